"""Latency floor of rclpy over loopback on this machine (prints JSON).

A bare echo node (subscribe best-effort, republish reliable, no engine) runs in a
subprocess; this process publishes ``std_msgs/Float64`` at ``--rate`` for ``--duration``
seconds and measures publish -> echo received. It separates the machine's and the
middleware's latency tail from the flutter_monitor node's own (``node_latency.py``).

Usage: ``python bench/loopback_baseline.py [--rate 100] [--duration 30]``.
"""

from __future__ import annotations

import argparse
import gc
import json
import signal
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def echo() -> int:
    """The echo node: ``in`` -> ``out``."""
    rclpy.init()
    node = Node("loopback_echo")
    pub = node.create_publisher(Float64, "out", RELIABLE)
    node.create_subscription(Float64, "in", pub.publish, BEST_EFFORT)
    gc.freeze()
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        ex.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=100.0, help="publish rate [Hz]")
    ap.add_argument("--duration", type=float, default=30.0, help="run length [s]")
    ap.add_argument("--echo", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.echo:
        return echo()
    proc = subprocess.Popen([sys.executable, __file__, "--echo"])
    ctx = Context()
    rclpy.init(context=ctx)
    try:
        node = Node("loopback_probe", context=ctx)
        pub = node.create_publisher(Float64, "in", RELIABLE)
        recv: dict[int, float] = {}
        node.create_subscription(
            Float64, "out", lambda m: recv.__setitem__(int(m.data), time.perf_counter()), RELIABLE
        )
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        t0 = time.monotonic()
        while pub.get_subscription_count() == 0 or node.count_publishers("out") == 0:
            ex.spin_once(timeout_sec=0.05)
            if time.monotonic() - t0 > 30:
                raise RuntimeError("echo node did not match within 30 s")
        sent: dict[int, float] = {}
        gc.collect()
        gc.disable()
        period, start = 1.0 / args.rate, time.perf_counter()
        nxt, k = start, 0
        while time.perf_counter() - start < args.duration:
            now = time.perf_counter()
            if now >= nxt:
                sent[k] = time.perf_counter()
                pub.publish(Float64(data=float(k)))
                k, nxt = k + 1, nxt + period
                continue
            ex.spin_once(timeout_sec=max(0.0, min(nxt - now, 0.01)))
        end = time.perf_counter() + 0.5
        while time.perf_counter() < end:
            ex.spin_once(timeout_sec=0.01)
        gc.enable()
        lat = np.array([recv[i] - sent[i] for i in sent if i in recv]) * 1e3
        print(
            json.dumps(
                {
                    "benchmark": "loopback_baseline",
                    "rate_hz": args.rate,
                    "sent": k,
                    "received": int(lat.size),
                    "median_ms": round(float(np.median(lat)), 3),
                    "p90_ms": round(float(np.percentile(lat, 90)), 3),
                    "p99_ms": round(float(np.percentile(lat, 99)), 3),
                    "max_ms": round(float(lat.max()), 3),
                },
                indent=2,
            )
        )
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
        rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == "__main__":
    sys.exit(main())
