"""Shared builders for the model tests."""

import torch

from rfsg.config import load_config


def make_cfg(fusion="rfsg", resolution=64, num_actions=4, **model):
    """A Config for ``fusion`` at ``resolution`` px; ``model`` keys override the model section."""
    overrides = [f"model.fusion={fusion}", f"env.resolution={resolution}", f"env.num_actions={num_actions}",
                 "device=cpu"]
    overrides += [f"model.{k}={'null' if v is None else str(v).lower() if isinstance(v, bool) else v}"
                  for k, v in model.items()]
    return load_config(None, overrides)


def random_obs(batch, resolution, generator, max_det=8):
    """Observations as the env produces them (uint8 images, K x 6 detections, counts)."""
    shape = (*batch, resolution, resolution, 3)
    boxes = torch.rand(*batch, max_det, 2, 2, generator=generator).sort(dim=-2).values.flatten(-2)
    conf = torch.rand(*batch, max_det, 1, generator=generator)
    cls = torch.randint(0, 80, (*batch, max_det, 1), generator=generator).float()
    num = torch.randint(0, max_det + 1, (*batch, 1), generator=generator)
    det = torch.cat([boxes[..., [0, 2, 1, 3]], conf, cls], dim=-1)
    det = det * (torch.arange(max_det) < num).unsqueeze(-1)
    obs = {
        "rgb": torch.randint(0, 256, shape, dtype=torch.uint8, generator=generator),
        "imagegoal": torch.randint(0, 256, shape, dtype=torch.uint8, generator=generator),
        "detections": det,
        "num_detections": num,
    }
    goal_num = torch.randint(1, max_det + 1, (*batch, 1), generator=generator)
    goal_det = torch.rand(*batch, max_det, 6, generator=generator).sort(dim=-1).values  # sorted: x1 <= x2, y1 <= y2
    goal_det[..., 5] = torch.randint(0, 80, (*batch, max_det), generator=generator).float()
    obs["imagegoal_detections"] = goal_det * (torch.arange(max_det) < goal_num).unsqueeze(-1)
    obs["imagegoal_num_detections"] = goal_num
    return obs
