"""Import ultralytics so that it never reaches the network.

Our machines (and CI) have no network, and a run must not depend on files fetched at run time:
``YOLO_OFFLINE`` turns off ultralytics' online check, and with it usage events, pip auto-updates and
asset downloads; ``YOLO_AUTOINSTALL=false`` stops it pip-installing packages it thinks are missing.
Must run before the first ``import ultralytics`` (the flags are read at import time).
"""

from __future__ import annotations

import os

INSTALL_HINT = (
    "the yolo detector needs the yolo extra: pip install 'rfsg[yolo]' in an environment whose torch and "
    "torchvision import together (on our machines: make install-yolo, which builds .venv-yolo; "
    "see docs/detection.md, 'Packaging')"
)


def _no_font(font: str = "Arial.ttf"):
    """Stand-in for ``check_font``: we draw no plots, so no font is needed."""
    return None


def import_ultralytics():
    """Return the ``ultralytics`` module, offline; a clear ImportError if the extra is missing."""
    os.environ.setdefault("YOLO_OFFLINE", "1")
    os.environ.setdefault("YOLO_AUTOINSTALL", "false")
    try:
        import ultralytics
        from ultralytics.data import utils as data_utils
    except ImportError as e:  # also the torchvision::nms error of a mismatched torchvision
        raise ImportError(f"{INSTALL_HINT} (import failed: {e})") from e
    except RuntimeError as e:
        raise ImportError(f"{INSTALL_HINT} (import failed: {e})") from e
    # check_det_dataset asks for Arial.ttf to label plots and would try to download it; plots=False
    # everywhere in rfsg, so the font is never used.
    data_utils.check_font = _no_font
    return ultralytics
