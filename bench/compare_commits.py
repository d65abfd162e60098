"""``FlutterMonitor.update`` of another commit against this tree, in one run (JSON).

The machine's speed drifts between days and with load, so two versions are compared in
one process: the other commit's ``flutter_monitor`` (``git archive REV``) is imported
under the package name ``flutter_monitor_old``, and the two monitors' updates are
interleaved on the same seeded conditions (:mod:`run_bench`'s). Panels: the default 10 x
10 panel, the stability map's panel with immovable edges, and the default panel with the
robust bound's ``uncertainty`` section. Prints medians and p99 [ms], the ratio new / old
of the medians, and the largest relative difference of ``lambda_cr``.

With ``steady`` the conditions are a steady climb instead (:func:`steady_conditions`: the
edge temperatures move by a fraction of a degree an update, Mach and ``q`` slowly), and the
new tree's monitor runs twice, as configured (the search's certificate reused) and with
the reuse off (``SearchState(reuse_samples=False)``: every changed problem searched
afresh), then on the same climb with the temperatures held (only Mach and ``q`` move); the
search kinds and eigenproblems are counted.

With ``random`` (after ``steady``'s place: ``REV N random [K]``) the first ``K`` seeded
random panels of the test set (``tests/random_panels.py``, the panels of ``make bench``'s
``online_random_panels``; the other commit's copy of that file, which draws the same
panels, builds its configurations) each run the steady climb inside their own envelope,
both trees interleaved: per panel the ratio of the medians and the largest ``lambda_cr``
difference (:func:`random_steady`).

Usage, from the repository root: ``python bench/compare_commits.py REV [n_updates] [steady |
random [n_panels]]``.
"""

from __future__ import annotations

import gc
import json
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))


def _import_old(rev: str, folder: Path) -> None:
    """Unpack ``rev``'s package into ``folder/flutter_monitor_old`` and make it importable."""
    tar = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev, "flutter_monitor"],
        capture_output=True,
        check=True,
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=tar, check=True)
    (folder / "flutter_monitor").rename(folder / "flutter_monitor_old")
    sys.path.insert(0, str(folder))


def _old_api() -> tuple:
    """The other tree's config loader, ``MeshConfig``, ``FlutterMonitor`` and ``FlightCondition``.

    The baseline's flat ``core`` or the sub-packages of later trees (whose loader returns
    the panel's configuration, or once a ``MonitorConfig`` holding it).
    """
    try:
        from flutter_monitor_old.core import config, monitor  # the baseline's layout

        return (lambda p: config.load_config(p).panel), config.MeshConfig, *_pair(monitor)
    except ImportError:
        from flutter_monitor_old.core.config import schema, sections
        from flutter_monitor_old.core.online import monitor, report

        def load(p):  # noqa: ANN001, ANN202
            cfg = schema.load_config(p)
            return getattr(cfg, "panel", cfg)

        return load, sections.MeshConfig, monitor.FlutterMonitor, report.FlightCondition


def _pair(monitor) -> tuple:  # noqa: ANN001
    return monitor.FlutterMonitor, monitor.FlightCondition


