"""The vehicle inputs of a multi-panel process: Mach and dynamic pressure taken once.

A :class:`~flutter_monitor.ros.node_group.PanelGroup` subscribes once to ``mach`` and
``dynamic_pressure`` in the vehicle's namespace and hands each sample to every panel; the
temperatures stay each panel's own. The references are separate single-panel nodes fed
the same inputs on their own four topics, in the same executor, and the engine
(:meth:`FlutterMonitor.update` on a copy) on the same conditions.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from cached import monitor as monitor_of

rclpy = pytest.importorskip("rclpy")

from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from ros_probe import Probe, private_context  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from flutter_monitor.core.config.errors import ConfigError  # noqa: E402
from flutter_monitor.core.online.report import FlightCondition  # noqa: E402
from flutter_monitor.ros.main import main as node_main  # noqa: E402
from flutter_monitor.ros.node import FlutterMonitorNode  # noqa: E402
from flutter_monitor.ros.node_config import MonitorConfig, load_node_config  # noqa: E402
from flutter_monitor.ros.node_group import PanelGroup, PanelPlan  # noqa: E402
from flutter_monitor.ros.update_policy import RATE_BURST  # noqa: E402
from msg_adapters import DiagnosticLevel  # noqa: E402

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config" / "flutter_monitor.yaml"
VEHICLE = "/vehicle"
#: Panel b is 3.5 mm thick (a: the default 3 mm) and runs 20 °C cooler.
COOLER_C = 20.0


@pytest.fixture(scope="module")
def configs(tmp_path_factory) -> tuple[MonitorConfig, MonitorConfig]:
    """Panel a: the default file; panel b: the same, 3.5 mm thick."""
    text = CONFIG.read_text()
    assert "thickness_m: 0.003 " in text
    path = tmp_path_factory.mktemp("panels") / "panel_b.yaml"
    path.write_text(text.replace("thickness_m: 0.003 ", "thickness_m: 0.0035 "))
    return load_node_config(CONFIG), load_node_config(path)


def _fast_timeout(cfg: MonitorConfig, timeout_s: float = 0.5) -> MonitorConfig:
    return dataclasses.replace(cfg, node=dataclasses.replace(cfg.node, input_timeout_s=timeout_s))


@pytest.fixture
def context() -> Iterator[Context]:
    with private_context(60) as ctx:
        yield ctx


class Rig:
    """A group of panels ``a`` and ``b`` under ``/vehicle`` and, beside them, the same
    panels as single nodes ``/single_a`` and ``/single_b``, all on one executor.

    ``vehicle`` publishes Mach and dynamic pressure on ``/vehicle/...`` (once for both
    group panels); ``probes[name]`` publishes that panel's temperatures (for a single
    node, all four inputs) and records its outputs.
    """

    def __init__(self, context: Context, cfgs: dict[str, MonitorConfig], singles: bool) -> None:
        self.ex = SingleThreadedExecutor(context=context)
        plans = [PanelPlan(CONFIG, cfgs[p], f"{VEHICLE}/{p}") for p in "ab"]
        engines = [copy.deepcopy(monitor_of(cfgs[p].panel)) for p in "ab"]
        self.group = PanelGroup(plans, context=context, monitors=engines, namespace=VEHICLE)
        self.nodes: dict[str, FlutterMonitorNode] = dict(zip("ab", self.group.panels, strict=True))
        self.probes: dict[str, Probe] = {}
        try:
            if singles:
                for p in "ab":
                    self.nodes[f"single_{p}"] = FlutterMonitorNode(
                        cfgs[p],
                        monitor=copy.deepcopy(monitor_of(cfgs[p].panel)),
                        context=context,
                        namespace=f"/single_{p}",
                    )
            for node in [self.group.vehicle, *self.nodes.values()]:
                self.ex.add_node(node)
            for name, node in self.nodes.items():
                self.probes[name] = Probe(
                    context, name=f"probe_{name}", namespace=node.get_namespace(), executor=self.ex
                )
            self.vehicle = self.probes["a"].node  # the vehicle's publishers live on probe a
            self.mach = self.vehicle.create_publisher(Float64, f"{VEHICLE}/mach", 10)
            self.q = self.vehicle.create_publisher(Float64, f"{VEHICLE}/dynamic_pressure", 10)
            self.wait_matched()
        except BaseException:
            self.destroy()
            raise

    def wait_matched(self, timeout: float = 20.0) -> None:
        vehicle_subs = list(self.group.inputs.subscriptions.values())

        def matched() -> bool:
            return (
                self.mach.get_subscription_count() > 0
                and self.q.get_subscription_count() > 0
                and all(s.get_publisher_count() > 0 for s in vehicle_subs)
                and all(self._probe_matched(name) for name in self.nodes)
            )

        assert self.probes["a"].spin_until(matched, timeout), "the topics did not match"

    def _probe_matched(self, name: str) -> bool:
        probe = self.probes[name]
        own = [k for k in probe.pubs if name.startswith("single") or "temperature" in k]
        return all(probe.pubs[k].get_subscription_count() > 0 for k in own) and all(
            s.get_publisher_count() > 0 for s in probe.node.subscriptions
        )

    def publish(self, conds: dict[str, FlightCondition], vehicle: bool = True) -> None:
        """Publish each node's inputs of ``conds``: the group's Mach and dynamic pressure
        once, from panel a's condition (``vehicle`` False: not at all)."""
        for name, c in conds.items():
            pubs = self.probes[name].pubs
            if name.startswith("single"):
                pubs["mach"].publish(Float64(data=float(c.mach)))
                pubs["dynamic_pressure"].publish(Float64(data=float(c.dynamic_pressure_pa)))
            pubs["leading_edge_temperature"].publish(Float64(data=float(c.t_leading_c)))
            pubs["trailing_edge_temperature"].publish(Float64(data=float(c.t_trailing_c)))
        if vehicle:
            self.mach.publish(Float64(data=float(conds["a"].mach)))
            self.q.publish(Float64(data=float(conds["a"].dynamic_pressure_pa)))

    def idle(self, name: str) -> bool:
        """Node ``name`` has no update pending and its probe has every output it published."""
        node, probe = self.nodes[name], self.probes[name]
        n = node.counts["margins_published"]
        return (
            node._policy.deferred_due is None
            and node._gate.is_open
            and len(probe.margins) == len(probe.qcr) == len(probe.freqs) == n
            and len(probe.natural) == n
        )

    def updated_on(self, conds: dict[str, FlightCondition]) -> bool:
        """Every node of ``conds`` has updated on its condition and is idle."""
        return all(
            self.nodes[n].last_report is not None
            and self.nodes[n].last_report.condition == c
            and self.idle(n)
            for n, c in conds.items()
        )

    def settle(self, conds: dict[str, FlightCondition], timeout: float = 30.0) -> None:
        """Publish ``conds`` until every node has updated on its condition and is idle.

        The inputs are best-effort: a set is published again until each node's last
        report is on it (a lost sample never lands later).
        """
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.publish(conds)
            if self.probes["a"].spin_until(lambda: self.updated_on(conds), 2.0):
                return
        raise AssertionError(f"the nodes did not update on {conds} within {timeout} s")

    def spin_until(self, pred: Callable[[], object], timeout: float, feed: Callable[[], None]):
        """Spin, calling ``feed`` every turn, until ``pred()``; returns it."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            feed()
            if pred():
                return pred()
            self.ex.spin_once(timeout_sec=0.01)
        return pred()

    def destroy(self) -> None:
        for probe in self.probes.values():
            probe.destroy()
        for name, node in self.nodes.items():
            if name.startswith("single"):
                node.destroy_node()
        self.group.destroy()


def _conditions(k: int) -> dict[str, FlightCondition]:
    """The ``k``-th set: the same flight condition for every node, b's panel cooler."""
    a = FlightCondition(
        mach=2.2 + 0.4 * k,
        dynamic_pressure_pa=30e3 + 7e3 * k,
        t_leading_c=120.0 + 15.0 * k,
        t_trailing_c=60.0 + 5.0 * k,
    )
    b = dataclasses.replace(a, t_leading_c=a.t_leading_c - COOLER_C, t_trailing_c=a.t_trailing_c)
    return {"a": a, "b": b, "single_a": a, "single_b": b}


