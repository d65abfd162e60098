"""ROS 2 node ``flutter_monitor``: a thin layer over :class:`~.monitor.FlutterMonitor`.

Topics (relative names, so a namespace or remapping places one node per panel):

* inputs (best-effort, depth 1, so reliable and best-effort publishers both match):
  ``mach`` [-], ``dynamic_pressure`` [Pa], ``leading_edge_temperature`` and
  ``trailing_edge_temperature`` [°C] (``std_msgs/Float64`` or, for the temperatures,
  ``sensor_msgs/Temperature``, chosen by ``monitor.<input>_type``);
* outputs (reliable): ``flutter/margin`` (q_cr/q - 1), ``flutter/critical_dynamic_pressure``
  [Pa], ``flutter/frequencies`` and ``flutter/natural_frequencies`` [Hz], with an
  ``uncertainty`` section also ``flutter/margin_lower_bound`` and
  ``flutter/critical_dynamic_pressure_lower_bound`` [Pa] (:mod:`.robust`), and ``/diagnostics``
  (every ``monitor.diagnostics_period_s`` and at once on a change of level), which stays
  global under a namespace: one ``DiagnosticStatus`` named ``"<fully qualified node name>:
  flutter margin"`` whose ``hardware_id`` is ``monitor.panel_id`` (default: the node's name).

Update policy (:class:`~.update_policy.UpdatePolicy`, shared with the bag tool;
``period = 1 / monitor.max_update_rate_hz``): the node updates on the
arrival that completes a new set (every input received since the last update), so inputs
published together cost one update, computed at once. An incomplete set waits at most one
period for the rest (inputs at different rates), then updates with the newest values. The
rate limit is a token bucket (one update per period on average, bursts of at most
``RATE_BURST``): with no token left, a one-shot timer defers the update to when one is
there. Until then the node stops listening to its inputs (their callback group is
closed, so the executor neither wakes for nor takes them; DDS keeps only the newest
sample of each, so no queue can build), and when the token is due it takes the newest
sample of each input and updates with it. Under a flood the node thus samples the inputs
at the rate limit instead of waking for every message (so the ``inputs_received`` count in
``/diagnostics`` counts samples taken, not messages sent, and a single bad sample that a
good one overwrites before the next sampling is neither used nor reported). The inputs
are closed for at most ``GATE_MAX_TIMEOUT_FRACTION`` of ``monitor.input_timeout_s``, and
all timers run on steady time. No update runs unless all four
inputs are present, valid and younger than ``monitor.input_timeout_s``; no non-finite
number is ever published.

Parameters: every model key is declared read-only as ``section.key``, each with a typed
value (an automatic optional temperature as NaN, see :mod:`.node_params`), so
``ros2 param dump`` shows them all and its output loads back with ``--params-file``; the
``monitor.*`` thresholds, timeout and rates can change at run time and invalid values are
refused with the reason.
"""

from __future__ import annotations

import argparse
import array
import dataclasses
import gc
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import CallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.exceptions import (
    InvalidHandle,
    InvalidParameterTypeException,
    InvalidParameterValueException,
)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64, Float64MultiArray

from msg_adapters import (
    AdapterError,
    DiagnosticLevel,
    diagnostic_array,
    diagnostic_status,
    float64_message,
    frequencies_message,
    input_message_class,
    input_to_value,
    report_values,
)

from ..core.config import (
    ConfigError,
    MonitorConfig,
    NodeConfig,
    PanelConfig,
    config_from_parameters,
    load_config,
)
from ..core.monitor import FlutterMonitor, MonitorReport, Status
from ..entry import startup_phase
from .health import assess
from .parameters import RUNTIME_PARAMETERS, coerce_override, parameter_specs
from .update_policy import INPUTS, UpdatePolicy, outputs_publishable

__all__ = [
    "DIAGNOSTIC_SUFFIX",
    "INPUTS",
    "INPUT_QOS",
    "OUTPUT_QOS",
    "FlutterMonitorNode",
    "default_config_path",
    "diagnostic_level",
    "diagnostic_values",
    "limit_blas_threads",
    "main",
    "one_line",
    "run_nodes",
]

