"""The layers: the ROS-free core loads neither rclpy, message packages nor matplotlib,
the validation layer no rclpy, msg_adapters only messages, and the pre-0.2 flat module
paths still import (every old public name, ``python -m``, the new module's own spec)."""

from __future__ import annotations

import ast
import importlib
import json
import os
import pkgutil
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

import pytest

import flutter_monitor
import flutter_monitor.core
from flutter_monitor import _compat

PACKAGE = Path(flutter_monitor.__file__).parent
ROOT = PACKAGE.parent
DEFAULT_YAML = ROOT / "config" / "flutter_monitor.yaml"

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


# --- the static check: every import statement, at module level and inside functions ---


def imported_names(source: str, package: str) -> list[tuple[int, str]]:
    """``(line, absolute name)`` of every import in ``source``, anywhere in it.

    ``package`` is the package the source sits in (``flutter_monitor.core`` for a module
    of core and for its ``__init__``): relative imports are resolved against it.
    ``from m import x`` yields ``m.x`` (x may be a submodule: ``from flutter_monitor
    import ros`` is ``flutter_monitor.ros``), ``from m import *`` yields ``m``. Also
    ``importlib.import_module("...")`` and ``__import__("...")`` with a literal name. A
    relative import beyond the top-level package yields ``"<beyond top level>"``.
    """
    found: list[tuple[int, str]] = []

    def resolve(level: int, module: str | None) -> str | None:
        if level == 0:
            return module
        parts = package.split(".")
        if level - 1 >= len(parts):
            return None
        base = ".".join(parts[: len(parts) - (level - 1)])
        return f"{base}.{module}" if module else base

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = resolve(node.level, node.module)
            if base is None:
                found.append((node.lineno, "<beyond top level>"))
            else:
                found += [
                    (node.lineno, base if a.name == "*" else f"{base}.{a.name}") for a in node.names
                ]
        elif (
            isinstance(node, ast.Call)
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
            and (
                (
                    isinstance(node.func, ast.Name)
                    and node.func.id in ("__import__", "import_module")
                )
                or (isinstance(node.func, ast.Attribute) and node.func.attr == "import_module")
            )
        ):
            name = node.args[0].value
            level = len(name) - len(name.lstrip("."))
            resolved = resolve(level, name[level:] or None)
            found.append((node.lineno, resolved or "<beyond top level>"))
    return found


def _under(name: str, *prefixes: str) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _is_stdlib(name: str) -> bool:
    return name.split(".")[0] in sys.stdlib_module_names


def _is_message_package(name: str) -> bool:
    """A ROS interface package: ``*_msgs``, ``builtin_interfaces``, ``<pkg>.msg|srv|action``."""
    parts = name.split(".")
    return (
        parts[0].endswith("_msgs")
        or parts[0] in ("builtin_interfaces", "rcl_interfaces", "rosidl_runtime_py")
        or (len(parts) > 1 and parts[1] in ("msg", "srv", "action"))
    )


def _core_allows(name: str) -> bool:
    """Core: the standard library, numpy, scipy, yaml and core itself; nothing else."""
    return _is_stdlib(name) or _under(name, "numpy", "scipy", "yaml", "flutter_monitor.core")


#: What the validation layer must not import: the ROS layer, the entry points above it,
#: ROS client libraries, bags and the message packages and their adapters.
_VALIDATION_FORBIDDEN = (
    "flutter_monitor.ros",
    "flutter_monitor.entry",
    "flutter_monitor.cli",
    "msg_adapters",
    "rclpy",
    "rosbags",
    "ament_index_python",
)


def _validation_allows(name: str) -> bool:
    return not (
        _under(name, *_VALIDATION_FORBIDDEN)
        or _is_message_package(name)
        or name == "<beyond top level>"
    )


def _adapters_allow(name: str) -> bool:
    """msg_adapters: the standard library, message packages, itself, core's input names.

    (And, lazily, ``core.report_values`` behind the deprecated ``msg_adapters.report_values``.)
    """
    return (
        _is_stdlib(name)
        or _is_message_package(name)
        or _under(
            name,
            "msg_adapters",
            "flutter_monitor.core.input_names",
            "flutter_monitor.core.report_values",
        )
    )


