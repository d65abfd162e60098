"""The compiled disc kernel against the NumPy disc code, per sample and at start-up (JSON).

Per sample, on plate-like modal problems of 8, 16 and 24 modes (simply supported strip:
``kappa_m = (pi m)^4``, piston-theory coupling ``4 m p / (m^2 - p^2)`` for ``m + p`` odd)
at half the two-mode onset (a real spectrum) and just above it (complex pairs): the
medians of

* ``discs``: the work the kernel replaces, after ``dgeev`` and the inverse of the
  eigenvectors (NumPy: ``_balance``, ``_rates``, ``_disc_parts``, ``_combine``; compiled:
  one ``disc_stack`` call);
* ``expand``: the whole sample (``flutter._expand``, with or without ``compiled``);
* ``stacked``: the 14 samples of a hinted search's first round (``flutter._expand_batch``);

the calls interleaved one at a time in one run, and the ratios compiled / NumPy.
Start-up: in fresh processes, importing numba alone, the first compilation (an empty
numba cache) and a load from the cache.

With a revision ``REV``, also the precompute (``FlutterMonitor`` built in a fresh
process: certification, and here the kernel loaded from the cache) at 10 x 10 and 20 x 20
of this tree beside ``REV``'s.

Run from the repository root: ``python bench/disc_kernel.py [repeats] [REV]``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flutter_monitor.core.search import discs as fl  # noqa: E402
from flutter_monitor.core.search.march import _HINT_GRID  # noqa: E402
from flutter_monitor.core.search.problem import two_mode_estimate  # noqa: E402

TOL = 1e-2
SIZES = (8, 16, 24)


def strip_problem(n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``kappa``, ``a_hat`` of an ``n``-mode strip and its two-mode onset estimate."""
    m = np.arange(1, n + 1, dtype=float)
    kappa = (math.pi * m) ** 4
    mm, pp = np.meshgrid(m, m, indexing="ij")
    with np.errstate(divide="ignore", invalid="ignore"):
        a_hat = np.where((mm + pp) % 2 == 1, 4.0 * mm * pp / (mm**2 - pp**2), 0.0)
    return kappa, a_hat, two_mode_estimate(kappa, a_hat)


def _numpy_discs(mu, x, xi, h, a_hat):  # noqa: ANN001, ANN202
    ok, x, xi = fl._balance(mu, x, xi)
    b, nu, a, g, h_e, f_d, e = fl._rates(mu, x, xi, h, a_hat, fl._CLOSE)
    h12, h3m = fl._disc_parts(mu, b.diagonal(), nu, a, g, f_d, TOL, math.inf)
    return fl._combine(mu, h12, h3m)


def _median_us(fns: dict, repeat: int) -> dict[str, float]:
    """Median time per call [us] of each of ``fns``, one call at a time, interleaved."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t)
    return {k: float(np.median(v)) * 1e6 for k, v in times.items()}


def per_sample(repeat: int) -> dict:
    kernel = fl.load_disc_kernel()
    out = {}
    w = math.inf  # no trust window
    for n in SIZES:
        kappa, a_hat, est = strip_problem(n)
        diag = np.diag(kappa)
        for label, lam in (("real", 0.5 * est), ("complex", 1.05 * est)):
            h = diag + lam * a_hat
            mu, x, xi = fl._decomposed(h)
            one = (mu[None], x[None], xi[None], h[None], a_hat, fl._CLOSE, TOL, w)
            fns = {
                "discs_numpy": partial(_numpy_discs, mu, x, xi, h, a_hat),
                "discs_compiled": partial(kernel, *one),
                "expand_numpy": partial(fl._expand, diag, a_hat, lam, TOL, w, compiled=False),
                "expand_compiled": partial(fl._expand, diag, a_hat, lam, TOL, w),
                "dgeev": partial(fl._geev, h, True),
            }
            if label == "real":
                lams = est * _HINT_GRID
                batch = (diag, a_hat, lams, TOL, w)
                fns["stacked_numpy"] = partial(fl._expand_batch, *batch, compiled=False)
                fns["stacked_compiled"] = partial(fl._expand_batch, *batch)
            us = _median_us(fns, repeat)
            row = {k: round(v, 2) for k, v in us.items()}
            for part in ("discs", "expand", "stacked"):
                if f"{part}_numpy" in us:
                    row[f"{part}_compiled_over_numpy"] = round(
                        us[f"{part}_compiled"] / us[f"{part}_numpy"], 3
                    )
            out[f"{n}x{n}_{label}"] = row
    return out


_LOAD = (
    "import time; t = time.perf_counter(); import numba; t1 = time.perf_counter();"
    "from flutter_monitor.core.search import discs; discs.load_disc_kernel();"
    "print(t1 - t, time.perf_counter() - t1)"
)


def start_up() -> dict:
    """Seconds to import numba, to compile the kernel (empty cache) and to load it (cached)."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        runs = []
        for _ in range(3):  # the first compiles, the others load from the cache
            res = subprocess.run(
                [sys.executable, "-c", _LOAD], env=env, capture_output=True, text=True, check=True
            )
            runs.append([float(v) for v in res.stdout.split()])
    return {
        "import_numba_s": round(min(r[0] for r in runs[1:]), 3),
        "first_compile_s": round(runs[0][1], 3),
        "load_from_cache_s": round(min(r[1] for r in runs[1:]), 3),
    }


_PRECOMPUTE = (
    "import json, sys, time\n"
    "sys.path.insert(0, {root!r})\n"
    "from dataclasses import replace\n"
    "from flutter_monitor.core.config.schema import MeshConfig, load_config\n"
    "from flutter_monitor.core.online.monitor import FlutterMonitor\n"
    "cfg = load_config('config/flutter_monitor.yaml')\n"
    "cfg = replace(getattr(cfg, 'panel', cfg), mesh=MeshConfig({n}, {n}))  # either tree's\n"
    "t = time.perf_counter(); FlutterMonitor(cfg); print(time.perf_counter() - t)\n"
)


def precompute(rev: str, repeat: int = 2) -> dict:
    """Median ``FlutterMonitor`` build [s] in fresh processes, this tree and ``rev``'s.

    At 10 x 10 and 20 x 20, alternating the two trees; the build includes the
    certification and, in this tree, loading the kernel from numba's cache (compiled by
    :func:`per_sample` before).
    """
    out: dict = {"other": rev}
    with tempfile.TemporaryDirectory() as tmp:
        tar = subprocess.run(
            ["git", "-C", str(ROOT), "archive", rev, "flutter_monitor", "config"],
            capture_output=True,
            check=True,
        ).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
        for n in (10, 20):
            times: dict[str, list[float]] = {"this": [], "other": []}
            for _ in range(repeat):
                for name, root in (("this", str(ROOT)), ("other", tmp)):
                    res = subprocess.run(
                        [sys.executable, "-c", _PRECOMPUTE.format(root=root, n=n)],
                        capture_output=True,
                        text=True,
                        check=True,
                        cwd=root,
                        env=dict(os.environ, PYTHONPATH=root),
                    )
                    times[name].append(float(res.stdout.split()[-1]))
            out[f"{n}x{n}"] = {
                "this_s": round(float(np.median(times["this"])), 3),
                "other_s": round(float(np.median(times["other"])), 3),
            }
    return out


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    out = {"per_sample_us": per_sample(repeat), "start_up": start_up()}
    if len(sys.argv) > 2:
        out["precompute"] = precompute(sys.argv[2])
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
