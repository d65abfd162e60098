"""How many panels one process sustains at 100 Hz each; RSS and CPU per update (JSON).

A child process (``bench/panel_process.py``) runs ``n`` panels as ``flutter-monitor node
--config A --config B ...`` does: a :class:`~flutter_monitor.ros.node_group.PanelGroup` on
one single-threaded executor, its vehicle inputs on ``/bench/mach`` and
``/bench/dynamic_pressure`` and each panel in ``/bench/p<i>``, all on the default panel
(one precompute, then a deep copy of the engine per extra panel, so that each panel holds
its own model in memory). This process feeds the inputs at ``--rate`` (100 Hz) per panel:
Mach and dynamic pressure once per sample for the vehicle, the two edge temperatures per
panel, and counts the samples each panel answers over a window of ``--window`` seconds.
``n`` grows 1, 2, 3, ... until some panel's answer rate falls below ``--min-fraction`` of
the rate (99 Hz at 100 Hz) in ``--attempts`` windows in a row, or ``--max-panels``, or
``--budget`` seconds: the answer is the largest ``n`` that kept up. Each step also reports
the share of the window that the child's executor thread waited for a CPU
(``executor_cpu_wait_share``, from ``/proc/.../schedstat``): on a machine shared with
other work, a step fails for want of a CPU, and that figure says so.

Conditions (``--conditions``):

* ``climb`` (the headline): a steady climb, every sample a new condition: Mach up by 1e-4,
  dynamic pressure by 1 Pa, the edge temperatures by 0.01 and 0.008 °C (a slow triangle
  wave, inside the certified envelope; each panel a few degrees off the next), so the
  engine solves a new problem at every update, as in flight;
* ``fixed``: Mach and temperatures fixed, only the dynamic pressure moves: the engine
  repeats its onset search's result (``search_kind`` ``"repeated"``), so the figure is
  nearly the ROS layer alone.

An answer is recognised by its sample: the dynamic pressure is ``Q0 + k`` Pa at sample
``k``, and ``q = q_cr / (1 + margin)`` from a panel's ``flutter/critical_dynamic_pressure``
and ``flutter/margin`` of the same update (the i-th message of each topic).

CPU: per step, the child's CPU time (all its threads: executor, DDS, ...) per update, and,
measured in the same run, the part spent in ``FlutterMonitor.update`` (thread CPU time
around each call): ``engine_cpu_ms_per_update``; the rest, receiving the inputs, the
update policy, publishing the outputs and ``/diagnostics`` and the executor, is
``ros_cpu_ms_per_update``. The full garbage collection that each reading of the RSS does
(below) runs on the executor's thread inside the window: its CPU time is left out.

RSS: the child's ``VmRSS`` (``/proc/self/status``, after a garbage collection and a
glibc ``malloc_trim``) at the end of each step, when every panel has been updating;
``rss_per_panel_mb`` is the least-squares slope over the steps, ``rss_first_panel_mb`` the
whole process with one panel. When the ramp stops before ``--rss-panels`` panels, the
process goes on adding panels up to that number, each fed briefly (so that its engine
has updated), for the memory figure only.

``--layout separate`` runs one single-panel node per panel instead, each with its own four
inputs (``/bench/p<i>/mach``, ...), as the process did before the vehicle inputs: the same
tree, the shared inputs' part of the figures.

``--profile PATH`` runs no ramp: ``--profile-panels`` panels fed for one window with the
child's executor thread under :mod:`cProfile`, whose statistics go to ``PATH`` (and the
top functions by cumulative time to stdout).

Usage: ``python bench/panels_per_process.py [--conditions climb|fixed] [--rate 100]
[--window 2] [--max-panels 16]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from panel_process import LAYOUTS, REPO, VEHICLE  # noqa: E402  (bench/, beside this script)

MACH, Q0, T_LE, T_TE = 2.5, 40e3, 150.0, 60.0
#: The climb: per sample, Mach +1e-4 and the temperatures +0.01 / +0.008 °C, on a triangle
#: wave of this many samples (up, then down), so that a long run stays in the envelope.
CLIMB_PERIOD = 20_000
CONDITIONS = ("climb", "fixed")


def condition(kind: str, k: int, panel: int) -> tuple[float, float, float, float]:
    """Sample ``k``'s (Mach, q [Pa], T_LE, T_TE [°C]) for ``panel`` (q: ``Q0 + k``)."""
    if kind == "fixed":
        return MACH, Q0 + k, T_LE, T_TE
    half = CLIMB_PERIOD // 2
    up = k % CLIMB_PERIOD
    s = up if up < half else CLIMB_PERIOD - up  # samples climbed, 0 .. half
    return (
        2.0 + 1e-4 * s,
        Q0 + k,
        100.0 + 0.01 * s + 3.0 * panel,
        60.0 + 0.008 * s + 1.5 * panel,
    )


