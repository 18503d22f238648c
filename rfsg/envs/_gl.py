"""Import MiniWorld headless (Mesa EGL), with an error that says which packages to install.

Also replaces MiniWorld's texture loader: pyglet 1.5 converts RGB to RGBA in pure Python (0.2 s per
512x512 texture, 15 s to load every asset); decoding with PIL gives the same pixels in a fraction of that.
"""

from __future__ import annotations

import ctypes

_MISSING_GL = (
    "MiniWorld could not open a headless OpenGL context ({err}). It renders on the CPU through Mesa EGL; "
    "on Debian/Ubuntu install: apt-get install --no-install-recommends libegl1 libgl1 libglu1-mesa libfreetype6"
)
_NO_CONFIG = (
    " If those are installed and the error is 'No standard config is available', Mesa's EGL driver "
    "is missing: apt-get install libegl-mesa0 libgbm1 libgl1-mesa-dri"
)

_miniworld = None


class RendererUnavailable(RuntimeError):
    """OpenGL (Mesa EGL) libraries needed by MiniWorld are missing."""


def import_miniworld():
    """Return the ``miniworld`` module, imported headless; raise RendererUnavailable naming the packages."""
    global _miniworld
    if _miniworld is not None:
        return _miniworld
    import pyglet

    # Must precede the first miniworld import: PYOPENGL_PLATFORM=egl is checked too late in 2.1.0.
    pyglet.options["headless"] = True
    try:
        import miniworld
        import miniworld.miniworld  # noqa: F401
    except Exception as e:
        err = renderer_error(e)
        if err is None:
            raise
        raise err from e
    _install_fast_texture_loader(miniworld.opengl.Texture)
    _miniworld = miniworld
    return miniworld


def renderer_error(e: BaseException) -> RendererUnavailable | None:
    """The RendererUnavailable for an exception raised while importing MiniWorld, or None if unrelated."""
    if isinstance(e, ImportError) and "not found" in str(e):  # pyglet: 'Library "EGL" not found.'
        return RendererUnavailable(_MISSING_GL.format(err=e))
    # pyglet's NoSuchConfigException / NoSuchDisplayException are plain Exceptions.
    if type(e).__name__ in ("NoSuchConfigException", "NoSuchDisplayException", "EGLException"):
        return RendererUnavailable(_MISSING_GL.format(err=f"{type(e).__name__}: {e}") + _NO_CONFIG)
    return None


class _GLTexture:
    """What MiniWorld needs of a pyglet texture: ``target``, ``id``, ``width``, ``height``."""

    def __init__(self, tex_id: int, width: int, height: int):
        from pyglet.gl import GL_TEXTURE_2D

        self.target = GL_TEXTURE_2D
        self.id = tex_id
        self.width = width
        self.height = height


def _install_fast_texture_loader(texture_cls) -> None:
    import numpy as np
    from PIL import Image
    from pyglet import gl

    def load(cls, tex_path):
        img = Image.open(tex_path).convert("RGBA").transpose(Image.Transpose.FLIP_TOP_BOTTOM)
        data = np.ascontiguousarray(np.asarray(img, dtype=np.uint8))
        tex_id = gl.GLuint(0)
        gl.glGenTextures(1, ctypes.byref(tex_id))
        gl.glEnable(gl.GL_TEXTURE_2D)
        gl.glBindTexture(gl.GL_TEXTURE_2D, tex_id)
        # Same upload as miniworld.opengl.Texture.load (RGB internal format, mipmaps, trilinear).
        gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, gl.GL_RGB, img.width, img.height, 0, gl.GL_RGBA,
                        gl.GL_UNSIGNED_BYTE, data.ctypes.data_as(ctypes.POINTER(gl.GLubyte)))
        gl.glHint(gl.GL_GENERATE_MIPMAP_HINT, gl.GL_NICEST)
        gl.glGenerateMipmap(gl.GL_TEXTURE_2D)
        gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MAG_FILTER, gl.GL_LINEAR)
        gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MIN_FILTER, gl.GL_LINEAR_MIPMAP_LINEAR)
        gl.glBindTexture(gl.GL_TEXTURE_2D, 0)
        return _GLTexture(tex_id.value, img.width, img.height)

    texture_cls.load = classmethod(load)
