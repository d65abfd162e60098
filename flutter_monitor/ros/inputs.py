"""The monitor node's inputs: the ROS driver of the update policy.

:class:`NodeInputs` holds the node's :class:`~.update_policy.UpdatePolicy` and drives it
on steady time: it subscribes to the four inputs (:data:`~.input_names.INPUTS`, relative
names), converts each message with :mod:`msg_adapters` and stores it in the policy, and
runs the policy's one-shot wake-up as a timer. The subscriptions share one callback group,
:class:`InputGate`, which the policy closes while the node is rate-limited: then the
executor neither wakes for nor takes them (DDS keeps only the newest sample of each,
:data:`INPUT_QOS`), and at the wake-up :meth:`NodeInputs.take_newest` takes that sample.
All its timing is steady time (``time.monotonic()``): with ``use_sim_time`` and a paused
``/clock``, or a stepped system clock, the deferred update must still come.

In a process of several panels, Mach and dynamic pressure come from the process's one
pair of subscriptions (:class:`SharedInputs`, :mod:`.vehicle_inputs`): they hand every
sample to each panel's :meth:`NodeInputs.deliver`, which stores it as its own
subscription would, or, while that panel's inputs are closed, holds the newest one until
they open (as DDS holds it for an input of its own). There, a message of a panel's own
input makes the group take every waiting sample (:meth:`SharedInputs.collect`) before each
panel tries its update.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from rclpy.callback_groups import CallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidHandle
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription

from msg_adapters import AdapterError, input_message_class, input_to_value

from ..core.config.input_names import INPUT_NAMES
from .entities import quiet_subscription
from .node_config import NodeConfig, type_key
from .update_policy import UpdatePolicy

__all__ = [
    "INPUT_QOS",
    "InputGate",
    "NodeInputs",
    "SharedInputs",
    "convert",
    "ros_type_name",
    "take_waiting",
]

#: Inputs: best effort takes both reliable and best-effort publishers; depth 1 keeps
#: only the newest sample, so bursts coalesce in DDS and never queue.
INPUT_QOS = QoSProfile(
    reliability=ReliabilityPolicy.BEST_EFFORT,
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    durability=DurabilityPolicy.VOLATILE,
)


def ros_type_name(cls: Any) -> str:
    """Return the ROS type name of a message class, e.g. ``"std_msgs/msg/Float64"``."""
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def convert(msg: Any, type_name: str) -> tuple[float | None, str | None]:
    """``(value, None)`` for a usable input message, ``(None, why)`` for a bad one."""
    try:
        return input_to_value(msg, type_name), None
    except AdapterError as exc:
        return None, str(exc)


def take_waiting(subscriptions: Mapping[str, Subscription]) -> list[tuple[str, Any]] | None:
    """Take the message waiting in each subscription's DDS history (depth 1).

    Returns ``(name, message)`` for each that had one, or None when a subscription is
    destroyed (the node is shutting down).
    """
    out = []
    for name, sub in subscriptions.items():
        try:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
        except InvalidHandle:
            return None
        if taken is not None:
            out.append((name, taken[0]))
    return out


class SharedInputs(Protocol):
    """Inputs that a process takes once for several panels (:mod:`.vehicle_inputs`)."""

    @property
    def subscriptions(self) -> Mapping[str, Subscription]:
        """Input name -> the process's subscription to it."""

    def attach(self, panel: NodeInputs) -> None:
        """Hand every sample to ``panel`` (:meth:`NodeInputs.deliver`) from now on."""

    def detach(self, panel: NodeInputs) -> None:
        """Stop handing samples to ``panel``."""

    def take_newest(self) -> None:
        """Take the sample waiting in each subscription's DDS history and hand it out."""

    def collect(self) -> None:
        """Take every sample waiting for the panels, then let each panel try an update."""


