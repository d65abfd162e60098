"""Mach and dynamic pressure taken once for every panel of a process (the vehicle's inputs).

In a process of several panels (:mod:`.node_group`) the flight condition, Mach and
dynamic pressure, is the same for every panel of the vehicle: :class:`VehicleInputs`
subscribes to each once, on a vehicle-level topic, and hands every sample to each
panel's inputs (:meth:`~.inputs.NodeInputs.deliver`). The temperatures stay each
panel's own (``<panel namespace>/leading_edge_temperature``, ...).

A panel then treats the sample as a message of its own subscription: its update policy,
staleness timeout and ``/diagnostics`` are those of the single-panel node (a shared input
that stops or turns invalid makes every panel STALE or ERROR, naming it). The
subscriptions' callback group (:class:`~.inputs.InputGate`) is open while any panel's
inputs are: when every panel is rate-limited the executor stops taking them, DDS keeps the
newest sample of each (depth 1), and the first panel to open takes it (for every panel;
one still closed holds it until it opens). The callback of any input of the group, a
vehicle input's or a panel's own, takes every sample waiting for the group
(:meth:`VehicleInputs.collect`) before any panel updates: a set of samples for every
panel costs the executor one wake-up and one callback. The group runs on a
single-threaded executor, as ``flutter-monitor node`` does: a sample reaches the panels
from the subscription's callback, which must not run beside theirs.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

from rclpy.node import Node
from rclpy.subscription import Subscription
from std_msgs.msg import Float64

from .entities import quiet_subscription
from .inputs import INPUT_QOS, InputGate, NodeInputs, convert, take_waiting
from .node_config import FLOAT64, MESSAGE_TYPES

__all__ = ["VEHICLE_INPUTS", "VehicleInputs"]

#: The inputs that are the vehicle's, the same for every panel (the panels' own are the
#: temperatures). Their one message type is ``std_msgs/Float64``.
VEHICLE_INPUTS: tuple[str, ...] = ("mach", "dynamic_pressure")
assert all(MESSAGE_TYPES[name] == (FLOAT64,) for name in VEHICLE_INPUTS)


class VehicleInputs:
    """The process's one subscription to each vehicle input, handed to every panel.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the subscriptions (the group's vehicle node, in the vehicle's
        namespace).
    topics : Mapping[str, str]
        Input name (:data:`VEHICLE_INPUTS`) -> its topic; a relative name resolves in
        ``node``'s namespace.

    Attributes
    ----------
    subscriptions : dict[str, Subscription]
        Input name -> its subscription.
    gate : InputGate
        The subscriptions' callback group: open while any attached panel's inputs are.
    """

    def __init__(self, node: Node, topics: Mapping[str, str]) -> None:
        unknown = sorted(set(topics) - set(VEHICLE_INPUTS))
        if unknown:
            raise ValueError(
                f"vehicle inputs {unknown}: allowed: {', '.join(VEHICLE_INPUTS)} (the "
                "temperatures are each panel's own)"
            )
        self._panels: list[NodeInputs] = []
        self.gate = InputGate(node.default_callback_group, self._any_open)
        self.subscriptions: dict[str, Subscription] = {
            name: quiet_subscription(
                node,
                Float64,
                topic,
                functools.partial(self._received, name),
                INPUT_QOS,
                self.gate,
            )
            for name, topic in topics.items()
        }

    @property
    def panels(self) -> tuple[NodeInputs, ...]:
        """The panels' inputs that the samples go to."""
        return tuple(self._panels)

    def topic_names(self) -> dict[str, str]:
        """Input name -> the fully qualified topic it comes on."""
        return {name: sub.topic_name for name, sub in self.subscriptions.items()}

    def _any_open(self) -> bool:
        return any(p.policy.gate_open for p in self._panels)

    def attach(self, panel: NodeInputs) -> None:
        """Hand every sample to ``panel`` from now on."""
        if panel not in self._panels:
            self._panels.append(panel)

    def detach(self, panel: NodeInputs) -> None:
        """Stop handing samples to ``panel`` (its node is going)."""
        if panel in self._panels:
            self._panels.remove(panel)

    def _hand_out(self, name: str, msg: Any, *, update: bool = True) -> None:
        """Convert ``msg`` once and give it to every panel (``update``: each tries one)."""
        value, error = convert(msg, FLOAT64)
        for panel in tuple(self._panels):
            panel.deliver(name, value, error, update=update)

    def _received(self, name: str, msg: Any) -> None:
        """Give a vehicle input's message to every panel, then :meth:`collect`."""
        self._hand_out(name, msg, update=False)
        self.collect()

    def take_newest(self) -> None:
        """Take the sample waiting in each subscription's DDS history and hand it out."""
        for name, msg in take_waiting(self.subscriptions) or ():
            self._hand_out(name, msg)

    def collect(self) -> None:
        """Take every sample waiting for the group, then let each panel try an update.

        Called from the callback of any input of the group (a vehicle input's or a
        panel's own): the samples of the vehicle inputs and of each open panel's own
        inputs that have come meanwhile are taken straight from their DDS histories
        (depth 1: the newest), as the executor would take them one wake-up and one
        callback at a time, and each panel then tries its update once. A panel whose
        set is now complete updates at once; the executor's own callbacks for samples
        taken here find nothing to take.
        """
        panels = tuple(self._panels)
        for name, msg in take_waiting(self.subscriptions) or ():
            self._hand_out(name, msg, update=False)
        for panel in panels:
            panel.take_own()
        for panel in panels:
            panel.try_now()
