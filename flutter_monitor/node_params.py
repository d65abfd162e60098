"""ROS parameters of the ``flutter_monitor`` node, derived from the configuration dataclasses.

Every field of every :class:`~flutter_monitor.config.PanelConfig` section and of
:class:`~flutter_monitor.config.NodeConfig` becomes a parameter ``section.key`` whose
type comes from its value (floats as doubles, tuples as double arrays). The model ones are
read-only; the ``monitor.*`` keys in :data:`RUNTIME_PARAMETERS` can change at run time.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

from .config import MonitorConfig, PanelConfig

__all__ = ["RUNTIME_PARAMETERS", "ParamSpec", "coerce_override", "parameter_specs"]

#: ``monitor.*`` keys that may change at run time: (description, low, high).
RUNTIME_PARAMETERS: dict[str, tuple[str, float, float]] = {
    "margin_warn_threshold": (
        "WARN when the margin q_cr/q - 1 is below this [-] (0.32 in q is 15% in EAS)",
        0.0,
        1000.0,
    ),
    "input_timeout_s": ("an input older than this is STALE [s]", 1e-3, 3600.0),
    "max_update_rate_hz": ("upper limit on the update rate [Hz]", 0.1, 10000.0),
    "diagnostics_period_s": ("period of /diagnostics [s]", 1e-2, 3600.0),
}

_UNITS = {
    "_m": "m",
    "_pa": "Pa",
    "_c": "°C",
    "_deg": "deg",
    "_s": "s",
    "_hz": "Hz",
    "_kg_m3": "kg/m³",
    "_per_c": "1/°C",
    "_m_s": "m/s",
}


def _ros_type(value: Any, annotation: str) -> int:
    """ROS parameter type for a config field value (or its annotation when ``None``)."""
    if value is None:
        if "tuple" in annotation:
            return ParameterType.PARAMETER_DOUBLE_ARRAY
        if "float" in annotation:
            return ParameterType.PARAMETER_DOUBLE
        if "int" in annotation:
            return ParameterType.PARAMETER_INTEGER
        return ParameterType.PARAMETER_STRING
    if isinstance(value, bool):
        return ParameterType.PARAMETER_BOOL
    if isinstance(value, int):
        return ParameterType.PARAMETER_INTEGER
    if isinstance(value, float):
        return ParameterType.PARAMETER_DOUBLE
    if isinstance(value, (tuple, list)):
        return ParameterType.PARAMETER_DOUBLE_ARRAY
    return ParameterType.PARAMETER_STRING


def _ros_value(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [float(v) for v in value]
    return value


def _unit(key: str) -> str:
    for suffix in sorted(_UNITS, key=len, reverse=True):
        if key.endswith(suffix):
            return f" [{_UNITS[suffix]}]"
    return ""


@dataclass(frozen=True)
class ParamSpec:
    name: str
    value: Any  # ROS value, or None for an unset optional
    type_: int
    descriptor: ParameterDescriptor


def parameter_specs(cfg: MonitorConfig) -> list[ParamSpec]:
    """One spec per ``section.key`` of the panel (read-only) and of ``monitor``."""
    specs: list[ParamSpec] = []
    sections = [(f.name, getattr(cfg.panel, f.name)) for f in fields(PanelConfig)]
    sections.append(("monitor", cfg.node))
    for section, obj in sections:
        for f in fields(obj):
            name = f"{section}.{f.name}"
            value = getattr(obj, f.name)
            type_ = _ros_type(value, str(f.type))
            runtime = section == "monitor" and f.name in RUNTIME_PARAMETERS
            desc = ParameterDescriptor(name=name, type=type_, read_only=not runtime)
            if runtime:
                text, lo, hi = RUNTIME_PARAMETERS[f.name]
                desc.description = text
                desc.floating_point_range = [
                    FloatingPointRange(from_value=lo, to_value=hi, step=0.0)
                ]
            elif section == "monitor":
                desc.description = f"{name}: input message type (read-only; restart to change)"
            else:
                desc.description = f"{name}{_unit(f.name)}: model parameter (read-only; restart)"
            specs.append(ParamSpec(name, None if value is None else _ros_value(value), type_, desc))
    return specs


def coerce_override(p: Parameter, type_: int) -> Parameter | None:
    """An integer where a double is expected (``2000`` for ``2000.0``) becomes a double."""
    v = p.value
    if type_ == ParameterType.PARAMETER_DOUBLE and p.type_ == Parameter.Type.INTEGER:
        return Parameter(p.name, Parameter.Type.DOUBLE, float(v))
    if type_ == ParameterType.PARAMETER_DOUBLE_ARRAY and p.type_ == Parameter.Type.INTEGER_ARRAY:
        return Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(x) for x in v])
    if (
        type_ == ParameterType.PARAMETER_INTEGER
        and p.type_ == Parameter.Type.DOUBLE
        and float(v).is_integer()
    ):
        return Parameter(p.name, Parameter.Type.INTEGER, int(v))
    return None