class InputGate(CallbackGroup):
    """Callback group of the input subscriptions, which the node closes while rate-limited.

    (And of the node's one-shot wake-up timer, open only while it is armed.)

    A closed group keeps its subscriptions out of the executor's wait set: no wake-up and
    no take per message. Otherwise it is the node's default (mutually exclusive) group,
    ``shared``: the inputs never run concurrently with the timers and the parameter
    callbacks, whatever the executor. Opened and closed only from those callbacks.

    Parameters
    ----------
    shared : CallbackGroup
        The node's default callback group.
    is_open : Callable[[], bool]
        Whether the gate is open now: for a node, its update policy's
        :attr:`UpdatePolicy.gate_open`; for the inputs shared by several panels, whether
        any of them is open (:mod:`.vehicle_inputs`).
    """

    def __init__(self, shared: CallbackGroup, is_open: Callable[[], bool]) -> None:
        super().__init__()
        self._shared = shared
        self._is_open = is_open

    @property
    def is_open(self) -> bool:
        """Open unless closed (by the update policy, see :class:`UpdatePolicy`)."""
        return self._is_open()

    def add_entity(self, entity: Any) -> None:
        """Add ``entity`` to this group and to the shared one."""
        super().add_entity(entity)
        self._shared.add_entity(entity)

    def can_execute(self, entity: Any) -> bool:
        """Whether ``entity`` may run now: the gate is open and the shared group allows it."""
        return self.is_open and self._shared.can_execute(entity)

    def beginning_execution(self, entity: Any) -> bool:
        """Start running ``entity`` (the shared group's bookkeeping)."""
        return self._shared.beginning_execution(entity)

    def ending_execution(self, entity: Any) -> None:
        """End running ``entity`` (the shared group's bookkeeping)."""
        self._shared.ending_execution(entity)