def _ros_allows(name: str) -> bool:
    """The ROS layer: anything but the layers above it (entry points) or beside it."""
    return not _under(
        name, "flutter_monitor.entry", "flutter_monitor.cli", "flutter_monitor.validation"
    )


#: Layer -> (its folder, its package, the rule every import must pass).
LAYERS: dict[str, tuple[Path, str, Callable[[str], bool]]] = {
    "core": (PACKAGE / "core", "flutter_monitor.core", _core_allows),
    "validation": (PACKAGE / "validation", "flutter_monitor.validation", _validation_allows),
    "msg_adapters": (ROOT / "msg_adapters", "msg_adapters", _adapters_allow),
    "ros": (PACKAGE / "ros", "flutter_monitor.ros", _ros_allows),
}


def layer_violations(source: str, layer: str) -> list[str]:
    """``"line N: name"`` for each import in ``source`` that ``layer`` does not allow."""
    _, package, allows = LAYERS[layer]
    return [f"line {n}: {name}" for n, name in imported_names(source, package) if not allows(name)]


_LAYER_FILES = [
    (layer, path) for layer, (d, _, _) in LAYERS.items() for path in sorted(d.glob("*.py"))
]


@pytest.mark.parametrize(
    "layer, path", _LAYER_FILES, ids=[f"{la}/{p.name}" for la, p in _LAYER_FILES]
)
def test_layer_imports_only_what_it_may(layer: str, path: Path) -> None:
    """Every import of every module of the layer, lazy ones in functions included."""
    assert layer_violations(path.read_text(), layer) == []


def test_layer_folders_are_not_empty() -> None:
    assert {la for la, _ in _LAYER_FILES} == set(LAYERS)
    assert sum(la == "core" for la, _ in _LAYER_FILES) >= 20


def test_the_walk_sees_lazy_imports_in_real_code() -> None:
    """PanelConfig.__post_init__ imports .boundary inside the method; the walk finds it."""
    names = imported_names((PACKAGE / "core" / "config.py").read_text(), "flutter_monitor.core")
    assert "flutter_monitor.core.boundary.constrained_dofs" in {name for _, name in names}


@pytest.mark.parametrize(
    "layer, source, flagged",
    [
        ("core", "def f():\n    from rclpy.node import Node\n", "rclpy.node.Node"),
        ("core", "def f():\n    import matplotlib.pyplot as plt\n", "matplotlib.pyplot"),
        ("core", "from std_msgs.msg import Float64\n", "std_msgs.msg.Float64"),
        ("core", "from msg_adapters import float64_message\n", "msg_adapters.float64_message"),
        (
            "core",
            "class A:\n    def m(self):\n        from ..ros import node\n",
            "flutter_monitor.ros.node",
        ),
        ("core", "from .. import validation\n", "flutter_monitor.validation"),
        ("core", "from ..entry import startup_phase\n", "flutter_monitor.entry.startup_phase"),
        ("core", "if TYPE_CHECKING:\n    import rclpy\n", "rclpy"),
        ("core", "import importlib\nimportlib.import_module('rclpy')\n", "rclpy"),
        ("core", "from .... import x\n", "<beyond top level>"),
        ("validation", "def f():\n    from rclpy.node import Node\n", "rclpy.node.Node"),
        (
            "validation",
            "def f():\n    from ..ros.node import main\n",
            "flutter_monitor.ros.node.main",
        ),
        ("validation", "from flutter_monitor import ros\n", "flutter_monitor.ros"),
        (
            "validation",
            "from msg_adapters import level_of_status\n",
            "msg_adapters.level_of_status",
        ),
        ("validation", "from builtin_interfaces.msg import Time\n", "builtin_interfaces.msg.Time"),
        ("validation", "try:\n    import rosbags\nexcept ImportError:\n    pass\n", "rosbags"),
        ("msg_adapters", "def f():\n    from rclpy.node import Node\n", "rclpy.node.Node"),
        (
            "msg_adapters",
            "from flutter_monitor.core.monitor import Status\n",
            "flutter_monitor.core.monitor.Status",
        ),
        ("msg_adapters", "import numpy as np\n", "numpy"),
        ("ros", "from ..entry import startup_phase\n", "flutter_monitor.entry.startup_phase"),
        (
            "ros",
            "def f():\n    from ..validation import study\n",
            "flutter_monitor.validation.study",
        ),
    ],
)
def test_checker_flags_a_forbidden_import(layer: str, source: str, flagged: str) -> None:
    """The check can fail: a forbidden import, hidden in a function or not, is flagged."""
    assert [v.partition(": ")[2] for v in layer_violations(source, layer)] == [flagged]


