"""The panel process of ``bench/panels_per_process.py``: panels on one executor (JSON lines).

Run by ``panels_per_process.py`` as ``python bench/panel_process.py --layout group|separate``:
the panels of ``flutter-monitor node --config A --config B ...`` (a
:class:`~flutter_monitor.ros.node_group.PanelGroup`, layout ``group``) or one single node
per panel (``separate``), all on the default panel (one precompute, then a deep copy of
the engine per extra panel). Commands on stdin, one JSON line per answer on stdout:
``add N`` (grow to ``N`` panels), ``stats`` (RSS, CPU times, the engines' share, the
panels' counts), ``profile on|off PATH`` (cProfile of the executor's thread), ``quit``.
"""

from __future__ import annotations

import argparse
import copy
import gc
import json
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "flutter_monitor.yaml"
#: The vehicle's namespace: its inputs ``/bench/mach``, ..., panel ``i`` in ``/bench/p<i>``.
VEHICLE = "/bench"
LAYOUTS = ("group", "separate")


def _rss_kib() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return -1


def _runqueue_wait_s() -> float:
    """Time this thread has waited for a CPU while runnable [s] (``schedstat``; -1: n/a)."""
    try:
        tid = threading.get_native_id()
        fields = Path(f"/proc/self/task/{tid}/schedstat").read_text().split()
    except OSError:
        return -1.0
    return int(fields[1]) * 1e-9


def _malloc_trim() -> None:
    """Give the heap's free pages back to the OS (glibc), so that RSS tracks live memory:
    else the precompute's freed temporaries absorb the first panels unseen."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


class EngineClock:
    """Thread CPU time spent in the engines' ``update`` (wrapped per monitor)."""

    def __init__(self) -> None:
        self.cpu_s = 0.0
        self.updates = 0

    def wrap(self, monitor: Any) -> Any:
        """Time ``monitor.update`` from now on; returns ``monitor``.

        A deep copy of a wrapped monitor carries the wrapper (a function is copied by
        reference), which would call the original's engine: it is dropped first, so that
        each panel's updates run on its own engine and are counted once.
        """
        monitor.__dict__.pop("update", None)
        inner = monitor.update  # the class's method, bound to this monitor

        def update(condition: Any, field: Any = None) -> Any:
            t0 = time.thread_time()
            try:
                return inner(condition, field)
            finally:
                self.cpu_s += time.thread_time() - t0
                self.updates += 1

        monitor.update = update
        return monitor


def child(layout: str) -> int:
    """Run panels; stdin ``add N`` grows the group to ``N`` panels, ``stats`` reports the
    resident set and CPU times, ``profile on|off PATH`` profiles, ``quit`` ends.

    ``layout``: ``group`` (a :class:`PanelGroup`) or ``separate`` (one single node per
    panel, each with its own four inputs, as before the vehicle inputs).
    """
    sys.path.insert(0, str(REPO))
    import cProfile

    import rclpy
    import scipy.linalg  # noqa: F401 - load scipy's OpenBLAS so that it is limited too
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from flutter_monitor.core.online.monitor import FlutterMonitor
    from flutter_monitor.ros.node import FlutterMonitorNode
    from flutter_monitor.ros.node_config import load_node_config
    from flutter_monitor.ros.node_group import PanelGroup, PanelPlan
    from flutter_monitor.ros.process import limit_blas_threads

    limit_blas_threads(1)
    mode = os.environ.get("RMW_FASTRTPS_PUBLICATION_MODE", "the RMW's default")
    config = load_node_config(CONFIG)
    base = FlutterMonitor.from_config(config.panel)
    rclpy.init()
    executor = SingleThreadedExecutor()
    group = PanelGroup([], namespace=VEHICLE)
    executor.add_node(group.vehicle)
    separate: list[Any] = []  # layout "separate": the single nodes
    panels = group.panels if layout == "group" else separate
    engines = EngineClock()
    profiler: list[Any] = []

    def emit(**kw: Any) -> None:
        sys.stdout.write(json.dumps(kw) + "\n")
        sys.stdout.flush()

    def add_panels(n: int) -> None:
        while len(panels) < n:
            k = len(panels)
            monitor = engines.wrap(base if k == 0 else copy.deepcopy(base))
            ns = f"{VEHICLE}/p{k}"
            if layout == "group":
                node = group.add_panel(PanelPlan(CONFIG, config, ns), monitor)
            else:
                node = FlutterMonitorNode(config, monitor=monitor, namespace=ns)
                separate.append(node)
            executor.add_node(node)
        gc.collect()
        gc.freeze()  # as run_nodes does: the models are long-lived
        emit(event="ready", panels=len(panels))

    stats_cpu_s = [0.0]  # CPU time of the collections below, not the panels' [s]

    def stats() -> None:
        c0 = time.thread_time()
        gc.collect()
        _malloc_trim()
        stats_cpu_s[0] += time.thread_time() - c0
        t = os.times()
        emit(
            event="stats",
            panels=len(panels),
            rss_kib=_rss_kib(),
            cpu_s=t.user + t.system,
            sys_cpu_s=t.system,
            executor_cpu_s=time.thread_time(),  # this task runs on the executor's thread
            executor_wait_s=_runqueue_wait_s(),
            stats_cpu_s=stats_cpu_s[0],  # the executor's thread, inside cpu_s
            engine_cpu_s=engines.cpu_s,
            engine_updates=engines.updates,
            counts={
                k: sum(node.counts[k] for node in panels)
                for k in ("inputs_received", "updates", "sync_waits", "rate_deferrals")
            },
        )

    def profile(on: bool, path: str) -> None:
        if on:
            profiler.append(cProfile.Profile(time.thread_time))
            profiler[0].enable()
        elif profiler:
            profiler[0].disable()
            profiler[0].dump_stats(path)
        emit(event="profile", on=on)

    def read_commands() -> None:
        for line in sys.stdin:
            cmd = line.split()
            if cmd[:1] == ["add"]:
                executor.create_task(add_panels, int(cmd[1]))
            elif cmd[:1] == ["stats"]:
                executor.create_task(stats)
            elif cmd[:1] == ["profile"]:
                executor.create_task(profile, cmd[1] == "on", cmd[2])
            elif cmd[:1] == ["quit"]:
                break
        executor.create_task(rclpy.try_shutdown)

    threading.Thread(target=read_commands, daemon=True).start()
    gc.collect()
    _malloc_trim()
    emit(
        event="started",
        rss_kib=_rss_kib(),
        precompute_s=base.precompute_time_s,
        publication_mode=mode,
    )
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in separate:
            node.destroy_node()
        group.destroy()
        rclpy.try_shutdown()
    return 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layout", choices=LAYOUTS, default="group")
    return child(p.parse_args().layout)


if __name__ == "__main__":
    sys.exit(main())
