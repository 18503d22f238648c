"""``rfsg bench model``: the paper's runtime table (``rfsg.bench.runtime``)."""

from __future__ import annotations


def register(sub) -> None:
    """No top-level command: the runtime table is a ``rfsg bench`` subcommand."""


def register_bench(bench_sub) -> None:
    p = bench_sub.add_parser("model", help="the paper's runtime table: ms/step per component, CPU 1 / all threads, GPU")
    p.add_argument("--json", metavar="PATH", help="also write the records (one per row x column x backend) as JSON")
    p.add_argument("--threads", type=int, nargs="+", default=None, help="CPU thread counts (default: 1 and all cores)")
    p.add_argument("--resolution", type=int, default=128)
    p.add_argument("--backends", default="reference,fast,onnx",
                   help="comma-separated: reference, fast, onnx, onnx_parallel, compile (slow to build), bf16")
    p.add_argument("--rounds", type=int, default=5, help="interleaved rounds over all cells")
    p.add_argument("--iters", type=int, default=20, help="batch-1 calls per cell per round")
    p.add_argument("--iters16", type=int, default=2, help="batch-16 calls per cell per round")
    p.add_argument("--episode", type=int, default=100, help="steps per episode (a new goal is encoded at each start)")
    p.add_argument("--ablations", action="store_true", help="also time each optimisation against what it replaces")
    p.add_argument("--no-gpu", action="store_true", help="skip the CUDA column even when a GPU is present")
    p.set_defaults(func=_bench_model)


def _bench_model(args) -> int:
    import json

    from rfsg.bench.runtime import BACKENDS, format_table, run
    from rfsg.errors import ConfigError

    backends = tuple(b.strip() for b in args.backends.split(",") if b.strip())
    bad = [b for b in backends if b not in BACKENDS]
    if bad:
        raise ConfigError(f"--backends: unknown {bad}; choose from {list(BACKENDS)}")
    result = run(args.threads, args.resolution, backends, args.rounds, args.iters, args.iters16, args.episode,
                 gpu=not args.no_gpu)
    m = result["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores, torch {m['torch']}, onnxruntime {m.get('onnxruntime', 'n/a')}, "
          f"GPU {m.get('gpu', 'none')}, load {m['load_avg_1m']:.1f}; {args.resolution} px, random weights")
    print(format_table(result["records"]))
    if args.ablations:
        from rfsg.bench.runtime import ablations, format_ablations

        result["ablations"] = ablations(args.resolution, 1, args.rounds, args.iters)
        print(format_ablations(result["ablations"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
        print(f"wrote {args.json}")
    return 0
