"""The layers: the ROS-free core loads neither rclpy, message packages nor matplotlib,
the validation layer no rclpy, msg_adapters only messages; and no two modules import each
other, directly or through others (the static import graph, lazy imports included)."""

from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import flutter_monitor
import flutter_monitor.core

PACKAGE = Path(flutter_monitor.__file__).parent
ROOT = PACKAGE.parent
DEFAULT_YAML = ROOT / "config" / "flutter_monitor.yaml"

#: Modules the layer must never load: ROS client libraries, message packages, plotting.
_FORBIDDEN = ("rclpy", "rosbags", "matplotlib", "ament_index_python")


def _modules(pkg: str) -> list[str]:
    path = PACKAGE / pkg.rpartition(".")[2]
    return sorted(m.name for m in pkgutil.walk_packages([str(path)], prefix=f"{pkg}."))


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


#: The sub-packages of core, lowest first: a module imports only from its own sub-package
#: and the ones before it.
CORE_LAYERS = ("fe", "config", "search", "full", "online", "flight")

#: The largest module, in lines (the style guide's "about 700").
MAX_MODULE_LINES = 700


def test_core_modules_exist() -> None:
    names = set(_modules("flutter_monitor.core"))
    assert {f"flutter_monitor.core.{p}" for p in CORE_LAYERS} <= names
    assert {
        "flutter_monitor.core.fe.materials",
        "flutter_monitor.core.full.model",
        "flutter_monitor.core.search.flutter",
        "flutter_monitor.core.online.reduced",
        "flutter_monitor.core.online.monitor",
        "flutter_monitor.core.config.schema",
    } <= names
    top = {m.name for m in pkgutil.iter_modules([str(PACKAGE / "core")])}
    assert top == set(CORE_LAYERS), "core holds sub-packages only"


def test_core_loads_no_ros_messages_or_matplotlib() -> None:
    loaded = _loaded_after_import(_modules("flutter_monitor.core") + ["flutter_monitor"])
    assert "flutter_monitor.core.online.monitor" in loaded
    assert _bad(loaded, _FORBIDDEN) == []


def test_node_config_imports_only_core_and_loads_no_ros() -> None:
    """The node's settings (read by the docs generator and the validation) are core-pure."""
    path = PACKAGE / "ros" / "node_config.py"
    names = imported_names(path.read_text(), "flutter_monitor.ros")
    assert len(names) >= 5
    assert [f"line {n}: {name}" for n, name in names if not _core_allows(name)] == []
    loaded = _loaded_after_import([NODE_CONFIG])
    assert NODE_CONFIG in loaded
    assert _bad(loaded, _FORBIDDEN) == []


def test_the_node_settings_are_not_defined_in_core() -> None:
    """``NodeConfig`` (and the file-with-node-settings ``MonitorConfig``) live in ros/."""
    defined = {
        (str(path.relative_to(ROOT)), node.name)
        for path in (PACKAGE / "core").rglob("*.py")
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.ClassDef) and node.name in ("NodeConfig", "MonitorConfig")
    }
    assert defined == set()
    import flutter_monitor.core.config.schema as schema
    import flutter_monitor.ros.node_config as node_config

    assert not hasattr(schema, "NodeConfig") and not hasattr(schema, "MonitorConfig")
    assert node_config.NodeConfig.__module__ == NODE_CONFIG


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
    """Core: the standard library, numpy, scipy, yaml, numba and core itself; nothing else.

    llvmlite is numba's own compiler back end (installed with it): ``search/pair_kernel``
    registers SciPy's ``dgeev`` with it under a name its cached code links against.
    """
    return _is_stdlib(name) or _under(
        name, "numpy", "scipy", "yaml", "numba", "llvmlite", "flutter_monitor.core"
    )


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


#: The one module of the ROS layer that loads no ROS: the node's own settings and the
#: loader of the whole file, which the validation reports read (the demo's thresholds).
NODE_CONFIG = "flutter_monitor.ros.node_config"


def _validation_allows(name: str) -> bool:
    if _under(name, NODE_CONFIG):
        return True
    return not (
        _under(name, *_VALIDATION_FORBIDDEN)
        or _is_message_package(name)
        or name == "<beyond top level>"
    )


def _adapters_allow(name: str) -> bool:
    """msg_adapters: the standard library, message packages and itself."""
    return _is_stdlib(name) or _is_message_package(name) or _under(name, "msg_adapters")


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


