"""rfsg.rl.aggregate: the buffer keeps whole episodes only, its minibatches have the rollout's layout
with every episode from a zero state, and the DAgger loss on them equals a hand computation."""

import pytest
import torch
import torch.nn.functional as F

from rfsg.config import ConfigError, load_config
from rfsg.rl.aggregate import EpisodeBuffer
from rfsg.rl.config import ILConfig
from rfsg.rl.il import il_loss
from rfsg.rl.rollout import RolloutStorage

N, T = 2, 6


def _storage():
    obs = {"rgb": torch.zeros(N, 2, 2, 3, dtype=torch.uint8)}
    state = {"rnn": torch.zeros(N, 1, 4)}
    labels = {"expert_action": torch.zeros(N, 1, dtype=torch.long)}
    return RolloutStorage(T, N, obs, state, "cpu", label_template=labels)


def _fill(st, ends, first_id):
    """One rollout; obs rgb[0,0,0] = a step counter (unique per step), ``ends[i]`` the steps at which env
    i's episode ends. Returns the counter after the last step."""
    c = first_id
    for t in range(T):
        obs = {"rgb": torch.zeros(N, 2, 2, 3, dtype=torch.uint8)}
        ended = torch.tensor([[float(t in ends[i])] for i in range(N)])
        lab = {"expert_action": torch.tensor([[(c + i) % 4] for i in range(N)])}
        for i in range(N):
            obs["rgb"][i, 0, 0, 0] = c + 1 + i
        st.insert(obs, {"rnn": torch.randn(N, 1, 4)}, torch.tensor([[1], [2]]), torch.zeros(N, 1),
                  torch.zeros(N, 1), torch.zeros(N, 1), ended, torch.zeros(N, 1), lab)
        c += N
    return c


def _ids(ep):
    return ep["obs"]["rgb"][:, 0, 0, 0].tolist()


def test_buffer_keeps_whole_episodes_across_rollouts():
    st, buf = _storage(), EpisodeBuffer(10, N)
    st.start({"rgb": torch.zeros(N, 2, 2, 3, dtype=torch.uint8)}, {"rnn": torch.zeros(N, 1, 4)},
             {"expert_action": torch.zeros(N, 1, dtype=torch.long)})
    c = _fill(st, [{2}, set()], 0)        # env 0: an episode of steps 0-2, then one running on; env 1 runs on
    buf.add_rollout(st)
    assert len(buf) == 1 and len(buf.episodes[0]["masks"]) == 3
    assert buf.episodes[0]["masks"][:, 0].tolist() == [0.0, 1.0, 1.0]
    st.after_update()
    _fill(st, [{1}, {4}], c)               # env 0's second episode ends at step 1 of rollout 2 (3 + 2 steps)
    buf.add_rollout(st)
    lengths = sorted(len(e["masks"]) for e in buf.episodes)
    assert lengths == [3, 5, 11]           # env 1: 6 + 5 steps, joined across the rollouts
    for ep in buf.episodes:                # whole: one start, at the first step, and ended at the last
        assert ep["masks"][0, 0] == 0 and (ep["masks"][1:, 0] == 1).all()
        assert "rnn" not in ep["states"]
    buf.clear()
    st.after_update()
    _fill(st, [{0}, set()], 100)           # after a clear, the episode in progress is not whole: dropped
    buf.add_rollout(st)
    assert len(buf) == 0


def test_minibatches_lay_whole_episodes_end_to_end():
    st, buf = _storage(), EpisodeBuffer(10, N)
    st.start({"rgb": torch.zeros(N, 2, 2, 3, dtype=torch.uint8)}, {"rnn": torch.zeros(N, 1, 4)},
             {"expert_action": torch.zeros(N, 1, dtype=torch.long)})
    _fill(st, [{1, 3, 5}, {2, 5}], 0)
    buf.add_rollout(st)
    episodes = {tuple(_ids(e)) for e in buf.episodes}
    torch.manual_seed(0)
    batches = list(buf.minibatches(3, 7, 4))
    assert len(batches) == 3
    for b in batches:
        assert b["masks"].shape == (7, 4, 1) and b["obs"]["rgb"].shape == (7, 4, 2, 2, 3)
        assert torch.equal(b["states"]["rnn"], torch.zeros(7, 4, 1, 4))
        for col in range(4):
            m, ids = b["masks"][:, col, 0], b["obs"]["rgb"][:, col, 0, 0, 0].tolist()
            assert m[0] == 0
            starts = [t for t in range(7) if m[t] == 0] + [7]
            for a, z in zip(starts, starts[1:]):
                run = tuple(ids[a:z])
                # a whole stored episode, or (the last one) its beginning
                assert run in episodes or (z == 7 and any(e[:len(run)] == run for e in episodes))
    assert list(EpisodeBuffer(4, N).minibatches(2, 7, 4)) == []  # empty: no extra batch


def test_il_loss_on_a_buffer_batch_by_hand():
    st, buf = _storage(), EpisodeBuffer(10, N)
    st.start({"rgb": torch.zeros(N, 2, 2, 3, dtype=torch.uint8)}, {"rnn": torch.zeros(N, 1, 4)},
             {"expert_action": torch.zeros(N, 1, dtype=torch.long)})
    _fill(st, [{2, 5}, {5}], 0)
    buf.add_rollout(st)
    torch.manual_seed(1)
    batch = next(buf.minibatches(1, 5, 2))
    logits = torch.randn(5, 2, 4)
    out = {"logits": logits, "value": torch.zeros(5, 2, 1), "aux_losses": {}}
    cfg = ILConfig(inflection_weight=3.0, value_loss_coef=0.0)
    loss, _ = il_loss(out, batch, cfg)
    want_num = want_den = 0.0
    for col in range(2):
        prev = None
        for t in range(5):
            a = int(batch["labels"]["expert_action"][t, col, 0])
            start = batch["masks"][t, col, 0] == 0
            w = 3.0 if start or a != prev else 1.0  # inflection: a new episode or a changed label
            want_num += w * float(F.cross_entropy(logits[t, col][None], torch.tensor([a])))
            want_den += w
            prev = a
    assert loss.item() == pytest.approx(want_num / want_den, rel=1e-6)


def test_buffer_settings_are_checked():
    with pytest.raises(ConfigError, match="buffer_episodes"):
        load_config(None, ["train.algo=il", "il.buffer_passes=2"])
    assert load_config(None, ["il.buffer_episodes=64", "il.buffer_passes=2"]).il.buffer_passes == 2