def test_the_vehicle_inputs_reach_every_panel_as_separate_nodes_would(context, configs) -> None:
    """Four flight conditions: each group panel publishes what a single node of its own,
    fed the same inputs on its own four topics, publishes, and what its engine gives."""
    cfgs = dict(zip("ab", configs, strict=True))
    rig = Rig(context, cfgs, singles=True)
    try:
        subs = {s.topic_name for s in rig.group.inputs.subscriptions.values()}
        assert subs == {f"{VEHICLE}/mach", f"{VEHICLE}/dynamic_pressure"}
        for node in rig.group.panels:  # the panels subscribe to their temperatures only
            own = {s.topic_name for s in node.subscriptions}
            assert f"{node.get_namespace()}/mach" not in own
            assert f"{node.get_namespace()}/leading_edge_temperature" in own
        engines = {p: copy.deepcopy(monitor_of(cfgs[p].panel)) for p in "ab"}
        margins = set()
        for k in range(4):
            conds = _conditions(k)
            rig.settle(conds)
            for p in "ab":
                group, single = rig.probes[p], rig.probes[f"single_{p}"]
                ref = engines[p].update(conds[p])
                assert group.margins[-1][1] == pytest.approx(single.margins[-1][1], rel=1e-9)
                assert group.margins[-1][1] == pytest.approx(ref.margin, rel=1e-9)
                assert group.qcr[-1] == pytest.approx(ref.critical_dynamic_pressure_pa, rel=1e-9)
                for got, want in ((group.freqs, single.freqs), (group.natural, single.natural)):
                    assert list(got[-1].data) == pytest.approx(list(want[-1].data), rel=1e-9)
                assert list(group.natural[-1].data) == pytest.approx(
                    list(ref.natural_frequencies_hz), rel=1e-9
                )
                margins.add(round(ref.margin, 6))
        assert len(margins) == 8, "the conditions and panels must differ"
        # Each vehicle sample was taken once by the process and counted by every panel.
        for p in "ab":
            assert rig.nodes[p].counts["inputs_received"] >= 4 * 4
    finally:
        rig.destroy()


