"""Drive an agent with rfsg.Navigator, the API a real robot would use.

The "robot" here is the embedded MiniWorld apartment, so the script runs anywhere; on a robot,
replace ``camera()`` and ``execute()`` with your camera and motion controller. The Navigator only
sees camera frames (any size: they are resized to the training resolution) and optional detections.

    python examples/navigator_example.py                     # the shipped RFSG agent
    python examples/navigator_example.py --checkpoint runs/my_run/ckpt/latest.pt
"""

from __future__ import annotations

import argparse
import dataclasses

from rfsg import Navigator


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", default=None, help="default: the agent shipped in the package")
    parser.add_argument("--device", default="auto", help="cpu, cuda, cuda:1, ... (auto: CUDA if present)")
    parser.add_argument("--split", default="test", help="shipped split of the agent's benchmark version")
    parser.add_argument("--difficulty", default="easy", help="easy, medium or hard; the set's first episode is run")
    args = parser.parse_args()

    nav = Navigator.from_checkpoint(args.checkpoint, device=args.device)

    from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_set_name
    from rfsg.envs.imagenav import ImageNavEnv

    episode = load_episodes(episode_set_path(shipped_set_name(nav.cfg.env.version, args.split, args.difficulty)))[0]
    env_cfg = dataclasses.replace(nav.cfg.env, max_steps=nav.cfg.eval.max_steps)  # the evaluation step limit
    env = ImageNavEnv(config=env_cfg, episodes=[episode], split=args.split)
    obs, info = env.reset(seed=nav.cfg.seed)

    def camera():
        return obs["rgb"]  # uint8 (H, W, 3); a robot's frame of another size is resized

    def detections():
        n = int(obs["num_detections"][0])
        return obs["detections"][:n]  # (n, 6): x1, y1, x2, y2 (normalised), confidence, class id

    nav.reset(obs["imagegoal"])  # the picture of where to go
    terminated = truncated = False
    step = 0
    while not (terminated or truncated):
        action = nav.act(camera(), detections())
        obs, _, terminated, truncated, info = env.step(action)  # execute(action) on a robot
        print(f"step {step:3d}: {Navigator.ACTIONS[action]:<13} distance to goal {info['distance_to_goal']:.2f} m")
        step += 1
    result = "reached the goal" if info.get("success") else "did not reach the goal"
    print(f"{result} after {info['steps']} steps (SPL {info['spl']:.2f})")


if __name__ == "__main__":
    main()
