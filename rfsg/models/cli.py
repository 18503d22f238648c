"""``rfsg model-info``: the policy's structure and its trainable parameter count."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("model-info", help="print the policy's structure summary and trainable parameter count")
    p.add_argument("--config", default=None, help="config YAML (default: built-in defaults)")
    p.add_argument("--full", action="store_true", help="print the whole module tree instead of the summary")
    p.add_argument("overrides", nargs="*", help="section.key=value overrides, e.g. env.resolution=64")
    p.set_defaults(func=_model_info)


def register_bench(bench_sub) -> None:
    """The model runtime benchmark lives in ``rfsg.models.perf_cli``."""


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