#: Inputs: best effort takes both reliable and best-effort publishers; depth 1 keeps
#: only the newest sample, so bursts coalesce in DDS and never queue.
INPUT_QOS = QoSProfile(
    reliability=ReliabilityPolicy.BEST_EFFORT,
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    durability=DurabilityPolicy.VOLATILE,
)
#: Outputs: reliable, so ``ros2 topic echo`` shows them with no flags.
OUTPUT_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    durability=DurabilityPolicy.VOLATILE,
)

#: Suffix of the ``DiagnosticStatus`` name, which aggregator analyzers match on.
DIAGNOSTIC_SUFFIX = "flutter margin"


def diagnostic_level(
    errors: Sequence[str],
    stale: Sequence[str],
    report: MonitorReport | None,
    ncfg: NodeConfig,
    panel: PanelConfig,
) -> tuple[DiagnosticLevel, str]:
    """The node's ``/diagnostics`` level and message (shared with the bag tool): the
    inputs' ``errors`` and ``stale`` descriptions and the last ``report``, judged with the
    WARN threshold of ``ncfg`` on the margin, or on its lower bound when ``panel``'s
    ``uncertainty`` section asks for it (:func:`~.health.assess`)."""
    unc = panel.uncertainty
    level, message = assess(
        errors,
        stale,
        report,
        ncfg.margin_warn_threshold,
        unc.enabled and unc.warn_on_lower_bound,
    )
    return DiagnosticLevel(int(level)), message


def diagnostic_values(
    report: MonitorReport | None,
    inputs: Mapping[str, Any],
    ncfg: NodeConfig,
    counts: Mapping[str, int],
    now: float,
) -> dict[str, Any]:
    """The key-values of the node's ``/diagnostics`` status (shared with the bag tool):
    the last ``report``'s values, each input's value and age at ``now`` [s] (``inputs``:
    name -> object with ``value``, ``error`` and ``stamp`` [s]), the run-time settings
    ``ncfg`` and the ``counts``."""
    values: dict[str, Any] = {}
    if report is not None:
        values.update(report_values(report))
    for name, inp in inputs.items():
        age = now - inp.stamp
        values[f"input.{name}"] = inp.value if inp.error is None else f"invalid: {inp.error}"
        values[f"input.{name}.age_s"] = round(age, 6) if math.isfinite(age) else "never"
    values["margin_warn_threshold"] = ncfg.margin_warn_threshold
    values["max_update_rate_hz"] = ncfg.max_update_rate_hz
    values["input_timeout_s"] = ncfg.input_timeout_s
    values.update(counts)
    return values


def default_config_path() -> Path:
    """The installed ``share/flutter_monitor/config/flutter_monitor.yaml``, else the repo's."""
    try:
        from ament_index_python.packages import get_package_share_directory

        p = Path(get_package_share_directory("flutter_monitor")) / "config" / "flutter_monitor.yaml"
        if p.is_file():
            return p
    except Exception:  # noqa: BLE001 - not installed with colcon: fall back to the repo
        pass
    return Path(__file__).resolve().parents[2] / "config" / "flutter_monitor.yaml"


# --------------------------------------------------------------------------- inputs
class _InputGate(CallbackGroup):
    """Callback group of the input subscriptions, which the node closes while rate-limited.

    A closed group keeps its subscriptions out of the executor's wait set: no wake-up and
    no take per message. Otherwise it is the node's default (mutually exclusive) group,
    ``shared``: the inputs never run concurrently with the timers and the parameter
    callbacks, whatever the executor. Opened and closed only from those callbacks.
    """

    def __init__(self, shared: CallbackGroup, policy: UpdatePolicy) -> None:
        super().__init__()
        self._shared = shared
        self._policy = policy

    @property
    def is_open(self) -> bool:
        """Open unless the update policy closed the inputs (see :class:`UpdatePolicy`)."""
        return self._policy.gate_open

    def add_entity(self, entity: Any) -> None:
        super().add_entity(entity)
        self._shared.add_entity(entity)

    def can_execute(self, entity: Any) -> bool:
        return self.is_open and self._shared.can_execute(entity)

    def beginning_execution(self, entity: Any) -> bool:
        return self._shared.beginning_execution(entity)

    def ending_execution(self, entity: Any) -> None:
        self._shared.ending_execution(entity)