def _levels(rig: Rig, names: list[str], level: DiagnosticLevel, since: float) -> dict[str, str]:
    """Each node's newest /diagnostics message at ``level`` received after ``since``."""
    out = {}
    for name in names:
        fqn = rig.nodes[name].get_fully_qualified_name()
        found = [
            d
            for d in rig.probes["a"].diags
            if d.t >= since and d.level == level and d.name.startswith(fqn + ":")
        ]
        if found:
            out[name] = found[-1].message
    return out


def test_a_missing_invalid_or_stale_vehicle_input_is_handled_as_by_a_single_node(
    context, configs
) -> None:
    """Mach missing, then NaN, then silent: every group panel reports what a single node
    whose own Mach does the same reports (level and message), publishes no margin from
    it, and recovers with the next good set."""
    cfgs = {p: _fast_timeout(c) for p, c in zip("ab", configs, strict=True)}
    rig = Rig(context, cfgs, singles=True)
    names = ["a", "b", "single_a"]
    conds = _conditions(1)
    good = {n: conds[n] for n in names}

    def without_mach() -> None:  # the other three inputs keep coming
        for name in names:
            pubs = rig.probes[name].pubs
            c = good[name]
            if name.startswith("single"):
                pubs["dynamic_pressure"].publish(Float64(data=c.dynamic_pressure_pa))
            pubs["leading_edge_temperature"].publish(Float64(data=c.t_leading_c))
            pubs["trailing_edge_temperature"].publish(Float64(data=c.t_trailing_c))
        rig.q.publish(Float64(data=good["a"].dynamic_pressure_pa))

    def all_at(
        level: DiagnosticLevel, since: float, ok: Callable[[str], bool] = lambda m: True
    ) -> Callable[[], dict[str, str] | None]:
        """Every node's newest status at ``level`` since ``since``, once ``ok`` for each
        message (a status whose level did not change comes again within a period)."""

        def found() -> dict[str, str] | None:
            got = _levels(rig, names, level, since)
            done = len(got) == len(names) and all(ok(m) for m in got.values())
            return got if done else None

        return found

    try:
        # Missing: no Mach yet.
        t0 = time.monotonic()
        missing = "stale input: mach: no message yet"
        stale = rig.spin_until(
            all_at(DiagnosticLevel.STALE, t0, missing.__eq__), 20.0, without_mach
        )
        got = _levels(rig, names, DiagnosticLevel.STALE, t0)
        assert stale, f"no STALE status naming Mach alone from every node: {got}"
        assert set(stale.values()) == {missing}, stale
        assert all(rig.nodes[n].counts["margins_published"] == 0 for n in names)
        # A good set: OK everywhere.
        rig.settle(good)
        # Invalid: a NaN Mach on the vehicle topic (and on the single node's own).
        published = {n: rig.nodes[n].counts["margins_published"] for n in names}
        t1 = time.monotonic()

        def nan_mach() -> None:
            without_mach()
            rig.mach.publish(Float64(data=math.nan))
            rig.probes["single_a"].pubs["mach"].publish(Float64(data=math.nan))

        invalid = "invalid input: mach: "
        errors = rig.spin_until(
            all_at(DiagnosticLevel.ERROR, t1, lambda m: m.startswith(invalid)), 20.0, nan_mach
        )
        assert errors, "no ERROR status from every node"
        assert len(set(errors.values())) == 1, errors
        assert next(iter(errors.values())).startswith(invalid), errors
        assert "nan" in next(iter(errors.values()))
        assert {n: rig.nodes[n].counts["margins_published"] for n in names} == published
        # Recovery with the next good set.
        t2 = time.monotonic()
        rig.settle(good)
        assert rig.spin_until(all_at(DiagnosticLevel.OK, t2), 20.0, lambda: None)
        # Stale: Mach stops, the rest keeps coming.
        t3 = time.monotonic()
        silent = "stale input: mach: last message "
        stale = rig.spin_until(
            all_at(DiagnosticLevel.STALE, t3, lambda m: m.startswith(silent)), 20.0, without_mach
        )
        assert stale, "no STALE status naming Mach from every node"
        for message in stale.values():
            assert message.startswith(silent), stale
            assert message.endswith("(timeout 0.5 s)"), stale
            assert "dynamic_pressure" not in message and "temperature" not in message
    finally:
        rig.destroy()


