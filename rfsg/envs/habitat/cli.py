"""``rfsg convert-checkpoint``: official FGPrompt / RFSG checkpoints -> rfsg checkpoints."""


def register(sub) -> None:
    p = sub.add_parser(
        "convert-checkpoint",
        help="import an official FGPrompt mid-fusion or RFSG checkpoint (habitat-baselines .pth)",
        description="Import an official checkpoint (keys 'actor_critic.*') into an rfsg checkpoint: FGPrompt "
                    "mid-fusion -> model.fusion=film, RFSG -> model.fusion=rfsg with the official options. The "
                    "result works with `rfsg eval --checkpoint` and `rfsg train --init-from`.")
    p.add_argument("checkpoint", help="official .pth file (e.g. FGPrompt's mid-fusion-r9.pth)")
    p.add_argument("--from", dest="source", choices=("fgprompt", "rfsg"), required=True, help="which code wrote it")
    p.add_argument("--out", required=True, help="rfsg checkpoint to write")
    p.add_argument("--config", default=None, help="base config for the non-model settings (e.g. configs/habitat/gibson.yaml)")
    p.add_argument("overrides", nargs="*", help="section.key=value overrides of the base config")
    p.set_defaults(func=_convert)


def _convert(args) -> int:
    from rfsg.config import load_config
    from rfsg.models.convert import ConversionError, convert_checkpoint

    base = load_config(args.config, args.overrides)
    try:
        summary = convert_checkpoint(args.checkpoint, args.out, args.source, base)
    except ConversionError as e:
        print(f"rfsg convert-checkpoint: {e}")
        return 1
    print(f"converted {summary['tensors']} tensors ({summary['source']}, {summary['num_actions']} actions, "
          f"model.fusion={summary['fusion']}) -> {summary['out']}")
    return 0


def register_bench(bench_sub) -> None:
    """No habitat benchmarks: habitat-sim is not installable on CPU-only machines."""


def inspect_official(path) -> int:
    """``rfsg episodes inspect`` for a habitat PointNav-v1 / ImageNav-v1 file."""
    from rfsg.envs.habitat.datasets import load_habitat_episodes, summarize

    s = summarize(load_habitat_episodes(path))
    print(f"{s['path']}: {s['format']}, {s['episodes']} episodes, {s['scenes']} scenes, {s['files']} files")
    if s["geodesic_distance"]:
        g = s["geodesic_distance"]
        print(f"  geodesic {g['min']:.2f}-{g['max']:.2f} m (mean {g['mean']:.2f})")
    if s["difficulty"]:
        print("  difficulty " + ", ".join(f"{k}: {v}" for k, v in s["difficulty"].items()))
    print(f"  goal radius {s['goal_radius']}, episodes with goal views: {s['with_views']}")
    return 0
