"""The monitor node's outputs: one publisher per output topic, fed a report at a time.

:class:`NodeOutputs` creates the node's output publishers (``flutter/*``, from the table
in :mod:`.output_table` that the bag tool shares, and ``/diagnostics``) and publishes a
:class:`~.monitor.MonitorReport`'s numbers, converted by :mod:`msg_adapters` into one
message per topic that it keeps and publishes again at every update (rclpy serializes a
message when it is published, so it can be rewritten after), and a report
whose outputs are not publishable (:attr:`~.monitor.MonitorReport.outputs_publishable`)
and any non-finite number are withheld and counted, never published.

Each kept message goes out already serialized (:class:`SerializedOutput`): the numbers of
every output message are its trailing float64s (``std_msgs/Float64``'s ``data``, or
``Float64MultiArray``'s ``data`` after its layout), so its bytes are those that rclpy's
serializer wrote once for the message's layout, followed by the numbers: the message
that rclpy would send, without converting and serializing it again at each update.
"""

from __future__ import annotations

import array
import struct
from collections.abc import Mapping, MutableMapping
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from msg_adapters import AdapterError, DiagnosticLevel

from ..core.online.report import MonitorReport
from .diagnostics import diagnostic_message
from .entities import quiet_publisher
from .output_table import MARGIN_ATTR, Output, flutter_outputs

__all__ = ["OUTPUT_QOS", "NodeOutputs", "SerializedOutput"]

#: Outputs: reliable, so ``ros2 topic echo`` shows them with no flags.
OUTPUT_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    durability=DurabilityPolicy.VOLATILE,
)


_DOUBLE = struct.Struct("=d")  # native order, as array("d").tobytes()


class SerializedOutput:
    """The serialized bytes of one output's kept message, its numbers written last.

    The message's layout (a ``Float64``; a ``Float64MultiArray``'s dimensions, offset and
    length) is serialized by rclpy once, then at each publication only the numbers
    change: the bytes are the layout's prefix followed by the float64s. A new layout
    is serialized again, and checked: when the message's serialization does not end with
    its numbers as this host writes them (another byte order), :meth:`bytes` returns
    None and the message is published as it is.
    """

    def __init__(self) -> None:
        self._key: Any = None
        self._prefix: bytes | None = None

    def bytes(self, msg: Any) -> bytes | None:
        """Return ``msg`` serialized (a ``Float64`` or ``Float64MultiArray``), or None."""
        data = msg.data
        if isinstance(data, float):
            key: Any = 1
            tail = _DOUBLE.pack(data)
        else:
            if not isinstance(data, array.array):  # rclpy stores float64[] as array("d")
                data = array.array("d", data)
            layout = msg.layout
            key = (
                len(data),
                layout.data_offset,
                *((d.label, d.size, d.stride) for d in layout.dim),
            )
            tail = data.tobytes()
        if key != self._key:
            serialized = serialize_message(msg)
            ok = serialized.endswith(tail)
            self._key, self._prefix = key, serialized[: len(serialized) - len(tail)] if ok else None
        return None if self._prefix is None else self._prefix + tail


class NodeOutputs:
    """The output publishers of one monitor node.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the publishers (created here, with :data:`OUTPUT_QOS`).
    counts : MutableMapping[str, int]
        Counters to increment: ``margins_published`` and ``outputs_withheld``.
    robust : bool
        Also publish the robust lower bounds (``uncertainty`` section configured).
    diagnostic_name : str
        Name of the node's ``DiagnosticStatus`` (:func:`~.node_diagnostics.diagnostic_name`).
    hardware_id : str
        The panel's name in ``/diagnostics`` (``monitor.panel_id``).
    """

    def __init__(
        self,
        node: Node,
        counts: MutableMapping[str, int],
        robust: bool,
        diagnostic_name: str,
        hardware_id: str,
    ) -> None:
        self._counts = counts
        self._diagnostic_name = diagnostic_name
        self._hardware_id = hardware_id
        # (output, its publisher, the message rewritten at each update, its bytes)
        self._publishers: list[tuple[Output, Publisher, Any, SerializedOutput]] = [
            (
                out,
                quiet_publisher(node, out.msg_type, out.topic, OUTPUT_QOS),
                out.msg_type(),
                SerializedOutput(),
            )
            for out in flutter_outputs(robust)
        ]
        self._diagnostics = quiet_publisher(node, DiagnosticArray, "/diagnostics", OUTPUT_QOS)

    def publish(self, report: MonitorReport) -> None:
        """Publish the report's numbers, each finite one on its topic.

        Parameters
        ----------
        report : MonitorReport
            The report of one update. Not publishable: nothing goes out (one
            ``outputs_withheld``); a non-finite number: that output is withheld (one
            ``outputs_withheld`` each; a bound the engine cannot vouch for is NaN).
        """
        if not report.outputs_publishable:
            self._counts["outputs_withheld"] += 1
            return
        for out, pub, kept, wire in self._publishers:
            try:
                msg = out.message(report, kept)
            except AdapterError:
                self._counts["outputs_withheld"] += 1
                continue
            serialized = wire.bytes(msg)
            pub.publish(msg if serialized is None else serialized)
            if out.attr == MARGIN_ATTR:
                self._counts["margins_published"] += 1

    def publish_diagnostics(
        self, level: DiagnosticLevel, message: str, values: Mapping[str, Any], stamp: Any
    ) -> None:
        """Publish the node's status on ``/diagnostics`` (global, whatever the namespace).

        Parameters
        ----------
        level : DiagnosticLevel
            The level (:func:`~.node_diagnostics.diagnostic_level`).
        message : str
            Its one-line message.
        values : Mapping[str, Any]
            The key-values (:func:`~.node_diagnostics.diagnostic_values`).
        stamp : builtin_interfaces.msg.Time
            The header stamp.
        """
        self._diagnostics.publish(
            diagnostic_message(
                level,
                message,
                values,
                name=self._diagnostic_name,
                hardware_id=self._hardware_id,
                stamp=stamp,
            )
        )
