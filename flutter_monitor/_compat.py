"""Deprecated flat module paths (``flutter_monitor.monitor`` ...), kept as aliases.

Until 0.2 the modules sat side by side in ``flutter_monitor/``; they now live in the
layer folders ``core/``, ``ros/`` and ``validation/``. Importing an old path still
works: it loads the new module under the old name too and warns once with a
:class:`DeprecationWarning` that names the new path. Nothing is imported before a
caller asks for it, so ``import flutter_monitor`` stays free of rclpy.

The new module keeps its own ``__spec__`` (so :func:`importlib.reload` and its deferred
relative imports work after an old path was imported), and ``python -m <old path>`` runs
the new module as ``__main__`` after the warning.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import CodeType, ModuleType

__all__ = ["MOVED", "install"]

#: Old module name (under ``flutter_monitor``) -> its new dotted path.
MOVED: dict[str, str] = {
    **{
        m: f"flutter_monitor.core.{m}"
        for m in (
            "analysis assembly atmosphere boundary config element envelope flutter heating "
            "laminate margin materials mesh model modeshape monitor montecarlo profile "
            "reduced robust thermal trajectory"
        ).split()
    },
    "bag": "flutter_monitor.ros.bag",
    "bag_record": "flutter_monitor.ros.bag_record",
    "health": "flutter_monitor.ros.health",
    "managed_node": "flutter_monitor.ros.managed_node",
    "node": "flutter_monitor.ros.node",
    "node_group": "flutter_monitor.ros.node_group",
    "node_params": "flutter_monitor.ros.parameters",
    "replay": "flutter_monitor.ros.replay",
    "update_policy": "flutter_monitor.ros.update_policy",
    "plots": "flutter_monitor.validation.plots",
    # The old module's names are spread over validation.tables, .study, .figures, .reproduce.
    "reproduce": "flutter_monitor.validation._reproduce_compat",
    "robust_report": "flutter_monitor.validation.robust_report",
    "validation_notes": "flutter_monitor.validation.report",
}

#: Where the warning sends the reader when it is not :data:`MOVED`'s target itself.
_ADVICE: dict[str, str] = {
    "reproduce": (
        "flutter_monitor.validation (or its modules tables, study, figures and reproduce)"
    ),
}


def _new_path(fullname: str) -> str:
    return MOVED[fullname.rpartition(".")[2]]


def _message(fullname: str) -> str:
    """Return the deprecation message for the old path ``fullname``."""
    leaf = fullname.rpartition(".")[2]
    return f"{fullname} is deprecated; import {_ADVICE.get(leaf, MOVED[leaf])} instead"


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``flutter_monitor.<old>`` and loads it as the module at its new path."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        """Return a spec for an old path, ``None`` for every other name."""
        pkg, _, leaf = fullname.rpartition(".")
        if pkg != "flutter_monitor" or leaf not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        """Import the new module and hand it out under the old name.

        The import machinery then sets the module's ``__spec__`` to the alias ``spec``;
        the module's own spec is kept in ``spec.loader_state`` for :meth:`exec_module`.
        """
        warnings.warn(_message(spec.name), DeprecationWarning, stacklevel=2)
        module = importlib.import_module(_new_path(spec.name))
        spec.loader_state = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        """Give the (already executed) new module its own ``__spec__`` back."""
        alias = module.__spec__
        if alias is not None and alias.loader is self and alias.loader_state is not None:
            module.__spec__ = alias.loader_state

    def get_code(self, fullname: str) -> CodeType:
        """Return the code ``python -m <old path>`` runs: warn, run the new module as main.

        :mod:`runpy` executes this code as ``__main__``; the new module then runs under
        its own spec (:func:`runpy.run_module`), so its relative imports resolve.
        """
        source = (
            "import runpy, warnings\n"
            f"warnings.warn({_message(fullname)!r}, DeprecationWarning, stacklevel=1)\n"
            f"runpy.run_module({_new_path(fullname)!r}, run_name='__main__', alter_sys=True)\n"
        )
        return compile(source, f"<{fullname}: deprecated alias>", "exec")


_FINDER = _Alias()


def install() -> None:
    """Put the alias finder on :data:`sys.meta_path` (once)."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.append(_FINDER)
