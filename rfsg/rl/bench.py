"""``rfsg bench train``: training throughput and peak memory (also ``benchmarks/train_throughput.py``).

Two measurements per (model config, resolution, precision, algorithm), each in a fresh subprocess so
that peak RSS belongs to that configuration alone:

- **end-to-end**: the real trainer (MiniWorld envs, rollouts, GAE, update) for 1 warm-up + k
  updates; frames/s = env steps / (rollout + update time) over the timed updates, read from the run's
  metrics.jsonl.
- **learner**: the update alone on a full rollout buffer (random images, real recurrent states);
  samples/s = ppo_epochs * T * N / update time, i.e. observation+goal pairs through forward+backward,
  the unit of the reference numbers in docs/training.md.

Algorithms (``--algos``): ``ppo`` is the config as it is (``train.algo=ppo``); ``il`` is the DAgger
loop (``train.algo=il``) with the goal-relative supervision head on (``model.supervision=true``), so
its env workers also compute the expert's action and the goal-relative targets, and its learner-only
buffer holds those labels (``RolloutStorage(label_template=...)``, as the trainer's ``_labels``);
``il_buffer`` is ``il`` with the aggregation buffer (rfsg.rl.aggregate: the last 64 episodes, 4 extra
minibatches per update), whose learner-only rollout ends an episode at each half so that the buffer
holds whole episodes. Learner samples/s counts every (observation, goal) step through forward and
backward, buffer steps included; end to end it is read from the run's ``perf/learner_samples``, so
one run gives the learner's rate and the rendered frames/s side by side.
Rollouts run with ``train.rollout_threads`` torch threads (``--rollout-threads``), the update with
``train.num_threads`` (``--threads``).

Peak memory: the learner process's max RSS (env workers excluded), and ``torch.cuda.max_memory_allocated``
on CUDA.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _peak_memory(device) -> dict:
    import torch

    out = {"peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    if device.type == "cuda":
        out["cuda_max_allocated_mb"] = torch.cuda.max_memory_allocated(device) / 2**20
    return out


ALGOS = ("ppo", "il", "il_buffer")
ALGO_OVERRIDES = {"ppo": ["train.algo=ppo"], "il": ["train.algo=il", "model.supervision=true"],
                  "il_buffer": ["train.algo=il", "model.supervision=true", "il.buffer_episodes=64", "il.buffer_passes=4"]}
"""What each ``--algos`` entry sets on top of the model config."""


def _config(spec: dict, run_dir: str):
    from rfsg.config import load_config

    T, N = spec["num_steps"], spec["num_envs"]
    return load_config(spec["config"], [
        f"env.resolution={spec['resolution']}", f"device={spec['device']}",
        f"train.num_envs={N}", f"ppo.num_steps={T}", f"train.total_frames={T * N * (1 + spec['updates'])}",
        f"train.bf16={spec['bf16']}", f"train.num_threads={spec['threads']}",
        f"train.rollout_threads={spec['rollout_threads']}", f"train.run_dir={run_dir}",
        "train.log_interval=1", "train.progress=false", f"train.checkpoint_interval={10**6}",
        *ALGO_OVERRIDES[spec["algo"]],
    ])


def _end_to_end(spec: dict) -> dict:
    from rfsg.rl.trainer import Trainer

    with tempfile.TemporaryDirectory() as run_dir:
        trainer = Trainer(_config(spec, run_dir))
        try:
            trainer.train()
        finally:
            trainer.close()
        rows = [json.loads(line) for line in open(Path(run_dir) / "metrics.jsonl")][1:]
        steps = spec["num_steps"] * spec["num_envs"] * len(rows)
        rollout = sum(r["perf/rollout_s"] for r in rows)
        update = sum(r["perf/update_s"] for r in rows)
        return {"frames_per_s": steps / (rollout + update), "rollout_frames_per_s": steps / rollout,
                "learner_samples_per_s": sum(r["perf/learner_samples"] for r in rows) / update,
                "samples_per_update": sum(r["perf/learner_samples"] for r in rows) / len(rows),
                "update_s": update / len(rows), **_peak_memory(trainer.device)}


def _learner(spec: dict) -> dict:
    import torch

    from rfsg.config import resolve_device
    from rfsg.envs.supervision import GOAL_RELATIVE
    from rfsg.models import build_policy
    from rfsg.models.fast import FastPolicy
    from rfsg.rl.aggregate import EpisodeBuffer
    from rfsg.rl.il import make_learner, stores_labels
    from rfsg.rl.rollout import RolloutStorage

    cfg = _config(spec, "unused")
    torch.set_num_threads(spec["threads"])
    torch.manual_seed(0)
    device = resolve_device(cfg.device)
    policy = build_policy(cfg).to(device).eval()
    T, N, R = spec["num_steps"], spec["num_envs"], spec["resolution"]
    k = cfg.env.max_detections
    obs = {"rgb": torch.randint(0, 256, (N, R, R, 3), dtype=torch.uint8, device=device),
           "imagegoal": torch.randint(0, 256, (N, R, R, 3), dtype=torch.uint8, device=device),
           "detections": torch.zeros(N, k, 6, device=device),
           "num_detections": torch.zeros(N, 1, dtype=torch.long, device=device)}
    every = max(1, T // 2) if cfg.il.buffer_episodes else T + 1  # episode length in the learner-only rollout

    def labels():  # what the trainer stores with each step (random values: runtime only)
        if not stores_labels(cfg):
            return None
        out = {"expert_action": torch.randint(0, cfg.env.num_actions, (N, 1), device=device),
               "goal_relative": torch.randn(N, len(GOAL_RELATIVE), device=device)}
        if cfg.il.teacher:
            out["teacher_log_probs"] = torch.log_softmax(torch.randn(N, policy.num_actions, device=device), -1)
        return out

    # Fill the buffer as the trainer does: act through the fast step, store the policy's own state keys.
    actor = FastPolicy(policy)
    keys = tuple(policy.initial_state(1, device))
    act_state = actor.initial_state(N, device)
    state = {k: act_state[k] for k in keys}
    storage = RolloutStorage(T, N, obs, state, device, label_template=labels())
    storage.start(obs, state, labels())
    with torch.no_grad():
        for t in range(T):
            o, _, pa, m = storage.current()
            value, action, log_prob, act_state = actor.act(o, act_state, pa, m)
            storage.insert(o, {k: act_state[k] for k in keys}, action, log_prob, value,
                           torch.randn(N, 1, device=device), torch.full((N, 1), float(t % every == every - 1), device=device),
                           torch.zeros(N, 1, device=device), labels())
        storage.compute_returns(policy.get_value(*storage.current()), 0.99, 0.95)
    buffer = EpisodeBuffer(cfg.il.buffer_episodes, N)
    if cfg.il.buffer_episodes:
        buffer.add_rollout(storage)
    learner = dict(bf16=spec["bf16"], supervision_coef=cfg.train.supervision_coef,
                   stop_coef=cfg.train.stop_coef)
    ppo = make_learner(policy, cfg, **learner)
    times = []
    for _ in range(1 + spec["updates"]):
        extra = buffer.minibatches(cfg.il.buffer_passes, T, max(1, N // cfg.ppo.num_mini_batch), device)
        t0 = time.perf_counter()
        samples = ppo.update(storage, extra)["samples"]
        if device.type == "cuda":
            torch.cuda.synchronize(device)
        times.append(time.perf_counter() - t0)
    per_update = sorted(times[1:])[len(times[1:]) // 2]
    return {"samples_per_s": samples / per_update, "samples_per_update": samples, "update_s": per_update,
            "bytes_per_step": storage.bytes_per_step, **_peak_memory(device)}


def _one(spec: dict) -> dict:
    return _learner(spec) if spec["kind"] == "learner" else _end_to_end(spec)


def run_benchmark(args) -> list[dict]:
    precisions = {"off": [False], "on": [True], "both": [False, True]}[args.bf16]
    results = []
    env = {**os.environ, "OMP_NUM_THREADS": str(args.threads)}
    algos = [a.strip() for a in args.algos.split(",") if a.strip()]
    bad = [a for a in algos if a not in ALGOS]
    if bad or not algos:
        from rfsg.errors import ConfigError

        raise ConfigError(f"--algos: unknown {bad or algos}; choose from {list(ALGOS)}")
    missing = [c for c in args.configs.split(",") if not Path(c).is_file()]
    if missing:
        from rfsg.errors import ConfigError

        raise ConfigError(f"--configs: no such config file {', '.join(missing)}; pass YAML paths such as "
                          "configs/film.yaml,configs/rfsg.yaml")
    for config in args.configs.split(","):
        for res in (int(r) for r in args.resolutions.split(",")):
            for bf16 in precisions:
                for kind in args.kinds.split(","):
                    for algo in algos:  # side by side: the same model, resolution and precision
                        spec = {"kind": kind, "algo": algo, "model": Path(config).stem,
                                "config": str(Path(config).resolve()), "resolution": res, "bf16": bf16,
                                "num_envs": args.num_envs, "num_steps": args.num_steps, "updates": args.updates,
                                "threads": args.threads, "rollout_threads": args.rollout_threads,
                                "device": args.device}
                        proc = subprocess.run([sys.executable, "-m", "rfsg.rl.bench", json.dumps(spec)], env=env,
                                              capture_output=True, text=True)
                        if proc.returncode != 0:
                            print(proc.stderr[-3000:], file=sys.stderr)
                            raise RuntimeError(f"benchmark failed for {spec}")
                        row = {**spec, **json.loads(proc.stdout.strip().splitlines()[-1])}
                        results.append(row)
                        _print_row(row)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return results


def _print_row(r: dict) -> None:
    rate = (f"{r['frames_per_s']:7.1f} frames/s (rollout {r['rollout_frames_per_s']:.0f}), learner "
            f"{r['learner_samples_per_s']:.0f} samples/s" if r["kind"] == "end_to_end" else f"{r['samples_per_s']:7.1f} samples/s")
    mem = f"peak RSS {r['peak_rss_mb']:.0f} MB" + (f", CUDA {r['cuda_max_allocated_mb']:.0f} MB"
                                                   if "cuda_max_allocated_mb" in r else "")
    print(f"{r['kind']:10s} {r['algo']:9s} {r['model']:5s} {r['resolution']:4d}px {'bf16' if r['bf16'] else 'fp32'}  "
          f"{rate}  update {r['update_s']:.2f}s  {mem}", flush=True)


if __name__ == "__main__":
    print(json.dumps(_one(json.loads(sys.argv[1]))))
