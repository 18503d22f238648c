"""rfsg: image-goal navigation with RFSG (goal-guided fusion, self-distillation, image scene graph).

``import rfsg`` is cheap: it registers the embedded benchmark as the Gymnasium env
``rfsg/ImageNav-v0`` and ``rfsg/ImageNav-v1`` without importing the simulator, and exposes :class:`Navigator` lazily.
"""

__version__ = "0.1.0"

import gymnasium as _gym

if "rfsg/ImageNav-v0" not in _gym.registry:
    # v0 names its version: EnvConfig's default is v1.
    _gym.register(id="rfsg/ImageNav-v0", entry_point="rfsg.envs.imagenav:ImageNavEnv", kwargs={"version": "v0"})
if "rfsg/ImageNav-v1" not in _gym.registry:  # v1: furnished apartments with paintings (docs/envs.md)
    _gym.register(id="rfsg/ImageNav-v1", entry_point="rfsg.envs.imagenav:ImageNavEnv", kwargs={"version": "v1"})


def __getattr__(name):
    if name == "Navigator":
        from rfsg.navigator import Navigator

        return Navigator
    raise AttributeError(f"module 'rfsg' has no attribute {name!r}")