@pytest.mark.parametrize(
    "layer, source",
    [
        (
            "core",
            "import numpy as np\nimport yaml\nfrom .thermal import LinearField\n"
            "def f():\n    from scipy.linalg import eigh\n    from . import mesh\n",
        ),
        (
            "validation",
            "def f():\n    import matplotlib\nfrom ..core.monitor import FlutterMonitor\n",
        ),
        (
            "msg_adapters",
            "from std_msgs.msg import Float64\nfrom .inputs import AdapterError\n"
            "from flutter_monitor.core.input_names import INPUT_NAMES\n",
        ),
    ],
)
def test_checker_passes_allowed_imports(layer: str, source: str) -> None:
    assert len(imported_names(source, LAYERS[layer][1])) >= 2
    assert layer_violations(source, layer) == []


# --- the pre-0.2 flat module paths (flutter_monitor._compat) ---


@pytest.mark.parametrize(
    "old, new",
    [
        ("monitor", "flutter_monitor.core.monitor"),
        ("config", "flutter_monitor.core.config"),
        ("reproduce", "flutter_monitor.validation._reproduce_compat"),
        ("validation_notes", "flutter_monitor.validation.report"),
    ],
    ids=lambda v: v.rpartition(".")[2],
)
def test_old_module_paths_still_import_with_a_warning(old: str, new: str) -> None:
    sys.modules.pop(f"flutter_monitor.{old}", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module(f"flutter_monitor.{old}")
    assert mod is importlib.import_module(new)
    named = new.removesuffix("._reproduce_compat")  # the shim is not what users should import
    assert any(
        issubclass(w.category, DeprecationWarning)
        and f"flutter_monitor.{old} is deprecated; import {named}" in str(w.message)
        for w in caught
    )


#: Public names (top-level functions, classes, constants and ``__all__``) of each pre-0.2
#: flat module, recorded once from its source (``git show 6113e66^:flutter_monitor/<old>.py``,
#: the last flat layout, joined with 660945e). Each must still import from the old path.
OLD_PUBLIC_NAMES: dict[str, str] = {
    "analysis": (
        "FlutterAnalysis MAX_MODES OUTSIDE_MARGIN SingularPanelError aero_damping_factor "
        "beta_of_mach effective_stiffness flutter_analysis krylov_vectors m_orthonormalize "
        "modal_aero modal_aero_damping natural_modes orthonormal_ritz thermal_buckling_factor "
        "uniform_buckling_temperature"
    ),
    "assembly": "Assembler",
    "atmosphere": (
        "ALTITUDE_MAX_M ALTITUDE_MIN_M AtmosphereState G0 GAMMA_AIR M0 R0_M R_STAR "
        "geopotential_altitude_m standard_atmosphere"
    ),
    "bag": (
        "BagError BagSummary INPUT_BAG_TYPES NODE_NAME OUTPUT_TOPICS STATUS_NAME STORAGES bag_main "
        "evaluate_bag format_summary open_writer"
    ),
    "bag_record": "BagRecorder RECORD_QOS RUN_TOPICS type_name",
    "boundary": (
        "EDGE_LETTERS UnsupportedPanelError constrained_dofs edge_spring_matrices "
        "elastic_membrane_dofs validate_boundary"
    ),
    "config": (
        "AeroConfig ConfigError DampingConfig FlutterConfig INPLANE_EDGES MAX_ELEMENT_ASPECT_RATIO "
        "MAX_SUBSTRUCTURE_ALPHA MeshConfig MonitorConfig NodeConfig PanelConfig PlateConfig "
        "ROS_NODE_PARAMETERS ReducedConfig SOLVERS ThermalConfig UncertaintyConfig "
        "config_from_mapping config_from_parameters load_config load_yaml"
    ),
    "element": "HermiteRectangle",
    "envelope": "COLDEST_DEFAULT_C EXTRAPOLATION_FLOOR Envelope default_limits modulus_limits",
    "flutter": (
        "FlutterResult aeroelastic_eigenvalues coalescence_boundary damped_boundary "
        "damped_eigenvalues two_mode_estimate"
    ),
    "health": "Level assess",
    "heating": (
        "RECOVERY_FACTOR_LAMINAR RECOVERY_FACTOR_TURBULENT first_order_lag recovery_temperature"
    ),
    "laminate": (
        "abd_matrix layup_matrices ply_interfaces reduced_stiffness thermal_resultant_matrices "
        "transformed_stiffness"
    ),
    "managed_node": "ManagedFlutterMonitorNode managed_option node_class_for",
    "margin": "FlightMargins Q_MIN_PA flight_margins",
    "materials": "MaterialRangeError PlyMaterial PlyProperties",
    "mesh": "DOFS_PER_NODE FIELDS RectMesh",
    "model": "PanelModel ROUNDOFF log",
    "modeshape": "dominant_half_waves half_waves sine_coefficients",
    "monitor": (
        "FlightCondition FlutterMonitor LOW_MACH_WARNING MACH_MAX MonitorReport N_REPORTED "
        "Q_MAX_PA Status log"
    ),
    "montecarlo": "MonteCarlo draw_parameters full_q_cr monte_carlo perturbed_config",
    "node": (
        "DIAGNOSTIC_SUFFIX FlutterMonitorNode INPUTS INPUT_QOS OUTPUT_QOS default_config_path "
        "diagnostic_level diagnostic_values limit_blas_threads main one_line run_nodes"
    ),
    "node_group": "PanelPlan create_panel_nodes plan_panels run_panels",
    "node_params": "AUTOMATIC ParamSpec RUNTIME_PARAMETERS coerce_override parameter_specs",
    "plots": (
        "flutter_mode_shapes plot_aspect_ratio plot_convergence plot_loci plot_mode_shapes "
        "plot_robust_histogram plot_stability_map plot_temperature"
    ),
    "profile": "FlightProfile ProfileError load_profile profile_from_mapping",
    "reduced": (
        "BUCKLING_SHARE Certificate CertificationError N_CERTIFIED_FREQUENCIES OnlineProblem "
        "ReducedModel build_certified_model build_reduced_model log project snapshots"
    ),
    "replay": "CSV_NAME PNG_NAME Replayer Row format_row run_main write_csv write_png",
    "reproduce": (
        "ASPECT CONV_MESH CONV_REF MAP_ALPHA MAP_BUCKLED MAP_GRADIENT MAP_RATIOS MapCurve PAPER "
        "SB_MATERIAL Study TEMPS Table buckling_rise cross_ply log make_figures map_field "
        "map_panel map_table pct reproduce_main run_tables stability_map table1 table2 table3 "
        "table3_variants table4 table5 table6 table6_8_order table7 table8 uniform_sweep"
    ),
    "robust": (
        "PARAMETERS RobustBound RobustPieces build_pieces layup_angle_derivatives "
        "material_derivatives parameter_names robust_bound sigmas"
    ),
    "robust_report": "BEGIN CONDITION END SCATTER log main robust_section",
    "thermal": "ColumnField LinearField TemperatureField UniformField",
    "trajectory": "Trajectory TrajectoryState",
    "update_policy": (
        "COUNTS GATE_MAX_TIMEOUT_FRACTION INPUTS InputState PolicySettings RATE_BURST UpdatePolicy "
        "outputs_publishable"
    ),
    "validation_notes": "validation_markdown",
}


def test_every_alias_has_recorded_names() -> None:
    assert set(OLD_PUBLIC_NAMES) == set(_compat.MOVED)


@pytest.mark.parametrize("old", sorted(OLD_PUBLIC_NAMES))
def test_old_public_names_import_from_the_old_path(old: str) -> None:
    target = _compat.MOVED[old]
    if target.startswith("flutter_monitor.ros."):
        pytest.importorskip("rclpy")
    if old == "bag":
        pytest.importorskip("rosbags")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        mod = importlib.import_module(f"flutter_monitor.{old}")
    assert mod is sys.modules[target]
    assert [n for n in OLD_PUBLIC_NAMES[old].split() if not hasattr(mod, n)] == []


def test_reproduce_names_beyond_the_validation_package() -> None:
    """The old module's tables, study constants and figures, not in validation's __all__."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from flutter_monitor.reproduce import (
            MAP_ALPHA,
            buckling_rise,
            make_figures,
            map_panel,
            reproduce_main,
            table3,
            uniform_sweep,
        )
    from flutter_monitor.validation import figures, reproduce, study, tables

    assert (MAP_ALPHA, buckling_rise, map_panel, uniform_sweep) == (
        study.MAP_ALPHA,
        study.buckling_rise,
        study.map_panel,
        study.uniform_sweep,
    )
    assert (table3, make_figures, reproduce_main) == (
        tables.table3,
        figures.make_figures,
        reproduce.reproduce_main,
    )


def _python(*args: str) -> subprocess.CompletedProcess[str]:
    """Run this interpreter on ``args`` in the repository root (the tree under test)."""
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    )
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=300, cwd=ROOT, env=env
    )


def test_python_m_old_path_runs_the_new_module() -> None:
    """``python -m flutter_monitor.robust_report --help``: the new module's usage, exit 0."""
    out = _python("-m", "flutter_monitor.robust_report", "--help")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: ")
    assert "--samples" in out.stdout
    assert (
        "DeprecationWarning: flutter_monitor.robust_report is deprecated; "
        "import flutter_monitor.validation.robust_report instead"
    ) in out.stderr
    assert "Traceback" not in out.stderr


def test_old_path_has_code_for_every_alias() -> None:
    """``python -m`` asks the loader for code; every old path has some, naming its target."""
    for old, new in _compat.MOVED.items():
        spec = _compat._FINDER.find_spec(f"flutter_monitor.{old}")
        assert spec is not None and spec.loader is not None
        code = spec.loader.get_code(f"flutter_monitor.{old}")
        assert new in code.co_consts


_SPEC_CHECK = """
import importlib, sys
{first}
new, old = sys.modules["flutter_monitor.core.config"], sys.modules["flutter_monitor.config"]
assert old is new
assert new.__spec__.name == "flutter_monitor.core.config", new.__spec__
assert new.__spec__.parent == new.__package__
new.load_config({yaml!r})  # PanelConfig.__post_init__ imports .boundary and .mesh lazily
new.load_config = None
assert importlib.reload(old) is new and callable(new.load_config)  # really re-executed
print("ok")
"""


@pytest.mark.parametrize(
    "first",
    [
        "import flutter_monitor.config",
        "import flutter_monitor.core.config\nimport flutter_monitor.config",
    ],
    ids=["old-path-first", "new-path-first"],
)
def test_old_path_keeps_the_new_modules_spec(first: str) -> None:
    """The new module keeps its own __spec__: deferred relative imports and reload work."""
    code = _SPEC_CHECK.format(first=first, yaml=str(DEFAULT_YAML))
    out = _python("-W", "error::ImportWarning", "-W", "ignore::DeprecationWarning", "-c", code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["ok"]


def test_old_path_in_process_keeps_spec() -> None:
    """The same in this process, where the new module was imported long before."""
    import flutter_monitor.core.monitor as new

    sys.modules.pop("flutter_monitor.monitor", None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        old = importlib.import_module("flutter_monitor.monitor")
    assert old is new
    assert new.__spec__ is not None and new.__spec__.name == "flutter_monitor.core.monitor"
    assert new.__spec__.parent == new.__package__ == "flutter_monitor.core"


def test_public_names() -> None:
    from flutter_monitor import FlightCondition, FlutterMonitor

    assert FlutterMonitor.__module__ == "flutter_monitor.core.monitor"
    assert FlightCondition.__module__ == "flutter_monitor.core.monitor"
