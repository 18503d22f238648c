"""ONNX export of the per-step policy and an onnxruntime runner with the policy's step API.

The export is the fast path of ``rfsg.models.fast`` as two graphs, written by the legacy TorchScript
exporter (``dynamo=False``; the dynamo exporter needs onnxscript):

- ``<out>.goal.onnx``: ``imagegoal`` uint8 (B, H, W, 3), ``imagegoal_detections`` (B, K, 6),
  ``imagegoal_num_detections`` (B, 1) -> the goal cache (run where an episode starts);
- ``<out>``: the step, inputs ``rgb, detections, num_detections, prev_actions, masks``, the recurrent
  state ``rnn`` (B, layers, hidden) and, with the scene graph, the graph memory ``graph_nodes``,
  ``graph_valid``, ``graph_adj``, then the goal cache; outputs ``logits, value`` and the new state.

Every state and cache tensor is an explicit input and output, batch-first with a dynamic batch axis.
The step graph's metadata (``rfsg`` key, JSON) lists the names and per-sample shapes, so
``OnnxPolicy`` needs nothing but the two files.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import torch

from rfsg.models.fast import GOAL_INPUTS, STEP_INPUTS, STEP_OUTPUTS, CachedGoalPolicy, GoalEncoder, StepCore

FORMAT = "rfsg-onnx-v1"
OPSET = 17


def goal_path(path: str | Path) -> Path:
    """The goal-encoder file that goes with the step file ``path``."""
    path = Path(path)
    return path.with_name(path.stem + ".goal.onnx")


def _example(policy, batch: int):
    res = policy.encoder.resolution
    g = torch.Generator().manual_seed(0)
    device = next(policy.parameters()).device
    obs = {
        "rgb": torch.randint(0, 256, (batch, res, res, 3), dtype=torch.uint8, generator=g),
        "imagegoal": torch.randint(0, 256, (batch, res, res, 3), dtype=torch.uint8, generator=g),
        "detections": torch.rand(batch, 4, 6, generator=g),
        "num_detections": torch.full((batch, 1), 2, dtype=torch.long),
        "imagegoal_detections": torch.rand(batch, 4, 6, generator=g),
        "imagegoal_num_detections": torch.full((batch, 1), 3, dtype=torch.long),
    }
    return {k: v.to(device) for k, v in obs.items()}


def export_onnx(policy, out: str | Path, paired: bool = False) -> tuple[Path, Path]:
    """Write the step graph to ``out`` and the goal encoder next to it; returns both paths.

    ``paired``: the observation stream and the node encoder as one double-width network (``StepCore``);
    off by default, because it measured within noise of two streams and it removes the independent
    branches that ``OnnxPolicy(parallel=True)`` runs at once."""
    import onnx

    policy = policy.eval()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    goal_enc, step = GoalEncoder(policy).eval(), StepCore(policy, paired).eval()
    obs = _example(policy, 2)
    device = obs["rgb"].device
    state = policy.initial_state(2, device)
    with torch.no_grad():
        cache = goal_enc(*[obs[k] for k in GOAL_INPUTS])
    batch = {0: "batch"}
    with warnings.catch_warnings():
        # Shape checks traced as constants, the GRU batch note (h0 is an input here), the legacy-exporter notice.
        warnings.simplefilter("ignore", (torch.jit.TracerWarning, UserWarning, DeprecationWarning))
        _export_graphs(goal_enc, step, obs, state, cache, out, batch)
    meta = {
        "format": FORMAT,
        "resolution": policy.encoder.resolution,
        "num_actions": policy.num_actions,
        "state": {k: list(state[k].shape[1:]) for k in step.state_names},
        "cache": {k: list(v.shape[1:]) for k, v in zip(step.cache_names, cache)},
    }
    model = onnx.load(str(out))
    entry = model.metadata_props.add()
    entry.key, entry.value = "rfsg", json.dumps(meta)
    onnx.save(model, str(out))
    return out, goal_path(out)


def _export_graphs(goal_enc, step, obs, state, cache, out, batch):
    device = obs["rgb"].device
    goal_axes = {n: batch for n in (*GOAL_INPUTS, *step.cache_names)}
    goal_axes["imagegoal_detections"] = {0: "batch", 1: "max_detections"}
    torch.onnx.export(goal_enc, tuple(obs[k] for k in GOAL_INPUTS), str(goal_path(out)), input_names=list(GOAL_INPUTS),
                      output_names=list(step.cache_names), opset_version=OPSET, dynamo=False, dynamic_axes=goal_axes)
    prev = torch.zeros(2, 1, dtype=torch.long, device=device)
    masks = torch.tensor([[0.0], [1.0]], device=device)
    args = (obs["rgb"], obs["detections"], obs["num_detections"], prev, masks,
            *[state[k] for k in step.state_names], *cache)
    new_names = [f"new_{k}" for k in step.state_names]
    inputs = [*STEP_INPUTS, *step.state_names, *step.cache_names]
    axes = {n: batch for n in (*inputs, *STEP_OUTPUTS, *new_names)}
    axes["detections"] = {0: "batch", 1: "max_detections"}
    torch.onnx.export(step, args, str(out), input_names=inputs, output_names=[*STEP_OUTPUTS, *new_names],
                      opset_version=OPSET, dynamo=False, dynamic_axes=axes)


def export_checkpoint(checkpoint: str | Path, out: str | Path) -> tuple[Path, Path]:
    """``rfsg export --onnx``: rebuild the policy of a training checkpoint and export it."""
    from rfsg.rl.checkpoint import load_policy

    policy, _ = load_policy(checkpoint, "cpu")
    return export_onnx(policy, out)


class OnnxPolicy(CachedGoalPolicy):
    """onnxruntime runner with ``initial_state`` / ``act`` / ``get_value`` on torch tensors (CPU).

    ``threads``: onnxruntime threads (None = its default, all cores). ``parallel``: run independent
    branches of the graph (the observation stream and the node encoder) at once, one thread each,
    instead of splitting every operator over the threads.
    """

    def __init__(self, path: str | Path, threads: int | None = None, providers: list[str] | None = None,
                 parallel: bool = False):
        import onnxruntime as ort

        path = Path(path)
        for p in (path, goal_path(path)):
            if not p.is_file():
                raise FileNotFoundError(f"ONNX file not found: {p}; make both files with "
                                        f"`rfsg export --onnx --checkpoint C --out {path}`")
        opts = ort.SessionOptions()
        if parallel:
            opts.execution_mode = ort.ExecutionMode.ORT_PARALLEL
            opts.intra_op_num_threads = 1
            if threads:
                opts.inter_op_num_threads = threads
        else:
            opts.inter_op_num_threads = 1
            if threads:
                opts.intra_op_num_threads = threads
        providers = providers or ["CPUExecutionProvider"]
        self.step_session = ort.InferenceSession(str(path), opts, providers=providers)
        self.goal_session = ort.InferenceSession(str(goal_path(path)), opts, providers=providers)
        raw = self.step_session.get_modelmeta().custom_metadata_map.get("rfsg")
        meta = json.loads(raw) if raw else {}
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path} has no rfsg metadata (format {meta.get('format')!r}, expected {FORMAT!r}); "
                             f"export it with `rfsg export --onnx`")
        self.meta = meta
        self.num_actions = meta["num_actions"]
        self.state_names, self.cache_names = tuple(meta["state"]), tuple(meta["cache"])
        res = meta["resolution"]
        self.template = {k: torch.zeros(1, *s) for k, s in meta["cache"].items()}
        self.template["goal_image"] = torch.zeros(1, res, res, 3, dtype=torch.uint8)
        # The exporter drops inputs a graph does not read (detections without the scene graph).
        self._all_names = (*STEP_INPUTS, *self.state_names, *self.cache_names)
        self._used = {i.name for i in self.step_session.get_inputs()}
        self._goal_used = {i.name for i in self.goal_session.get_inputs()}

    def base_initial_state(self, batch_size, device):
        return {k: torch.zeros(batch_size, *s, device=device) for k, s in self.meta["state"].items()}

    def _encode_goal(self, *goal):
        feed = {}
        for name, t in zip(GOAL_INPUTS, goal):
            if name in self._goal_used:
                a = t.detach().cpu().numpy()
                feed[name] = a.astype(np.int64) if name == "imagegoal_num_detections" else (
                    a if a.dtype == np.uint8 else a.astype(np.float32, copy=False))
        return tuple(torch.from_numpy(o) for o in self.goal_session.run(None, feed))

    def _run_step(self, tensors):
        feed = {}
        for name, t in zip(self._all_names, tensors):
            if name not in self._used:
                continue
            a = t.detach().cpu().numpy()
            feed[name] = a.astype(np.int64) if name in ("num_detections", "prev_actions") else (
                a if a.dtype == np.uint8 else a.astype(np.float32, copy=False))
        device = tensors[0].device
        return tuple(torch.from_numpy(o).to(device) for o in self.step_session.run(None, feed))


def parity_check(policy, path: str | Path, steps: int = 50, reset_at: int | None = None, batch: int = 1,
                 seed: int = 0) -> float:
    """Max abs difference between ``policy.act`` (torch) and ``OnnxPolicy(path).act`` over ``steps`` steps
    (values, log-probs and every state tensor), with an episode start at step 0 and at ``reset_at``
    (default: halfway) with a new goal; actions are the torch policy's greedy ones, fed to both."""
    policy = policy.eval()
    runner = OnnxPolicy(path)
    reset_at = steps // 2 if reset_at is None else reset_at
    obs = _example(policy, batch)
    device = obs["rgb"].device
    g = torch.Generator().manual_seed(seed)
    s_ref, s_ort = policy.initial_state(batch, device), runner.initial_state(batch, device)
    prev = torch.zeros(batch, 1, dtype=torch.long, device=device)
    worst = 0.0
    for t in range(steps):
        masks = torch.full((batch, 1), 0.0 if t in (0, reset_at) else 1.0, device=device)
        if t == reset_at:
            obs["imagegoal"] = torch.randint(0, 256, obs["imagegoal"].shape, dtype=torch.uint8, generator=g).to(device)
            obs["imagegoal_detections"] = torch.rand(obs["imagegoal_detections"].shape, generator=g).to(device)
        obs["rgb"] = torch.randint(0, 256, obs["rgb"].shape, dtype=torch.uint8, generator=g).to(device)
        with torch.no_grad():
            v1, a1, l1, s_ref = policy.act(obs, s_ref, prev, masks, deterministic=True)
        v2, _, l2, s_ort = runner.act(obs, s_ort, prev, masks, deterministic=True)
        diffs = [(v1 - v2).abs().max(), (l1 - l2).abs().max()] + [(s_ref[k] - s_ort[k]).abs().max() for k in s_ref]
        worst = max(worst, max(float(d) for d in diffs))
        prev = a1
    return worst
