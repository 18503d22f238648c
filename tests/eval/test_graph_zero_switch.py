"""``rfsg eval ... model.graph_zero=true`` switches a trained policy's scene-graph output off (H_graph = 0)
while the memory is still built, in the reference and in the fast path alike."""

import argparse

import pytest
import torch

from rfsg.config import ConfigError
from rfsg.eval.evaluate import resolve_config
from rfsg.models.fast import FastPolicy
from tests.eval.conftest import write_random_checkpoint
from tests.models.helpers import random_obs


def _checkpoint(tmp_path, scene_graph: bool):
    return write_random_checkpoint(tmp_path / "p.pt", [f"model.scene_graph={str(scene_graph).lower()}"])


def test_graph_zero_switches_off_h_graph_and_keeps_the_memory(tmp_path):
    path = _checkpoint(tmp_path, scene_graph=True)
    _, intact = resolve_config(argparse.Namespace(checkpoint=str(path), config=None, overrides=[]))
    cfg, zeroed = resolve_config(argparse.Namespace(checkpoint=str(path), config=None,
                                                    overrides=["model.graph_zero=true"]))
    assert cfg.model.graph_zero and zeroed.encoder.scene_graph.zero_output and not intact.encoder.scene_graph.zero_output
    g = torch.Generator().manual_seed(1)
    goal = random_obs((2,), 64, g)["imagegoal"]
    obs = [{**random_obs((2,), 64, g), "imagegoal": goal} for _ in range(4)]
    outs = {}
    for name, policy in (("intact", intact), ("zeroed", zeroed)):
        ref_state = policy.initial_state(2, "cpu")
        fast = FastPolicy(policy)
        fast_state = fast.initial_state(2, "cpu")
        prev, h = torch.zeros(2, 1, dtype=torch.long), []
        for t, o in enumerate(obs):
            masks = torch.full((2, 1), float(t > 0))
            graph = {k: v for k, v in ref_state.items() if k != "rnn"}
            with torch.no_grad():
                h.append(policy.encoder.scene_graph.step(o, graph, masks)[0])
                v1, a1, l1, ref_state = policy.act(o, ref_state, prev, masks, deterministic=True)
            v2, a2, l2, fast_state = fast.act(o, fast_state, prev, masks, deterministic=True)
            torch.testing.assert_close(v1, v2, atol=1e-5, rtol=0)
            prev = a1
        outs[name] = (torch.stack(h), ref_state)
    assert outs["zeroed"][0].abs().max() == 0 and outs["intact"][0].abs().max() > 0
    for key in ("graph_nodes", "graph_valid", "graph_adj"):  # the memory is built the same way
        torch.testing.assert_close(outs["zeroed"][1][key], outs["intact"][1][key])
    assert not torch.allclose(outs["zeroed"][1]["rnn"], outs["intact"][1]["rnn"])


def test_graph_zero_without_a_graph_is_an_error(tmp_path):
    path = _checkpoint(tmp_path, scene_graph=False)
    with pytest.raises(ConfigError, match="graph_zero"):
        resolve_config(argparse.Namespace(checkpoint=str(path), config=None, overrides=["model.graph_zero=true"]))
