"""Monitor reports -> output messages (``std_msgs`` and ``diagnostic_msgs``).

Pure functions: they build messages and never publish. Non-finite numbers are
refused with :class:`~msg_adapters.inputs.AdapterError`, so a NaN or inf never
reaches a margin topic as a number.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from flutter_monitor.core.input_names import INPUT_NAMES

from .inputs import AdapterError

__all__ = [
    "DiagnosticLevel",
    "diagnostic_array",
    "diagnostic_status",
    "float64_message",
    "frequencies_message",
    "key_values",
    "level_of_status",
    "report_values",
]


class DiagnosticLevel(enum.IntEnum):
    """``diagnostic_msgs/DiagnosticStatus`` levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


def level_of_status(status: DiagnosticStatus) -> DiagnosticLevel:
    """Read the :class:`DiagnosticLevel` of a received ``DiagnosticStatus`` (its ``level`` byte)."""
    raw = status.level
    value = raw[0] if isinstance(raw, (bytes, bytearray)) else int(raw)
    return DiagnosticLevel(value)


def float64_message(value: float) -> Float64:
    """Build a ``std_msgs/Float64``; raise :class:`AdapterError` unless ``value`` is finite."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise AdapterError(f"output value {value!r} is not a number")
    x = float(value)
    if not math.isfinite(x):
        raise AdapterError(f"output value {x!r} is not finite; not published")
    return Float64(data=x)


def frequencies_message(frequencies_hz: Iterable[float], label: str = "mode") -> Float64MultiArray:
    """Frequencies [Hz] as a 1-D ``Float64MultiArray`` whose dimension is labelled ``label``.

    Raises :class:`AdapterError` when any value is non-finite or the input is not 1-D.
    """
    try:
        data = [float(v) for v in frequencies_hz]
    except (TypeError, ValueError) as exc:
        raise AdapterError(f"frequencies: not a 1-D sequence of numbers ({exc})") from None
    if not data:
        raise AdapterError("frequencies: empty")
    if not all(math.isfinite(v) for v in data):
        raise AdapterError(f"frequencies: {data!r} contains non-finite values; not published")
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=len(data), stride=len(data))]
    msg.layout.data_offset = 0
    msg.data = data
    return msg


def _fmt(v: Any) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (tuple, list)):
        return ",".join(_fmt(x) for x in v)
    return str(v)


def key_values(values: Mapping[str, Any]) -> list[KeyValue]:
    """``KeyValue`` list; floats are written with ``repr`` (round-trip exact)."""
    return [KeyValue(key=str(k), value=_fmt(v)) for k, v in values.items()]


def report_values(report: Any) -> dict[str, Any]:
    """Build the diagnostic key/values of a :class:`~flutter_monitor.core.monitor.MonitorReport`.

    Units are in the key names: Pa, °C (``_c``), s, Hz.
    """
    c = report.condition
    modes = report.coalescing_modes
    waves = report.coalescing_half_waves
    cert = report.certificate
    out = {
        **{i.diagnostic_key: getattr(c, i.field) for i in INPUT_NAMES},
        "status": report.status.value,
        "lambda": report.lambda_now,
        "lambda_cr": report.lambda_cr,
        "critical_dynamic_pressure_pa": report.critical_dynamic_pressure_pa,
        "margin": report.margin,
        "eas_margin": report.eas_margin,
        "flutter_found": report.flutter_found,
        "coalescing_modes": "none" if modes is None else f"{modes[0]}-{modes[1]}",
        "coalescing_half_waves": (
            "none" if waves is None else " ".join(f"({m},{n})" for m, n in waves)
        ),
        "search_certified": report.search_certified,
        "thermal_buckling_factor": report.thermal_buckling_factor,
        "extrapolated": report.extrapolated,
        "compute_time_s": report.compute_time_s,
    }
    rb = getattr(report, "robust", None)
    if rb is not None:
        out["critical_dynamic_pressure_lower_bound_pa"] = (
            report.critical_dynamic_pressure_lower_bound_pa
        )
        out["margin_lower_bound"] = report.margin_lower_bound
        out["lower_bound_available"] = rb.available
        if not rb.available:
            out["lower_bound_reason"] = rb.reason
        if getattr(rb, "note", ""):
            out["lower_bound_note"] = rb.note
        out["lower_bound_sigma_rel"] = rb.sigma_rel
        out["lower_bound_linear_pa"] = rb.q_linear_pa
        out["lower_bound_design_point_pa"] = rb.q_design_pa
        out["lower_bound_mode_switch"] = rb.mode_switch
        for name, v in zip(rb.names, rb.sensitivities, strict=True):
            out[f"sensitivity.dlnq_cr_d_{name}"] = float(v)
    if cert is not None:
        out.update(
            {
                "certified_lambda_rel_error": cert.lambda_rel_error,
                "certified_frequency_rel_error": cert.frequency_rel_error,
                "certified_envelope_c": (cert.envelope.t_min_c, cert.envelope.t_max_c),
                "certified_gradient_max_c": cert.envelope.gradient_max_c,
            }
        )
    return out


def diagnostic_status(
    level: DiagnosticLevel,
    name: str,
    message: str,
    values: Mapping[str, Any] | Sequence[KeyValue] = (),
    hardware_id: str = "",
) -> DiagnosticStatus:
    """One ``DiagnosticStatus``; ``values`` is a mapping (formatted) or ready ``KeyValue``s."""
    st = DiagnosticStatus()
    st.level = bytes([int(DiagnosticLevel(level))])
    st.name = name
    st.message = message
    st.hardware_id = hardware_id
    st.values = key_values(values) if isinstance(values, Mapping) else list(values)
    return st


def diagnostic_array(statuses: Iterable[DiagnosticStatus], stamp: Any = None) -> DiagnosticArray:
    """Build a ``DiagnosticArray``; ``stamp`` is a ``builtin_interfaces/Time`` (or None)."""
    arr = DiagnosticArray()
    if stamp is not None:
        arr.header.stamp = stamp
    arr.status = list(statuses)
    return arr
