"""Deprecated flat module paths (``flutter_monitor.monitor`` ...), kept as aliases.

Until 0.2 the modules sat side by side in ``flutter_monitor/``; they now live in the
layer folders ``core/``, ``ros/`` and ``validation/``. Importing an old path still
works: it loads the new module under the old name too and warns once with a
:class:`DeprecationWarning` that names the new path. Nothing is imported before a
caller asks for it, so ``import flutter_monitor`` stays free of rclpy.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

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
    "reproduce": "flutter_monitor.validation",
    "robust_report": "flutter_monitor.validation.robust_report",
    "validation_notes": "flutter_monitor.validation.report",
}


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
        """Import the new module and hand it out under the old name."""
        new = MOVED[spec.name.rpartition(".")[2]]
        warnings.warn(
            f"{spec.name} is deprecated; import {new} instead",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the new module is already executed."""


_FINDER = _Alias()


def install() -> None:
    """Put the alias finder on :data:`sys.meta_path` (once)."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.append(_FINDER)
