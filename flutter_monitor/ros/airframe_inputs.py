"""The monitor node's optional airframe inputs: the flow angle and the in-plane loads.

Two optional topics (relative names, as the four main inputs), subscribed when the panel
configuration enables them:

* ``flow_angle`` (``std_msgs/Float64``, degrees from +x toward +y) with
  ``aero.flow_angle_topic: true``;
* ``inplane_load`` (``geometry_msgs/Vector3``: ``x`` = N_x, ``y`` = N_y, ``z`` = N_xy, in
  N/m, tension positive) with ``loads.inplane_load_topic: true``.

While a sample is fresh (younger than ``monitor.input_timeout_s``, as the main inputs) it
replaces the configured ``aero.flow_angle_deg`` / ``loads.*`` in the next update's
:class:`~flutter_monitor.core.online.report.FlightCondition`; the engine rejects a NaN or
an out-of-envelope value with ERROR and no margin for that update, keeping its last good
state (:func:`~flutter_monitor.core.online.airframe.airframe_problems`). An enabled input
never received, or stale, never blocks the four main inputs: the update uses the
configured value and its report is WARN, naming the input. The subscriptions are in the
node's default callback group, outside the inputs' gate (as ``measured_modes``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

from geometry_msgs.msg import Vector3
from rclpy.node import Node
from std_msgs.msg import Float64

from ..core.config.schema import PanelConfig
from ..core.online.report import FlightCondition, MonitorReport, Status
from .entities import quiet_subscription
from .inputs import INPUT_QOS
from .node_config import NodeConfig

__all__ = ["FLOW_ANGLE_TOPIC", "INPLANE_LOAD_TOPIC", "AirframeInputs", "NodeAirframeInputs"]

#: The optional input topics (relative).
FLOW_ANGLE_TOPIC = "flow_angle"
INPLANE_LOAD_TOPIC = "inplane_load"


class AirframeInputs:
    """The newest airframe samples of one monitor, without a ROS graph (node and tests).

    Parameters
    ----------
    panel : the panel configuration (which inputs are enabled, the configured values)
    settings : returns the node's current settings (``input_timeout_s``)
    """

    def __init__(self, panel: PanelConfig, settings: Callable[[], NodeConfig]) -> None:
        self.panel = panel
        self._settings = settings
        #: Input name -> ``(value, stamp [s])`` of its newest sample; only enabled inputs.
        self.samples: dict[str, tuple[Any, float]] = {}
        self.enabled = tuple(
            name
            for name, on in (
                (FLOW_ANGLE_TOPIC, panel.aero.flow_angle_topic),
                (INPLANE_LOAD_TOPIC, panel.loads.inplane_load_topic),
            )
            if on
        )
        self.counts = {f"{name}_received": 0 for name in self.enabled}

    def store(self, name: str, value: Any, now: float) -> None:
        """Keep the newest sample of input ``name`` taken at ``now`` [s] (validated at use)."""
        self.samples[name] = (value, now)
        self.counts[f"{name}_received"] += 1

    def apply(self, cond: FlightCondition, now: float) -> tuple[FlightCondition, tuple[str, ...]]:
        """``cond`` with the fresh samples at ``now`` [s], and a WARN line per unused input."""
        if not self.enabled and cond.flow_angle_deg is None and cond.inplane_load_n_per_m is None:
            return cond, ()  # nothing to replace (the common case: no airframe input)
        timeout = self._settings().input_timeout_s
        fresh: dict[str, Any] = {}
        warn = []
        for name in self.enabled:
            sample = self.samples.get(name)
            if sample is None:
                warn.append(f"{name}: no sample received: the configured value is used")
                continue
            age = now - sample[1]
            if age > timeout:
                warn.append(
                    f"{name}: stale ({age:.3g} s old > monitor.input_timeout_s {timeout:g} s): "
                    "the configured value is used"
                )
                continue
            fresh[name] = sample[0]
        return (
            dataclasses.replace(
                cond,
                flow_angle_deg=fresh.get(FLOW_ANGLE_TOPIC),
                inplane_load_n_per_m=fresh.get(INPLANE_LOAD_TOPIC),
            ),
            tuple(warn),
        )

    def diagnostic_values(self, now: float) -> dict[str, Any]:
        """Return the key-values for ``/diagnostics``: each enabled input's value and age."""
        out: dict[str, Any] = dict(self.counts)
        for name in self.enabled:
            sample = self.samples.get(name)
            if sample is None:
                out[f"{name}.age_s"] = "never"
                continue
            value, stamp = sample
            out[name] = value if name == FLOW_ANGLE_TOPIC else ", ".join(f"{v:g}" for v in value)
            age = now - stamp
            out[f"{name}.age_s"] = round(age, 6) if math.isfinite(age) else "never"
        return out


def with_warnings(report: MonitorReport, lines: tuple[str, ...]) -> MonitorReport:
    """``report`` with ``lines`` among its reasons; an OK report becomes WARN."""
    if not lines:
        return report
    status = Status.WARN if report.status is Status.OK else report.status
    return dataclasses.replace(report, status=status, reasons=(*report.reasons, *lines))


class NodeAirframeInputs(AirframeInputs):
    """The ``flow_angle`` and ``inplane_load`` subscriptions of one node (module docstring).

    Parameters
    ----------
    node : the node that owns the subscriptions (created here, for the enabled inputs)
    panel, settings : as :class:`AirframeInputs`
    clock : monotonic time [s] (the node's steady time)
    """

    def __init__(
        self,
        node: Node,
        panel: PanelConfig,
        settings: Callable[[], NodeConfig],
        clock: Callable[[], float],
    ) -> None:
        super().__init__(panel, settings)
        self._clock = clock
        self._warned: set[str] = set()
        self._log = node.get_logger()
        self.subscriptions = []
        if FLOW_ANGLE_TOPIC in self.enabled:
            self.subscriptions.append(
                quiet_subscription(
                    node,
                    Float64,
                    FLOW_ANGLE_TOPIC,
                    lambda m: self.store(FLOW_ANGLE_TOPIC, float(m.data), self._clock()),
                    INPUT_QOS,
                )
            )
        if INPLANE_LOAD_TOPIC in self.enabled:
            self.subscriptions.append(
                quiet_subscription(
                    node,
                    Vector3,
                    INPLANE_LOAD_TOPIC,
                    lambda m: self.store(
                        INPLANE_LOAD_TOPIC, (float(m.x), float(m.y), float(m.z)), self._clock()
                    ),
                    INPUT_QOS,
                )
            )

    def condition(self, cond: FlightCondition) -> tuple[FlightCondition, tuple[str, ...]]:
        """:meth:`apply` now; each input's change to unused is logged once as a WARN."""
        out, lines = self.apply(cond, self._clock())
        if not lines and not self._warned:
            return out, lines
        unused = {line.partition(":")[0] for line in lines}
        for line in lines:
            name = line.partition(":")[0]
            if name not in self._warned:
                self._log.warning(line)
        self._warned = unused
        return out, lines
