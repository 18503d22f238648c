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


class Framebuffer:
    """An RGBA8 + depth/stencil render target with MiniWorld's FrameBuffer interface (``bind``, ``resolve``).

    MiniWorld renders into a float (RGBA32F) multisample texture and also resolves the depth buffer;
    8-bit colour and a colour-only resolve cost llvmpipe about a third less for the same image
    (mean pixel difference 0.008/255). The stencil buffer carries per-pixel object ids (``read_ids``)."""

    def __init__(self, width: int, height: int, samples: int = 4):
        import numpy as np
        from pyglet import gl

        self.width, self.height, self.samples = width, height, samples
        self.draw_fbo = self._make(samples)
        self.read_fbo = self._make(1) if samples > 1 else self.draw_fbo
        self._rgb = np.zeros((height, width, 3), np.uint8)
        self._ids = np.zeros((height, width), np.uint8)
        self._depth = np.zeros((height, width), np.float32)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)

    def _make(self, samples: int):
        from pyglet import gl

        fbo = gl.GLuint(0)
        gl.glGenFramebuffers(1, ctypes.byref(fbo))
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fbo)
        for fmt, attachment in ((gl.GL_RGBA8, gl.GL_COLOR_ATTACHMENT0), (gl.GL_DEPTH24_STENCIL8, gl.GL_DEPTH_STENCIL_ATTACHMENT)):
            rb = gl.GLuint(0)
            gl.glGenRenderbuffers(1, ctypes.byref(rb))
            gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
            if samples > 1:
                gl.glRenderbufferStorageMultisample(gl.GL_RENDERBUFFER, samples, fmt, self.width, self.height)
            else:
                gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, fmt, self.width, self.height)
            gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, attachment, gl.GL_RENDERBUFFER, rb)
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:
            raise RendererUnavailable(f"OpenGL framebuffer incomplete (status {status:#x}, {samples} samples)")
        return fbo

    def bind(self) -> None:
        from pyglet import gl

        gl.glEnable(gl.GL_MULTISAMPLE)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.draw_fbo)
        gl.glViewport(0, 0, self.width, self.height)

    def _read(self, bit, fmt, kind, out):
        import numpy as np
        from pyglet import gl

        if self.samples > 1:
            gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.draw_fbo)
            gl.glBindFramebuffer(gl.GL_DRAW_FRAMEBUFFER, self.read_fbo)
            gl.glBlitFramebuffer(0, 0, self.width, self.height, 0, 0, self.width, self.height, bit, gl.GL_NEAREST)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.read_fbo)
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        gl.glReadPixels(0, 0, self.width, self.height, fmt, kind, out.ctypes.data_as(ctypes.POINTER(gl.GLubyte)))
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        return np.ascontiguousarray(out[::-1])  # OpenGL rows start at the bottom

    def resolve(self):
        """The rendered image as a new (H, W, 3) uint8 array, top row first."""
        from pyglet import gl

        return self._read(gl.GL_COLOR_BUFFER_BIT, gl.GL_RGB, gl.GL_UNSIGNED_BYTE, self._rgb)

    def read_ids(self):
        """The stencil buffer (H, W) uint8, top row first: the id written by the front-most fragment of each pixel
        (one sample per pixel: multisample resolves of stencil take a sample, never an average)."""
        from pyglet import gl

        return self._read(gl.GL_STENCIL_BUFFER_BIT, gl.GL_STENCIL_INDEX, gl.GL_UNSIGNED_BYTE, self._ids)

    def read_depth(self, near: float, far: float):
        """The depth buffer as metres along the view axis, (H, W) float32, top row first, for a perspective
        projection with clipping planes ``near`` and ``far`` (one sample per pixel, as ``read_ids``)."""
        import numpy as np
        from pyglet import gl

        d = self._read(gl.GL_DEPTH_BUFFER_BIT, gl.GL_DEPTH_COMPONENT, gl.GL_FLOAT, self._depth)
        ndc = 2.0 * d - 1.0
        return (2.0 * near * far / (far + near - ndc * (far - near))).astype(np.float32)
