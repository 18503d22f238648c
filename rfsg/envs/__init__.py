"""Embedded benchmark: procedural MiniWorld apartments and the ImageNav task (``rfsg/ImageNav-v0``).

Import-light: the simulator is imported only when an env is made (``rfsg.envs.imagenav``).
"""


def __getattr__(name):
    if name == "make_vector_env":
        from rfsg.envs.vector import make_vector_env

        return make_vector_env
    if name == "ImageNavEnv":
        from rfsg.envs.imagenav import ImageNavEnv

        return ImageNavEnv
    raise AttributeError(f"module 'rfsg.envs' has no attribute {name!r}")
