"""STOP rules that read more than one frame, replayed exactly on an agent's own traces: would a switch that
integrates its evidence over time stop the runs that hover at the goal?

The traces are ``rfsg diagnose --sample-moves --json`` files (greedy STOP, moves drawn from a seeded
generator). The generator draws a move at every step whether or not the agent STOPs, and the env is
deterministic, so a rule that STOPs wherever the agent did *or* wherever its own condition holds plays the
very steps of the trace up to its first STOP: the replay is exact, with no new rollout. Each rule's
condition reads the trace's P(STOP) (the switch's s):

- ``p>T``: P(STOP) above T at that step (a lower operating point);
- ``meanK>T``: the mean P(STOP) over the last K steps (fewer at the episode's start) above T;
- ``NofK>T``: at least N of the last K steps with P(STOP) above T.

A STOP succeeds where the trace's geodesic distance at that step is within the success distance
(``rfsg.envs.task.is_success``). For each rule: SR (overall and by difficulty), wrong STOPs and never STOPs
over the episodes, and SR's paired difference from the agent's own (bootstrap over episodes, 95%).

usage: python benchmarks/stop_rules.py --agent LABEL=EASY.json.gz,MEDIUM.json.gz ... [--rule p>0.2 ...]
           [--docs PAGE --snippet NAME]
"""

from __future__ import annotations

import argparse
import re

import numpy as np

from rfsg.bench.docs import labelled, write_block
from rfsg.envs.task import is_success
from rfsg.eval.diagnose import read_report
from rfsg.eval.metrics import bootstrap_interval

RULES = ("p>0.3", "p>0.2", "p>0.15", "mean5>0.2", "mean5>0.15", "mean10>0.15", "mean10>0.1", "mean20>0.1",
         "3of10>0.2", "5of20>0.15")
"""Fixed before the replay: operating points below the switch's and windows of 5 to 20 steps (the runs
that hover spend 100 to 340 steps within the success distance)."""
_RULE = re.compile(r"^(?:(p)|mean(\d+)|(\d+)of(\d+))>([0-9.]+)$")


def condition(rule: str, p: np.ndarray) -> np.ndarray:
    """(T,) P(STOP) of one episode -> (T,) bool: where ``rule``'s own condition holds."""
    m = _RULE.match(rule)
    if m is None:
        raise SystemExit(f"{rule!r}: a rule is p>T, meanK>T or NofK>T (e.g. p>0.2, mean10>0.15, 3of10>0.2)")
    single, mean_k, n, k, t = m.groups()
    t = float(t)
    if single:
        return p > t
    if mean_k:
        total, count = _last(p, int(mean_k))
        return total / count > t
    n, k = int(n), int(k)
    if not 0 < n <= k:
        raise SystemExit(f"{rule!r}: the rule N of K needs 0 < N <= K")
    return _last(p > t, k)[0] >= n


def _last(x: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """At each step, the sum of ``x`` over the last ``k`` steps and how many steps that is (fewer at the start)."""
    c = np.cumsum(np.concatenate([[0.0], x]))
    i = np.arange(1, len(x) + 1)
    lo = np.maximum(i - k, 0)
    return c[i] - c[lo], i - lo


def outcome(distance, stopped: bool, fires, success_distance: float) -> str:
    """"success", "wrong" or "never": how a run whose steps were ``distance`` (m to the goal at each step)
    ends when it STOPs wherever the agent did (at its last step if ``stopped``) or at the first step where
    ``fires`` (bool per step, or None for the agent's own STOP) holds."""
    stop = len(distance) - 1 if stopped else None
    if fires is not None:
        fired = np.flatnonzero(fires)
        if len(fired) and (stop is None or fired[0] < stop):
            stop = int(fired[0])
    if stop is None:
        return "never"
    return "success" if is_success(True, distance[stop], success_distance) else "wrong"


def replay(episode: dict, rule: str | None, success_distance: float) -> str:
    """The outcome of a trace's ``episode`` under "the agent's STOP or ``rule``" (None: the agent's own)."""
    fires = None if rule is None else condition(rule, np.asarray(episode["p_stop"], float))
    return outcome(episode["distance"], episode["stopped"], fires, success_distance)


def load(paths: list[str]) -> tuple[list[dict], float]:
    episodes, distances = [], set()
    for path in paths:
        d = read_report(path)
        if not d.get("sample_moves"):
            raise SystemExit(f"{path}: a trace of greedy moves; the replay is exact only for sampled moves "
                             "(rfsg diagnose --sample-moves)")
        distances.add(d["success_distance"])
        episodes += [dict(e, difficulty=d["difficulty"]) for e in d["episodes"]]
    if len(distances) != 1:
        raise SystemExit(f"{paths}: traces of different success distances {sorted(distances)}")
    return episodes, distances.pop()


def rows(label: str, episodes: list[dict], success_distance: float, rules, difficulties) -> list[str]:
    own = np.array([replay(e, None, success_distance) for e in episodes])
    of = np.array([e["difficulty"] for e in episodes])
    out = []
    for rule in (None, *rules):
        o = own if rule is None else np.array([replay(e, rule, success_distance) for e in episodes])
        sr = (o == "success").mean()
        if rule is None:
            diff = "—"
        else:
            ci = bootstrap_interval((o == "success").astype(float) - (own == "success"))
            diff = f"{sr - (own == 'success').mean():+.3f}" + ("" if ci is None else f" [{ci[0]:+.3f}, {ci[1]:+.3f}]")
        by = " | ".join(f"{(o[of == d] == 'success').mean():.3f}" if (of == d).any() else "—" for d in difficulties)
        out.append(f"| {label} | {'its own STOP' if rule is None else 'own or ' + rule} | {sr:.3f} | {diff} | {by} | "
                   f"{(o == 'wrong').mean():.3f} | {(o == 'never').mean():.3f} |")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--agent", action="append", required=True, metavar="LABEL=TRACE[,TRACE...]")
    p.add_argument("--rule", action="append", help=f"a rule (repeatable; default: {', '.join(RULES)})")
    p.add_argument("--docs")
    p.add_argument("--snippet", default="agents")
    args = p.parse_args(argv)
    rules = args.rule or RULES
    for r in rules:
        condition(r, np.zeros(1))
    agents = []
    for spec in args.agent:
        label, paths = labelled(spec, "TRACE[,TRACE...]")
        agents.append((label, *load(paths.split(","))))
    difficulties = list(dict.fromkeys(e["difficulty"] for _, episodes, _ in agents for e in episodes))
    lines = ["| agent | STOP rule | SR | SR − its own [95% CI] | " + " | ".join(f"SR {d}" for d in difficulties)
             + " | wrong STOPs | never STOPs |", "|---" * (6 + len(difficulties)) + "|"]
    counts = []
    for label, episodes, sd in agents:
        counts.append(f"{label}: {len(episodes)}")
        lines += rows(label, episodes, sd, rules, difficulties)
    text = (f"Episodes ({'; '.join(counts)}) replayed exactly under each rule; paired bootstrap over episodes "
            f"(written by benchmarks/stop_rules.py)\n\n" + "\n".join(lines) + "\n")
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- stop_rules:{args.snippet} -->\n", "<!-- /stop_rules -->", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
