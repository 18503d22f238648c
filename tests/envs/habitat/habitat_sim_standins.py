"""Stand-ins for the three modules that exist only inside the habitat-sim binary: ``habitat_sim``,
``magnum`` and ``corrade``.

``import habitat`` (habitat-lab) imports them at module level, for the simulator, robots and
rearrangement code; habitat-sim itself is a conda-only C++ build that needs EGL, so it cannot be
installed in CI. Its dataset code (``PointNavDatasetV1``, ``NavigationEpisode``, ``NavigationGoal``)
never calls into them. A stand-in module hands out a permissive placeholder class for any attribute
(usable as a base class, a type annotation or a default value), and ``installed()`` lists the modules
it made, so a test can check that nothing else was replaced.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types

STANDIN_MODULES = ("habitat_sim", "magnum", "corrade")


class _PlaceholderType(type):
    def __getattr__(cls, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _placeholder(f"{cls.__qualname__}.{name}")

    def __getitem__(cls, item):  # Generic-style annotations: mn.Vector3[...]
        return cls

    def __or__(cls, other):  # `mn.Vector3 | None` in annotations
        return cls

    __ror__ = __or__


class _Placeholder(metaclass=_PlaceholderType):
    def __init__(self, *args, **kwargs):
        pass

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _placeholder(name)()

    def __call__(self, *args, **kwargs):
        return _Placeholder()


def _placeholder(name: str) -> type:
    return _PlaceholderType(name, (_Placeholder,), {"__module__": __name__})


class StandInModule(types.ModuleType):
    """A package whose every attribute is a placeholder class."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        value = _placeholder(f"{self.__name__}.{name}")
        setattr(self, name, value)
        return value


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if fullname.split(".")[0] in STANDIN_MODULES:
            return importlib.machinery.ModuleSpec(fullname, self, is_package=True)
        return None

    def create_module(self, spec):
        module = StandInModule(spec.name)
        module.__path__ = []
        return module

    def exec_module(self, module):
        pass


def install() -> None:
    """Put the stand-ins on ``sys.meta_path``; refuses where a real habitat-sim is installed."""
    real = [m for m in STANDIN_MODULES if m not in sys.modules and importlib.util.find_spec(m) is not None]
    if real:
        raise RuntimeError(f"{real} are installed for real; the stand-ins are only for machines without habitat-sim")
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())


def installed() -> list[str]:
    """Names of the modules in ``sys.modules`` that are stand-ins."""
    return sorted(name for name, m in sys.modules.items() if isinstance(m, StandInModule))
