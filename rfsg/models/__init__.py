"""RFSG policy network: ResNet9 streams, goal fusion, self-distillation, image scene graph, GRU actor-critic.

Import-light: torch and the model modules are imported inside ``build_policy``.
"""

from __future__ import annotations


def build_policy(cfg, device=None, load_node_encoder: bool = True):
    """The policy for ``cfg`` (an ``rfsg.config.Config``), on ``device`` (default: ``cfg.device``).

    Image size comes from ``cfg.env.resolution``, the action count from ``cfg.env.num_actions``.
    With the scene graph, the frozen node encoder is read from ``cfg.model.node_encoder`` (or is a
    seeded random ResNet9 when that is null). ``load_node_encoder=False`` skips reading the file and
    builds a placeholder, for callers that load a full checkpoint (which holds the encoder's weights)
    right after.
    """
    import torch

    from rfsg.config import ConfigError, resolve_device
    from rfsg.models.policy import RFSGPolicy
    from rfsg.models.scene_graph import load_node_encoder as read_encoder
    from rfsg.models.scene_graph import random_node_encoder

    res = cfg.env.resolution
    if res % 32 or res < 64:
        raise ConfigError(f"'env.resolution' must be a multiple of 32 and at least 64 for ResNet9 "
                          f"(stage 4 is 1/32 of the input and SimAM needs 2 x 2 maps), got {res}")
    m = cfg.model
    node_encoder = None
    if m.scene_graph:
        if m.node_encoder is None or not load_node_encoder:
            node_encoder = random_node_encoder(m.node_encoder_seed)
        else:
            node_encoder = read_encoder(m.node_encoder)
        node_encoder.center = m.node_center
    policy = RFSGPolicy(m, res, cfg.env.num_actions, node_encoder)
    if policy.encoder.scene_graph is not None:
        policy.encoder.scene_graph.zero_output = m.graph_zero
    return policy.to(resolve_device(cfg.device) if device is None else torch.device(device))


def submodules(policy, names, setting: str) -> list:
    """The submodules of ``policy`` that ``names`` (dotted, e.g. ``encoder.fusions``) name, in order; a name it
    does not have is an error that names ``setting`` and the policy's top-level modules."""
    from rfsg.errors import ConfigError

    modules = dict(policy.named_modules())
    unknown = [n for n in names if not n or n not in modules]
    if unknown:
        top = sorted(n for n in modules if n and "." not in n)
        raise ConfigError(f"{setting} names {unknown}, which this policy does not have; its modules are {top} "
                          "and their dotted submodules (e.g. encoder.fusions, encoder.compression)")
    return [modules[n] for n in names]