def steady_conditions(mon, n: int) -> list:
    """``n`` conditions of the steady climb inside ``mon``'s envelope (``tests/climb.py``)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from climb import steady_climb

    return steady_climb(mon, n)


def _import_old_panels(rev: str, folder: Path):
    """``rev``'s ``tests/random_panels.py``, importing ``flutter_monitor_old``, as a module."""
    import importlib.util

    text = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:tests/random_panels.py"],
        capture_output=True,
        check=True,
        text=True,
    ).stdout
    path = folder / "random_panels_old.py"
    path.write_text(text.replace("from flutter_monitor.", "from flutter_monitor_old."))
    spec = importlib.util.spec_from_file_location("random_panels_old", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["random_panels_old"] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def random_steady(old_fm, old_fc, old_panels, n_panels: int, n_updates: int) -> dict:
    """The steady climb on the first ``n_panels`` random panels, both trees interleaved.

    ``old_fm``, ``old_fc`` the other tree's ``FlutterMonitor`` and ``FlightCondition``;
    ``old_panels`` its ``random_panels`` module. Per panel :func:`_compare`'s figures (a
    panel that one tree cannot build is reported with its error); the worst ratio of the
    medians over the panels, against the issue's 0.2.
    """
    sys.path.insert(0, str(ROOT / "tests"))
    from random_panels import random_panel

    from flutter_monitor.core.online.monitor import FlutterMonitor

    rows = []
    for seed in range(n_panels):
        cfg, _, desc = random_panel(seed)
        try:
            new, old = FlutterMonitor(cfg), old_fm(old_panels.random_panel(seed)[0])
        except Exception as exc:  # noqa: BLE001 - reported, not hidden
            rows.append({"seed": seed, "panel": desc, "error": str(exc)[:200]})
            continue
        row = {"seed": seed, "panel": desc}
        row.update(_compare(new, old, old_fc, steady_conditions(new, n_updates)))
        rows.append(row)
    ratios = [r["new_over_old"] for r in rows if "new_over_old" in r]
    return {
        "panels": rows,
        "worst_new_over_old": max(ratios) if ratios else None,
        "median_new_over_old": float(np.median(ratios)) if ratios else None,
        "panels_over_0_2": sum(r > 0.2 for r in ratios),
        "build_errors": sum("error" in r for r in rows),
    }


def _compare(new, old, old_cond, conds) -> dict:
    oc = [old_cond(c.mach, c.dynamic_pressure_pa, c.t_leading_c, c.t_trailing_c) for c in conds]
    for c, o in zip(conds[:30], oc[:30], strict=True):  # warm-up
        new.update(c)
        old.update(o)
    gc.collect()
    gc.freeze()
    tn, to, dl = [], [], 0.0
    kinds: dict[str, int] = {}
    evals: list[int] = []
    for c, o in zip(conds, oc, strict=True):
        rn, ro = new.update(c), old.update(o)
        tn.append(rn.compute_time_s)
        to.append(ro.compute_time_s)
        kind = getattr(rn, "search_kind", "")
        kinds[kind] = kinds.get(kind, 0) + 1
        evals.append(getattr(rn, "search_eigenproblems", 0))
        if np.isfinite(rn.lambda_cr) or np.isfinite(ro.lambda_cr):
            dl = max(dl, abs(rn.lambda_cr / ro.lambda_cr - 1.0))
    gc.unfreeze()
    mn, mo = float(np.median(tn)) * 1e3, float(np.median(to)) * 1e3
    return {
        "old_median_ms": round(mo, 3),
        "new_median_ms": round(mn, 3),
        "new_over_old": round(mn / mo, 3),
        "old_p99_ms": round(float(np.percentile(to, 99)) * 1e3, 3),
        "new_p99_ms": round(float(np.percentile(tn, 99)) * 1e3, 3),
        "new_p99_over_old_median": round(float(np.percentile(tn, 99)) * 1e3 / mo, 3),
        "max_rel_lambda_cr_difference": dl,
        "new_search_kinds": kinds,
        "new_eigenproblems_median": float(np.median(evals)),
    }


def main() -> int:
    if len(sys.argv) < 2:
        sys.stderr.write(__doc__.split("Usage, ")[1])
        return 2
    rev = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 400
    steady = len(sys.argv) > 3 and sys.argv[3] == "steady"
    randoms = len(sys.argv) > 3 and sys.argv[3] == "random"
    with tempfile.TemporaryDirectory() as tmp:
        _import_old(rev, Path(tmp))
        old_load, old_mesh, old_fm, old_fc = _old_api()
        from flutter_monitor_old.validation import robust_report as old_robust
        from flutter_monitor_old.validation import study as old_study
        from run_bench import _conditions, envelope_conditions

        from flutter_monitor.core.config.schema import load_config
        from flutter_monitor.core.config.sections import MeshConfig
        from flutter_monitor.core.online.monitor import FlutterMonitor
        from flutter_monitor.validation.robust_report import SCATTER
        from flutter_monitor.validation.study import map_panel

        path = ROOT / "config" / "flutter_monitor.yaml"
        cfg = replace(load_config(path), mesh=MeshConfig(10, 10))
        ocfg = replace(old_load(path), mesh=old_mesh(10, 10))
        out: dict = {"old": rev, "updates": n}
        if randoms:
            k = int(sys.argv[4]) if len(sys.argv) > 4 else 40
            old_panels = _import_old_panels(rev, Path(tmp))
            out["random_steady"] = random_steady(old_fm, old_fc, old_panels, k, n)
            print(json.dumps(out, indent=2))
            return 0
        if steady:
            from flutter_monitor.core.search.search_state import SearchState

            for name, pc, opc in (
                ("default", cfg, ocfg),
                ("immovable", map_panel(cfg), old_study.map_panel(ocfg)),
            ):
                new, old = FlutterMonitor(pc), old_fm(opc)
                conds = steady_conditions(new, n)
                out[f"{name}_steady"] = _compare(new, old, old_fc, conds)
                new.search_state = SearchState(reuse_samples=False)
                out[f"{name}_steady_no_reuse"] = _compare(new, old, old_fc, conds)
                new.search_state = SearchState()
                held = [replace(c, t_leading_c=conds[0].t_leading_c) for c in conds]
                held = [replace(c, t_trailing_c=conds[0].t_trailing_c) for c in held]
                out[f"{name}_held_temperatures"] = _compare(new, old, old_fc, held)
            print(json.dumps(out, indent=2))
            return 0
        new, old = FlutterMonitor(cfg), old_fm(ocfg)
        out["default"] = _compare(new, old, old_fc, _conditions(n))
        new, old = FlutterMonitor(map_panel(cfg)), old_fm(old_study.map_panel(ocfg))
        out["immovable"] = _compare(new, old, old_fc, envelope_conditions(new, n))
        new = FlutterMonitor(replace(cfg, uncertainty=SCATTER))
        old = old_fm(replace(ocfg, uncertainty=old_robust.SCATTER))
        out["robust"] = _compare(new, old, old_fc, _conditions(n, seed=14))
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
