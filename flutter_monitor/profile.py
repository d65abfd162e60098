"""Flight profiles for the replayer: waypoints, linearly interpolated in time.

File format (YAML)::

    flight_profile:
      rate_hz: 20.0                 # samples per second of profile time
      points:                       # strictly increasing t_s
        - {t_s: 0.0, mach: 1.5, dynamic_pressure_pa: 5.0e4,
           leading_edge_temperature_c: 20.0, trailing_edge_temperature_c: 20.0}
        - ...

Units: time [s], dynamic pressure [Pa], temperatures [°C].
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .config import load_yaml
from .monitor import FlightCondition

__all__ = ["FlightProfile", "ProfileError", "load_profile"]

_KEYS = (
    "t_s",
    "mach",
    "dynamic_pressure_pa",
    "leading_edge_temperature_c",
    "trailing_edge_temperature_c",
)


class ProfileError(ValueError):
    """Invalid flight profile; the message names the key, its value and what is allowed."""


@dataclass(frozen=True)
class FlightProfile:
    """Waypoints ``(t_s, mach, q_pa, t_le_c, t_te_c)`` as arrays, sampled at ``rate_hz``."""

    t_s: np.ndarray
    mach: np.ndarray
    dynamic_pressure_pa: np.ndarray
    t_leading_c: np.ndarray
    t_trailing_c: np.ndarray
    rate_hz: float

    @property
    def duration_s(self) -> float:
        """Profile length [s]."""
        return float(self.t_s[-1] - self.t_s[0])

    @property
    def n_samples(self) -> int:
        """Number of samples from start to end inclusive."""
        return int(math.floor(self.duration_s * self.rate_hz + 1e-9)) + 1

    def at(self, t: float) -> FlightCondition:
        """The condition at profile time ``t`` [s] (clamped to the ends)."""

        def f(y: np.ndarray) -> float:
            return float(np.interp(t, self.t_s, y))

        return FlightCondition(
            mach=f(self.mach),
            dynamic_pressure_pa=f(self.dynamic_pressure_pa),
            t_leading_c=f(self.t_leading_c),
            t_trailing_c=f(self.t_trailing_c),
        )

    def samples(self) -> Iterator[tuple[float, FlightCondition]]:
        """``(t, condition)`` every ``1 / rate_hz`` seconds from the first waypoint."""
        t0 = float(self.t_s[0])
        for k in range(self.n_samples):
            t = t0 + k / self.rate_hz
            yield t, self.at(t)


def _num(name: str, v: Any) -> float:
    # PyYAML (YAML 1.1) reads "5.0e4" (no exponent sign) as a string: accept numeric strings.
    if isinstance(v, str):
        try:
            v = float(v)
        except ValueError:
            pass
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ProfileError(f"{name}: {v!r} must be a finite number")
    return float(v)


def profile_from_mapping(doc: Any) -> FlightProfile:
    """Build from the parsed YAML document (top key ``flight_profile``)."""
    if not isinstance(doc, dict) or not isinstance(doc.get("flight_profile"), dict):
        raise ProfileError("flight_profile: required top-level mapping is missing")
    sec = doc["flight_profile"]
    rate = _num("flight_profile.rate_hz", sec.get("rate_hz", 20.0))
    if not 0.1 <= rate <= 10000.0:
        raise ProfileError(f"flight_profile.rate_hz: {rate!r} must be from 0.1 to 10000")
    points = sec.get("points")
    if not isinstance(points, list) or len(points) < 2:
        raise ProfileError(f"flight_profile.points: {points!r} must be a list of >= 2 waypoints")
    cols: dict[str, list[float]] = {k: [] for k in _KEYS}
    for i, p in enumerate(points):
        if not isinstance(p, dict):
            raise ProfileError(f"flight_profile.points[{i}]: {p!r} must be a mapping")
        unknown = sorted(set(p) - set(_KEYS))
        if unknown:
            raise ProfileError(
                f"flight_profile.points[{i}].{unknown[0]}: unknown key; allowed: {', '.join(_KEYS)}"
            )
        for k in _KEYS:
            if k not in p:
                raise ProfileError(f"flight_profile.points[{i}].{k}: required key is missing")
            cols[k].append(_num(f"flight_profile.points[{i}].{k}", p[k]))
    t = np.asarray(cols["t_s"])
    if np.any(np.diff(t) <= 0):
        raise ProfileError(f"flight_profile.points[].t_s: {t.tolist()} must increase strictly")
    return FlightProfile(
        t_s=t,
        mach=np.asarray(cols["mach"]),
        dynamic_pressure_pa=np.asarray(cols["dynamic_pressure_pa"]),
        t_leading_c=np.asarray(cols["leading_edge_temperature_c"]),
        t_trailing_c=np.asarray(cols["trailing_edge_temperature_c"]),
        rate_hz=rate,
    )


def load_profile(path: str | Path) -> FlightProfile:
    """Read a flight-profile YAML file; raises :class:`ProfileError`."""
    p = Path(path)
    try:
        doc = load_yaml(p.read_text())
    except OSError as exc:
        raise ProfileError(f"profile file {str(p)!r}: cannot be read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ProfileError(f"profile file {str(p)!r}: is not valid YAML ({exc})") from None
    return profile_from_mapping(doc)
