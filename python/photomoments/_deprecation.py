"""Renamed public names keep working for one release and warn once (CHANGELOG.md states the
policy). Two kinds of renames:

* a moved module (`photomoments.scenes` is now `photomoments.app.scenes`): `MOVED_MODULES`
  maps the old dotted name to the new one (a prefix maps its submodules too), and the
  import finder below makes the old name an alias of the new module, warning on first import;
  an old name that stood for several modules is a module whose attributes are looked up in
  each in turn;
* a moved attribute (`photomoments.Status.LEFT_SCENE` is now `sim.StopReason.LEFT_SCENE`):
  `moved_attribute` warns and returns the new object.

This is the one place that reaches across the layers of docs/design.md (a deprecated name in
the library may stand for an application module), by importlib and at the time of use only;
it empties when the deprecated names go.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import os
import sys
import types
import warnings
from collections.abc import Sequence
from typing import Any

#: The release in which the deprecated names below stop working.
REMOVED_IN = "0.3.0"


class PhotomomentsDeprecationWarning(FutureWarning):
    """A name or flag that was renamed: it works for one more release. A FutureWarning, so
    that users see it by default (Python hides DeprecationWarning outside __main__)."""


_warned: set[str] = set()


def warn_once(old: str, new: str) -> None:
    """Warn, once per process, that `old` is now `new`, pointing at the user's line."""
    if old in _warned:
        return
    _warned.add(old)
    warnings.warn(
        f"{old} is deprecated: use {new} (the old name goes in photomoments {REMOVED_IN})",
        PhotomomentsDeprecationWarning,
        stacklevel=_user_level(),
    )


def _user_level() -> int:
    """The stacklevel, for a warning raised in warn_once, of the first frame outside this
    package, counted as `warnings` counts: without the import system's own frames."""
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    importer = os.path.dirname(os.path.abspath(importlib.__file__)) + os.sep
    frame: types.FrameType | None = sys._getframe(2)  # warn_once's caller
    level = 2
    while frame is not None:
        name = frame.f_code.co_filename
        if not ("importlib" in name and "_bootstrap" in name):  # warnings skips those frames
            path = os.path.abspath(name)
            if not (path.startswith(package) or path.startswith(importer)):
                return level
            level += 1
        frame = frame.f_back
    return level


#: Old module name -> the module(s) that now hold its names. The longest matching prefix wins,
#: so "photomoments.experiments.study.config" maps to "photomoments.app.study.config".
MOVED_MODULES: dict[str, tuple[str, ...]] = {
    "photomoments.scenes": ("photomoments.app.scenes",),
    "photomoments.record": ("photomoments.app.record",),
    "photomoments.experiments.study": ("photomoments.app.study",),
    "photomoments.experiments.runner": (
        "photomoments.app.experiments.runner",
        "photomoments.app.experiments.results",
        "photomoments.app.output",
    ),
    "photomoments.experiments": ("photomoments.app.experiments", "photomoments.app.study", "photomoments.app.output"),
    "photomoments.figures": (
        "photomoments.sim.plot",
        "photomoments.app.experiments.figures",
        "photomoments.app.study.figures",
    ),
    "photomoments.cli": ("photomoments.app.cli",),
    "photomoments.cli_study": ("photomoments.app.cli.study",),
    "photomoments.cli_servo": ("photomoments.app.cli.servo",),
    "photomoments.weight_map": ("photomoments.weights.map",),
}


def new_names(old: str) -> tuple[str, tuple[str, ...]] | None:
    """(the rename that covers the module `old`, the module(s) that replace it), or None if
    it did not move."""
    for prefix in sorted(MOVED_MODULES, key=len, reverse=True):
        if old == prefix:
            return prefix, MOVED_MODULES[prefix]
        if old.startswith(prefix + "."):
            return prefix, (MOVED_MODULES[prefix][0] + old[len(prefix) :],)
    return None


class _Merged(types.ModuleType):
    """An old module whose names now live in several modules."""

    def __init__(self, name: str, sources: Sequence[types.ModuleType]) -> None:
        super().__init__(name, f"deprecated: see {', '.join(s.__name__ for s in sources)}")
        self._sources = list(sources)
        self.__path__: list[str] = []  # a package, so that old submodule names resolve

    def __getattr__(self, attr: str) -> Any:
        for source in self._sources:
            if hasattr(source, attr):
                return getattr(source, attr)
        raise AttributeError(f"module {self.__name__!r} has no attribute {attr!r}")


class _MovedLoader(importlib.abc.Loader):
    """Gives the new module(s) for an old name: the module itself (so that old and new names
    are one object), or a _Merged module over several."""

    def __init__(self, rename: str, sources: list[types.ModuleType]) -> None:
        self.rename = rename  # the entry of MOVED_MODULES: one warning for it and its submodules
        self.sources = sources
        self._spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        warn_once(self.rename, " and ".join(MOVED_MODULES[self.rename]))
        if len(self.sources) > 1:
            return _Merged(spec.name, self.sources)
        self._spec = self.sources[0].__spec__  # the import system sets the alias's spec: put it back
        return self.sources[0]

    def exec_module(self, module: types.ModuleType) -> None:
        """Nothing to run: the module is the new one, already imported."""
        if not isinstance(module, _Merged):
            module.__spec__ = self._spec


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old names of moved modules. It runs before the regular finders, so that a
    submodule of an old package name is the new submodule, not a second copy of its file."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        moved = new_names(fullname) if fullname.startswith("photomoments.") else None
        if moved is None:
            return None
        sources = [importlib.import_module(t) for t in moved[1]]
        package = len(sources) > 1 or hasattr(sources[0], "__path__")
        return importlib.machinery.ModuleSpec(fullname, _MovedLoader(moved[0], sources), is_package=package)


def install() -> None:
    """Put the finder first on sys.meta_path (once)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())


def moved_attribute(old: str, module: str, attr: str) -> Any:
    """Warn once that `old` is now `module.attr` (`attr` may be dotted), and return it."""
    warn_once(old, f"{module}.{attr}")
    value: Any = importlib.import_module(module)
    for part in attr.split("."):
        value = getattr(value, part)
    return value
