"""``rfsg bench model``: the paper's runtime table (Tab. "Runtime analysis") for the machine it runs on.

Rows (paper order): ``baseline`` (two ResNet9 streams summed, no fusion weights: ``film_wo_w1_w2``),
``fusion`` (+ SCA/WDM fusion), ``distillation`` (+ self-distillation: a training-time cost, so its
cell times the training forward with the loss, ``evaluate_actions`` with gradients on), and
``scene_graph`` (the full method). The scene-graph row is split into ``node_encoding`` (the frozen
ResNet9 on the frame), ``graph`` (instance MLP, memory update, GCN) and detection: ``detection_sim``
(the env's ground-truth pass, ``ImageNavEnv.ground_truth_boxes(render=False)`` + ``pack``) and ``detection_yolo`` (when ultralytics
is importable). Columns: CPU on 1 thread, CPU on all threads, and CUDA when present.

Backends: ``reference`` (``RFSGPolicy.act`` under ``no_grad``), ``fast`` (``rfsg.models.fast``, fp32),
``onnx`` (``rfsg.models.export.OnnxPolicy``, fp32) and, on request, ``compile`` and ``bf16``.
Each cell: median and p90 ms per step at batch 1, steps/s at batch 16. The cells of one column are
measured in interleaved rounds, so a burst of load from other processes spreads over all of them.
Weights are random (seeded): runtime does not depend on their values.
"""

from __future__ import annotations

import importlib.util
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROWS = {
    "baseline": {"fusion": "film_wo_w1_w2", "distill": False, "scene_graph": False},
    "fusion": {"fusion": "rfsg", "distill": False, "scene_graph": False},
    "distillation": {"fusion": "rfsg", "distill": True, "scene_graph": False},
    "scene_graph": {"fusion": "rfsg", "distill": True, "scene_graph": True},
}
PARTS = ("node_encoding", "graph", "detection_sim", "detection_yolo")
BACKENDS = ("reference", "fast", "onnx", "onnx_parallel", "compile", "bf16")


ISA_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile")
"""The /proc/cpuinfo flags that change CPU timings here (bf16 autocast is fast only with AMX)."""


def machine_description() -> dict:
    """The machine a measurement ran on, read from it: CPU model, the ISA_FLAGS it has, cores, versions."""
    import torch

    cpu, flags = platform.processor() or platform.machine(), set()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name") and cpu == (platform.processor() or platform.machine()):
                cpu = line.split(":", 1)[1].strip()
            elif line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
                break
    except OSError:
        pass
    info = {"cpu": cpu, "isa": [f for f in ISA_FLAGS if f in flags], "cores": os.cpu_count(),
            "torch": torch.__version__, "python": platform.python_version(),
            "load_avg_1m": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}
    if importlib.util.find_spec("onnxruntime"):
        import onnxruntime

        info["onnxruntime"] = onnxruntime.__version__
    if torch.cuda.is_available():
        info["gpu"] = torch.cuda.get_device_name(0)
    return info


