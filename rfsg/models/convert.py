"""Import official checkpoints: FGPrompt mid-fusion (-> ``film``) and RFSG (-> ``rfsg``, official options).

Both are habitat-baselines checkpoints ``{"state_dict": agent.state_dict(), "config", "extra_state"}``
whose keys start with ``actor_critic.`` (reference §5.2). The networks are laid out as in reference
§1 (``net.visual_encoder.encoder`` = ``Sequential(RunningMeanAndVar, MidFusionResNet[, compression])``,
``stem_o`` / ``stem_g`` ResNet9 streams with ``layers.i.0`` blocks, fusion in ``stem_o.film.f.i``);
``RULES`` rewrites those names to ours, and every tensor must then match our model by name and
shape, or the import fails with the list of keys that do not.
"""

from __future__ import annotations

import re
from pathlib import Path

import torch

PREFIX = "actor_critic."
ENC = r"net\.visual_encoder\.encoder\."

_STREAM = [  # both streams, and the graph node encoder's layout too
    (r"stem\.(\d)\.", r"stem.\1."),
    (r"layers\.(\d)\.0\.", r"stages.\1."),
]
_SEP = [  # SEPAtten (WDM): gamma = sigmoid branch, beta = bias branch, scale = channel branch
    # group 1 of the full pattern is the stage, so the sub-index is group 2
    (r"gamma\.(\d)\.", r"spatial.\2."),
    (r"beta\.(\d)\.", r"bias.\2."),
    (r"scale\.1\.", r"channel.0."),
    (r"scale\.3\.", r"channel.2."),
]

COMMON = [
    (ENC + r"0\.(_mean|_var|_count)$", r"encoder.normalizer.\1"),
    (r"net\.visual_fc\.1\.", r"encoder.visual_fc.1."),
    (r"net\.prev_action_embedding\.", r"prev_action_embedding."),
    (r"net\.state_encoder\.rnn\.", r"core.rnn."),
    (r"action_distribution\.linear\.", r"actor."),
    (r"critic\.fc\.", r"critic."),
] + [(ENC + r"1\.stem_o\." + a, r"encoder.obs." + b) for a, b in _STREAM] \
  + [(ENC + r"1\.stem_g\." + a, r"encoder.goal." + b) for a, b in _STREAM]

RULES = {
    # FGPrompt FiLM: x <- f_i(g) * x + h_i(g); compression is encoder.2 (F:src/models.py).
    "fgprompt": COMMON + [
        (ENC + r"1\.stem_o\.film\.f\.(\d)\.", r"encoder.fusions.\1.weight1."),
        (ENC + r"1\.stem_o\.film\.h\.(\d)\.", r"encoder.fusions.\1.term2."),
        (ENC + r"2\.", r"encoder.compression."),
    ],
    # RFSG GFAttention: x <- conv1(SCA(g)) * x + conv2(g) * g; graph head and compression inside
    # MidFusionResNet (R:src/midfusion.py, R:src/FG_atten.py, R:src/GCN_layer.py).
    "rfsg": COMMON + [
        (ENC + r"1\.stem_o\.film\.f\.(\d)\.to_qk\.", r"encoder.fusions.\1.focus.qk."),
        (ENC + r"1\.stem_o\.film\.f\.(\d)\.g_conv1\.", r"encoder.fusions.\1.focus.channel_in."),
        (ENC + r"1\.stem_o\.film\.f\.(\d)\.conv_1d1\.", r"encoder.fusions.\1.focus.local."),
        (ENC + r"1\.stem_o\.film\.f\.(\d)\.g_conv2\.", r"encoder.fusions.\1.focus.channel_out."),
    ] + [(ENC + r"1\.stem_o\.film\.f\.(\d)\.conv1\." + a, r"encoder.fusions.\1.weight1." + b) for a, b in _SEP]
      + [(ENC + r"1\.stem_o\.film\.f\.(\d)\.conv2\." + a, r"encoder.fusions.\1.term2.weight." + b) for a, b in _SEP]
      + [
        (ENC + r"1\.gcn\.gc(\d)\.", lambda m: f"encoder.scene_graph.gcn.layers.{int(m.group(1)) - 1}."),
        (ENC + r"1\.global_conv\.(\d)\.", r"encoder.goal_gate.\1."),
        (ENC + r"1\.conv_trans\.", r"encoder.goal_residual."),
        (ENC + r"1\.compression\.", r"encoder.compression."),
    ],
}

# What the rfsg model has and the official RFSG checkpoint cannot: its graph front-end was never
# registered (reference §3.6-4), so the node encoder and instance MLP come from our config.
NOT_IN_OFFICIAL = {"rfsg": (r"encoder\.scene_graph\.node_encoder\.", r"encoder\.scene_graph\.instance\.")}

