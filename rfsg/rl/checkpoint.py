"""Checkpoints: atomic writes, the last K kept plus ``latest.pt``, exact RNG capture, strict loading.

A checkpoint is a ``torch.save`` dict (docs/architecture.md): ``model`` (state dict, including the
observation normaliser's running statistics), ``config`` (the full Config as a dict), ``optimizer``,
``counters``, ``rng`` (python, numpy, torch, CUDA generator states; one entry per DD-PPO worker),
``git_revision``, plus ``format``.

Writes go to a temp file in the same directory, are fsynced and then renamed over the target, so a
run killed at any moment leaves either the old or the new file, never a torn one.
"""

from __future__ import annotations

import os
import pickle
import random
import re
import subprocess
import tempfile
import typing
from pathlib import Path

import numpy as np
import torch
from torch import nn

from rfsg.config import ConfigError, _merge, config_from_dict, config_to_dict, parse_overrides

FORMAT = "rfsg-checkpoint-v1"
_NUMBERED = re.compile(r"ckpt\.(\d+)\.pt$")


class CheckpointError(ConfigError):
    """A checkpoint does not fit the model it is loaded into, or is not an rfsg checkpoint."""


def git_revision() -> str:
    """The code revision (``git describe``-like), with ``-dirty`` when the tree has local changes."""
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10)
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def capture_rng() -> dict:
    state = {"python": random.getstate(), "numpy": np.random.get_state(), "torch": torch.get_rng_state()}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def restore_rng(state: dict) -> None:
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def atomic_save(obj, path: str | Path) -> None:
    """``torch.save`` to a temp file beside ``path``, fsync it, rename it over ``path``, fsync the dir."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(obj, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def _fsync_dir(directory: Path) -> None:
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def numbered_checkpoints(ckpt_dir: str | Path) -> list[Path]:
    """``ckpt.<update>.pt`` files in update order."""
    found = [(int(m.group(1)), p) for p in Path(ckpt_dir).glob("ckpt.*.pt") if (m := _NUMBERED.search(p.name))]
    return [p for _, p in sorted(found)]


def save_checkpoint(payload: dict, ckpt_dir: str | Path, update: int, keep: int) -> Path:
    """Write ``ckpt.<update>.pt`` and ``latest.pt`` atomically and drop all but the newest ``keep``."""
    ckpt_dir = Path(ckpt_dir)
    payload = {"format": FORMAT, **payload}
    path = ckpt_dir / f"ckpt.{update:07d}.pt"
    atomic_save(payload, path)
    # latest.pt is a hard link to the same bytes, swapped in atomically; copy where links are unsupported.
    tmp = ckpt_dir / f".latest.{os.getpid()}.tmp"
    tmp.unlink(missing_ok=True)
    try:
        os.link(path, tmp)
        os.replace(tmp, ckpt_dir / "latest.pt")
        _fsync_dir(ckpt_dir)
    except OSError:
        atomic_save(payload, ckpt_dir / "latest.pt")
    for old in numbered_checkpoints(ckpt_dir)[:-keep]:
        old.unlink(missing_ok=True)
    return path


def load_checkpoint(path: str | Path, map_location="cpu") -> dict:
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint not found: {path}")
    try:  # shipped snapshots hold only tensors and plain config values
        ckpt = torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError:  # a training checkpoint also holds the numpy/python RNG states
        ckpt = torch.load(path, map_location=map_location, weights_only=False)
    if not isinstance(ckpt, dict) or "model" not in ckpt or "config" not in ckpt:
        raise CheckpointError(f"{path} is not an rfsg checkpoint (expected a dict with 'model' and 'config')")
    model_cfg = ckpt["config"].get("model")
    if isinstance(model_cfg, dict):  # saved before model.graph_scale: F_env was never rescaled
        model_cfg.setdefault("graph_scale", "none")
    return ckpt


SNAPSHOT_KEYS = ("model", "config", "counters", "git_revision")


def _fp16_safe(key: str, value: torch.Tensor) -> bool:
    """fp16 for weights; float32 for the observation normaliser's running statistics (its sample
    count passes fp16's 65504 within minutes, and a fine-tune keeps updating them), for the frozen
    node encoder (its standardised features are differences 0.3% the size of the features
    themselves, which fp16's 0.05% rounding of weights and mean would visibly blur; docs/model.md)
    and for anything fp16 cannot hold."""
    if not value.is_floating_point() or ".normalizer._" in f".{key}" or ".node_encoder." in f".{key}":
        return False
    return bool(torch.isfinite(value.half()).all())


SNAPSHOT_SETTINGS = ("model.stop_threshold", "model.stop_switch", "model.stop_gate")
"""Config keys a snapshot may set (``rfsg snapshot --set``): how the policy reads heads it already has,
chosen after training (the switch's threshold tuned on val), never what the weights mean."""


def save_snapshot(src: str | Path, dst: str | Path, fp16: bool = True, card: dict | None = None,
                  settings: typing.Sequence[str] = ()) -> Path:
    """A weights-only copy of a training checkpoint for shipping: the model (fp16 floats with
    ``fp16``), its config with the ``key=value`` ``settings`` (keys of SNAPSHOT_SETTINGS) applied,
    counters and git revision, plus a ``card`` dict (the model card).
    ``torch.load(dst, weights_only=True)`` loads it; ``load_policy`` and ``--init-from`` read it."""
    ckpt = load_checkpoint(src)
    model = {k: (v.half() if fp16 and _fp16_safe(k, v) else v) for k, v in ckpt["model"].items()}
    payload = {k: ckpt[k] for k in SNAPSHOT_KEYS if k in ckpt}
    payload["model"] = model
    if settings:
        bad = sorted({item.split("=", 1)[0] for item in settings} - set(SNAPSHOT_SETTINGS))
        if bad:
            raise ConfigError(f"rfsg snapshot --set: {', '.join(bad)} would change what the weights mean; a "
                              f"snapshot may set only {', '.join(SNAPSHOT_SETTINGS)}")
        payload["config"] = config_to_dict(config_from_dict(_merge(payload["config"], parse_overrides(settings))))
    payload["counters"] = {k: float(v) for k, v in payload.get("counters", {}).items()}
    if card is not None:
        payload["card"] = card
    dst = Path(dst)
    dst.parent.mkdir(parents=True, exist_ok=True)
    atomic_save(payload, dst)
    return dst


def state_dict_mismatch(model: nn.Module, state: dict[str, torch.Tensor]) -> list[str]:
    """Human-readable differences between a model's state dict and ``state``; empty when they fit."""
    own = model.state_dict()
    lines = [f"missing from checkpoint: {k} {tuple(v.shape)}" for k, v in own.items() if k not in state]
    lines += [f"unexpected in checkpoint: {k} {tuple(v.shape)}" for k, v in state.items() if k not in own]
    lines += [f"shape differs: {k} model {tuple(own[k].shape)} vs checkpoint {tuple(v.shape)}"
              for k, v in state.items() if k in own and own[k].shape != v.shape]
    return lines


def with_legacy_defaults(model: nn.Module, state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """``state`` plus the tensors added to the model after it was written, at the value that keeps its
    old behaviour: the node encoder's ``feature_mean`` (zeros: uncentred, as before it existed) and
    ``feature_scale`` (ones: centred only, as before the scale existed)."""
    legacy = {"node_encoder.feature_mean": torch.zeros_like, "node_encoder.feature_scale": torch.ones_like}
    added = {k: fill(v) for k, v in model.state_dict().items() if k not in state
             for suffix, fill in legacy.items() if k.endswith(suffix)}
    return {**state, **added} if added else state


def load_model_state(model: nn.Module, state: dict[str, torch.Tensor], source: str = "checkpoint") -> None:
    """Strict load that explains a mismatch instead of raising torch's bare RuntimeError."""
    state = with_legacy_defaults(model, state)
    diff = state_dict_mismatch(model, state)
    if diff:
        shown = "\n  ".join(diff[:30]) + (f"\n  ... and {len(diff) - 30} more" if len(diff) > 30 else "")
        raise CheckpointError(
            f"{source} was saved from a different model config ({len(diff)} differences):\n  {shown}\n"
            "Load it with the config it was trained with (rfsg.rl.checkpoint.load_policy does), or fine-tune "
            "from it with --init-from, which skips what does not fit.")
    model.load_state_dict(state)


def load_policy(path: str | Path, device) -> tuple[nn.Module, "object"]:
    """Rebuild the policy from the checkpoint's own config and load its weights; ``(policy, cfg)``."""
    from rfsg.config import config_from_dict
    from rfsg.models import build_policy

    ckpt = load_checkpoint(path)
    cfg = config_from_dict(ckpt["config"])
    # The checkpoint holds the frozen node encoder's weights, so its file is not needed.
    policy = build_policy(cfg, device="cpu", load_node_encoder=False)
    load_model_state(policy, ckpt["model"], source=str(path))
    return policy.to(device).eval(), cfg


# The official filter drops every key containing "action" (prev_action_embedding, action_distribution);
# our action head is named "actor".
ACTION_DEPENDENT = ("action", "actor.")


# The compression conv reads [u_4 ; F_env]: a model without the scene graph has only u_4's channels.
WIDENED_INPUT = ("encoder.compression.0.weight",)


def init_from(model: nn.Module, path: str | Path, skip: tuple[str, ...] = ACTION_DEPENDENT) -> tuple[list[str], list[str]]:
    """Load the tensors of another run that fit ``model`` (official RFSG fine-tuning from FGPrompt).

    Like the official trainer, every key containing one of ``skip`` (the previous-action embedding
    and the action head, which depend on the action space) is skipped; so is anything whose shape
    differs or that the model does not have, except the compression conv of ``WIDENED_INPUT``: from a
    model without the scene graph its weights fill the first (u_4) input channels and the F_env
    channels start at zero, so the loaded model computes what the source did until F_env's weights
    learn. Returns ``(loaded, skipped)`` key lists, skipped keys with the reason.
    """
    state = load_checkpoint(path)["model"]
    own = model.state_dict()
    loaded, skipped, keep = [], [], {}
    for k, v in state.items():
        if any(s in k for s in skip):
            skipped.append(f"{k} (action-dependent)")
        elif k not in own:
            skipped.append(f"{k} (not in this model)")
        elif own[k].shape != v.shape and _widened(k, v, own[k]):
            keep[k] = torch.cat([v.to(own[k].dtype), own[k].new_zeros(v.shape[0], own[k].shape[1] - v.shape[1], *v.shape[2:])], 1)
            loaded.append(k)
        elif own[k].shape != v.shape:
            skipped.append(f"{k} (shape {tuple(v.shape)} vs {tuple(own[k].shape)})")
        else:
            keep[k] = v
            loaded.append(k)
    skipped += [f"{k} (not in checkpoint, left at init)" for k in own if k not in state]
    model.load_state_dict(keep, strict=False)
    return loaded, skipped


def _widened(key: str, source: torch.Tensor, own: torch.Tensor) -> bool:
    return (key in WIDENED_INPUT and source.dim() == own.dim() >= 2 and source.shape[1] < own.shape[1]
            and source.shape[0] == own.shape[0] and source.shape[2:] == own.shape[2:])
