"""Soak benchmark of the flutter_monitor node (prints JSON; ``make soak``).

The node runs in a subprocess on the default model; this process publishes all four
inputs at ``--rate`` (default 200 Hz) for ``--duration`` seconds (default 600) in windows
of ``--window`` seconds (default 60), and reports per window the latency percentiles
(input published -> ``flutter/margin`` received; see ``node_latency.py`` for how a margin
is matched to its sample), the samples not reflected by any margin (dropped or coalesced)
and the node's RSS. Targets: RSS growth < 5 MB; p99 of the last window within +-20% of
the first.

Usage: ``python bench/soak.py [--duration 600] [--rate 200]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.context import Context

sys.path.insert(0, str(Path(__file__).resolve().parent))

from node_latency import (  # noqa: E402
    CONFIG,
    Probe,
    _rss_kib,
    bench_domain,
    connect,
    run_phase,
    shutdown,
    start_node,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0, help="total length [s]")
    ap.add_argument("--rate", type=float, default=200.0, help="input rate [Hz]")
    ap.add_argument("--window", type=float, default=60.0, help="statistics window [s]")
    ap.add_argument("--config", type=Path, default=CONFIG)
    ap.add_argument("--domain-id", type=int, default=None)
    opts = ap.parse_args(argv)
    domain, env = bench_domain(opts.domain_id, 11)
    proc, node_log = start_node(opts.config, env)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    result: dict[str, Any] = {"benchmark": "soak", "rate_hz": opts.rate}
    try:
        probe = Probe(ctx)
        k = connect(probe, proc, node_log)
        result["rss_kib_start"] = _rss_kib(proc.pid)
        windows = []
        n_win = max(1, round(opts.duration / opts.window))
        for i in range(n_win):
            stats, k = run_phase(probe, opts.rate, opts.window, k + 10, warmup_s=0.0)
            lat = stats["latency_ms"]
            windows.append(
                {
                    "window": i,
                    "samples_published": stats["samples_published"],
                    "margins_received": stats["margins_received"],
                    "samples_not_reflected": stats["samples_not_reflected"],
                    "output_rate_hz": stats["output_rate_hz"],
                    "latency_ms": {x: lat[x] for x in ("median", "p90", "p99", "max")},
                    "rss_kib": _rss_kib(proc.pid),
                }
            )
            print(json.dumps(windows[-1]), file=sys.stderr, flush=True)
        result["windows"] = windows
        result["rss_kib_end"] = _rss_kib(proc.pid)
        t_diag = time.monotonic() + 1.2
        while time.monotonic() < t_diag:
            probe.ex.spin_once(timeout_sec=0.05)
        result["node_counts"] = probe.node_counts
        published = sum(w["samples_published"] for w in windows)
        dropped = sum(w["samples_not_reflected"] for w in windows)
        result["samples_published"] = published
        result["samples_not_reflected"] = dropped
        rs, re_ = result["rss_kib_start"], result["rss_kib_end"]
        p99_first = windows[0]["latency_ms"]["p99"]
        p99_last = windows[-1]["latency_ms"]["p99"]
        result["rss_growth_kib"] = None if rs is None or re_ is None else re_ - rs
        result["p99_last_over_first"] = round(p99_last / p99_first, 3) if p99_first else None
        result["targets"] = {
            "rss_growth_lt_5mb": result["rss_growth_kib"] is not None
            and result["rss_growth_kib"] < 5 * 1024,
            "p99_flat_within_20pct": result["p99_last_over_first"] is not None
            and abs(result["p99_last_over_first"] - 1.0) <= 0.2,
        }
        probe.node.destroy_node()
    finally:
        shutdown(ctx, proc, result)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
