"""Policy network settings (owned by ``rfsg.models``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class ModelConfig:
    fusion: str = "rfsg"
    """Goal-guided fusion at the end of each ResNet9 stage: film (FGPrompt) or rfsg (SCA + WDM), or an ablation row."""
    distill: bool = True
    """Self-distillation auxiliary loss (Eqs. 8-10); training only."""
    scene_graph: bool = True
    """Image scene graph branch F_env (Eqs. 11-15)."""
    hidden_size: int = 128
    num_recurrent_layers: int = 2
