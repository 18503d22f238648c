"""Env throughput benchmark (same as ``rfsg bench env``): steps/s single-process and vectorised, 64 and 128 px.

    python benchmarks/env_throughput.py --json env.json
"""

import argparse

from rfsg.envs.bench import run

if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", help="write one record per setting (resolution, num_envs, steps_per_s, ...)")
    p.add_argument("--steps", type=int, default=1000, help="timed steps per setting")
    p.add_argument("--resolutions", type=int, nargs="+", default=[64, 128])
    p.add_argument("--num-envs", type=int, nargs="+", default=[1, 2, 4])
    a = p.parse_args()
    run(a.resolutions, a.num_envs, a.steps, a.json)