def _config(row: dict, resolution: int, device: str):
    from rfsg.config import load_config

    return load_config(None, [f"model.{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in row.items()]
                       + [f"env.resolution={resolution}", f"device={device}", "env.num_actions=4"])


def _obs(batch: int, resolution: int, device, max_det: int = 8):
    import torch

    g = torch.Generator().manual_seed(batch)
    det = torch.rand(batch, max_det, 6, generator=g)
    det[..., 5] = torch.randint(0, 10, (batch, max_det), generator=g).float()
    obs = {"rgb": torch.randint(0, 256, (batch, resolution, resolution, 3), dtype=torch.uint8, generator=g),
           "imagegoal": torch.randint(0, 256, (batch, resolution, resolution, 3), dtype=torch.uint8, generator=g),
           "detections": det, "num_detections": torch.full((batch, 1), 3, dtype=torch.long)}
    return {k: v.to(device) for k, v in obs.items()}


class Stepper:
    """A closure over one policy and batch that runs one env step; keeps its recurrent state going.

    Every ``episode`` calls the step is marked as an episode start (new goal encoded, memory reset), so
    the measurement includes the amortised per-episode cost at an episode length of ``episode``.
    """

    def __init__(self, policy, batch: int, resolution: int, device, episode: int, no_grad: bool):
        import torch

        self.policy, self.batch, self.episode = policy, batch, episode
        self.obs = _obs(batch, resolution, device)
        self.state = policy.initial_state(batch, device)
        self.prev = torch.zeros(batch, 1, dtype=torch.long, device=device)
        self.ones, self.zeros = torch.ones(batch, 1, device=device), torch.zeros(batch, 1, device=device)
        self.t = 0
        self.grad = torch.no_grad if no_grad else torch.enable_grad

    def __call__(self):
        masks = self.zeros if self.t % self.episode == 0 else self.ones
        self.t += 1
        with self.grad():
            _, action, _, self.state = self.policy.act(self.obs, self.state, self.prev, masks)
        self.prev = action


class TrainForward:
    """``evaluate_actions`` on one step (T = 1) with gradients on: forward + distillation loss, no backward."""

    def __init__(self, policy, batch: int, resolution: int, device):
        import torch

        self.policy = policy
        self.obs = {k: v.unsqueeze(0) for k, v in _obs(batch, resolution, device).items()}
        self.states = {k: v.unsqueeze(0) for k, v in policy.initial_state(batch, device).items()}
        self.prev = torch.zeros(1, batch, 1, dtype=torch.long, device=device)
        self.masks = torch.ones(1, batch, 1, device=device)

    def __call__(self):
        value, logp, ent, aux = self.policy.evaluate_actions(self.obs, self.states, self.prev, self.masks, self.prev)
        return value.sum() + sum(aux.values())


def _sim_detector(resolution: int):
    """The env's ground-truth detection pass on a real MiniWorld apartment. The RGB render that the
    observation needs anyway is done once outside the timing; what is timed is the per-step extra:
    reading the stencil ids of that frame, turning them into boxes and packing them."""
    from rfsg.envs.detections import pack
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="train", resolution=resolution, seed=0)
    env.reset(seed=0)
    cfg = env.cfg
    env.ground_truth_boxes(render=True)

    def detect():
        pack(env.ground_truth_boxes(render=False), cfg.max_detections)

    return detect, env


def _yolo_detector(resolution: int):
    if importlib.util.find_spec("ultralytics") is None:
        return None
    import numpy as np

    from rfsg.detect.yolo import YoloDetector

    try:
        detector = YoloDetector()
    except (FileNotFoundError, ImportError, RuntimeError) as e:
        print(f"detection_yolo: n/a ({e})")
        return None
    image = np.random.default_rng(0).integers(0, 256, (1, resolution, resolution, 3), dtype=np.uint8)
    return lambda: detector(image)


def _sync(device):
    import torch

    if device.type == "cuda":
        torch.cuda.synchronize(device)


def _measure(cells: dict, rounds: int, iters: dict, device) -> dict:
    """Interleave: each round runs every cell ``iters[key]`` times; returns per-call wall and process-CPU
    seconds per cell. CPU time (all threads of this process) is what the step costs when the machine is
    shared: waiting for a core shows in wall time only."""
    times = {k: [] for k in cells}
    cpu = {k: [] for k in cells}
    for fn in cells.values():  # warm-up (first goal encoding, allocator, oneDNN primitive caches)
        for _ in range(3):
            fn()
    _sync(device)
    for _ in range(rounds):
        for key, fn in cells.items():
            for _ in range(iters[key]):
                t0, c0 = time.perf_counter(), time.process_time()
                fn()
                _sync(device)
                times[key].append(time.perf_counter() - t0)
                cpu[key].append(time.process_time() - c0)
    return times, cpu


def _quantile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def _build_policies(resolution, device, backends, threads, tmp):
    """{(row, backend): (policy-like, no_grad)} for the step cells; ``row`` ``scene_graph`` etc."""
    import torch

    from rfsg.models import build_policy
    from rfsg.models.fast import FastPolicy

    out = {}
    for row, spec in ROWS.items():
        torch.manual_seed(0)
        ref = build_policy(_config(spec, resolution, str(device))).eval()
        if row == "distillation":
            out[(row, "train_forward")] = ref
            continue
        for backend in backends:
            if backend == "reference":
                out[(row, backend)] = ref
            elif backend == "fast":
                out[(row, backend)] = FastPolicy(ref)
            elif backend == "bf16":
                out[(row, backend)] = FastPolicy(ref, bf16=True)
            elif backend == "compile":
                fp = FastPolicy(ref, compile=True)
                if not fp.compiled:  # freezing hit the inductor bug: try once without it
                    fp = FastPolicy(ref, compile=True, freezing=False)
                out[(row, backend)] = fp
            elif backend.startswith("onnx") and device.type == "cpu":
                from rfsg.models.export import OnnxPolicy, export_onnx

                if backend == "onnx_parallel" and threads < 2:
                    continue
                path = Path(tmp) / f"{row}.onnx"
                if not path.exists():
                    export_onnx(ref, path)
                out[(row, backend)] = OnnxPolicy(path, threads=threads, parallel=backend == "onnx_parallel")
        if row == "fusion":
            out[(row, "train_forward")] = ref  # the same forward without the loss, for comparison
    return out


