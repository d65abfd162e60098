"""The steady update's compiled onset against its Python reference, per call (JSON).

On the bench's steady climb (:func:`compare_commits.steady_conditions`) of the default
panel (and with ``immovable`` the stability map's panel with immovable edges), every
refresh's onset problem is recorded (the kept certificate and the online problem, as
:func:`~flutter_monitor.core.search.pair_roots._onset` receives them); then, calls
interleaved one at a time in one run, the medians [us] of

* ``onset``: ``pair_roots._onset`` compiled (one ``pair_kernel.pair_onset`` call) and
  with ``compiled=False`` (the Python reference: ``_pairs_at``, ``_pick``,
  ``_bracketed``, ``march._root``), and their ratio;
* ``dgeev``: one ``dgeev`` of the problem's ``H`` at ``lambda_cr``, without eigenvectors,
  by the kernel's ``_geev`` called from Python and by ``discs._geev`` (SciPy's wrapper);

and the eigenproblems per onset.

Run from the repository root: ``python bench/pair_kernel.py [n_updates] [immovable]``.
"""

from __future__ import annotations

import copy
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from compare_commits import steady_conditions  # noqa: E402

from flutter_monitor.core.config.schema import load_config  # noqa: E402
from flutter_monitor.core.config.sections import MeshConfig  # noqa: E402
from flutter_monitor.core.online.monitor import FlutterMonitor  # noqa: E402
from flutter_monitor.core.search import discs, pair_kernel, pair_roots, steady  # noqa: E402
from flutter_monitor.validation.study import map_panel  # noqa: E402


def _record(which: str, n: int) -> list[tuple]:
    """The onset calls of ``n`` steady updates: ``(kept, srch, lam_a, check_a, w, a)``."""
    cfg = replace(load_config(ROOT / "config" / "flutter_monitor.yaml"), mesh=MeshConfig(10, 10))
    mon = FlutterMonitor(map_panel(cfg) if which == "immovable" else cfg)
    calls: list[tuple] = []
    onset = pair_roots._onset

    def record(kept, srch, lam_a, check_a, w, a, compiled=True):  # noqa: ANN001, ANN202
        calls.append(copy.deepcopy((kept, srch, lam_a, check_a, w, a)))
        return onset(kept, srch, lam_a, check_a, w, a, compiled)

    steady._onset = record
    try:
        for c in steady_conditions(mon, n):
            mon.update(c)
    finally:
        steady._onset = onset
    return calls


def _median_us(times: list[float]) -> float:
    return round(float(np.median(times)) * 1e6, 2)


def main(n: int, which: str) -> dict:
    calls = _record(which, n)
    t_c, t_p, g_c, g_p, evals = [], [], [], [], []
    for kept, srch, lam_a, check_a, w, a in calls:
        e0 = srch.evaluations
        t = time.perf_counter()
        got = pair_roots._onset(kept, srch, lam_a, check_a, w, a, True)
        t_c.append(time.perf_counter() - t)
        evals.append(srch.evaluations - e0)
        t = time.perf_counter()
        pair_roots._onset(kept, srch, lam_a, check_a, w, a, False)
        t_p.append(time.perf_counter() - t)
        if got is None:
            continue
        k, a_hat, lam = srch.diag, srch.a_hat, got[0]
        size = k.shape[0]
        buf = (np.empty((size, size)), np.empty(size), np.empty(size), np.empty((size, size)))
        work, ints, chars = np.empty(4 * size), np.zeros(6, np.int32), np.zeros(2, np.int8)
        t = time.perf_counter()
        pair_kernel._geev(k, a_hat, lam, False, *buf, work, ints, chars)
        g_c.append(time.perf_counter() - t)
        t = time.perf_counter()
        discs._geev(k + lam * a_hat, False)
        g_p.append(time.perf_counter() - t)
    return {
        "panel": which,
        "onsets": len(calls),
        "size": int(calls[0][1].diag.shape[0]) if calls else 0,
        "eigenproblems_median": float(np.median(evals)) if evals else 0.0,
        "onset_compiled_us": _median_us(t_c),
        "onset_python_us": _median_us(t_p),
        "onset_ratio": round(float(np.median(t_c) / np.median(t_p)), 3),
        "dgeev_compiled_us": _median_us(g_c),
        "dgeev_scipy_us": _median_us(g_p),
    }


if __name__ == "__main__":
    args = sys.argv[1:]
    which = "immovable" if "immovable" in args else "default"
    nums = [int(v) for v in args if v.isdigit()]
    print(json.dumps(main(nums[0] if nums else 300, which), indent=2))
