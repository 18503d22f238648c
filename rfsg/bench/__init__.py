"""Benchmark harnesses that are not part of the library's inference or training paths.

``rfsg.bench.runtime`` is the paper's runtime table (``rfsg bench model``); the env and training
throughput benchmarks stay next to what they time (``rfsg.envs.bench``, ``rfsg.rl.bench``);
``rfsg.bench.docs`` writes the benchmark scripts' measurements into the docs.
Import-light: nothing here imports torch at import time.
"""
