"""The node's outputs go out serialized: the same messages as rclpy's own serialization.

:class:`~flutter_monitor.ros.outputs.SerializedOutput` writes rclpy's serialization of a
kept message's layout once, then only its numbers. The reference is rclpy's
``serialize_message`` of the same message: the bytes must deserialize to the message and
have its length (CDR padding bytes are not initialised by the serializer, so they are
not compared), over seeded random values, lengths and labels, and across layout changes.
"""

from __future__ import annotations

import random

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from std_msgs.msg import Float64, Float64MultiArray  # noqa: E402

from flutter_monitor.ros.output_table import OUTPUTS  # noqa: E402
from flutter_monitor.ros.outputs import SerializedOutput  # noqa: E402
from msg_adapters import fill_float64, fill_frequencies  # noqa: E402

pytestmark = pytest.mark.ros


def _same(wire: bytes | None, msg: object, msg_type: type) -> None:
    assert wire is not None
    assert deserialize_message(wire, msg_type) == msg
    assert len(wire) == len(serialize_message(msg))


@pytest.mark.parametrize("seed", [0, 1, 2], ids=lambda s: f"seed{s}")
def test_a_float64_output_is_the_message_rclpy_serializes(seed: int) -> None:
    rng = random.Random(seed)
    wire, msg = SerializedOutput(), Float64()
    values = [0.0, -0.0, 5e-324, 1.7976931348623157e308, -1.0]
    values += [rng.uniform(-1e6, 1e6) for _ in range(50)]
    for value in values:
        fill_float64(msg, value)
        _same(wire.bytes(msg), msg, Float64)
        assert deserialize_message(wire.bytes(msg), Float64).data == value


@pytest.mark.parametrize("seed", [0, 1, 2], ids=lambda s: f"seed{s}")
def test_a_frequencies_output_is_the_message_rclpy_serializes(seed: int) -> None:
    """Random lengths (1 to 12) and labels, so that the layout changes between messages."""
    rng = random.Random(seed)
    wire, msg = SerializedOutput(), Float64MultiArray()
    for _ in range(60):
        n = rng.randint(1, 12)
        label = rng.choice(["mode", "m", "frequency", ""])
        freqs = [rng.uniform(0.0, 2000.0) for _ in range(n)]
        fill_frequencies(msg, freqs, label)
        got = wire.bytes(msg)
        _same(got, msg, Float64MultiArray)
        back = deserialize_message(got, Float64MultiArray)
        assert list(back.data) == freqs
        assert [(d.label, d.size, d.stride) for d in back.layout.dim] == [(label, n, n)]


def test_every_output_type_is_one_the_serialized_form_covers() -> None:
    """Each output's message type: its numbers are its trailing float64s."""
    assert {o.msg_type for o in OUTPUTS} == {Float64, Float64MultiArray}