# Model settings under which our modules have the official shapes and arithmetic (reference §1-3).
OFFICIAL_MODEL = {
    "fgprompt": {"fusion": "film", "distill": False, "scene_graph": False, "sca_scale": "width",
                 "hidden_size": 128, "num_recurrent_layers": 2, "prev_action_dim": 32},
    "rfsg": {"fusion": "rfsg", "distill": True, "distill_loss": "mse", "scene_graph": True, "sca_scale": "width",
             "graph_adjacency_norm": "none", "graph_last_relu": False, "graph_goal_residual": True, "graph_scale": "none",
             "graph_dropout": 0.1, "instance_mlp_frozen": True, "hidden_size": 128, "num_recurrent_layers": 2,
             "prev_action_dim": 32},
}


class ConversionError(ValueError):
    """The official state dict does not fit the target architecture; the message lists the keys."""


def official_state_dict(ckpt) -> dict[str, torch.Tensor]:
    """The ``actor_critic.``-prefixed tensors of a habitat-baselines checkpoint (or a bare state dict)."""
    state = ckpt.get("state_dict", ckpt) if isinstance(ckpt, dict) else None
    if not isinstance(state, dict) or not any(isinstance(k, str) and k.startswith(PREFIX) for k in state):
        keys = list(state)[:5] if isinstance(state, dict) else type(ckpt).__name__
        raise ConversionError(f"not an official checkpoint: expected a 'state_dict' with keys starting "
                              f"'{PREFIX}', found {keys}")
    return {k[len(PREFIX):]: v for k, v in state.items() if k.startswith(PREFIX)}


def rename(key: str, source: str) -> str | None:
    """Our name for an official key (without ``actor_critic.``), or None when no rule applies."""
    for pattern, repl in RULES[source]:
        new, n = re.subn("^" + pattern, repl, key)
        if n:
            return new
    return None


def convert_state_dict(official: dict[str, torch.Tensor], model: torch.nn.Module, source: str) -> dict:
    """Map ``official`` onto ``model``'s names; every official tensor must land on a same-shaped tensor
    and every model tensor must be filled, except those in ``NOT_IN_OFFICIAL`` (kept from ``model``)."""
    if source not in RULES:
        raise ConversionError(f"unknown source {source!r}; use one of {sorted(RULES)}")
    own = model.state_dict()
    keep = [re.compile(p) for p in NOT_IN_OFFICIAL.get(source, ())]
    out, problems = {}, []
    for key, value in official.items():
        new = rename(key, source)
        if new is None:
            problems.append(f"no rule for official key {PREFIX}{key} {tuple(value.shape)}")
        elif new not in own:
            problems.append(f"official {PREFIX}{key} -> {new}: not in the {source} target model")
        elif own[new].shape != value.shape:
            problems.append(f"official {PREFIX}{key} {tuple(value.shape)} -> {new} {tuple(own[new].shape)}: shape differs")
        else:
            out[new] = value.detach().clone().to(own[new].dtype)
    for key, value in own.items():
        if key not in out and not any(p.match(key) for p in keep):
            problems.append(f"model key {key} {tuple(value.shape)}: nothing in the official checkpoint maps to it")
    if problems:
        raise ConversionError(
            f"the official {source} checkpoint does not fit the target model ({len(problems)} keys):\n  "
            + "\n  ".join(problems)
            + "\nCheck the target config: env.num_actions (4 for the official agents), env.resolution (128), "
              "and the model options in rfsg.models.convert.OFFICIAL_MODEL.")
    for key, value in own.items():
        out.setdefault(key, value)
    return out


def target_config(base_cfg, source: str, num_actions: int):
    """``base_cfg`` with the official-compatible model options and the checkpoint's action count."""
    import dataclasses

    model = dataclasses.replace(base_cfg.model, **OFFICIAL_MODEL[source])
    env = dataclasses.replace(base_cfg.env, num_actions=num_actions)
    return dataclasses.replace(base_cfg, model=model, env=env)


def convert_checkpoint(path: str | Path, out: str | Path, source: str, base_cfg) -> dict:
    """Read an official checkpoint, write an rfsg checkpoint (usable with ``rfsg eval --checkpoint`` and
    ``--init-from``); returns a summary."""
    from rfsg.config import config_to_dict
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import FORMAT, atomic_save, git_revision

    path = Path(path)
    if not path.is_file():
        raise ConversionError(f"official checkpoint not found: {path}")
    official = official_state_dict(torch.load(path, map_location="cpu", weights_only=False))
    actor = official.get("action_distribution.linear.weight")
    if actor is None:
        raise ConversionError(f"{path}: no {PREFIX}action_distribution.linear.weight, so not a habitat NetPolicy")
    cfg = target_config(base_cfg, source, int(actor.shape[0]))
    model = build_policy(cfg, device="cpu")
    state = convert_state_dict(official, model, source)
    model.load_state_dict(state)
    atomic_save({"format": FORMAT, "model": model.state_dict(), "config": config_to_dict(cfg), "optimizer": None,
                 "counters": {}, "rng": {}, "git_revision": git_revision(),
                 "source": f"{source}:{path.name}"}, out)
    return {"source": source, "tensors": len(official), "num_actions": cfg.env.num_actions,
            "fusion": cfg.model.fusion, "out": str(out)}
