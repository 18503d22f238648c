"""eval.sample_moves: STOP stays the greedy decision, the moves are drawn from the policy's move
probabilities, and the summary records it (with the STOP switch's threshold)."""

import dataclasses

import pytest
import torch

from rfsg.errors import ConfigError
from rfsg.eval.agents import PolicyAgent, load_policy
from rfsg.eval.config import EvalConfig
from rfsg.eval.evaluate import make_eval_envs, run_config, select_episodes
from rfsg.eval.runner import run_episodes
from rfsg.models.policy import greedy_stop_sampled_moves


def test_stop_stays_greedy_and_moves_follow_their_probabilities():
    logits = torch.log(torch.tensor([[0.5, 0.3, 0.1, 0.1],     # STOP is the argmax: always STOP
                                     [0.2, 0.2, 0.6, 0.0],     # moves 1 / 2 in 1 : 3, never 3
                                     [0.01, 0.33, 0.33, 0.33]]).clamp_min(1e-12))
    g = torch.Generator().manual_seed(0)
    draws = torch.stack([greedy_stop_sampled_moves(logits, g) for _ in range(4000)])
    assert (draws[:, 0] == 0).all()
    assert (draws[:, 1:] != 0).all()  # STOP is never drawn where it is not the argmax
    row = draws[:, 1]
    assert (row == 3).sum() == 0
    assert (row == 1).float().mean().item() == pytest.approx(0.25, abs=0.03)
    counts = torch.bincount(draws[:, 2], minlength=4)[1:].float() / 4000
    assert counts.tolist() == pytest.approx([1 / 3] * 3, abs=0.03)
    # reproducible from the generator's seed; another seed draws otherwise
    a = greedy_stop_sampled_moves(logits.repeat(50, 1), torch.Generator().manual_seed(1))
    b = greedy_stop_sampled_moves(logits.repeat(50, 1), torch.Generator().manual_seed(1))
    c = greedy_stop_sampled_moves(logits.repeat(50, 1), torch.Generator().manual_seed(2))
    assert torch.equal(a, b) and not torch.equal(a, c)


@pytest.mark.parametrize("temperature", [0.5, 2.0])
def test_move_temperature_draws_from_the_tempered_softmax_and_stop_stays_greedy(temperature):
    """eval.move_temperature: moves 1 / 2 / 3 at probabilities 0.2 / 0.6 / 0.2 (STOP 0 not the argmax) are
    drawn in proportion to p ** (1 / T), by hand; the row where STOP is the argmax still STOPs."""
    logits = torch.log(torch.tensor([[0.0, 0.2, 0.6, 0.2], [0.7, 0.1, 0.1, 0.1]]).clamp_min(1e-12))
    g = torch.Generator().manual_seed(0)
    draws = torch.stack([greedy_stop_sampled_moves(logits, g, temperature) for _ in range(6000)])
    assert (draws[:, 1] == 0).all() and (draws[:, 0] != 0).all()
    w = torch.tensor([0.2, 0.6, 0.2]) ** (1 / temperature)
    counts = torch.bincount(draws[:, 0], minlength=4)[1:].float() / 6000
    assert counts.tolist() == pytest.approx((w / w.sum()).tolist(), abs=0.02)
    # control: at 1 the draws are exactly those of the untempered call, seed for seed
    one = greedy_stop_sampled_moves(logits.repeat(50, 1), torch.Generator().manual_seed(1), 1.0)
    assert torch.equal(one, greedy_stop_sampled_moves(logits.repeat(50, 1), torch.Generator().manual_seed(1)))


@pytest.mark.parametrize("kwargs", [dict(sample_moves=True, move_temperature=0.0),
                                    dict(sample_moves=False, move_temperature=0.5)])
def test_a_move_temperature_without_sampled_moves_or_at_zero_is_named(kwargs):
    with pytest.raises(ConfigError, match="'eval.move_temperature'"):
        EvalConfig(**kwargs).validate()


def test_sample_moves_needs_greedy_actions():
    with pytest.raises(ConfigError, match="eval.deterministic=true"):
        EvalConfig(deterministic=False, sample_moves=True).validate()


def test_episodes_with_sampled_moves(random_checkpoint):
    """The random-weights policy on 3 test episodes: sampled moves change the actions against greedy,
    are the same for the same seed, and STOP is taken only where greedy would take it."""
    policy, cfg = load_policy(random_checkpoint, torch.device("cpu"))
    cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, split="test", episodes=1, num_envs=1,
                                                            max_steps=40))
    episodes = select_episodes(cfg)
    envs = make_eval_envs(cfg, episodes)
    try:
        rc = run_config(cfg)
        greedy = run_episodes(PolicyAgent(policy, torch.device("cpu")), rc, episodes, envs)
        moves = [run_episodes(PolicyAgent(policy, torch.device("cpu"), sample_moves=True, seed=s), rc, episodes, envs)
                 for s in (0, 0, 1)]
    finally:
        envs.close()
    acts = [[list(r.actions) for r in runs] for runs in moves]
    assert acts[0] == acts[1] and acts[0] != acts[2]
    assert acts[0] != [list(r.actions) for r in greedy]
    assert len({a for ep in acts[0] for a in ep} - {0}) >= 2  # more than one move is drawn


def test_summary_records_sample_moves_and_the_switch_threshold():
    from rfsg.config import load_config
    from rfsg.eval.evaluate import settings_of
    from rfsg.eval.metrics import format_settings

    cfg = load_config(None, ["model.stop_switch=true", "model.supervision=true", "model.stop_threshold=0.15",
                             "eval.sample_moves=true"])
    s = settings_of(cfg)
    assert s["sample_moves"] is True and s["stop_threshold"] == 0.15
    assert "greedy STOP, sampled moves" in format_settings(s) and "threshold 0.15" in format_settings(s)
    assert "stop_threshold" not in settings_of(load_config(None, []))
    assert "move_temperature" not in s and "temperature" not in format_settings(s)
    tempered = settings_of(load_config(None, ["eval.sample_moves=true", "eval.move_temperature=0.7"]))
    assert tempered["move_temperature"] == 0.7 and "sampled moves (seed 100, temperature 0.7)" in format_settings(tempered)


def test_make_agent_takes_the_move_temperature():
    from rfsg.config import load_config
    from rfsg.eval.agents import make_agent

    cfg = load_config(None, ["eval.sample_moves=true", "eval.move_temperature=0.7"])
    class Logits:  # stands for a torch policy: the fast path's forward_step is all PolicyAgent checks for
        forward_step = None

    assert make_agent("policy", cfg, "cpu", policy=Logits()).move_temperature == 0.7