def _close_panel_a(rig):  # noqa: ANN001, ANN202
    """Limit panel a to 1 Hz and feed both panels until a waits with its inputs closed.

    Returns a's node; its token is then well ahead (more than 0.3 s).
    """
    slow = rig.nodes["a"]
    res = slow.set_parameters(
        [
            Parameter("monitor.max_update_rate_hz", value=1.0),
            Parameter("monitor.input_timeout_s", value=30.0),
        ]
    )
    assert all(r.successful for r in res)
    rig.settle({p: _conditions(0)[p] for p in "ab"})

    def waiting() -> bool:  # a's inputs closed, its token well ahead
        due = slow._policy.deferred_due
        return not slow._gate.is_open and due is not None and due - time.monotonic() > 0.3

    k = 0

    def feed() -> None:
        nonlocal k
        k += 1
        rig.publish(
            {p: dataclasses.replace(_conditions(0)[p], dynamic_pressure_pa=31e3 + k) for p in "ab"}
        )

    assert rig.spin_until(waiting, 30.0, feed), "panel a's inputs did not close"
    return slow


def test_a_rate_limited_panel_takes_the_newest_vehicle_sample(context, configs) -> None:
    """Panel a limited to 1 Hz (its inputs close while it waits for a token), b at the
    default 200 Hz (open, so the vehicle subscriptions keep taking): the vehicle sample
    that comes while a waits is held for a and used at a's deferred update."""
    cfgs = dict(zip("ab", configs, strict=True))
    rig = Rig(context, cfgs, singles=False)
    try:
        slow, fast = _close_panel_a(rig), rig.nodes["b"]
        last = {p: dataclasses.replace(_conditions(1)[p], mach=2.5) for p in "ab"}
        rig.publish(last)
        q = last["a"].dynamic_pressure_pa
        # b takes the vehicle sample at once; a, closed, holds it.
        assert rig.probes["a"].spin_until(
            lambda: fast._policy.inputs["dynamic_pressure"].value == q, 10.0
        )
        assert not slow._gate.is_open
        assert slow._inputs._held["dynamic_pressure"] == (q, None)
        assert slow._policy.inputs["dynamic_pressure"].value != q
        # At its token a takes its temperatures from DDS and the held vehicle sample.
        assert rig.probes["a"].spin_until(lambda: rig.updated_on(last), 30.0), (
            "the panels did not update on the newest inputs"
        )
        assert not slow._inputs._held
        for p in "ab":
            ref = copy.deepcopy(monitor_of(cfgs[p].panel)).update(last[p])
            assert rig.probes[p].margins[-1][1] == pytest.approx(ref.margin, rel=1e-9)
    finally:
        rig.destroy()


