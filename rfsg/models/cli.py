"""``rfsg model-info`` (the policy's structure and its trainable parameter count) and ``rfsg export --onnx``."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("model-info", help="print the policy's structure summary and trainable parameter count")
    p.add_argument("--config", default=None, help="config YAML (default: built-in defaults)")
    p.add_argument("--full", action="store_true", help="print the whole module tree instead of the summary")
    p.add_argument("overrides", nargs="*", help="section.key=value overrides, e.g. env.resolution=64")
    p.set_defaults(func=_model_info)
    p = sub.add_parser("export", help="export a trained policy's per-step network (ONNX) for onnxruntime")
    p.add_argument("--onnx", action="store_true", help="write ONNX (the only format so far)")
    p.add_argument("--checkpoint", required=True, help="training checkpoint (.pt) to export")
    p.add_argument("--out", required=True, help="step graph path (.onnx); the goal encoder goes to <stem>.goal.onnx")
    p.add_argument("--check", action="store_true", help="run 20 steps in torch and onnxruntime and print the max abs difference")
    p.set_defaults(func=_export)


def register_bench(bench_sub) -> None:
    """The model runtime table (``rfsg bench model``) lives in ``rfsg.bench.cli``."""


def summary_lines(policy) -> list[str]:
    """One line per top-level block and per encoder part: name, trainable and frozen parameter counts."""

    def counts(module):
        train = sum(p.numel() for p in module.parameters() if p.requires_grad)
        frozen = sum(p.numel() for p in module.parameters() if not p.requires_grad)
        return train, frozen

    lines = [f"{'module':<40}{'trainable':>12}{'frozen':>12}"]
    blocks = [(f"encoder.{n}", m) for n, m in policy.encoder.named_children()]
    blocks += [(n, m) for n, m in policy.named_children() if n != "encoder"]
    for name, module in blocks:
        train, frozen = counts(module)
        lines.append(f"{name + ' (' + type(module).__name__ + ')':<40}{train:>12,}{frozen:>12,}")
    return lines


def _model_info(args) -> int:
    from rfsg.config import load_config
    from rfsg.models import build_policy
    from rfsg.models.policy import trainable_parameters

    cfg = load_config(args.config, args.overrides)
    policy = build_policy(cfg, device="cpu")
    m = cfg.model
    print(f"fusion={m.fusion} distill={m.distill}({m.distill_loss}) scene_graph={m.scene_graph} "
          f"resolution={cfg.env.resolution} num_actions={cfg.env.num_actions}")
    print(policy if args.full else "\n".join(summary_lines(policy)))
    print(f"trainable parameters: {trainable_parameters(policy)}")
    return 0


def _export(args) -> int:
    import sys

    if not args.onnx:
        print("rfsg export: choose a format; --onnx is the only one", file=sys.stderr)
        return 2
    from rfsg.models.export import export_checkpoint

    step, goal = export_checkpoint(args.checkpoint, args.out)
    print(f"wrote {step} (step) and {goal} (goal encoder)")
    if args.check:
        from rfsg.models.export import parity_check
        from rfsg.rl.checkpoint import load_policy

        policy, _ = load_policy(args.checkpoint, "cpu")
        print(f"max abs difference torch vs onnxruntime over 20 steps: {parity_check(policy, step, steps=20):.2e}")
    return 0