def run_column(device_name: str, threads: int, resolution: int, backends, rounds: int, n1: int, n16: int,
               episode: int, tmp: str) -> list[dict]:
    """All cells of one column (device, thread count) -> records."""
    import torch

    device = torch.device(device_name)
    torch.set_num_threads(threads)
    policies = _build_policies(resolution, device, backends, threads, tmp)
    cells, iters = {}, {}
    for (row, backend), pol in policies.items():
        for batch in (1, 16):
            if backend == "train_forward":
                fn = TrainForward(pol, batch, resolution, device)
            else:
                fn = Stepper(pol, batch, resolution, device, episode, no_grad=True)
            cells[(row, backend, batch)] = fn
            iters[(row, backend, batch)] = n1 if batch == 1 else n16
    ref_sg = policies.get(("scene_graph", "reference"))
    if ref_sg is not None:
        sg = ref_sg.encoder.scene_graph
        for batch in (1, 16):
            obs = _obs(batch, resolution, device)
            mem = sg.initial_state(batch, device)
            ones = torch.ones(batch, 1, device=device)
            feature = torch.zeros(batch, sg.node_dim, device=device)

            def node(obs=obs):
                with torch.no_grad():
                    sg.node_encoder(obs["rgb"])

            def graph(obs=obs, mem=mem, ones=ones, feature=feature):
                with torch.no_grad():
                    inst = sg.instance(obs["detections"], obs["num_detections"])
                    m = sg.memory.insert(sg.memory.reset(mem, ones), torch.cat([feature[:, :-inst.shape[1]], inst], 1),
                                         ones.view(-1) > 0)
                    sg.gcn(m["graph_nodes"], m["graph_adj"], m["graph_valid"])

            for part, fn in (("node_encoding", node), ("graph", graph)):
                cells[(part, "reference", batch)] = fn
                iters[(part, "reference", batch)] = n1 if batch == 1 else n16
    env = None
    if device.type == "cpu":
        detect, env = _sim_detector(resolution)
        cells[("detection_sim", "env", 1)] = detect
        iters[("detection_sim", "env", 1)] = n1
        yolo = _yolo_detector(resolution)
        if yolo is not None:
            cells[("detection_yolo", "yolo", 1)] = yolo
            iters[("detection_yolo", "yolo", 1)] = max(5, n1 // 10)
    try:
        times, cpu = _measure(cells, rounds, iters, device)
    finally:
        if env is not None:
            env.close()
    records = []
    keys = sorted({(r, b) for r, b, _ in cells}, key=lambda rb: (list(ROWS) + list(PARTS)).index(rb[0]))
    for row, backend in keys:
        t1 = times.get((row, backend, 1), [])
        t16 = times.get((row, backend, 16))
        rec = {"row": row, "backend": backend, "device": device.type, "threads": threads,
               "median_ms": 1e3 * statistics.median(t1), "p90_ms": 1e3 * _quantile(t1, 0.9),
               # Detectors run one frame per call: batch 16 is 16 calls.
               "steps_per_s": 16 / statistics.median(t16) if t16 else 1 / statistics.median(t1),
               "cpu_ms": 1e3 * statistics.median(cpu[(row, backend, 1)]), "samples": len(t1),
               "resolution": resolution}
        if backend == "train_forward":
            rec["mode"] = "forward+loss, grad on" if row == "distillation" else "forward, grad on (no distillation)"
        records.append(rec)
    return records


def ratios(records: list[dict]) -> list[dict]:
    """scene_graph / fusion (and with the simulator detection added) per backend and column, measured together."""
    by = {(r["row"], r["backend"], r["device"], r["threads"]): r for r in records}
    out = []
    for (row, backend, device, threads), r in by.items():
        if row != "scene_graph" or backend == "train_forward":
            continue
        fus = by.get(("fusion", backend, device, threads))
        base = by.get(("baseline", backend, device, threads))
        det = by.get(("detection_sim", "env", device, threads))
        if fus is None:
            continue
        full = r["median_ms"] + (det["median_ms"] if det else 0.0)
        out.append({"backend": backend, "device": device, "threads": threads,
                    "scene_graph_ms": r["median_ms"], "with_sim_detection_ms": full, "fusion_ms": fus["median_ms"],
                    "baseline_ms": base["median_ms"] if base else None,
                    "ratio_sg_over_fusion": r["median_ms"] / fus["median_ms"],
                    "ratio_sg_det_over_fusion": full / fus["median_ms"],
                    "ratio_cpu_sg_over_fusion": r["cpu_ms"] / fus["cpu_ms"]})
    return out


def format_table(records: list[dict]) -> str:
    cols = sorted({(r["device"], r["threads"]) for r in records}, key=lambda c: (c[0] != "cpu", c[1]))
    header = [f"{d.upper()} {t}T" for d, t in cols]
    lines = []
    backends = [b for b in BACKENDS if any(r["backend"] == b for r in records)]
    by = {(r["row"], r["backend"], r["device"], r["threads"]): r for r in records}

    def cell(r):
        return "-" if r is None else (f"{r['median_ms']:.1f}/{r['p90_ms']:.1f} ({r['cpu_ms']:.1f}) ms, "
                                      f"{r['steps_per_s']:.0f}/s")

    width = 34
    for backend in backends:
        lines.append(f"[{backend}]  median/p90 wall (median process CPU) ms per step at batch 1, steps/s at batch 16")
        lines.append(f"{'row':<26}" + "".join(f"{h:>{width}}" for h in header))
        for row in ROWS:
            b = "train_forward" if row == "distillation" else backend
            name = row + (" (train fwd+loss)" if row == "distillation" else "")
            lines.append(f"{name:<26}" + "".join(f"{cell(by.get((row, b, d, t))):>{width}}" for d, t in cols))
        lines.append("")
    lines.append("scene-graph parts (reference torch)")
    for part, b in (("node_encoding", "reference"), ("graph", "reference"), ("detection_sim", "env"),
                    ("detection_yolo", "yolo")):
        row = [by.get((part, b, d, t)) for d, t in cols]
        if part == "detection_yolo" and not any(row):
            lines.append(f"  {part:<24}n/a (install rfsg[yolo])")
            continue
        lines.append(f"  {part:<24}" + "".join(f"{cell(r):>{width}}" for r in row))
    lines.append("")
    lines.append("full step / fusion-only step, same backend and column (paper: 35.2 / 7.3 = 4.8x on CPU)")
    for q in ratios(records):
        lines.append(f"  {q['backend']:<10}{q['device']} {q['threads']}T: scene_graph {q['scene_graph_ms']:.2f} ms "
                     f"(+ sim detection {q['with_sim_detection_ms']:.2f} ms) / fusion {q['fusion_ms']:.2f} ms "
                     f"= {q['ratio_sg_over_fusion']:.2f}x ({q['ratio_sg_det_over_fusion']:.2f}x); "
                     f"process CPU {q['ratio_cpu_sg_over_fusion']:.2f}x")
    return "\n".join(lines)


def run(threads=None, resolution: int = 128, backends=("reference", "fast", "onnx"), rounds: int = 5,
        n1: int = 20, n16: int = 2, episode: int = 100, gpu: bool = True) -> dict:
    """Every column -> {"machine", "records", "ratios"}."""
    import torch

    if threads is None:
        threads = sorted({1, os.cpu_count() or 1})
    for b in backends:
        if b not in BACKENDS:
            raise ValueError(f"unknown backend {b!r}; use any of {BACKENDS}")
    if "onnx" in backends and importlib.util.find_spec("onnxruntime") is None:
        print("onnx backend: n/a (install rfsg[onnx])")
        backends = tuple(b for b in backends if b != "onnx")
    records = []
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:  # only settable before the first parallel op; then it stays as it is
        pass
    with tempfile.TemporaryDirectory() as tmp:
        for t in threads:
            print(f"measuring CPU, {t} thread(s) ...", file=sys.stderr, flush=True)
            records += run_column("cpu", t, resolution, backends, rounds, n1, n16, episode, tmp)
        if gpu and torch.cuda.is_available():
            records += run_column("cuda", torch.get_num_threads(), resolution,
                                  tuple(b for b in backends if b != "onnx"), rounds, n1, n16, episode, tmp)
    return {"machine": machine_description(), "records": records, "ratios": ratios(records)}


def ablations(resolution: int = 128, threads: int = 1, rounds: int = 5, n1: int = 20) -> list[dict]:
    """Each optimisation against what it replaces, on the full method at batch 1, interleaved.

    ``inference_mode`` vs ``no_grad`` (reference act); ``goal cache`` (fast path) vs per-step goal
    encoding; ``channels_last`` and ``bf16`` on the fast path; ``incremental graph update`` vs
    recomputing the whole adjacency (Eq. 14) after the insertions; ``node features once per frame``:
    the frame alone through the node encoder vs frame and goal every step (the official code's
    two calls); ``batched encoders``: the observation stream and the node encoder as one
    double-width onnxruntime graph vs two.
    """
    import torch

    from rfsg.models import build_policy
    from rfsg.models.fast import FastPolicy

    torch.set_num_threads(threads)
    cpu = torch.device("cpu")
    cfg = _config(ROWS["scene_graph"], resolution, "cpu")
    torch.manual_seed(0)
    ref = build_policy(cfg).eval()
    ref_cl = build_policy(cfg).eval()
    ref_cl.load_state_dict(ref.state_dict())
    sg = ref.encoder.scene_graph
    cells = {
        ("inference_mode", "no_grad (reference act)"): Stepper(ref, 1, resolution, cpu, 100, no_grad=True),
        ("goal cache", "fast path, fp32"): Stepper(FastPolicy(ref), 1, resolution, cpu, 100, no_grad=True),
        ("channels_last", "fast path, channels_last"): Stepper(FastPolicy(ref_cl, channels_last=True), 1, resolution,
                                                               cpu, 100, no_grad=True),
        ("bf16", "fast path, bf16 autocast"): Stepper(FastPolicy(ref, bf16=True), 1, resolution, cpu, 100, no_grad=True),
    }
    step_im = Stepper(ref, 1, resolution, cpu, 100, no_grad=True)

    def inference_mode_step():
        with torch.inference_mode():
            step_im()

    cells[("inference_mode", "inference_mode (reference act)")] = inference_mode_step
    for batch in (1, 16):
        obs = _obs(batch, resolution, cpu)
        mem = sg.initial_state(batch, cpu)
        g = torch.Generator().manual_seed(0)
        for _ in range(sg.memory.capacity):  # a full memory: the replacement branch, the common case
            mem = sg.memory.insert(mem, torch.randn(batch, sg.node_dim, generator=g), torch.ones(batch, dtype=torch.bool))
        feat = torch.randn(batch, sg.node_dim, generator=g)
        yes = torch.ones(batch, dtype=torch.bool)

        def incremental(mem=mem, feat=feat, yes=yes):
            with torch.inference_mode():
                sg.memory.insert(mem, feat, yes)

        def full(mem=mem, feat=feat, yes=yes):
            with torch.inference_mode():
                m = sg.memory.insert(mem, feat, yes)
                sg.memory.full_adjacency(m["graph_nodes"], m["graph_valid"])

        cells[("incremental graph update", f"incremental insert, batch {batch}")] = incremental
        cells[("incremental graph update", f"insert + full adjacency, batch {batch}")] = full
    obs = _obs(1, resolution, cpu)
    both = torch.cat([obs["rgb"], obs["imagegoal"]])

    def frame_only():
        sg.node_encoder(obs["rgb"])

    def frame_and_goal():
        sg.node_encoder(both)

    cells[("node features once per frame", "frame only (ours)")] = frame_only
    cells[("node features once per frame", "frame + goal every step (official)")] = frame_and_goal
    if importlib.util.find_spec("onnxruntime") is not None:
        import tempfile

        from rfsg.models.export import OnnxPolicy, export_onnx

        tmp = tempfile.mkdtemp()
        for paired in (False, True):
            path = Path(tmp) / f"paired_{paired}.onnx"
            export_onnx(ref, path, paired=paired)
            name = "one double-width network (paired)" if paired else "two networks"
            cells[("batched encoders (onnx)", name)] = Stepper(OnnxPolicy(path, threads=threads), 1, resolution, cpu,
                                                              100, no_grad=True)
    times, cpu_t = _measure(cells, rounds, {k: n1 for k in cells}, cpu)
    return [{"ablation": a, "variant": v, "threads": threads, "median_ms": 1e3 * statistics.median(times[(a, v)]),
             "p90_ms": 1e3 * _quantile(times[(a, v)], 0.9), "cpu_ms": 1e3 * statistics.median(cpu_t[(a, v)])}
            for a, v in cells]


def format_ablations(rows: list[dict]) -> str:
    lines = ["optimisations, one at a time (full method, batch 1): median/p90 wall (process CPU) ms"]
    for r in rows:
        lines.append(f"  {r['ablation']:<30}{r['variant']:<42}{r['median_ms']:8.2f}/{r['p90_ms']:.2f} ({r['cpu_ms']:.2f})")
    return "\n".join(lines)
