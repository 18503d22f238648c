"""What the scene graph contributes to a trained RFSG checkpoint (issue: the scene graph must carry information).

usage: python benchmarks/graph_effect.py --checkpoint C [--split val --difficulty easy --episodes 50]
       [--json out.json]

Runs the checkpoint greedily on the same episodes twice, intact and with ``model.graph_zero=true``
(H_graph = 0, so F_env = 0; the memory is still built), and reports SR/SPL with 95% CIs for both and
the size of F_env against F_backbone at the compression layer's input, over every step of the intact
run: the ratio of their root-mean-square values, and of their norms per step. Under
``model.graph_scale=backbone`` that ratio is 1 by construction, so it also reports what the layer reads
of each: the RMS of the conv's output from F_env's input channels alone over that from F_backbone's
alone (the conv has no bias, so the two add up to its output).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

import numpy as np
import torch


def run(checkpoint: str, split: str, difficulty: str, episodes: int | None, num_envs: int,
        max_steps: int | None = None) -> dict:
    from rfsg.eval.evaluate import evaluate, resolve_config
    from rfsg.models.encoder import GRAPH_DIM

    overrides = ["eval.video=false", "eval.maps=false"] + ([f"eval.max_steps={max_steps}"] if max_steps else [])
    args = argparse.Namespace(checkpoint=checkpoint, config=None, split=split, difficulty=difficulty,
                              episodes=episodes, num_envs=num_envs, overrides=overrides)
    report = {"checkpoint": checkpoint, "split": split, "difficulty": difficulty}
    for name in ("intact", "graph_zero"):
        args.overrides = overrides + (["model.graph_zero=true"] if name == "graph_zero" else [])
        cfg, policy = resolve_config(args)
        if policy.encoder.scene_graph is None:
            raise SystemExit(f"{checkpoint} has no scene graph (model.scene_graph=false)")
        rms, ratio, read = [], [], []
        conv = policy.encoder.compression[0]

        def hook(_module, inputs):
            x = inputs[0].float()
            backbone, env = x[:, :-GRAPH_DIM], x[:, -GRAPH_DIM:]
            rms.append((env.pow(2).mean((1, 2, 3)).sqrt() / backbone.pow(2).mean((1, 2, 3)).sqrt()).numpy())
            ratio.append((env.flatten(1).norm(dim=1) / backbone.flatten(1).norm(dim=1)).numpy())
            w = conv.weight.float()
            from_env = torch.nn.functional.conv2d(env, w[:, -GRAPH_DIM:], padding=conv.padding)
            from_backbone = torch.nn.functional.conv2d(backbone, w[:, :-GRAPH_DIM], padding=conv.padding)
            read.append((from_env.pow(2).mean((1, 2, 3)).sqrt() / from_backbone.pow(2).mean((1, 2, 3)).sqrt()).numpy())

        handle = policy.encoder.compression.register_forward_pre_hook(hook)
        try:
            summary, _ = evaluate(dataclasses.replace(cfg, device="cpu"), policy, checkpoint=checkpoint,
                                  out=f"outputs/graph_effect/{name}", quiet=True)
        finally:
            handle.remove()
        o = summary["overall"]
        report[name] = {"n": o["n"], "sr": o["sr"], "sr_ci95": o["sr_ci95"], "spl": o["spl"], "spl_ci95": o["spl_ci95"]}
        if name == "intact":
            rms, ratio, read = np.concatenate(rms), np.concatenate(ratio), np.concatenate(read)
            report["f_env_over_f_backbone"] = {"steps": int(len(ratio)), "rms_ratio_mean": float(rms.mean()),
                                               "norm_ratio_mean": float(ratio.mean()),
                                               "norm_ratio_p10_p90": [float(np.percentile(ratio, 10)),
                                                                      float(np.percentile(ratio, 90))],
                                               "graph_scale": cfg.model.graph_scale,
                                               "conv_read_ratio_mean": float(read.mean())}
    return report


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--split", default="val")
    p.add_argument("--difficulty", default="easy")
    p.add_argument("--episodes", type=int, default=None, help="first N episodes per difficulty (default all)")
    p.add_argument("--num-envs", type=int, default=2)
    p.add_argument("--max-steps", type=int, default=None, help="episode step limit (default eval.max_steps, 500)")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    report = run(args.checkpoint, args.split, args.difficulty, args.episodes, args.num_envs, args.max_steps)
    for name in ("intact", "graph_zero"):
        r = report[name]
        print(f"{name:<11} n={r['n']}  SR {r['sr']:.3f} {r['sr_ci95']}  SPL {r['spl']:.3f} {r['spl_ci95']}")
    f = report["f_env_over_f_backbone"]
    print(f"F_env / F_backbone over {f['steps']} steps: RMS ratio {f['rms_ratio_mean']:.3f}, norm ratio "
          f"{f['norm_ratio_mean']:.3f} (10-90%: {f['norm_ratio_p10_p90'][0]:.3f}-{f['norm_ratio_p10_p90'][1]:.3f}), "
          f"graph_scale {f['graph_scale']}; what the compression conv reads of F_env over F_backbone (RMS of its "
          f"output from each): {f['conv_read_ratio_mean']:.4f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
