"""The package's import graph: no module-level import circle, and the three circles issue 23 named
(config -> envs.config -> scenes -> config, geodesic <-> passages, eval.cli <-> eval.demo) are gone
even counting the imports inside functions."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "rfsg"


def _modules() -> dict[str, Path]:
    mods = {}
    for p in ROOT.rglob("*.py"):
        name = ".".join(p.relative_to(ROOT.parent).with_suffix("").parts)
        mods[name.removesuffix(".__init__")] = p
    return mods


def import_graph(top_level_only: bool) -> dict[str, set[str]]:
    mods = _modules()
    graph = {}
    for name, path in mods.items():
        tree = ast.parse(path.read_text())
        out = set()
        for node in (tree.body if top_level_only else ast.walk(tree)):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("rfsg"):
                out |= {f"{node.module}.{a.name}" for a in node.names} | {node.module}
            elif isinstance(node, ast.Import):
                out |= {a.name for a in node.names}
        graph[name] = {m for m in out if m in mods and m != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_cycle_finder_finds_a_circle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_module_level_import_circle():
    assert cycles(import_graph(top_level_only=True)) == []


def test_the_named_circles_are_gone():
    graph = import_graph(top_level_only=False)
    found = cycles(graph)
    for pair in (("rfsg.envs.scenes", "rfsg.config"), ("rfsg.envs.geodesic", "rfsg.envs.passages"),
                 ("rfsg.eval.cli", "rfsg.eval.demo")):
        assert not any(set(pair) <= set(c) for c in found), (pair, found)
    assert "rfsg.config" not in graph["rfsg.envs.scenes"] and "rfsg.envs.geodesic" not in graph["rfsg.envs.passages"]
    assert "rfsg.eval.cli" not in graph["rfsg.eval.demo"]
