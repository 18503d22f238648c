"""The actor-critic: encoder -> core -> heads (sample-factory split), with habitat's policy API.

``a_t ~ pi([F_backbone ; F_env] + a_{t-1} | h_{t-1})`` (Eq. 16): the visual embedding (128) and a
previous-action embedding (32; index 0 = "episode start") go into a 2-layer GRU; a categorical actor
(orthogonal init, gain 0.01) and a critic (orthogonal, gain 1) read its output.

The recurrent state is a dict of batch-first tensors: ``rnn`` (B, layers, hidden) and, with the scene
graph, its memory (``graph_nodes``, ``graph_valid``, ``graph_adj``). ``act`` takes the state that came
out of the previous step and the ``masks`` of this one (0 = this step starts an episode);
``evaluate_actions`` takes, for each step, the state that was fed to ``act`` and recomputes exactly
what ``act`` did (the scene graph from the stored memory of each step, the GRU over the masked sequence).
The normaliser updates its statistics in train mode only: act in eval mode for rollouts.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn
from torch.distributions import Categorical

from rfsg.models.config import ModelConfig
from rfsg.models.core import MaskedGRU
from rfsg.models.encoder import GoalFusionEncoder
from rfsg.models.scene_graph import NodeEncoder
from rfsg.models.supervision import STOP_SUCCESS, GoalRelativeHead


def _flat(x: torch.Tensor) -> torch.Tensor:
    return x.reshape(x.shape[0] * x.shape[1], *x.shape[2:])


class RFSGPolicy(nn.Module):
    def __init__(self, cfg: ModelConfig, resolution: int, num_actions: int, node_encoder: NodeEncoder | None = None):
        super().__init__()
        self.num_actions = num_actions
        self.encoder = GoalFusionEncoder(cfg, resolution, node_encoder)
        self.prev_action_embedding = nn.Embedding(num_actions + 1, cfg.prev_action_dim)
        self.core = MaskedGRU(cfg.hidden_size + cfg.prev_action_dim, cfg.hidden_size, cfg.num_recurrent_layers)
        self.actor = nn.Linear(cfg.hidden_size, num_actions)
        self.critic = nn.Linear(cfg.hidden_size, 1)
        self.supervision = GoalRelativeHead(cfg.hidden_size) if cfg.supervision else None
        self.stop_gate = cfg.stop_gate
        self.stop_switch = cfg.stop_switch
        self.stop_threshold = cfg.stop_threshold
        for head, gain in ((self.actor, 0.01), (self.critic, 1.0)):
            nn.init.orthogonal_(head.weight, gain=gain)
            nn.init.zeros_(head.bias)

    def initial_state(self, batch_size: int, device) -> dict[str, torch.Tensor]:
        return {"rnn": self.core.initial_state(batch_size, device), **self.encoder.initial_state(batch_size, device)}

    def _core_input(self, obs, state, prev_actions, masks, with_aux, goal_index=None):
        graph_state = {k: v for k, v in state.items() if k != "rnn"}
        visual, aux, new_graph = self.encoder(obs, graph_state, masks, with_aux, goal_index)
        return torch.cat([visual, self.embed_prev_actions(prev_actions, masks)], dim=-1), aux, new_graph, visual

    def embed_prev_actions(self, prev_actions: torch.Tensor, masks: torch.Tensor) -> torch.Tensor:
        """a_{t-1} embedded; index 0 ("episode start") where ``masks == 0``."""
        return self.prev_action_embedding((prev_actions.view(-1) + 1) * masks.view(-1).long())

    def _step(self, obs, state, prev_actions, masks):
        x, _, new_graph, visual = self._core_input(obs, state, prev_actions, masks, with_aux=False)
        out, rnn = self.core.step(x, state["rnn"], masks)
        return out, {"rnn": rnn, **new_graph}, visual

    def action_logits(self, out: torch.Tensor, visual: torch.Tensor) -> torch.Tensor:
        """The actor's logits; with ``model.stop_gate`` the STOP logit is added ``log sigmoid`` of the
        supervision head's STOP-success logit on the visual embedding: pi(STOP) is the actor's times the
        success classifier's belief, renormalised (a product of experts); with ``model.stop_switch`` the
        log-probabilities of :func:`stop_switch_log_probs`."""
        logits = self.actor(out)
        if self.stop_switch:
            return stop_switch_log_probs(logits, self.supervision(visual)[..., STOP_SUCCESS], self.stop_threshold)
        if not self.stop_gate:
            return logits
        gate = F.logsigmoid(self.supervision(visual)[..., STOP_SUCCESS])
        return torch.cat([logits[..., :1] + gate.unsqueeze(-1), logits[..., 1:]], dim=-1)

    def act(self, obs, state, prev_actions, masks, deterministic: bool = False):
        """-> (value (B, 1), action (B, 1), log_prob (B, 1), new_state)."""
        out, new_state, visual = self._step(obs, state, prev_actions, masks)
        dist = Categorical(logits=self.action_logits(out, visual))
        action = dist.probs.argmax(-1) if deterministic else dist.sample()
        return self.critic(out), action.unsqueeze(-1), dist.log_prob(action).unsqueeze(-1), new_state

    def get_value(self, obs, state, prev_actions, masks) -> torch.Tensor:
        return self.critic(self._step(obs, state, prev_actions, masks)[0])

    def evaluate_sequence(self, obs, states, prev_actions, masks) -> dict:
        """Time-major (T, N, ...) rollout inputs -> ``logits`` (T, N, A), ``value`` (T, N, 1),
        ``aux_losses`` (``{"distill": weighted loss}`` with self-distillation) and, with the
        supervision head, ``supervision`` (T, N, 6) predictions. Each episode's goal is encoded once."""
        T, N = masks.shape[:2]
        flat_obs = {k: _flat(v) for k, v in obs.items()}
        goals = episode_goals(obs["imagegoal"], masks)
        if goals is not None:
            flat_obs["imagegoal"], goal_index = goals
        else:
            goal_index = None
        flat_state = {k: _flat(v) for k, v in states.items() if k != "rnn"}
        x, aux, _, visual = self._core_input(flat_obs, flat_state, _flat(prev_actions), _flat(masks), True, goal_index)
        out, _ = self.core.sequence(x.view(T, N, -1), states["rnn"][0], masks)
        result = {"logits": self.action_logits(out, visual.view(T, N, -1)), "value": self.critic(out),
                  "aux_losses": {} if aux is None else {"distill": aux}}
        if self.supervision is not None:
            result["supervision"] = self.supervision(visual.view(T, N, -1))
        return result

    def evaluate_actions(self, obs, states, prev_actions, masks, actions):
        """Time-major (T, N, ...) inputs -> (value, log_prob, entropy) each (T, N, 1), and ``aux_losses``."""
        r = self.evaluate_sequence(obs, states, prev_actions, masks)
        dist = Categorical(logits=r["logits"])
        a = actions.view(*actions.shape[:2])
        return r["value"], dist.log_prob(a).unsqueeze(-1), dist.entropy().unsqueeze(-1), r["aux_losses"]


