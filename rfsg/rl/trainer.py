"""The training loop: collect a rollout, compute GAE, run the update (PPO or DAgger), log, checkpoint. Repeat.

One process = one DD-PPO worker with ``train.num_envs`` environments (``rfsg.rl.distributed``).

Exact resume: at every checkpoint all environments are reset with fresh seeds derived from
``(seed, env_epoch, rank)``, and the checkpoint holds every RNG state as it is at that moment. A run
resumed from it therefore replays the same episodes, actions and minibatches as a run that was never
interrupted (bit-exact on CPU with the same thread count). The unfinished episodes cut off by the
reset are treated as truncated: the last rollout bootstraps them from V(s_T), and their metrics are
not counted.
"""

from __future__ import annotations

import dataclasses
import math
import random
import time
from contextlib import nullcontext
from pathlib import Path

import numpy as np
import torch
from torch import nn

from rfsg.config import Config, ConfigError, config_to_dict, resolve_device, save_config
from rfsg.envs.task import STOP
from rfsg.models import submodules
from rfsg.models.fast import FastPolicy
from rfsg.models.policy import greedy_stop_sampled_moves, move_log_probs
from rfsg.rl import checkpoint as ckpt_io
from rfsg.rl.distributed import (DistInfo, StragglerCounter, all_gather_objects, barrier, init_distributed,
                                 shutdown, worker_device, wrap_ddp)
from rfsg.rl.logger import EpisodeWindow, RunLogger
from rfsg.rl.aggregate import EpisodeBuffer
from rfsg.rl.il import beta, make_learner, stores_labels
from rfsg.rl.ppo import EvaluateSequence
from rfsg.rl.rollout import RolloutStorage, obs_to_torch
from rfsg.rl.teacher import Teacher

EPISODE_METRICS = ("success", "spl", "soft_spl", "distance_to_goal", "steps", "collisions")
# Keys that may change between a run and its --resume without breaking it.
RESUMABLE_CHANGES = ("train.total_frames", "train.progress", "train.log_interval", "train.keep_checkpoints",
                     "device", "train.init_from", "pretrain.eval_interval", "pretrain.checkpoint_interval",
                     "pretrain.render_workers", "pretrain.cache_dir")


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def env_seeds(cfg: Config, info: DistInfo, env_epoch: int) -> list[int]:
    """Distinct seeds for every (epoch, worker, env); epoch 0 of a 1-worker run gives env i seed + i."""
    n = cfg.train.num_envs
    first = cfg.seed + (env_epoch * info.world_size + info.rank) * n
    return [first + i for i in range(n)]


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def check_resume_config(saved: dict, cfg: Config) -> None:
    """Raise unless ``cfg`` is the saved run's config, up to RESUMABLE_CHANGES and the keys that a
    newer version of rfsg added since the checkpoint was written, left at their defaults (listed)."""
    a, b = _flat(saved), _flat(config_to_dict(cfg))
    defaults = _flat(config_to_dict(Config()))
    added = [k for k in sorted(set(b) - set(a)) if b[k] == defaults.get(k, object())]
    if added:
        print("resume: config keys added since the checkpoint was written, at their defaults: " + ", ".join(added))
    diff = [f"{k}: checkpoint {a.get(k)!r}, now {b.get(k)!r}" for k in sorted(set(a) | set(b))
            if a.get(k) != b.get(k) and k not in RESUMABLE_CHANGES and k not in added]
    if diff:
        raise ConfigError("--resume with a config that differs from the run's:\n  " + "\n  ".join(diff)
                          + "\nResume with the same config, or start a new run_dir (use --init-from to fine-tune).")


def run_checkpoint(ckpt_dir: Path, cfg: Config, resume: bool, policy: nn.Module, device) -> dict | None:
    """With ``resume``: load ``ckpt_dir/latest.pt`` into ``policy`` after checking its config against
    ``cfg``, and return it. Without: refuse a ``ckpt_dir`` that already holds checkpoints; None."""
    latest = ckpt_dir / "latest.pt"
    if resume:
        if not latest.is_file():
            raise ConfigError(f"--resume: no checkpoint at {latest}; start the run without --resume")
        saved = ckpt_io.load_checkpoint(latest, map_location=device)
        check_resume_config(saved["config"], cfg)
        ckpt_io.load_model_state(policy, saved["model"], source=str(latest))
        return saved
    if ckpt_dir.is_dir() and any(ckpt_dir.glob("*.pt")):
        raise ConfigError(f"{ckpt_dir} already holds checkpoints: pass --resume to continue that run, "
                          "or choose another train.run_dir")
    return None