def test_the_vehicle_inputs_close_when_every_panel_waits(context, configs) -> None:
    """Both panels limited to 1 Hz: once both wait for a token with their inputs closed,
    the vehicle subscriptions close too (the executor stops taking them); the sample that
    comes then waits in DDS, and the first panel to wake takes it for both."""
    cfgs = dict(zip("ab", configs, strict=True))
    rig = Rig(context, cfgs, singles=False)
    try:
        for node in rig.group.panels:
            res = node.set_parameters(
                [
                    Parameter("monitor.max_update_rate_hz", value=1.0),
                    Parameter("monitor.input_timeout_s", value=30.0),
                ]
            )
            assert all(r.successful for r in res)
        rig.settle({p: _conditions(0)[p] for p in "ab"})
        gate = rig.group.inputs.gate

        def waiting() -> bool:  # both closed, their tokens well ahead
            now = time.monotonic()
            return not gate.is_open and all(
                n._policy.deferred_due is not None and n._policy.deferred_due - now > 0.3
                for n in rig.group.panels
            )

        k = 0

        def feed() -> None:
            nonlocal k
            k += 1
            conds = _conditions(0)
            rig.publish(
                {p: dataclasses.replace(conds[p], dynamic_pressure_pa=31e3 + k) for p in "ab"}
            )

        assert rig.spin_until(waiting, 30.0, feed), "the vehicle inputs did not close"
        last = {p: dataclasses.replace(_conditions(1)[p], mach=2.5) for p in "ab"}
        q = last["a"].dynamic_pressure_pa
        rig.publish(last)
        # Until a panel wakes, nobody takes the vehicle sample: it waits in DDS.
        rig.probes["a"].spin_for(0.1)
        if not gate.is_open:
            for node in rig.group.panels:
                assert node._policy.inputs["dynamic_pressure"].value != q
                assert not node._inputs._held
        assert rig.probes["a"].spin_until(lambda: rig.updated_on(last), 30.0), (
            "the panels did not update on the newest inputs"
        )
    finally:
        rig.destroy()


def _all_waiting(context: Context, subs: list) -> bool:
    """Every subscription of ``subs`` has a sample waiting in DDS (a wait set, nothing taken)."""
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    with contextlib.ExitStack() as stack:
        for sub in subs:
            stack.enter_context(sub.handle)
        stack.enter_context(context.handle)
        ws = _rclpy.WaitSet(len(subs), 0, 0, 0, 0, 0, context.handle)
        ws.clear_entities()
        for sub in subs:
            ws.add_subscription(sub.handle)
        ws.wait(0)
        ready = ws.get_ready_entities("subscription")
    return all(sub.handle.pointer in ready for sub in subs)


