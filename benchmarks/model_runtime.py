"""The paper's runtime table on this machine; the same as ``rfsg bench model`` (see rfsg/bench/runtime.py).

    python benchmarks/model_runtime.py --json model.json [--threads 1 2 --backends reference,fast,onnx --ablations]
"""

import argparse
import sys

from rfsg.bench.cli import register_bench

if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="model_runtime")
    register_bench(parser.add_subparsers(dest="bench"))
    args = parser.parse_args(["model", *sys.argv[1:]])
    sys.exit(args.func(args))
