"""The recurrent core: a masked multi-layer GRU (habitat-baselines' GRUStateEncoder).

The hidden state is zeroed wherever ``masks == 0`` (a new episode) before it is used. For a PPO update
``sequence`` runs whole (T, N) rollouts: one fused cuDNN-style call when no environment resets after
step 0, otherwise one call per segment between the steps where any environment resets.
Hidden states are batch-first (N, layers, hidden) so the rollout storage can index them by env.
"""

from __future__ import annotations

import torch
from torch import nn


class MaskedGRU(nn.Module):
    def __init__(self, input_size: int, hidden_size: int, num_layers: int):
        super().__init__()
        self.num_layers, self.hidden_size = num_layers, hidden_size
        self.rnn = nn.GRU(input_size, hidden_size, num_layers)
        for name, p in self.rnn.named_parameters():
            if "weight" in name:
                nn.init.orthogonal_(p)
            else:
                nn.init.zeros_(p)

    def initial_state(self, batch_size: int, device) -> torch.Tensor:
        return torch.zeros(batch_size, self.num_layers, self.hidden_size, device=device)

    def step(self, x: torch.Tensor, hidden: torch.Tensor, masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One step: ``x`` (B, I), ``hidden`` (B, L, H), ``masks`` (B, 1) -> (output (B, H), hidden (B, L, H))."""
        h = (hidden * masks.view(-1, 1, 1)).transpose(0, 1).contiguous()
        out, h = self.rnn(x.unsqueeze(0), h)
        return out.squeeze(0), h.transpose(0, 1)

    def sequence(self, x: torch.Tensor, hidden: torch.Tensor, masks: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A rollout: ``x`` (T, N, I), ``hidden`` (N, L, H) = the state before step 0, ``masks`` (T, N, 1)
        -> (outputs (T, N, H), final hidden (N, L, H))."""
        T = x.shape[0]
        starts = (masks[1:] < 0.5).flatten(1).any(1).nonzero().view(-1).add(1).tolist()
        bounds = [0, *starts, T]
        h = hidden.transpose(0, 1)
        outs = []
        for a, b in zip(bounds[:-1], bounds[1:]):
            h = h * masks[a].view(1, -1, 1)
            out, h = self.rnn(x[a:b], h.contiguous())
            outs.append(out)
        return torch.cat(outs, 0), h.transpose(0, 1)