class NodeInputs:
    """The input subscriptions and the update policy of one monitor node.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the subscriptions and the wake-up timer (created here).
    settings : Callable[[], NodeConfig]
        Returns the node's current settings: the input message types (read once) and
        the rate limit and timeout (read at every decision).
    on_input : Callable[[], None]
        Called after each message received by a subscription and after each wake-up
        (the node tries an update).
    on_rejected : Callable[[], None]
        Called after an invalid sample was stored (the node refreshes its level).
    shared : SharedInputs, optional
        The process's subscriptions to some of the inputs (Mach and dynamic pressure, in
        a process of several panels): those come from it (:meth:`deliver`), and this
        node subscribes only to the others.

    Attributes
    ----------
    policy : UpdatePolicy
        The update policy, on ``time.monotonic``.
    gate : InputGate
        The subscriptions' callback group.
    subscriptions : dict[str, Subscription]
        Input name -> this node's own subscription (after :meth:`subscribe`).
    """

    def __init__(
        self,
        node: Node,
        settings: Callable[[], NodeConfig],
        on_input: Callable[[], None],
        on_rejected: Callable[[], None],
        shared: SharedInputs | None = None,
    ) -> None:
        self._node = node
        self._on_input = on_input
        self._on_rejected = on_rejected
        self._shared = shared
        self._held: dict[str, tuple[float | None, str | None]] = {}  # shared, while closed
        self._taking = False  # in take_newest: a delivered sample does not update yet
        ncfg = settings()
        self.policy = UpdatePolicy(
            {i.name: getattr(ncfg, type_key(i.name)) for i in INPUT_NAMES},
            settings=settings,
            clock=time.monotonic,
            arm=self._arm,
            cancel=lambda: self._deferred.cancel(),
        )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        policy = self.policy
        # The one-shot wake-up is out of the executor's wait set while not armed: a timer
        # costs every wake-up of the executor, for every panel of the process.
        armed = InputGate(node.default_callback_group, lambda: policy.deferred_due is not None)
        self._deferred = node.create_timer(
            1.0, self._on_deferred, callback_group=armed, autostart=False, clock=steady
        )
        self.gate = InputGate(node.default_callback_group, lambda: policy.gate_open)
        self.subscriptions: dict[str, Subscription] = {}

    @property
    def shared_names(self) -> tuple[str, ...]:
        """The inputs that come from the process's shared subscriptions (may be none)."""
        return () if self._shared is None else tuple(self._shared.subscriptions)

    def subscribe(self) -> None:
        """Create the input subscriptions (the last step of the node's wiring)."""
        shared = self.shared_names
        for name, inp in self.policy.inputs.items():
            if name in shared:
                continue
            self.subscriptions[name] = quiet_subscription(
                self._node,
                input_message_class(inp.type_name),
                name,
                functools.partial(self._received, name),
                INPUT_QOS,
                self.gate,
            )
        if self._shared is not None:
            self._shared.attach(self)

    def close(self) -> None:
        """Take no more samples from the shared subscriptions (the node is going)."""
        if self._shared is not None:
            self._shared.detach(self)

    def _received(self, name: str, msg: Any) -> None:
        self.store(name, msg)
        if self._shared is None:
            self._on_input()
        else:  # the samples that came beside this one, for every panel, at once
            self._shared.collect()

    def try_now(self) -> None:
        """Let the node try an update (after :meth:`SharedInputs.collect`).

        Not while its inputs are closed: then only its wake-up updates, after taking the
        newest samples (:meth:`take_newest`), as a message of its own cannot come.
        """
        if self.policy.gate_open:
            self._on_input()

    def take_own(self) -> None:
        """Store the sample waiting in each of this node's own inputs (open inputs only).

        Called by :meth:`SharedInputs.collect` beside the shared inputs' samples; the node
        tries its update after (:meth:`try_now`).
        """
        if not self.policy.gate_open:
            return
        for name, msg in take_waiting(self.subscriptions) or ():
            self.store(name, msg)

    def deliver(
        self, name: str, value: float | None, error: str | None, *, update: bool = True
    ) -> None:
        """Take one sample of a shared input (from :class:`SharedInputs`).

        With the inputs open it is stored and the node tries an update, as on a message of
        its own; while they are closed the newest one is held, and stored when they open
        (:meth:`take_newest`), as DDS holds the newest sample of the node's own inputs.

        Parameters
        ----------
        name : str
            The input's name.
        value, error : float or None, str or None
            The converted sample (:func:`convert`): a finite value, or why it is invalid.
        update : bool
            False: stored only; the caller lets the node try its update after
            (:meth:`SharedInputs.collect`).
        """
        if not self.policy.gate_open:
            self._held[name] = (value, error)
            return
        self._held.pop(name, None)
        self._record(name, value, error)
        if update and not self._taking:
            self._on_input()

    def _arm(self, due: float, now: float) -> None:
        """Fire :meth:`_on_deferred` once at ``due`` (monotonic) [s]."""
        self._deferred.timer_period_ns = max(int((due - now) * 1e9), 1)
        self._deferred.reset()

    def _on_deferred(self) -> None:
        # Whether the inputs were closed (rate limit) or the set was incomplete (sync
        # window): samples that arrived meanwhile but that the executor has not handed
        # over yet (it runs late under load, or behind other panels' messages) are taken
        # now, so that the update has them.
        self.policy.wake_up()
        self.take_newest()
        self._on_input()

    def store(self, name: str, msg: Any) -> None:
        """Convert and record one input message (valid or not).

        Parameters
        ----------
        name : str
            The input's name.
        msg : Any
            The message, of the input's configured type.
        """
        value, error = convert(msg, self.policy.inputs[name].type_name)
        self._record(name, value, error)

    def _record(self, name: str, value: float | None, error: str | None) -> None:
        self.policy.store(name, value, error)
        if error is not None:
            self._on_rejected()

    def take_newest(self) -> None:
        """Take the sample waiting in each input's DDS history (depth 1), if any.

        The shared inputs' newest samples too: those waiting in their DDS history (handed
        to every panel), else the one held while this node's inputs were closed.
        """
        self._taking = True
        try:
            taken = take_waiting(self.subscriptions)
            if taken is None:  # shutting down
                return
            for name, msg in taken:
                self.store(name, msg)
            if self._shared is not None:
                self._shared.take_newest()  # a new sample replaces the held one
            held, self._held = self._held, {}
            for name, (value, error) in held.items():
                self._record(name, value, error)
        finally:
            self._taking = False

    def foreign_publishers(self) -> list[str]:
        """Describe the inputs that have a publisher of another message type.

        Such a publisher never matches the subscription (DDS matches on the type), so its
        messages never arrive: the input looks silent. The graph says why.
        """
        out: list[str] = []
        subs = dict(self.subscriptions)
        if self._shared is not None:
            subs.update(self._shared.subscriptions)
        for name, sub in subs.items():
            want = ros_type_name(sub.msg_type)
            try:
                infos = self._node.get_publishers_info_by_topic(sub.topic_name)
            except (InvalidHandle, RuntimeError):  # the node is shutting down
                return out
            other = sorted({i.topic_type for i in infos} - {want})
            if other:
                out.append(
                    f"{name}: publisher of {', '.join(other)} on {sub.topic_name}, which "
                    f"takes {want}"
                )
        return out

    def reopen(self) -> None:
        """Open the inputs (if closed) and take the newest sample of each."""
        if self.policy.reopen():
            self.take_newest()
