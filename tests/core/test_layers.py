"""The layers: the ROS-free core loads neither rclpy, message packages nor matplotlib,
the validation layer no rclpy, and the pre-0.2 flat module paths still import."""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import flutter_monitor
import flutter_monitor.core

PACKAGE = Path(flutter_monitor.__file__).parent

#: Modules the layer must never load: ROS client libraries, message packages, plotting.
_FORBIDDEN = ("rclpy", "rosbags", "matplotlib", "ament_index_python")


def _modules(pkg: str) -> list[str]:
    path = PACKAGE / pkg.rpartition(".")[2]
    return sorted(f"{pkg}.{m.name}" for m in pkgutil.iter_modules([str(path)]))


def _loaded_after_import(modules: list[str]) -> list[str]:
    """Names in ``sys.modules`` of a fresh interpreter after importing ``modules``."""
    code = (
        "import importlib, json, sys\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    return json.loads(out.stdout)


def _bad(loaded: list[str], forbidden: tuple[str, ...]) -> list[str]:
    return [m for m in loaded if m.split(".")[0] in forbidden or m.split(".")[0].endswith("_msgs")]


def test_core_modules_exist() -> None:
    names = {m.rpartition(".")[2] for m in _modules("flutter_monitor.core")}
    assert {"materials", "laminate", "model", "flutter", "reduced", "monitor", "config"} <= names


def test_core_loads_no_ros_messages_or_matplotlib() -> None:
    loaded = _loaded_after_import(_modules("flutter_monitor.core") + ["flutter_monitor"])
    assert "flutter_monitor.core.monitor" in loaded
    assert _bad(loaded, _FORBIDDEN) == []


def test_validation_loads_no_ros() -> None:
    loaded = _loaded_after_import(
        [m for m in _modules("flutter_monitor.validation") if not m.endswith(".plots")]
    )
    assert "flutter_monitor.validation.reproduce" in loaded
    assert _bad(loaded, ("rclpy", "rosbags", "ament_index_python")) == []


def test_core_source_names_no_upper_layer() -> None:
    """No core module imports from the ROS or validation layers, even lazily."""
    for path in sorted((PACKAGE / "core").glob("*.py")):
        text = path.read_text()
        for needle in ("from ..ros", "from ..validation", "import rclpy", "flutter_monitor.ros"):
            assert needle not in text, f"{path.name} has {needle!r}"


@pytest.mark.parametrize(
    "old, new",
    [
        ("monitor", "flutter_monitor.core.monitor"),
        ("config", "flutter_monitor.core.config"),
        ("reproduce", "flutter_monitor.validation"),
        ("validation_notes", "flutter_monitor.validation.report"),
    ],
    ids=lambda v: v.rpartition(".")[2],
)
def test_old_module_paths_still_import_with_a_warning(old: str, new: str) -> None:
    import importlib

    sys.modules.pop(f"flutter_monitor.{old}", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module(f"flutter_monitor.{old}")
    assert mod is importlib.import_module(new)
    assert any(issubclass(w.category, DeprecationWarning) and new in str(w.message) for w in caught)


def test_public_names() -> None:
    from flutter_monitor import FlightCondition, FlutterMonitor

    assert FlutterMonitor.__module__ == "flutter_monitor.core.monitor"
    assert FlightCondition.__module__ == "flutter_monitor.core.monitor"