# --------------------------------------------------------------------------- parent
class Feeder:
    """Publishes the vehicle's and the panels' inputs and counts the panels' answers.

    It subscribes to each panel's four ``flutter/*`` outputs (so that they go out as to a
    real consumer) and takes what arrived straight from the subscriptions after each
    sample it sends, without an executor: so that this process, on the same machine,
    keeps up with the panels' outputs for as little CPU as it can.
    """

    def __init__(self, ctx: Any, kind: str, layout: str) -> None:
        import rclpy
        from std_msgs.msg import Float64

        self.kind = kind
        #: The inputs each panel has of its own (layout "separate": all four).
        self.own = ("leading_edge_temperature", "trailing_edge_temperature")
        if layout == "separate":
            self.own = ("mach", "dynamic_pressure", *self.own)
        self.node = rclpy.create_node("panels_feeder", context=ctx)
        self.vehicle = {
            name: self.node.create_publisher(Float64, f"{VEHICLE}/{name}", 10)
            for name in ("mach", "dynamic_pressure")
        }
        self.pubs: list[dict[str, Any]] = []
        self.subs: list[list[Any]] = []  # per panel: margin, q_cr, then the others (raw)
        self.answered: list[set[int]] = []  # sample numbers whose answer came back
        self.margins: list[list[float]] = []  # received, not yet paired with a q_cr
        self.q_cr: list[list[float]] = []

    def ensure(self, n: int) -> None:
        from std_msgs.msg import Float64, Float64MultiArray

        while len(self.pubs) < n:
            k = len(self.pubs)
            ns = f"{VEHICLE}/p{k}"
            self.pubs.append(
                {name: self.node.create_publisher(Float64, f"{ns}/{name}", 10) for name in self.own}
            )
            self.answered.append(set())
            self.margins.append([])
            self.q_cr.append([])
            outputs = (
                ("margin", Float64, False),
                ("critical_dynamic_pressure", Float64, False),
                ("frequencies", Float64MultiArray, True),
                ("natural_frequencies", Float64MultiArray, True),
            )
            self.subs.append(
                [
                    self.node.create_subscription(
                        t, f"{ns}/flutter/{topic}", lambda m: None, 1000, raw=raw
                    )
                    for topic, t, raw in outputs
                ]
            )

    def take_outputs(self, n: int) -> None:
        """Take every output message waiting for panels ``0 .. n-1`` and pair them.

        The i-th margin and the i-th q_cr of a panel come from its i-th update (reliable,
        in order): ``q = q_cr / (1 + margin) = Q0 + sample number``.
        """
        for i, subs in enumerate(self.subs[:n]):
            for sub, got in zip(subs, (self.margins[i], self.q_cr[i], None, None), strict=True):
                while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                    if got is not None:
                        got.append(taken[0].data)
            margins, q_cr = self.margins[i], self.q_cr[i]
            while margins and q_cr:
                q = q_cr.pop(0) / (1.0 + margins.pop(0))
                self.answered[i].add(round(q - Q0))

    def wait_matched(self, n: int, timeout: float) -> bool:
        end = time.monotonic() + timeout
        vehicle = [] if "mach" in self.own else list(self.vehicle.values())
        pubs = [*vehicle, *(p for d in self.pubs[:n] for p in d.values())]
        subs = [s for group in self.subs[:n] for s in group]
        while time.monotonic() < end:
            if all(p.get_subscription_count() > 0 for p in pubs) and all(
                s.get_publisher_count() > 0 for s in subs
            ):
                return True
            time.sleep(0.02)
        return False

    def feed(self, n: int, rate: float, duration: float, k0: int) -> tuple[int, float, float]:
        """Publish ``n`` panels' inputs at ``rate`` for ``duration`` s, samples ``k0, ...``.

        Returns (samples sent, start, end) in ``time.monotonic()``. A send slot that this
        process misses by more than a period is skipped, not caught up.
        """
        from std_msgs.msg import Float64

        period = 1.0 / rate
        start = time.monotonic()
        t_next = start
        sent = 0
        mach_msg, q_msg, t_msg = Float64(), Float64(), Float64()
        while True:
            now = time.monotonic()
            if now >= start + duration:
                break
            if now >= t_next:
                k = k0 + sent
                mach, q, _, _ = condition(self.kind, k, 0)
                mach_msg.data, q_msg.data = mach, q
                for i, pubs in enumerate(self.pubs[:n]):
                    _, _, t_le, t_te = condition(self.kind, k, i)
                    t_msg.data = t_le
                    pubs["leading_edge_temperature"].publish(t_msg)
                    t_msg.data = t_te
                    pubs["trailing_edge_temperature"].publish(t_msg)
                    if "mach" in pubs:  # layout "separate": each panel its own
                        pubs["mach"].publish(mach_msg)
                        pubs["dynamic_pressure"].publish(q_msg)
                if "mach" not in self.own:
                    self.vehicle["mach"].publish(mach_msg)
                    self.vehicle["dynamic_pressure"].publish(q_msg)
                sent += 1
                t_next += period
                if t_next < now - period:  # fell behind: skip the missed slots
                    t_next = now + period
                self.take_outputs(n)
            time.sleep(max(0.0, min(t_next - time.monotonic(), 0.002)))
        return sent, start, time.monotonic()

    def drain(self, n: int, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.take_outputs(n)
            time.sleep(0.01)


def _slope(points: list[tuple[int, int]]) -> float | None:
    """Least-squares slope of the ``(x, y)`` points."""
    if len(points) < 2:
        return None
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    mx, my = sum(xs) / len(ys), sum(ys) / len(ys)
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / den


class PanelProcess:
    """The child process and this process's feeder of it."""

    def __init__(self, kind: str, layout: str) -> None:
        import rclpy
        from rclpy.context import Context

        env = dict(os.environ, PYTHONUNBUFFERED="1", OPENBLAS_NUM_THREADS="1")
        paths = (str(REPO), env.get("PYTHONPATH", ""))
        env["PYTHONPATH"] = os.pathsep.join(p for p in paths if p)
        self.proc = subprocess.Popen(
            [
                sys.executable,
                str(Path(__file__).resolve().parent / "panel_process.py"),
                "--layout",
                layout,
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            cwd=REPO,
            env=env,
        )
        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.feeder = Feeder(self.ctx, kind, layout)
        self.started = self.ask(None)
        self.k = 0  # next sample number

    def ask(self, command: str | None) -> dict:
        """Send ``command`` (None: none) and return the child's next JSON line."""
        assert self.proc.stdin is not None and self.proc.stdout is not None
        if command is not None:
            self.proc.stdin.write(command + "\n")
            self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the panel process ended")
        return json.loads(line)

    def grow(self, n: int) -> bool:
        """Grow to ``n`` panels; False when the topics did not match."""
        self.ask(f"add {n}")
        self.feeder.ensure(n)
        return self.feeder.wait_matched(n, 30.0)

    def feed(self, n: int, rate: float, seconds: float) -> tuple[int, float, float]:
        sent, t0, t1 = self.feeder.feed(n, rate, seconds, self.k)
        self.k += sent
        return sent, t0, t1

    def close(self) -> None:
        import rclpy

        try:
            assert self.proc.stdin is not None
            self.proc.stdin.write("quit\n")
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            pass
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)
        self.feeder.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def _step(pp: PanelProcess, n: int, rate: float, window: float, threshold: float) -> dict:
    """One step of the ramp at ``n`` panels: warm-up, window, drain; its record."""
    pp.feed(n, rate, 0.5)  # warm-up: every panel has a full input set and its outputs
    s0 = pp.ask("stats")
    k0 = pp.k
    me0 = os.times()
    sent, t0, t1 = pp.feed(n, rate, window)
    me1 = os.times()
    pp.feeder.drain(n, 0.5)  # the last samples' answers
    s1 = pp.ask("stats")
    span = t1 - t0
    window_samples = set(range(k0, k0 + sent))
    out_hz = [len(a & window_samples) / span for a in pp.feeder.answered[:n]]
    updates = max(s1["engine_updates"] - s0["engine_updates"], 1)
    stats_s = s1["stats_cpu_s"] - s0["stats_cpu_s"]  # the RSS figure's collection, not ROS
    cpu_ms = 1e3 * (s1["cpu_s"] - s0["cpu_s"] - stats_s) / updates
    engine_ms = 1e3 * (s1["engine_cpu_s"] - s0["engine_cpu_s"]) / updates
    executor_ms = 1e3 * (s1["executor_cpu_s"] - s0["executor_cpu_s"] - stats_s) / updates
    sys_ms = 1e3 * (s1["sys_cpu_s"] - s0["sys_cpu_s"]) / updates
    feed_hz = sent / span
    counts = {k: v - s0["counts"][k] for k, v in s1["counts"].items()}
    if counts["updates"] != s1["engine_updates"] - s0["engine_updates"]:  # a wrong clock
        raise RuntimeError(
            f"the engines timed {s1['engine_updates'] - s0['engine_updates']} updates, the "
            f"panels ran {counts['updates']}"
        )
    return {
        "panels": n,
        "feed_hz": round(feed_hz, 2),
        "min_output_hz": round(min(out_hz), 2),
        "mean_output_hz": round(sum(out_hz) / n, 2),
        # CPU time of the panel process per update (window and drain), and its parts.
        "cpu_ms_per_update": round(cpu_ms, 3),
        "engine_cpu_ms_per_update": round(engine_ms, 3),
        "ros_cpu_ms_per_update": round(cpu_ms - engine_ms, 3),
        # Of the ROS layer's: the executor's thread (rclpy and this package's layer), the
        # other threads (DDS), and the kernel's share of the whole.
        "ros_executor_thread_ms": round(executor_ms - engine_ms, 3),
        "ros_other_threads_ms": round(cpu_ms - executor_ms, 3),
        "kernel_ms_per_update": round(sys_ms, 3),
        "sustained": feed_hz >= threshold and min(out_hz) >= threshold,
        # This (feeding) process's share of a core over the window.
        "feeder_cpu_share": round((me1.user + me1.system - me0.user - me0.system) / span, 3),
        # The share of the window that the executor's thread was runnable but waited for a
        # CPU (other processes on the machine): a starved thread drops samples.
        "executor_cpu_wait_share": round(
            (s1["executor_wait_s"] - s0["executor_wait_s"]) / (span + 0.5), 3
        ),
        # Per sample sent and panel: the panels' counts over the window and drain.
        **{f"{k}_per_sample": round(v / max(sent * n, 1), 3) for k, v in counts.items()},
        "_rss_kib": s1["rss_kib"],
    }


def measure(
    kind: str,
    rate: float,
    window: float,
    max_panels: int,
    min_fraction: float,
    budget: float,
    rss_panels: int,
    attempts: int = 3,
    start_panels: int = 1,
    layout: str = "group",
) -> dict:
    """Run the ramp (see the module docstring) and return the JSON-ready result."""
    t_begin = time.monotonic()
    pp = PanelProcess(kind, layout)
    steps: list[dict] = []
    rss: list[tuple[int, int]] = []  # (panels, VmRSS [KiB])
    threshold = min_fraction * rate
    try:
        n = start_panels - 1
        while n < max_panels and time.monotonic() - t_begin < budget:
            n += 1
            if not pp.grow(n):
                steps.append({"panels": n, "error": "topics did not match"})
                break
            tries = []  # a window that fails is measured again, up to `attempts` times
            while len(tries) < attempts and not (tries and tries[-1]["sustained"]):
                tries.append(_step(pp, n, rate, window, threshold))
            step = max(tries, key=lambda t: (t["sustained"], t["min_output_hz"]))
            step["attempts"] = len(tries)
            rss.append((n, step.pop("_rss_kib")))
            steps.append(step)
            if not step["sustained"]:
                break
        while n < rss_panels:  # memory only
            n += 1
            pp.grow(n)
            pp.feed(n, rate, 0.3)
            rss.append((n, pp.ask("stats")["rss_kib"]))
    finally:
        pp.close()
    ok = [s["panels"] for s in steps if s.get("sustained")]
    best = next((s for s in steps if s["panels"] == max(ok)), None) if ok else None
    last = next((s for s in reversed(steps) if "error" not in s), None)
    at = best or last
    slope = _slope(rss)
    # The executor's thread does the updates one after the other: its CPU per update at the
    # largest step (engine and ROS layer) sets how many panels one core could carry.
    thread_ms = last and last["engine_cpu_ms_per_update"] + last["ros_executor_thread_ms"]
    return {
        "conditions": kind,
        "layout": layout,
        "rate_hz_per_panel": rate,
        "criterion": (
            f"inputs sent at >= {threshold:g} Hz and every panel answers >= {threshold:g} "
            f"samples/s over {window:g} s"
        ),
        "panels_sustained": max(ok) if ok else 0,
        "limited_by": (
            "max_panels"
            if steps and steps[-1].get("sustained") and steps[-1]["panels"] == max_panels
            else "budget"
            if steps and steps[-1].get("sustained")
            else "output rate"
        ),
        # At the largest sustained step (none: the last one measured), the CPU per update
        # in the engine and in the rest of the process, and the executor thread's part.
        "cpu_at_panels": at and at["panels"],
        "engine_cpu_ms_per_update": at and at["engine_cpu_ms_per_update"],
        "ros_cpu_ms_per_update": at and at["ros_cpu_ms_per_update"],
        "ros_executor_thread_ms_per_update": at and at["ros_executor_thread_ms"],
        "ros_over_engine": at
        and round(at["ros_cpu_ms_per_update"] / max(at["engine_cpu_ms_per_update"], 1e-9), 3),
        # Not measured but derived: 1 s / (rate x the executor thread's CPU per update at
        # the largest step), the panels one core would carry if the thread had it alone.
        "cpu_bound_panels_estimate": thread_ms and int(1e3 / (rate * max(thread_ms, 1e-9))),
        # The largest share of a window that the executor's thread waited for a CPU: well
        # above 0, the machine was busy and the ramp says so, not the monitor.
        "executor_cpu_wait_share_max": max(
            (s["executor_cpu_wait_share"] for s in steps if "error" not in s), default=None
        ),
        "steps": steps,
        "rss_first_panel_mb": round(rss[0][1] / 1024, 1) if rss else None,
        "rss_per_panel_mb": None if slope is None else round(slope / 1024, 2),
        "rss_mb_by_panels": {n: round(r / 1024, 1) for n, r in rss},
        "child_rss_before_nodes_mb": round(pp.started["rss_kib"] / 1024, 1),
        "publication_mode": pp.started["publication_mode"],
        "load_average_1_5_15": [round(x, 2) for x in os.getloadavg()],
        "cpus": os.cpu_count(),
        "elapsed_s": round(time.monotonic() - t_begin, 1),
    }


def profile(
    kind: str, rate: float, window: float, panels: int, path: Path, layout: str = "group"
) -> dict:
    """Feed ``panels`` panels for one window with the child's executor under cProfile."""
    import pstats

    pp = PanelProcess(kind, layout)
    try:
        if not pp.grow(panels):
            return {"error": "topics did not match"}
        pp.feed(panels, rate, 0.5)
        pp.ask(f"profile on {path}")
        step_s0 = pp.ask("stats")
        pp.feed(panels, rate, window)
        step_s1 = pp.ask("stats")
        pp.ask(f"profile off {path}")
    finally:
        pp.close()
    stats = pstats.Stats(str(path))
    rows = sorted(stats.stats.items(), key=lambda kv: -kv[1][3])  # type: ignore[attr-defined]
    updates = max(step_s1["engine_updates"] - step_s0["engine_updates"], 1)
    top = [
        {
            "function": f"{Path(f).name}:{line}({name})",
            "calls": nc,
            "cumulative_ms_per_update": round(1e3 * ct / updates, 4),
            "own_ms_per_update": round(1e3 * tt / updates, 4),
        }
        for (f, line, name), (_cc, nc, tt, ct, _callers) in rows[:40]
    ]
    return {
        "conditions": kind,
        "panels": panels,
        "updates": updates,
        "profile": str(path),
        "top": top,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--conditions", choices=CONDITIONS, default="climb")
    p.add_argument(
        "--layout",
        choices=LAYOUTS,
        default="group",
        help="group: the vehicle inputs once (flutter-monitor node); separate: one single "
        "node per panel with its own four inputs",
    )
    p.add_argument("--rate", type=float, default=100.0, help="input sets per panel [Hz]")
    p.add_argument("--window", type=float, default=2.0, help="measurement window [s]")
    p.add_argument("--start-panels", type=int, default=1, help="the ramp's first step")
    p.add_argument("--max-panels", type=int, default=16)
    p.add_argument("--min-fraction", type=float, default=0.99)
    p.add_argument("--budget", type=float, default=90.0, help="stop adding panels after [s]")
    p.add_argument("--rss-panels", type=int, default=6, help="panels for the RSS slope")
    p.add_argument(
        "--attempts", type=int, default=3, help="windows per step before it counts as failed"
    )
    p.add_argument("--profile", type=Path, metavar="PATH", help="cProfile the child, no ramp")
    p.add_argument("--profile-panels", type=int, default=4)
    args = p.parse_args()
    if args.profile is not None:
        result = profile(
            args.conditions,
            args.rate,
            args.window,
            args.profile_panels,
            args.profile.resolve(),
            args.layout,
        )
    else:
        result = measure(
            args.conditions,
            args.rate,
            args.window,
            args.max_panels,
            args.min_fraction,
            args.budget,
            args.rss_panels,
            args.attempts,
            args.start_panels,
            args.layout,
        )
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