def _package_of(layer: str, path: Path) -> str:
    """The package that a module of ``layer`` at ``path`` resolves relative imports against."""
    folder, package, _ = LAYERS[layer]
    sub = path.parent.relative_to(folder).parts
    return ".".join((package, *sub))


_LAYER_FILES = [
    (layer, path) for layer, (d, _, _) in LAYERS.items() for path in sorted(d.rglob("*.py"))
]


@pytest.mark.parametrize(
    "layer, path", _LAYER_FILES, ids=[f"{la}/{p.name}" for la, p in _LAYER_FILES]
)
def test_layer_imports_only_what_it_may(layer: str, path: Path) -> None:
    """Every import of every module of the layer, lazy ones in functions included."""
    _, _, allows = LAYERS[layer]
    names = imported_names(path.read_text(), _package_of(layer, path))
    assert [f"line {n}: {name}" for n, name in names if not allows(name)] == []


def test_layer_folders_are_not_empty() -> None:
    assert {la for la, _ in _LAYER_FILES} == set(LAYERS)
    assert sum(la == "core" for la, _ in _LAYER_FILES) >= 20


def test_the_walk_sees_lazy_imports_in_real_code() -> None:
    """PanelConfig.__post_init__ imports .boundary inside the method; the walk finds it."""
    names = imported_names(
        (PACKAGE / "core" / "config" / "schema.py").read_text(), "flutter_monitor.core.config"
    )
    assert "flutter_monitor.core.fe.boundary.constrained_dofs" in {name for _, name in names}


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
            "def f():\n    from ..ros.main import main\n",
            "flutter_monitor.ros.main.main",
        ),
        ("validation", "from flutter_monitor import ros\n", "flutter_monitor.ros"),
        ("validation", "from ..ros.node import X\n", "flutter_monitor.ros.node.X"),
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
            "from flutter_monitor.core.online.report import Status\n",
            "flutter_monitor.core.online.report.Status",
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
            "def f():\n    import matplotlib\nfrom ..core.online.monitor import FlutterMonitor\n"
            "from ..ros.node_config import load_node_config\n",
        ),
        (
            "msg_adapters",
            "from std_msgs.msg import Float64\nfrom .inputs import AdapterError\n",
        ),
    ],
)
def test_checker_passes_allowed_imports(layer: str, source: str) -> None:
    assert len(imported_names(source, LAYERS[layer][1])) >= 2
    assert layer_violations(source, layer) == []


def test_core_sub_packages_import_only_lower_ones() -> None:
    """A module of ``core/<p>/`` imports core only from ``<p>`` and the layers before it."""
    files = _module_files()
    core = {m: v for m, v in files.items() if m.startswith("flutter_monitor.core.")}
    graph = import_graph({m: (p.read_text(), pkg) for m, (p, pkg) in files.items()})
    rank = {p: i for i, p in enumerate(CORE_LAYERS)}
    bad = []
    for module in core:
        own = module.split(".")[2]
        for dep in graph[module]:
            parts = dep.split(".")
            if parts[:2] == ["flutter_monitor", "core"] and len(parts) > 2:
                if rank[parts[2]] > rank[own]:
                    bad.append(f"{module} -> {dep}")
    assert bad == []
    assert "flutter_monitor.core.config.schema" in graph["flutter_monitor.core.online.reduced"]


def test_no_module_is_over_the_size_limit() -> None:
    """No module of the package or of msg_adapters has more than ``MAX_MODULE_LINES``."""
    sizes = {
        str(path.relative_to(ROOT)): len(path.read_text().splitlines())
        for top in ("flutter_monitor", "msg_adapters")
        for path in (ROOT / top).rglob("*.py")
    }
    assert len(sizes) > 60
    assert {f: n for f, n in sizes.items() if n > MAX_MODULE_LINES} == {}


# --- no import circles: the static graph of every module, lazy imports included ---