def stop_switch_log_probs(logits: torch.Tensor, switch_logit: torch.Tensor, threshold: float) -> torch.Tensor:
    """``model.stop_switch``: log [s, (1 - s) softmax(moves)] with s = sigmoid(switch - logit(threshold)),
    a normalised distribution whose STOP depends on ``switch_logit`` only (the actor's STOP logit is dropped)."""
    s = switch_logit.float() - math.log(threshold / (1.0 - threshold))
    moves = F.log_softmax(logits[..., 1:].float(), dim=-1) + F.logsigmoid(-s).unsqueeze(-1)
    return torch.cat([F.logsigmoid(s).unsqueeze(-1), moves], dim=-1).to(logits.dtype)


def greedy_stop_sampled_moves(logits: torch.Tensor, generator: torch.Generator | None = None,
                              temperature: float = 1.0) -> torch.Tensor:
    """(B, A) action logits -> (B,) actions for ``eval.sample_moves``: STOP (action 0) where it is the
    argmax, elsewhere a move drawn from the softmax over the moves alone (of logits / ``temperature``:
    ``eval.move_temperature``). STOP stays the greedy decision (a drawn STOP would end the episode wherever
    P(STOP) is small but not zero), and a greedy policy's loops (turning in place, pressing FORWARD into a
    wall for hundreds of steps) are broken."""
    probs = torch.softmax(logits.float(), dim=-1)
    # at 1 the very draws of the runs measured before the temperature existed
    weights = probs[:, 1:] if temperature == 1.0 else torch.softmax(logits[:, 1:].float() / temperature, dim=-1)
    drawn = torch.multinomial(weights, 1, generator=generator).squeeze(-1) + 1  # renormalises itself
    return torch.where(probs.argmax(-1) == 0, torch.zeros_like(drawn), drawn)


def move_log_probs(logits: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(..., A) logits and (...) actions of :func:`greedy_stop_sampled_moves` -> (log-probability,
    entropy), each (...), of the policy that function draws from (``ppo.sample_moves``): a move's
    log-probability under the softmax over the moves alone and that softmax's entropy; 0 and 0 at a
    STOP, which is the greedy decision, not a draw."""
    moves = F.log_softmax(logits[..., 1:].float(), dim=-1)
    is_move = actions > 0
    log_prob = moves.gather(-1, (actions - 1).clamp(min=0).unsqueeze(-1)).squeeze(-1)
    entropy = -(moves.exp() * moves).sum(-1)
    zero = torch.zeros_like(log_prob)
    return torch.where(is_move, log_prob, zero), torch.where(is_move, entropy, zero)


def episode_goals(imagegoal: torch.Tensor, masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor] | None:
    """The distinct goals of a (T, N) rollout: ``(goal images (M, H, W, 3), index (T * N,))`` with
    ``imagegoal`` flattened time-major equal to ``goals[index]``, one goal per episode segment (a new
    one at t = 0 and wherever ``masks == 0``). None if some step's goal differs from its episode's
    first one (then the caller encodes every step)."""
    T, N = masks.shape[:2]
    starts = masks.view(T, N) < 0.5
    starts[0] = True
    per_env = starts.long().cumsum(0) - 1  # (T, N): segment number within each env
    offsets = torch.cumsum(starts.sum(0), 0) - starts.sum(0)  # first segment id of each env
    index = (per_env + offsets).reshape(-1)
    n, t = starts.t().nonzero(as_tuple=True)  # ordered by env, then time: the order of the segment ids
    goals = imagegoal[t, n]
    if not torch.equal(goals.index_select(0, index), imagegoal.reshape(T * N, *imagegoal.shape[2:])):
        return None
    return goals, index


def trainable_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters() if p.requires_grad)