def test_one_input_callback_takes_every_waiting_sample_of_the_group(context, configs) -> None:
    """A complete set for both panels waiting in DDS (the vehicle's two samples and each
    panel's two temperatures): the first input callback the executor runs takes all six
    and both panels update in it, on their engine's answer, one update each."""
    cfgs = dict(zip("ab", configs, strict=True))
    rig = Rig(context, cfgs, singles=False)
    try:
        rig.settle({p: _conditions(0)[p] for p in "ab"})
        subs = [*rig.group.inputs.subscriptions.values()]
        for node in rig.group.panels:
            subs += node._inputs.subscriptions.values()
        assert len(subs) == 6
        conds = {p: _conditions(1)[p] for p in "ab"}
        end = time.monotonic() + 20.0
        while True:  # nothing spins meanwhile; best effort: publish again until all came
            rig.publish(conds)
            again = min(time.monotonic() + 0.5, end)
            while not (ready := _all_waiting(context, subs)) and time.monotonic() < again:
                pass
            if ready:
                break
            assert time.monotonic() < end, "the samples did not all arrive"
        counts = {p: rig.nodes[p].counts for p in "ab"}
        before = {p: dict(c) for p, c in counts.items()}
        for _ in range(100):  # timers and the probes' callbacks may come first
            rig.ex.spin_once(timeout_sec=1.0)
            if any(c["inputs_received"] != before[p]["inputs_received"] for p, c in counts.items()):
                break  # the first callback that took an input
        for p, c in counts.items():  # it took the six samples, and both panels updated
            assert c["inputs_received"] == before[p]["inputs_received"] + 4, p
            assert c["updates"] == before[p]["updates"] + 1, p
        for p in "ab":
            assert rig.nodes[p].last_report.condition == conds[p]
            ref = copy.deepcopy(monitor_of(cfgs[p].panel)).update(conds[p])
            assert rig.nodes[p].last_report.margin == pytest.approx(ref.margin, rel=1e-9)
    finally:
        rig.destroy()


def test_a_closed_panel_updates_only_at_its_own_wake_up(context, configs) -> None:
    """Panel a limited to 1 Hz and waiting with its inputs closed, its token there before
    its wake-up has fired (a late timer): another input's collect leaves it alone (no
    update from stale samples, its inputs still closed and its wake-up still armed), and
    its wake-up then takes the newest samples and updates."""
    cfgs = dict(zip("ab", configs, strict=True))
    rig = Rig(context, cfgs, singles=False)
    try:
        slow = _close_panel_a(rig)
        policy = slow._policy
        policy._tokens = RATE_BURST  # its token is there; its wake-up has not fired yet
        before, due = slow.counts["updates"], policy.deferred_due
        rig.group.inputs.collect()  # what the callback of any input of the group runs
        assert slow.counts["updates"] == before
        assert not slow._gate.is_open and policy.deferred_due == due
        last = {p: dataclasses.replace(_conditions(1)[p], mach=2.5) for p in "ab"}
        rig.publish(last)
        assert rig.probes["a"].spin_until(lambda: rig.updated_on(last), 30.0), (
            "the panels did not update on the newest inputs"
        )
    finally:
        rig.destroy()


def test_an_invalid_vehicle_topic_is_a_configuration_error(context, configs) -> None:
    plan = PanelPlan(CONFIG, configs[0], f"{VEHICLE}/a")
    with pytest.raises(ConfigError, match=r"--mach-topic 'air data/mach': not a valid ROS topic"):
        PanelGroup([plan], context=context, vehicle_topics={"mach": "air data/mach"})


def test_vehicle_topics_can_be_renamed(context, configs) -> None:
    plan = PanelPlan(CONFIG, configs[0], f"{VEHICLE}/a")
    group = PanelGroup(
        [plan],
        context=context,
        monitors=[monitor_of(configs[0].panel)],
        namespace=VEHICLE,
        vehicle_topics={"mach": "air_data/mach", "dynamic_pressure": "/air_data/qbar"},
    )
    try:
        assert group.inputs.topic_names() == {
            "mach": f"{VEHICLE}/air_data/mach",
            "dynamic_pressure": "/air_data/qbar",
        }
        assert group.vehicle.get_fully_qualified_name() == f"{VEHICLE}/flutter_vehicle"
    finally:
        group.destroy()


def test_vehicle_topic_options_need_several_panels(capsys) -> None:
    """``--mach-topic`` with one ``--config`` is refused before ROS starts (exit code 2)."""
    assert node_main(["--config", str(CONFIG), "--mach-topic", "/air/mach"]) == 2
    err = capsys.readouterr().err
    assert "--mach-topic: for a process of several panels" in err
    assert "-r mach:=TOPIC" in err


def test_the_managed_node_refuses_shared_inputs(context, configs) -> None:
    from flutter_monitor.ros.managed_node import ManagedFlutterMonitorNode

    group = PanelGroup([], context=context)
    try:
        with pytest.raises(ValueError, match="shared_inputs: the managed node"):
            ManagedFlutterMonitorNode(configs[0], context=context, shared_inputs=group.inputs)
    finally:
        group.destroy()