def _module_files() -> dict[str, tuple[Path, str]]:
    """Module name -> (its file, the package its relative imports resolve against).

    Every ``.py`` file under ``flutter_monitor/`` (sub-packages included) and
    ``msg_adapters/``; a package's ``__init__`` is the package's own name.
    """
    out: dict[str, tuple[Path, str]] = {}
    for top in ("flutter_monitor", "msg_adapters"):
        for path in sorted((ROOT / top).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
                out[".".join(parts)] = (path, ".".join(parts))
            else:
                out[".".join(parts)] = (path, ".".join(parts[:-1]))
    return out


def import_graph(sources: dict[str, tuple[str, str]]) -> dict[str, set[str]]:
    """Module -> the modules among ``sources`` it imports (every import statement in it).

    ``sources``: module name -> (source, package for relative imports). An imported name
    counts as its longest prefix that is one of the modules (``from .config import
    ConfigError`` is ``...core.config``; ``from . import mesh`` is ``...core.mesh``).
    Imports inside functions and under ``TYPE_CHECKING`` count; the implicit import of a
    module's parent packages does not (it cannot be written otherwise).
    """
    graph: dict[str, set[str]] = {}
    for module, (source, package) in sources.items():
        deps: set[str] = set()
        for _, name in imported_names(source, package):
            parts = name.split(".")
            target = next(
                (
                    ".".join(parts[:i])
                    for i in range(len(parts), 0, -1)
                    if ".".join(parts[:i]) in sources
                ),
                None,
            )
            if target is not None and target != module:
                deps.add(target)
        graph[module] = deps
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Each import circle of ``graph`` as ``[a, b, ..., a]`` (one per strongly connected set).

    Tarjan's strongly connected components; in each component of more than one module, a
    shortest path back to its first module (breadth-first) names one circle through it.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    cycles = []
    for comp in components:
        start, members = comp[0], set(comp)
        parent: dict[str, str] = {}
        frontier = [start]
        while frontier and start not in parent:
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & members):
                    if w not in parent:
                        parent[w] = v
                        nxt.append(w)
            frontier = nxt
        path = [start]
        while path[-1] != start or len(path) == 1:
            path.append(parent[path[-1]])
        cycles.append(path[::-1])
    return sorted(cycles)


def test_no_import_cycles() -> None:
    """No module imports itself through others, lazily or not (``a -> b -> a`` listed)."""
    files = _module_files()
    assert {
        "flutter_monitor.core.online.reduced",
        "msg_adapters.inputs",
        "flutter_monitor.ros.main",
    } <= set(files)
    graph = import_graph({m: (p.read_text(), pkg) for m, (p, pkg) in files.items()})
    assert "flutter_monitor.core.config.schema" in graph["flutter_monitor.core.online.membrane"]
    assert [" -> ".join(c) for c in import_cycles(graph)] == []


@pytest.mark.parametrize(
    "sources, cycles",
    [
        (
            {"p.a": ("from . import b\n", "p"), "p.b": ("from .a import X\n", "p")},
            [["p.a", "p.b", "p.a"]],
        ),
        (
            {
                "p.a": ("from .b import f\n", "p"),
                "p.b": ("def f():\n    from .c import g\n", "p"),
                "p.c": ("import p.a\n", "p"),
            },
            [["p.a", "p.b", "p.c", "p.a"]],
        ),
        (
            {
                "p.a": ("if TYPE_CHECKING:\n    from .b import B\n", "p"),
                "p.b": ("import importlib\nimportlib.import_module('p.a')\n", "p"),
            },
            [["p.a", "p.b", "p.a"]],
        ),
        (
            {
                "p": ("from .q.a import A\n", "p"),
                "p.q.a": ("from . import b\n", "p.q"),
                "p.q.b": ("from p import A\n", "p.q"),
            },
            [["p", "p.q.a", "p.q.b", "p"]],
        ),
        (
            {
                "p.a": ("from .b import f\nimport numpy\n", "p"),
                "p.b": ("from .c import g\n", "p"),
                "p.c": ("import os\nfrom . import d\n", "p"),
                "p.d": ("", "p"),
            },
            [],
        ),
    ],
    ids=["direct", "three-lazy", "type-checking-and-importlib", "through-a-package", "none"],
)
def test_cycle_finder_finds_circles(
    sources: dict[str, tuple[str, str]], cycles: list[list[str]]
) -> None:
    """The check can fail: a circle, direct or through lazy imports, is found and named."""
    assert import_cycles(import_graph(sources)) == cycles


def test_public_names() -> None:
    from flutter_monitor import FlightCondition, FlutterMonitor

    assert FlutterMonitor.__module__ == "flutter_monitor.core.online.monitor"
    assert FlightCondition.__module__ == "flutter_monitor.core.online.report"