def reset_critic(policy: nn.Module) -> None:
    """Orthogonal gain 1, bias 0, as after the official pretrained load (``reset_critic: True``)."""
    if hasattr(policy, "reset_critic"):
        policy.reset_critic()
        return
    critic = getattr(policy, "critic", None)
    if not isinstance(critic, nn.Linear):
        raise ConfigError("train.init_reset_critic: the policy has neither reset_critic() nor a Linear .critic")
    nn.init.orthogonal_(critic.weight)
    nn.init.zeros_(critic.bias)


def init_policy(policy: nn.Module, train_cfg, verbose: bool = True) -> None:
    """``train.init_from``: load the fitting tensors of another run, as ``train.init_keep_actions`` and
    ``train.init_reset_critic`` say (rfsg train and rfsg pretrain)."""
    skip = () if train_cfg.init_keep_actions else ckpt_io.ACTION_DEPENDENT
    loaded, skipped = ckpt_io.init_from(policy, train_cfg.init_from, skip=skip)
    if train_cfg.init_reset_critic:
        reset_critic(policy)
    if verbose:
        print(f"init-from {train_cfg.init_from}: loaded {len(loaded)} tensors, skipped {len(skipped)}")
        for k in skipped:
            print(f"  skipped {k}")
        for k in loaded:
            print(f"  loaded  {k}")


def freeze_modules(policy: nn.Module, names: list[str]) -> list[nn.Module]:
    """``train.frozen``: the named submodules stop learning (``requires_grad`` off); -> the modules, which
    the learner keeps in eval mode while the rest trains."""
    frozen = submodules(policy, names, "train.frozen")
    for m in frozen:
        m.requires_grad_(False)
    return frozen


