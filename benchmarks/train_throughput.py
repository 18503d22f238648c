"""Training throughput benchmark; the same as ``rfsg bench train`` (see rfsg/rl/bench.py for what it measures).

    python benchmarks/train_throughput.py --json train.json [--configs configs/film.yaml,configs/rfsg.yaml --resolutions 64,128 --bf16 both]
"""

import argparse
import sys

from rfsg.rl.cli import register_bench

if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="train_throughput")
    register_bench(parser.add_subparsers(dest="bench"))
    args = parser.parse_args(["train", *sys.argv[1:]])
    sys.exit(args.func(args))
