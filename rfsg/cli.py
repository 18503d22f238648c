"""The ``rfsg`` command line. Each subpackage registers its own subcommands (``rfsg.<pkg>.cli``)."""

from __future__ import annotations

import argparse
import importlib
import sys

# Each module defines register(sub) and register_bench(bench_sub).
CLI_MODULES = (
    "rfsg.envs.cli",
    "rfsg.envs.habitat.cli",
    "rfsg.models.cli",
    "rfsg.bench.cli",
    "rfsg.rl.cli",
    "rfsg.eval.cli",
    "rfsg.detect.cli",
)

DESCRIPTION = """\
Image-goal navigation with RFSG. Train and evaluate on the embedded MiniWorld apartments
(no dataset, no GPU needed) or on Habitat's Gibson/HM3D.

examples:
  rfsg demo                                       # evaluate the shipped agent, write a video and a map
  rfsg train --config configs/rfsg.yaml train.run_dir=runs/rfsg
  rfsg eval --checkpoint runs/rfsg/ckpt/latest.pt --split test
  rfsg bench env --json env.json
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rfsg", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"rfsg {__import__('rfsg').__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench = sub.add_parser("bench", help="benchmarks: env throughput, model runtime table, training throughput")
    bench_sub = bench.add_subparsers(dest="bench", metavar="BENCH")
    bench.set_defaults(func=lambda args: bench.print_help() or 2)
    for name in CLI_MODULES:
        module = importlib.import_module(name)
        module.register(sub)
        module.register_bench(bench_sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from rfsg.config import ConfigError

    try:
        rc = args.func(args)
    except ConfigError as e:
        print(f"rfsg: config error: {e}", file=sys.stderr)
        return 2
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