class Trainer:
    def __init__(self, cfg: Config, resume: bool = False):
        self.cfg, tc = cfg, cfg.train
        if cfg.ppo.num_mini_batch > tc.num_envs:
            raise ConfigError(f"ppo.num_mini_batch ({cfg.ppo.num_mini_batch}) must not exceed train.num_envs "
                              f"({tc.num_envs}): minibatches are split by environment")
        self.update_threads = tc.num_threads or torch.get_num_threads()
        self.rollout_threads = tc.rollout_threads or self.update_threads
        device = resolve_device(cfg.device)
        self.info = init_distributed(tc.dist_backend, device)
        self.device = worker_device(device, self.info)
        seed_everything(cfg.seed + self.info.rank)
        self.run_dir, self.ckpt_dir = Path(tc.run_dir), Path(tc.run_dir) / "ckpt"
        self.frames_per_update = cfg.ppo.num_steps * tc.num_envs * self.info.world_size
        self.num_updates = math.ceil(tc.total_frames / self.frames_per_update)
        self.counters = {"update": 0, "frames": 0, "env_epoch": 0, "skipped_updates": 0, "wall_time": 0.0}
        self.window = EpisodeWindow(tc.window)

        from rfsg.envs import make_vector_env
        from rfsg.models import build_policy

        # The privileged signals (rfsg.envs.supervision) go to the learner only, never to the policy's input.
        self.supervised = stores_labels(cfg)
        env_cfg = dataclasses.replace(cfg.env, supervision=True) if self.supervised else cfg.env
        self.envs = make_vector_env(env_cfg, tc.num_envs, env_seeds(cfg, self.info, 0)[0], detector_cfg=cfg.detector)
        self.policy = build_policy(cfg).to(self.device)
        saved = self._load(resume)
        # Rollouts act through the inference fast path (goal side once per episode, rfsg.models.fast);
        # the learner recomputes the same numbers with gradients (RFSGPolicy.evaluate_sequence).
        self.actor = FastPolicy(self.policy)
        self.state_keys = tuple(self.policy.initial_state(1, self.device))
        evaluate = EvaluateSequence(self.policy)
        if self.info.distributed:
            evaluate = wrap_ddp(evaluate, self.device)
        learner = dict(evaluate=evaluate, bf16=tc.bf16, supervision_coef=tc.supervision_coef,
                       stop_coef=tc.stop_coef,
                       frozen_modules=freeze_modules(self.policy, tc.frozen))
        self.ppo = make_learner(self.policy, cfg, **learner)
        self.teacher = Teacher(cfg.il.teacher, cfg, self.device) if cfg.il.teacher else None
        self.buffer = (EpisodeBuffer(cfg.il.buffer_episodes, tc.num_envs)
                       if tc.algo == "il" and cfg.il.buffer_episodes else None)
        if saved is not None:
            self.ppo.optimizer.load_state_dict(saved["optimizer"])
            ckpt_io.restore_rng(saved["rng"][self.info.rank])
        self.straggler = StragglerCounter(self.info, tc.sync_frac)
        self.logger = RunLogger(self.run_dir, tc.total_frames, self.counters["frames"], self.info.is_main,
                                tc.progress)
        if self.info.is_main:
            self.run_dir.mkdir(parents=True, exist_ok=True)
            save_config(cfg, self.run_dir / "config.yaml")
            (self.run_dir / "git_revision.txt").write_text(ckpt_io.git_revision() + "\n")
        self._start_episodes()

    # ----------------------------------------------------------------------------------------- state
    def _load(self, resume: bool) -> dict | None:
        saved = run_checkpoint(self.ckpt_dir, self.cfg, resume, self.policy, self.device)
        if saved is not None:
            if len(saved["rng"]) != self.info.world_size:
                raise ConfigError(f"--resume: the run had {len(saved['rng'])} workers, now {self.info.world_size}")
            self.counters.update(saved["counters"])
            self.window.load_state_dict(saved["window"])
            return saved
        if self.cfg.train.init_from:
            init_policy(self.policy, self.cfg.train, verbose=self.info.is_main)
        return None

    def _start_episodes(self) -> None:
        """Reset every environment with this epoch's seeds and start a fresh rollout from it."""
        obs, infos = self.envs.reset(seed=env_seeds(self.cfg, self.info, self.counters["env_epoch"]))
        obs = obs_to_torch(obs, self.device)
        labels = self._labels(infos)
        if self.teacher is not None:
            self.teacher.reset(self.cfg.train.num_envs)
            labels["teacher_log_probs"] = torch.zeros(self.cfg.train.num_envs, self.policy.num_actions, device=self.device)
        self.act_state = self.actor.initial_state(self.cfg.train.num_envs, self.device)
        state = {k: self.act_state[k] for k in self.state_keys}
        if not hasattr(self, "storage"):
            self.storage = RolloutStorage(self.cfg.ppo.num_steps, self.cfg.train.num_envs, obs, state, self.device,
                                          label_template=labels)
        self.storage.start(obs, state, labels)
        self.episode_return = np.zeros(self.cfg.train.num_envs)

    def save(self) -> Path | None:
        rng = all_gather_objects(ckpt_io.capture_rng(), self.info)
        if not self.info.is_main:
            return None
        payload = {"model": self.policy.state_dict(), "optimizer": self.ppo.optimizer.state_dict(),
                   "config": config_to_dict(self.cfg), "counters": dict(self.counters), "rng": rng,
                   "window": self.window.state_dict(), "git_revision": ckpt_io.git_revision(),
                   "world_size": self.info.world_size}
        return ckpt_io.save_checkpoint(payload, self.ckpt_dir, self.counters["update"], self.cfg.train.keep_checkpoints)

    # ----------------------------------------------------------------------------------------- loop
    def _autocast(self):
        return torch.autocast(self.device.type, dtype=torch.bfloat16) if self.cfg.train.bf16 else nullcontext()

    def _labels(self, infos) -> dict[str, torch.Tensor]:
        """The privileged signals of the returned observations as tensors (empty when not supervised)."""
        if not self.supervised:
            return {}
        missing = [k for k in ("expert_action", "goal_relative") if k not in infos]
        if missing:
            raise ConfigError(f"the env backend {self.cfg.env.backend!r} gives no {missing} in its infos: "
                              f"train.algo=il and model.supervision need an env with a shortest-path expert "
                              f"(rfsg.envs.supervision); use env.backend=miniworld or habitat, or train.algo=ppo "
                              f"with model.supervision=false")
        expert = np.asarray(infos["expert_action"], np.int64).reshape(-1, 1)
        target = np.stack(infos["goal_relative"]).astype(np.float32)
        return {"expert_action": torch.as_tensor(expert, device=self.device),
                "goal_relative": torch.as_tensor(target, device=self.device)}

    def _executed(self, action: torch.Tensor) -> torch.Tensor:
        """DAgger's executed action: the expert's with probability beta, else the policy's sample."""
        if self.cfg.train.algo != "il":
            return action
        b = beta(self.cfg.il, self.counters["frames"])
        take = torch.as_tensor(np.random.random(action.shape[0]) < b, device=action.device).unsqueeze(-1)
        expert = self.storage.labels["expert_action"][self.storage.step]
        if self.cfg.il.continue_after_wrong_stop:
            take |= (action == STOP) & (expert != STOP)
        return torch.where(take, expert, action)

    @torch.no_grad()
    def collect_rollout(self) -> list[dict]:
        """Step all envs ``ppo.num_steps`` times (fewer if preempted); return the finished episodes."""
        st, episodes = self.storage, []
        self.policy.eval()
        self.act_time = 0.0
        for step in range(self.cfg.ppo.num_steps):
            if self.straggler.should_stop(step, self.cfg.ppo.num_steps):
                break
            obs, _, prev_actions, masks = st.current()
            if self.teacher is not None:
                st.labels["teacher_log_probs"][st.step] = self.teacher.log_probs(obs, prev_actions, masks)
            t0 = time.perf_counter()
            with self._autocast():
                if self.cfg.ppo.sample_moves:
                    logits, value, self.act_state = self.actor.forward_step(obs, self.act_state, prev_actions, masks)
                    action = greedy_stop_sampled_moves(logits)
                    log_prob = move_log_probs(logits, action)[0].unsqueeze(-1)
                    action = action.unsqueeze(-1)
                else:
                    value, action, log_prob, self.act_state = self.actor.act(obs, self.act_state, prev_actions, masks)
            new_state = {k: self.act_state[k] for k in self.state_keys}
            action = self._executed(action)
            self.act_time += time.perf_counter() - t0
            next_obs, reward, terminated, truncated, infos = self.envs.step(action.squeeze(-1).cpu().numpy())
            boot = self._bootstrap_values(infos, terminated, truncated, new_state, action)
            ended = np.logical_or(terminated, truncated)
            self.episode_return += reward
            for i in np.flatnonzero(ended):
                episodes.append(self._episode_metrics(infos, i))
                self.episode_return[i] = 0.0
            st.insert(obs_to_torch(next_obs, self.device), new_state, action, log_prob.float(), value.float(),
                      self._column(reward), self._column(ended), boot, self._labels(infos))
        self.straggler.mark_done()
        return episodes

    def _column(self, x) -> torch.Tensor:
        """A per-env numpy vector as an ``(N, 1)`` float32 tensor on the device."""
        return torch.as_tensor(np.asarray(x, dtype=np.float32), device=self.device).unsqueeze(-1)

    def _bootstrap_values(self, infos, terminated, truncated, new_state, action) -> torch.Tensor:
        """``V(final_obs)`` for envs cut off by the step limit (not for STOP), else 0 (see rfsg.rl.gae)."""
        boot = torch.zeros(len(terminated), 1, device=self.device)
        idx = np.flatnonzero(np.logical_and(truncated, np.logical_not(terminated)))
        if len(idx) == 0 or not self.cfg.ppo.bootstrap_truncation:
            return boot
        final = infos["final_obs"]
        obs = obs_to_torch({k: np.stack([final[i][k] for i in idx]) for k in final[idx[0]]}, self.device)
        sel = torch.as_tensor(idx, device=self.device)
        state = {k: v[sel] for k, v in new_state.items()}
        with self._autocast():
            v = self.policy.get_value(obs, state, action[sel], torch.ones(len(idx), 1, device=self.device))
        boot[sel] = v.float()
        return boot

    def _episode_metrics(self, infos, i: int) -> dict[str, float]:
        final = infos["final_info"]
        out = {"reward": float(self.episode_return[i])}
        for k in EPISODE_METRICS:
            if k in final and final.get(f"_{k}", np.ones(len(self.episode_return), bool))[i]:
                out[k] = float(final[k][i])
        return out

    def train(self) -> Path | None:
        c, tc, info = self.counters, self.cfg.train, self.info
        t_start, frames_start = time.time(), c["frames"]
        last_path = None
        while c["update"] < self.num_updates:
            self.ppo.set_progress(c["update"] / self.num_updates, c["update"])
            t0 = time.time()
            torch.set_num_threads(self.rollout_threads)
            episodes = self.collect_rollout()
            torch.set_num_threads(self.update_threads)
            steps = self.storage.step
            t_rollout = time.time() - t0
            with torch.no_grad(), self._autocast():
                next_value = self.policy.get_value(*self.storage.current()).float()
            self.storage.compute_returns(next_value, self.cfg.ppo.gamma, self.cfg.ppo.gae_lambda)
            extra = ()
            if self.buffer is not None:
                self.buffer.add_rollout(self.storage)
                extra = self.buffer.minibatches(self.cfg.il.buffer_passes, self.cfg.ppo.num_steps,
                                                max(1, tc.num_envs // self.cfg.ppo.num_mini_batch), self.device)
            stats = self.ppo.update(self.storage, extra)
            self.storage.after_update()
            self.act_state.pop("goal_image")  # the weights changed: re-encode every goal at the next step
            t_update = time.time() - t0 - t_rollout

            gathered = all_gather_objects((steps, episodes), info)
            c["frames"] += sum(s for s, _ in gathered) * tc.num_envs
            for _, eps in gathered:
                for e in eps:
                    self.window.add(e)
            c["update"] += 1
            c["skipped_updates"] += int(stats["skipped"])
            c["wall_time"] += time.time() - t0
            fps = (c["frames"] - frames_start) / max(time.time() - t_start, 1e-9)
            self.logger.progress(c["frames"], self.window.means(), fps)
            if c["update"] % tc.log_interval == 0 or c["update"] == self.num_updates:
                scalars = {f"episode/{k}": v for k, v in self.window.means().items()}
                scalars.update({f"loss/{k}": v for k, v in stats.items() if k not in ("skipped", "samples")})
                scalars.update({"perf/fps": fps, "perf/rollout_s": t_rollout, "perf/update_s": t_update,
                                "perf/learner_samples": stats.get("samples", 0.0),
                                "perf/act_s": self.act_time,
                                "train/lr": self.ppo.lr, "train/clip": self.ppo.clip,
                                "train/beta": beta(self.cfg.il, c["frames"]) if tc.algo == "il" else 0.0,
                                "train/skipped_updates": c["skipped_updates"], "episode/count": self.window.count})
                self.logger.scalars(c["update"], c["frames"], scalars)
            if c["update"] % tc.checkpoint_interval == 0 or c["update"] == self.num_updates:
                c["env_epoch"] += 1
                if self.buffer is not None:
                    self.buffer.clear()  # its episodes are not in the checkpoint: a resumed run starts empty too
                last_path = self.save()
                if c["update"] < self.num_updates:
                    self._start_episodes()
        barrier(info)
        return last_path

    def close(self) -> None:
        self.logger.close()
        self.envs.close()
        shutdown(self.info)


def train(cfg: Config, resume: bool = False) -> Path | None:
    """Run (or continue, with ``resume``) a training run; returns the last checkpoint's path on rank 0."""
    trainer = Trainer(cfg, resume=resume)
    try:
        return trainer.train()
    finally:
        trainer.close()