class FlutterMonitorNode(Node):
    """The ``flutter_monitor`` node.

    Parameters
    ----------
    config : the loaded configuration; it provides the parameter defaults, which
        ``--params-file`` / ``-p`` overrides may replace. ``None`` loads
        :func:`default_config_path`.
    monitor : an already-built engine for ``config.panel`` (tests); else built here.
    context : the rclpy context (tests use a private one).
    node_name, namespace, **node_kwargs : passed to :class:`rclpy.node.Node`.

    Raises :class:`~flutter_monitor.core.config.ConfigError` for an invalid configuration.
    """

    def __init__(
        self,
        config: MonitorConfig | None = None,
        *,
        monitor: FlutterMonitor | None = None,
        context: Context | None = None,
        node_name: str = "flutter_monitor",
        namespace: str | None = None,
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, context=context, namespace=namespace, **node_kwargs)
        try:
            self._setup(config, monitor)
        except BaseException:
            self.destroy_node()
            raise

    # ------------------------------------------------------------------ set-up
    def _setup(self, config: MonitorConfig | None, monitor: FlutterMonitor | None) -> None:
        if config is None:
            config = load_config(default_config_path(), node_name=self.get_name())
        if not config.node.panel_id:  # default panel_id: the node's name
            node_cfg = dataclasses.replace(config.node, panel_id=self.get_name())
            config = dataclasses.replace(config, node=node_cfg)
        self._specs = {s.name: s for s in parameter_specs(config)}
        cfg = self._declare_and_read(config)
        self.config = cfg
        self._ncfg: NodeConfig = cfg.node
        log = self.get_logger()

        if monitor is None:
            monitor = FlutterMonitor.from_config(cfg.panel, solver=cfg.node.solver)
            log.info(
                f"precomputed FE matrices and reduced basis in {monitor.precompute_time_s:.3f} s"
                if monitor.solver == "reduced"
                else f"precomputed FE matrices in {monitor.precompute_time_s:.3f} s (solver "
                "'full': the full-order model at every update)"
            )
        else:
            if monitor.config != cfg.panel:
                raise ConfigError("monitor: the prebuilt monitor was built for another panel")
            if monitor.solver != cfg.node.solver:
                raise ConfigError(
                    f"monitor.solver: {cfg.node.solver!r}, but the prebuilt monitor's solver "
                    f"is {monitor.solver!r}"
                )
            log.info(f"prebuilt monitor (its precompute took {monitor.precompute_time_s:.3f} s)")
        self.monitor = monitor
        self._wire()

    def _wire(self) -> None:
        """Create the run-time state, publishers, timers, parameter callbacks and inputs.

        The last step of :meth:`_setup`; the managed node (:mod:`.managed_node`) defers it
        to its activation.
        """
        cfg = self.config
        log = self.get_logger()

        # The update policy (sync window, token bucket, gate) on steady time; its wake-up
        # is the one-shot timer self._deferred, created below.
        self._policy = UpdatePolicy(
            {name: getattr(cfg.node, f"{name}_type") for name in INPUTS},
            settings=lambda: self._ncfg,
            clock=time.monotonic,
            arm=self._arm_deferred,
            cancel=lambda: self._deferred.cancel(),
        )
        self._inputs = self._policy.inputs
        self.counts = self._policy.counts
        self.last_report: MonitorReport | None = None
        self._published_level: DiagnosticLevel | None = None

        # No QoS event handlers on the outputs: a subscriber with an incompatible QoS or
        # type is told so on its own side, and each handler is one more entity that the
        # executor rebuilds into its wait set on every wake-up (a third of the per-wake
        # cost with the rclpy defaults, which matters under an input flood).
        def pub(msg_type: type, topic: str) -> Any:
            return self.create_publisher(
                msg_type,
                topic,
                OUTPUT_QOS,
                event_callbacks=PublisherEventCallbacks(use_default_callbacks=False),
            )

        self._pub_margin = pub(Float64, "flutter/margin")
        self._pub_qcr = pub(Float64, "flutter/critical_dynamic_pressure")
        self._pub_freq = pub(Float64MultiArray, "flutter/frequencies")
        self._pub_nat = pub(Float64MultiArray, "flutter/natural_frequencies")
        self._pub_diag = pub(DiagnosticArray, "/diagnostics")
        # The robust margin's outputs exist only with an ``uncertainty`` section.
        self._pub_robust = (
            (
                pub(Float64, "flutter/margin_lower_bound"),
                pub(Float64, "flutter/critical_dynamic_pressure_lower_bound"),
            )
            if cfg.panel.uncertainty.enabled
            else None
        )

        # All the node's timing is steady time (time.monotonic()): with use_sim_time and a
        # paused /clock, or a stepped system clock, the deferred update must still come.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        timer = self.create_timer
        self._deferred = timer(1.0, self._on_deferred, autostart=False, clock=steady)
        self._diag_timer = timer(self._ncfg.diagnostics_period_s, self._on_diag_timer, clock=steady)
        self._watchdog = timer(self._watchdog_period(), self._refresh_level, clock=steady)

        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)

        self._gate = _InputGate(self.default_callback_group, self._policy)
        self._subs = {}
        for name, inp in self._inputs.items():
            cls = input_message_class(inp.type_name)
            self._subs[name] = self.create_subscription(
                cls,
                name,
                lambda msg, n=name: self._on_input(n, msg),
                INPUT_QOS,
                callback_group=self._gate,
            )
        log.info(
            f"subscribed to {', '.join(INPUTS)}; rate limit {self._ncfg.max_update_rate_hz:g} Hz, "
            f"input timeout {self._ncfg.input_timeout_s:g} s"
        )

    def _declare_and_read(self, config: MonitorConfig) -> MonitorConfig:
        overrides = getattr(self, "_parameter_overrides", None)
        if isinstance(overrides, dict):
            for name, p in list(overrides.items()):
                spec = self._specs.get(name)
                if spec is not None:
                    fixed = coerce_override(p, spec.type_)
                    if fixed is not None:
                        overrides[name] = fixed
        for spec in self._specs.values():
            try:
                self.declare_parameter(spec.name, spec.value, spec.descriptor)
            except InvalidParameterTypeException as exc:
                raise ConfigError(
                    f"{spec.name}: wrong type ({exc}); allowed: "
                    f"{Parameter.Type(spec.type_).name.lower()}"
                ) from None
            except InvalidParameterValueException as exc:
                raise ConfigError(f"{spec.name}: {exc}") from None
        flat: dict[str, Any] = {}
        for name in self._specs:
            value = self.get_parameter(name).value
            if isinstance(value, array.array):
                value = list(value)
            flat[name] = value
        return config_from_parameters(flat)

    def _watchdog_period(self) -> float:
        return min(max(self._ncfg.input_timeout_s / 5.0, 0.01), 0.25)

    # ------------------------------------------------------------------ parameters
    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        updates: dict[str, Any] = {}
        for p in params:
            section, _, key = p.name.partition(".")
            if p.name in self._specs:
                if not (section == "monitor" and key in RUNTIME_PARAMETERS):
                    return SetParametersResult(
                        successful=False,
                        reason=f"{p.name}: read-only model parameter; restart to change it",
                    )
                updates[key] = p.value
        if not updates:
            return SetParametersResult(successful=True)
        try:
            dataclasses.replace(self._ncfg, **updates)
        except (ConfigError, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _after_set_parameters(self, params: list[Parameter]) -> None:
        updates = {
            p.name.partition(".")[2]: p.value
            for p in params
            if p.name.startswith("monitor.") and p.name.partition(".")[2] in RUNTIME_PARAMETERS
        }
        if not updates:
            return
        old = self._ncfg
        self._ncfg = dataclasses.replace(old, **updates)
        if self._ncfg.diagnostics_period_s != old.diagnostics_period_s:
            self._diag_timer.timer_period_ns = int(self._ncfg.diagnostics_period_s * 1e9)
            self._diag_timer.reset()
        if self._ncfg.input_timeout_s != old.input_timeout_s:
            self._watchdog.timer_period_ns = int(self._watchdog_period() * 1e9)
            self._watchdog.reset()
        self.get_logger().info(
            "run-time parameters: " + ", ".join(f"monitor.{k}={v!r}" for k, v in updates.items())
        )
        if not self._gate.is_open:  # a closing decided under the old rate or timeout
            self._reopen_inputs()
            self._try_update()
        self._refresh_level()

    # ------------------------------------------------------------------ update policy
    def _on_input(self, name: str, msg: Any) -> None:
        self._store(name, msg)
        self._try_update()

    def _store(self, name: str, msg: Any) -> None:
        """Record one received input message (valid or not)."""
        inp = self._inputs[name]
        try:
            self._policy.store(name, input_to_value(msg, inp.type_name))
        except AdapterError as exc:
            self._policy.store(name, None, str(exc))
            self._refresh_level()

    def _take_newest(self) -> None:
        """Take the sample waiting in each input's DDS history (depth 1), if any."""
        for name, sub in self._subs.items():
            try:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
            except InvalidHandle:  # destroyed: the node is shutting down
                return
            if taken is not None:
                self._store(name, taken[0])

    def _reopen_inputs(self) -> None:
        """Open the inputs (if closed) and take the newest sample of each."""
        if self._policy.reopen():
            self._take_newest()

    def _on_deferred(self) -> None:
        if self._policy.wake_up():
            self._take_newest()
        self._try_update()

    def _arm_deferred(self, due: float, now: float) -> None:
        """Fire :meth:`_on_deferred` once at ``due`` (monotonic) [s]."""
        self._deferred.timer_period_ns = max(int((due - now) * 1e9), 1)
        self._deferred.reset()

    def _try_update(self) -> None:
        """Update now if a complete new input set (or the sync window) and the rate allow."""
        now = self._policy.try_update()
        if now is not None:
            self._update(now)

    def _input_problems(self, now: float) -> tuple[list[str], list[str]]:
        """(errors, stale-or-missing) descriptions of the inputs at ``now``."""
        return self._policy.input_problems(now)

    def _update(self, now: float) -> None:
        cond = self._policy.condition(now)
        if cond is None:
            self._refresh_level()
            return
        try:
            report = self.monitor.update(cond)
        except Exception as exc:  # noqa: BLE001 - the engine must never stop the node
            self.get_logger().error(f"monitor update failed on {cond}: {exc!r}")
            report = MonitorReport(Status.ERROR, (f"internal engine error: {exc!r}",), cond)
        self.counts["updates"] += 1
        self.last_report = report
        self._publish_report(report)
        self._refresh_level()

    def _publish_report(self, r: MonitorReport) -> None:
        if not outputs_publishable(r):
            self.counts["outputs_withheld"] += 1
            return
        try:
            margin = float64_message(r.margin)
        except AdapterError:
            margin = None
            self.counts["outputs_withheld"] += 1
        if margin is not None:
            self._pub_margin.publish(margin)
            self.counts["margins_published"] += 1
        for pub, make, value in (
            (self._pub_qcr, float64_message, r.critical_dynamic_pressure_pa),
            (self._pub_freq, frequencies_message, r.frequencies_hz),
            (self._pub_nat, frequencies_message, r.natural_frequencies_hz),
        ):
            try:
                pub.publish(make(value))
            except AdapterError:
                self.counts["outputs_withheld"] += 1
        if self._pub_robust is not None:
            # A bound the engine cannot vouch for is NaN: withheld (the report says why).
            for pub, value in zip(
                self._pub_robust,
                (r.margin_lower_bound, r.critical_dynamic_pressure_lower_bound_pa),
                strict=True,
            ):
                try:
                    pub.publish(float64_message(value))
                except AdapterError:
                    self.counts["outputs_withheld"] += 1

    # ------------------------------------------------------------------ diagnostics
    def diagnostic_level(self, now: float | None = None) -> tuple[DiagnosticLevel, str]:
        """The current level and its one-line message."""
        now = time.monotonic() if now is None else now
        errors, stale = self._input_problems(now)
        return diagnostic_level(errors, stale, self.last_report, self._ncfg, self.config.panel)

    def _diagnostic_values(self, now: float) -> dict[str, Any]:
        return diagnostic_values(self.last_report, self._inputs, self._ncfg, self.counts, now)

    def publish_diagnostics(self) -> DiagnosticLevel:
        """Publish ``/diagnostics`` now; returns the level published."""
        now = time.monotonic()
        level, message = self.diagnostic_level(now)
        status = diagnostic_status(
            level,
            name=self.diagnostic_name,
            message=message,
            values=self._diagnostic_values(now),
            hardware_id=self.config.node.panel_id,
        )
        self._pub_diag.publish(diagnostic_array([status], self.get_clock().now().to_msg()))
        if level != self._published_level:
            log = self.get_logger()
            text = f"diagnostics level {level.name}: {message}"
            if level in (DiagnosticLevel.OK,):
                log.info(text)
            else:
                log.warning(text)
        self._published_level = level
        return level

    @property
    def diagnostic_name(self) -> str:
        """Name of the node's ``DiagnosticStatus``: ``"<fully qualified node name>: "`` +
        :data:`DIAGNOSTIC_SUFFIX`, e.g. ``"/panel_7/flutter_monitor: flutter margin"``."""
        return f"{self.get_fully_qualified_name()}: {DIAGNOSTIC_SUFFIX}"

    def _on_diag_timer(self) -> None:
        self.publish_diagnostics()

    def _refresh_level(self) -> None:
        level, _ = self.diagnostic_level()
        if level != self._published_level:
            self.publish_diagnostics()


# --------------------------------------------------------------------------- main
def limit_blas_threads(n: int = 1) -> int:
    """Limit every loaded OpenBLAS to ``n`` threads; returns how many libraries were set.

    The online problems are tiny (tens of modes): BLAS threads only add wake-up jitter
    and, on a loaded 2-core machine, spin against the executor. Process-wide; done by
    :func:`main` (not by the node class). Uses ``/proc/self/maps`` (Linux) and ctypes.
    """
    import ctypes

    done = 0
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted({ln.split()[-1] for ln in fh if "openblas" in ln.lower()})
    except OSError:
        return 0
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for sym in (
            "scipy_openblas_set_num_threads64_",
            "scipy_openblas_set_num_threads",
            "openblas_set_num_threads64_",
            "openblas_set_num_threads",
        ):
            fn = getattr(lib, sym, None)
            if fn is not None:
                fn(ctypes.c_int(n))
                done += 1
                break
    return done


def _ros_option(ros_args: list[str], names: tuple[str, ...]) -> list[str]:
    """Values following any of ``names`` in the ROS arguments."""
    out = []
    for i, tok in enumerate(ros_args[:-1]):
        if tok in names:
            out.append(ros_args[i + 1])
    return out


def _split_ros_args(args: list[str]) -> tuple[list[str], list[str]]:
    """(user args, ROS args) — ROS args lie between ``--ros-args`` and ``--``."""
    user: list[str] = []
    ros: list[str] = []
    inside = False
    for tok in args:
        if tok == "--ros-args":
            inside = True
        elif inside and tok == "--":
            inside = False
        elif inside:
            ros.append(tok)
        else:
            user.append(tok)
    return user, ros


def _node_name_from_remaps(ros_args: list[str]) -> str:
    name = "flutter_monitor"
    for rule in _ros_option(ros_args, ("-r", "--remap")):
        if rule.startswith("__node:=") or rule.startswith("__name:="):
            name = rule.split(":=", 1)[1]
    return name


def _namespace_from_remaps(ros_args: list[str]) -> str:
    ns = ""
    for rule in _ros_option(ros_args, ("-r", "--remap")):
        if rule.startswith("__ns:="):
            ns = rule.split(":=", 1)[1]
    return ns


def main(argv: list[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; returns the exit code (0 clean, 2 bad config).

    ``argv`` excludes the program name; ROS arguments follow ``--ros-args``
    (e.g. ``--ros-args --params-file config/flutter_monitor.yaml``). ``--config PATH``
    is a shortcut for the same file; several ``--config`` run one node per panel
    (:func:`flutter_monitor.ros.node_group.run_panels`). ``--ros-args -p managed:=true`` runs
    the lifecycle node instead (:mod:`.managed_node`).
    """
    try:
        return _main(sys.argv[1:] if argv is None else list(argv))
    except KeyboardInterrupt:  # SIGINT before rclpy took over the signals
        return 0


def _main(args: list[str]) -> int:
    startup_phase("imported")
    user, ros = _split_ros_args(args)
    parser = argparse.ArgumentParser(
        prog="flutter_monitor_node", description="On-line panel flutter margin monitor (ROS 2)."
    )
    parser.add_argument(
        "--config",
        type=Path,
        action="append",
        help="ROS-parameters YAML file (the model); repeated, one node per panel in this "
        "process, each in its own namespace (see flutter_monitor.ros.node_group)",
    )
    opts = parser.parse_args(user)
    if opts.config and len(opts.config) > 1:
        from .node_group import run_panels

        return run_panels(opts.config, ros)
    node_name = _node_name_from_remaps(ros)
    params_files = _ros_option(ros, ("--params-file",))
    config_file = opts.config[0] if opts.config else None
    path = config_file or (Path(params_files[-1]) if params_files else default_config_path())
    from .managed_node import node_class_for  # -p managed:=true; imports this module

    try:
        config = load_config(path, node_name=node_name, namespace=_namespace_from_remaps(ros))
        node_class = node_class_for(ros)
    except ConfigError as exc:
        print(f"flutter_monitor_node: configuration error: {one_line(exc)}", file=sys.stderr)
        return 2
    startup_phase("configured")

    def make_node() -> list[Node]:
        if node_class is FlutterMonitorNode:
            startup_phase("precomputing")
        return [node_class(config)]

    return run_nodes("flutter_monitor_node", ros, make_node)


def run_nodes(prog: str, ros: list[str], make_nodes: Callable[[], list[Node]]) -> int:
    """Start ROS with the ROS arguments ``ros``, build the nodes and spin them on one
    single-threaded executor until SIGINT/SIGTERM.

    Returns the exit code: 0 clean (a stop request at any moment included), 2 for a
    ROS-argument or configuration error, 1 for any other error; messages go to stderr
    prefixed with ``prog``.
    """
    import scipy.linalg  # noqa: F401 - load scipy's OpenBLAS so that it is limited too

    limit_blas_threads(1)
    try:
        rclpy.init(args=[prog] + (["--ros-args", *ros] if ros else []))
    except Exception as exc:  # noqa: BLE001 - rcl argument/params-file errors
        print(f"{prog}: cannot start ROS: {_first_line(exc)}", file=sys.stderr)
        return 2
    nodes: list[Node] = []
    code = 0
    try:
        nodes = make_nodes()
        # The models and bases are long-lived: keep them out of the collector's scans.
        gc.collect()
        gc.freeze()
        executor = SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:
        print(f"{prog}: configuration error: {one_line(exc)}", file=sys.stderr)
        code = 2
    except Exception as exc:  # noqa: BLE001
        if rclpy.ok():
            print(f"{prog}: error: {_first_line(exc)}", file=sys.stderr)
            code = 1
        # else: a signal shut the context down during start-up: a clean exit
    finally:
        for node in nodes:
            node.destroy_node()
        try:
            rclpy.try_shutdown()
        except _rclpy.RCLError:
            # A stop signal's own shutdown of the context raced with this one: it is
            # down either way.
            if rclpy.ok():
                raise
    return code


def one_line(exc: BaseException | str) -> str:
    """The message on a single line (whitespace runs, newlines included, become one space)."""
    return " ".join(str(exc).split())


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


if __name__ == "__main__":
    sys.exit(main())
