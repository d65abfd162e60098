"""`make bench`: timings of the full-order core and the online engine, printed as JSON.

All figures are measured in this run on this machine. Ratios compare two paths in the
same run. Memory is the peak resident set of a fresh subprocess that only builds the model.
``--markdown PATH`` also writes the whole run's page (``make bench``: docs/benchmarks.md,
:mod:`report`).
"""

from __future__ import annotations

import argparse
import gc
import importlib.metadata
import json
import os
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.linalg.lapack import dgeev as _dgeev

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from report import write_page  # noqa: E402  (bench/report.py, beside this script)

from flutter_monitor.core.config.files import check_writable  # noqa: E402
from flutter_monitor.core.config.schema import load_config  # noqa: E402
from flutter_monitor.core.config.sections import DampingConfig, MeshConfig  # noqa: E402
from flutter_monitor.core.fe.laminate import reduced_stiffness  # noqa: E402
from flutter_monitor.core.fe.thermal import LinearField  # noqa: E402
from flutter_monitor.core.full.analysis import flutter_analysis, natural_modes  # noqa: E402
from flutter_monitor.core.full.model import PanelModel  # noqa: E402
from flutter_monitor.core.online.membrane import buckling_factor  # noqa: E402
from flutter_monitor.core.online.monitor import FlutterMonitor  # noqa: E402
from flutter_monitor.core.online.report import FlightCondition  # noqa: E402
from flutter_monitor.core.online.update_steps import station_zones as _station_zones  # noqa: E402
from flutter_monitor.core.search.flutter import coalescence_boundary  # noqa: E402
from flutter_monitor.validation.robust_report import SCATTER  # noqa: E402
from flutter_monitor.validation.study import map_panel  # noqa: E402

CONFIG = ROOT / "config" / "flutter_monitor.yaml"


def _panel(n: int):
    cfg = load_config(CONFIG)
    return replace(cfg, mesh=MeshConfig(n, n))


def _conditions(n: int, seed: int = 1) -> list[FlightCondition]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        mean, diff = rng.uniform(20, 300), rng.uniform(-200, 200)
        out.append(
            FlightCondition(
                rng.uniform(1.2, 6.0), rng.uniform(1e4, 2e5), mean + diff / 2, mean - diff / 2
            )
        )
    return out


def envelope_conditions(mon: FlutterMonitor, n: int, seed: int = 11) -> list[FlightCondition]:
    """``n`` seeded conditions inside ``mon``'s certified envelope, every other one uniform."""
    env = mon.certificate.envelope
    rng = np.random.default_rng(seed)
    out: list[FlightCondition] = []
    while len(out) < n:
        t_le = float(rng.uniform(env.t_min_c, env.t_max_c))
        t_te = t_le if len(out) % 2 == 0 else float(rng.uniform(env.t_min_c, env.t_max_c))
        if env.contains(t_le, t_te):
            out.append(FlightCondition(rng.uniform(1.2, 6.0), rng.uniform(1e4, 2e5), t_le, t_te))
    return out


def _best_of(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def core(n: int) -> dict:
    cfg = _panel(n)
    field = LinearField(180.0, 90.0)
    t0 = time.perf_counter()
    model = PanelModel(cfg)
    _ = model.mass, model.aero
    build = time.perf_counter() - t0
    assemble = _best_of(lambda: model.stiffness(field))
    modal = _best_of(lambda: natural_modes(model, field, 12), 2)
    flutter = _best_of(lambda: flutter_analysis(model, field), 2)
    return {
        "mesh": f"{n}x{n}",
        "free_dofs": model.n_free,
        "model_build_s": round(build, 4),
        "stiffness_assembly_s": round(assemble, 5),
        "natural_frequency_solve_s": round(modal, 4),
        "flutter_boundary_solve_s": round(flutter, 4),
    }


def online(n: int, n_updates: int, n_full: int) -> dict:
    t0 = time.perf_counter()
    mon = FlutterMonitor(_panel(n))
    pre = time.perf_counter() - t0
    conds = _conditions(n_updates)
    for c in conds[:50]:  # warm-up
        mon.update(c)
    gc.collect()
    gc.freeze()  # as the node does after start-up: the precomputed model is long-lived
    times = np.array([mon.update(c).compute_time_s for c in conds])
    out = {
        "mesh": f"{n}x{n}",
        "reduced_basis_size": mon.certificate.basis_size if mon.certificate else None,
        "online_basis_size": mon.certificate.online_size if mon.certificate else None,
        "precompute_s": round(pre, 3),
        "updates": int(times.size),
        "update_median_ms": round(float(np.median(times)) * 1e3, 4),
        "update_p99_ms": round(float(np.percentile(times, 99)) * 1e3, 4),
        "update_max_ms": round(float(times.max()) * 1e3, 4),
    }
    if n_full:
        full = FlutterMonitor(_panel(n), solver="full")
        sub = conds[:n_full]
        tf = np.array([full.update(c).compute_time_s for c in sub])
        tr = np.array([mon.update(c).compute_time_s for c in sub])
        out.update(
            full_conditions=n_full,
            full_update_median_ms=round(float(np.median(tf)) * 1e3, 3),
            reduced_update_median_ms_same_conditions=round(float(np.median(tr)) * 1e3, 4),
            full_over_reduced_ratio=round(float(np.median(tf) / np.median(tr)), 1),
        )
    return out


def _one_eig_ms(h: np.ndarray, repeat: int = 20) -> float:
    """Median time [ms] of one LAPACK ``dgeev`` (eigenvalues and right vectors) of ``h``."""
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        _dgeev(h, compute_vl=0, compute_vr=1)
        t.append(time.perf_counter() - t0)
    return round(float(np.median(t)) * 1e3, 4)


def zone_stiffness(mon: FlutterMonitor, c: FlightCondition) -> np.ndarray:
    """Zone stiffnesses ``(4, nx, 2)`` [Pa] of the linear field of ``c`` (as the engine)."""
    s = np.arange(mon.model.mesh.nx + 1) / mon.model.mesh.nx
    props = mon.model.material.properties(c.t_leading_c + (c.t_trailing_c - c.t_leading_c) * s)
    return _station_zones(reduced_stiffness(props))


def _timed_updates(mon: FlutterMonitor, conds: list[FlightCondition]) -> np.ndarray:
    for c in conds[:50]:  # warm-up
        mon.update(c)
    gc.collect()
    gc.freeze()
    return np.array([mon.update(c).compute_time_s for c in conds])


def thermal(n_updates: int, n_full: int) -> dict:
    """Issue 11: ``update`` with immovable in-plane edges on the default 10 x 10 laminate.

    With the stability map's expansion coefficients
    (:func:`~flutter_monitor.validation.study.map_panel`), beside the free-edge update on
    the same conditions and the full-order thermal update (sparse membrane solve,
    assembled geometric stiffness, sparse buckling eigsh)."""
    cfg = map_panel(_panel(10))
    t0 = time.perf_counter()
    mon = FlutterMonitor(cfg)
    pre = time.perf_counter() - t0
    free = FlutterMonitor(_panel(10))
    conds = envelope_conditions(mon, n_updates)
    t_imm = _timed_updates(mon, conds)
    t_free = _timed_updates(free, conds)
    # The prestress part alone (reduced membrane, projected K_G, buckling factor).
    model, red = mon.model, mon.reduced.operators
    strains = mon._strains
    s = np.arange(model.mesh.nx + 1) / model.mesh.nx
    t_pre = []
    for c in conds:
        t = time.perf_counter()
        tp = c.t_leading_c + (c.t_trailing_c - c.t_leading_c) * s
        q = reduced_stiffness(model.material.properties(tp))  # at the stations, as update()
        zq = _station_zones(q)
        kg = red.prestress.geometric(zq, _station_zones(model.online_resultants(q, strains(tp))))
        buckling_factor(red.station_stiffness(q), kg)
        t_pre.append(time.perf_counter() - t)
    full = FlutterMonitor(cfg, solver="full")
    sub = conds[:n_full]
    t_full = np.array([full.update(c).compute_time_s for c in sub])
    cert = mon.certificate
    return {
        "panel": "default [0/90]4 10x10, immovable edges, alpha = MAP_ALPHA",
        "precompute_s": round(pre, 3),
        "basis_size": cert.basis_size,
        "online_basis_size": cert.online_size,
        "flutter_basis_size": cert.flutter_size,
        "flutter_modes": cert.flutter_modes,
        "free_edge_basis_size": free.certificate.basis_size,
        "free_edge_flutter_modes": free.certificate.flutter_modes,
        "membrane_size": cert.membrane_size,
        "resultant_fields": cert.resultant_fields,
        "prestress_tensors_mb": round(red.prestress.nbytes / 1e6, 3),
        "certified_buckling_rel_error": cert.buckling_rel_error,
        "updates": int(t_imm.size),
        "immovable_update_median_ms": round(float(np.median(t_imm)) * 1e3, 4),
        "immovable_update_p99_ms": round(float(np.percentile(t_imm, 99)) * 1e3, 4),
        "prestress_part_median_ms": round(float(np.median(t_pre)) * 1e3, 4),
        "free_edge_update_median_ms": round(float(np.median(t_free)) * 1e3, 4),
        "free_edge_update_p99_ms": round(float(np.percentile(t_free, 99)) * 1e3, 4),
        "full_conditions": int(t_full.size),
        "full_thermal_update_median_ms": round(float(np.median(t_full)) * 1e3, 3),
        "full_over_reduced_ratio": round(float(np.median(t_full) / np.median(t_imm)), 1),
    }


def online_random_panels(n_panels: int, n_updates: int) -> dict:
    """Update timings on the random panels of the test set (tests/random_panels.py), at
    seeded conditions inside each panel's certified envelope."""
    sys.path.insert(0, str(ROOT / "tests"))
    from random_panels import random_panel

    rows = []
    for seed in range(n_panels):
        cfg, _, desc = random_panel(seed)
        t0 = time.perf_counter()
        try:
            mon = FlutterMonitor(cfg)
        except Exception as exc:  # noqa: BLE001 - reported, not hidden
            rows.append({"panel": desc, "error": str(exc)[:200]})
            continue
        pre = time.perf_counter() - t0
        env = mon.certificate.envelope
        rng = np.random.default_rng(seed)
        conds = []
        while len(conds) < n_updates:
            t_le, t_te = (float(v) for v in rng.uniform(env.t_min_c, env.t_max_c, 2))
            if env.contains(t_le, t_te):
                conds.append(FlightCondition(2.5, 3.0e4, t_le, t_te))
        times = np.array([mon.update(c).compute_time_s for c in conds])
        # The floor of one update: a single dense eigen-decomposition of the certified
        # flutter basis (q_f x q_f), timed on the panel's own matrix at the first condition.
        prob = (
            mon.reduced.zone_problem(zone_stiffness(mon, conds[0]))
            if cfg.thermal.inplane_edges == "free"
            else None
        )
        one_eig = _one_eig_ms(prob.a_f * 300.0 + prob.k_f) if prob else None
        evals = (
            coalescence_boundary(
                prob.k_f,
                prob.a_f,
                cfg.flutter.lambda_max,
                cfg.flutter.imag_tolerance,
                kappa_max=prob.kappa_max,
                natural=prob.natural_f,
            ).evaluations
            if prob
            else None
        )
        rows.append(
            {
                "panel": desc,
                "precompute_s": round(pre, 2),
                "flutter_modes": mon.certificate.flutter_modes,
                "basis_size": mon.certificate.basis_size,
                "online_basis_size": mon.certificate.online_size,
                "flutter_basis_size": mon.certificate.flutter_size,
                "certified_lambda_rel_error": mon.certificate.lambda_rel_error,
                "update_median_ms": round(float(np.median(times)) * 1e3, 3),
                "update_p99_ms": round(float(np.percentile(times, 99)) * 1e3, 3),
                "one_flutter_eig_ms": one_eig,
                "eigenproblems_per_search": evals,
                # LAPACK time alone of the search's eigen-decompositions: its floor.
                "search_eig_floor_ms": (
                    None if one_eig is None or evals is None else round(one_eig * evals, 3)
                ),
            }
        )
    med = [r["update_median_ms"] for r in rows if "update_median_ms" in r]
    return {
        "panels": rows,
        "worst_update_median_ms": max(med) if med else None,
        "panels_with_median_over_1ms": sum(m > 1.0 for m in med),
        # Panels where the LAPACK time of the search's eigen-decompositions alone exceeds
        # 1 ms: no implementation of this certified search meets a 1 ms median there.
        "panels_with_eig_floor_over_1ms": sum(
            (r.get("search_eig_floor_ms") or 0.0) > 1.0 for r in rows
        ),
        "build_errors": sum("error" in r for r in rows),
    }


def memory(n: int) -> dict:
    """Precompute time and peak RSS of a fresh process that builds the monitor."""
    code = (
        "import sys, time, resource, json, tracemalloc\n"
        f"sys.path.insert(0, {str(ROOT)!r})\n"
        "from bench.run_bench import _panel\n"
        "from flutter_monitor.core.online.monitor import FlutterMonitor\n"
        "r0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "tracemalloc.start()\n"
        f"t = time.perf_counter(); FlutterMonitor(_panel({n})); dt = time.perf_counter() - t\n"
        "heap = tracemalloc.get_traced_memory()[1]\n"
        "r1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "print(json.dumps({'precompute_s': dt, 'peak_rss_mb': r1 / 1024,"
        " 'rss_before_mb': r0 / 1024, 'heap_peak_mb': heap / 2**20}))\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=1200, cwd=ROOT
    )
    if res.returncode != 0:
        return {"mesh": f"{n}x{n}", "error": res.stderr.strip().splitlines()[-1:]}
    d = json.loads(res.stdout)
    return {
        "mesh": f"{n}x{n}",
        "precompute_s": round(d["precompute_s"], 3),
        "peak_rss_mb": round(d["peak_rss_mb"], 1),
        "rss_before_precompute_mb": round(d["rss_before_mb"], 1),
        "allocation_peak_mb": round(d["heap_peak_mb"], 1),
    }


def node_latency(duration: float) -> dict | None:
    script = ROOT / "bench" / "node_latency.py"
    if not script.exists():
        return None
    res = subprocess.run(
        [sys.executable, str(script), "--duration", str(duration)],
        capture_output=True,
        text=True,
        timeout=900,
        cwd=ROOT,
    )
    if res.returncode != 0:
        return {"error": (res.stderr or res.stdout).strip().splitlines()[-3:]}
    text = res.stdout
    try:
        return json.loads(text[text.index("{") :])
    except ValueError:
        return {"error": "unparsable output", "stdout": text[-500:]}


def panels_per_process(conditions: str = "climb") -> dict:
    """Panels one process sustains at 100 Hz each, RSS per panel, and the engine's and the
    ROS layer's CPU per update in the same run (bench/panels_per_process.py), on a steady
    climb (``"climb"``: a new condition every sample) or at a fixed condition (``"fixed"``:
    the engine repeats its search, so nearly the ROS layer alone)."""
    script = ROOT / "bench" / "panels_per_process.py"
    res = subprocess.run(
        [sys.executable, str(script), "--conditions", conditions],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    if res.returncode != 0:
        return {"error": (res.stderr or res.stdout).strip().splitlines()[-3:]}
    text = res.stdout
    try:
        return json.loads(text[text.index("{") :])
    except ValueError:
        return {"error": "unparsable output", "stdout": text[-500:]}


def robust(n: int, n_updates: int) -> dict:
    """``update`` with the robust lower bound (``uncertainty`` section, issue 14) against the
    plain ``update`` of the same panel, interleaved on the same conditions in this run.

    The section tightens the automatic certification target (``ROBUST_LAMBDA_RTOL``), so
    the bound runs on a larger reduced model than the plain panel's: ``same_engine`` is the
    plain ``update`` of that model (the bound's own cost is ``robust / same_engine``, the
    larger engine's ``same_engine / plain``)."""
    unc = SCATTER  # the documented case of docs/validation.md
    plain = FlutterMonitor(_panel(n))
    t0 = time.perf_counter()
    rob = FlutterMonitor(replace(_panel(n), uncertainty=unc))
    pre = time.perf_counter() - t0
    cfg = _panel(n)
    same = FlutterMonitor(
        replace(cfg, reduced=replace(cfg.reduced, lambda_rtol=rob.certificate.lambda_rtol))
    )
    conds = _conditions(n_updates, seed=14)
    for c in conds[:50]:  # warm-up
        plain.update(c)
        same.update(c)
        rob.update(c)
    gc.collect()
    gc.freeze()
    tp, ts, tr, avail = [], [], [], 0
    for c in conds:
        tp.append(plain.update(c).compute_time_s)
        ts.append(same.update(c).compute_time_s)
        r = rob.update(c)
        tr.append(r.compute_time_s)
        avail += bool(r.robust is not None and r.robust.available)
    mp, ms, mr = float(np.median(tp)), float(np.median(ts)), float(np.median(tr))
    return {
        "mesh": f"{n}x{n}",
        "updates": len(conds),
        "precompute_plain_s": round(plain.precompute_time_s, 3),
        "precompute_with_pieces_s": round(pre, 3),
        "basis_plain": [plain.certificate.basis_size, plain.certificate.flutter_modes],
        "basis_robust": [rob.certificate.basis_size, rob.certificate.flutter_modes],
        "robust_lambda_rtol": rob.certificate.lambda_rtol,
        "plain_update_median_ms": round(mp * 1e3, 4),
        "same_engine_update_median_ms": round(ms * 1e3, 4),
        "robust_update_median_ms": round(mr * 1e3, 4),
        "robust_update_p99_ms": round(float(np.percentile(tr, 99)) * 1e3, 4),
        "robust_over_plain_ratio": round(mr / mp, 3),
        "robust_over_same_engine_ratio": round(mr / ms, 3),
        "bound_available_share": round(avail / len(conds), 3),
    }


def damped(n: int, n_updates: int) -> dict:
    """``update`` with damping (aerodynamic, and aerodynamic with 1 % structural) against
    the undamped ``update`` of the same panel, interleaved on the same conditions: the
    damped boundary's certified march (``flutter.damped_boundary``) and how often it
    certifies."""
    base = _panel(n)
    plain = FlutterMonitor(base)
    mons = {
        "aerodynamic": FlutterMonitor(replace(base, damping=DampingConfig(aerodynamic=True))),
        "aerodynamic_and_structural_1pc": FlutterMonitor(
            replace(base, damping=DampingConfig(aerodynamic=True, structural_ratio=0.01))
        ),
    }
    conds = _conditions(n_updates, seed=15)
    times: dict[str, list[float]] = {"undamped": [], **{k: [] for k in mons}}
    certified = {k: 0 for k in mons}
    for c in conds:
        times["undamped"].append(plain.update(c).compute_time_s)
        for k, m in mons.items():
            r = m.update(c)
            times[k].append(r.compute_time_s)
            certified[k] += bool(r.search_certified)
    out: dict = {"mesh": f"{n}x{n}", "updates": len(conds)}
    for k, t in times.items():
        out[f"{k}_update_median_ms"] = round(float(np.median(t)) * 1e3, 4)
    for k in mons:
        out[f"{k}_certified_share"] = round(certified[k] / len(conds), 3)
    return out


#: Issue 11's targets for the restrained-edge update on the default 10 x 10 laminate.
THERMAL_TARGETS = {"thermal_update_median_ms_10x10": 1.0, "thermal_update_p99_ms_10x10": 3.0}


def linalg_floor(n_updates: int) -> dict:
    """Issues 10 and 11: the time one update spends in LAPACK and ``numpy.linalg`` alone
    (:mod:`linalg_floor`), beside its median, on the default panel free and restrained."""
    sys.path.insert(0, str(ROOT / "bench"))
    from linalg_floor import floor

    return floor(n_updates)


def measured_modes(n_updates: int) -> dict:
    """Issue 29: the median added cost of a fresh ``measured_modes`` sample (model check,
    ZW parameter, fit, messages) against the update's, interleaved in one process."""
    sys.path.insert(0, str(ROOT / "bench"))
    from measured_modes import cost

    return cost(n_updates)


#: The commit issue 32's speed targets are measured against.
BASELINE = "77e567d"


def steady_against_baseline(n_updates: int, n_random: int) -> dict:
    """Issue 32: the steady climb against :data:`BASELINE`, both trees interleaved in one
    process (``bench/compare_commits.py REV N steady`` and ``... random K``, each in a
    subprocess): the default and immovable-edge panels, then the first ``n_random``
    random panels, each on the climb inside its own envelope."""
    script = ROOT / "bench" / "compare_commits.py"
    out: dict = {}
    for key, extra in (("panels", ["steady"]), ("random_panels", ["random", str(n_random)])):
        res = subprocess.run(
            [sys.executable, str(script), BASELINE, str(n_updates), *extra],
            capture_output=True,
            text=True,
            timeout=3600,
            cwd=ROOT,
        )
        if res.returncode != 0:
            out[key] = {"error": (res.stderr or res.stdout).strip().splitlines()[-3:]}
            continue
        got = json.loads(res.stdout)
        out[key] = got["random_steady"] if key == "random_panels" else got
    return out


def airframe_inputs(n_updates: int) -> dict:
    """Issue 31: the update with the ``flow_angle`` and ``inplane_load`` inputs against
    without, on one engine certified with the airframe ranges, interleaved in one process
    (:mod:`airframe_inputs`; target at most 1.2 times)."""
    sys.path.insert(0, str(ROOT / "bench"))
    from airframe_inputs import cost

    return cost(n_updates)


def disc_kernel(repeat: int) -> dict:
    """Issue 32: the compiled disc kernel against the NumPy disc code per sample (8 to 24
    modes, interleaved in one process) and its start-up cost (:mod:`disc_kernel`)."""
    sys.path.insert(0, str(ROOT / "bench"))
    from disc_kernel import per_sample, start_up

    return {"per_sample_us": per_sample(repeat), "start_up": start_up()}


def _single_threaded() -> int:
    from flutter_monitor.ros.process import limit_blas_threads

    return limit_blas_threads(1)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="fewer repetitions, no 30x30, no node")
    p.add_argument("--node-duration", type=float, default=30.0)
    p.add_argument(
        "--markdown",
        type=Path,
        metavar="PATH",
        help="also write the run as a Markdown page (make bench: docs/benchmarks.md)",
    )
    p.add_argument(
        "--robust-only", action="store_true", help="only the robust-bound timing (issue 14)"
    )
    p.add_argument("--damped-only", action="store_true", help="only the damped-boundary timing")
    p.add_argument(
        "--panels-only",
        action="store_true",
        help="only the panels per process, climbing and fixed (issue 32)",
    )
    p.add_argument(
        "--measured-only",
        action="store_true",
        help="only the cost of the model check and data margin beside an update (issue 29)",
    )
    p.add_argument(
        "--thermal-only",
        action="store_true",
        help="only the restrained-edge (thermal prestress) update timing (issue 11)",
    )
    p.add_argument(
        "--airframe-only",
        action="store_true",
        help="only the update with the flow angle and load inputs against without (issue 31)",
    )
    p.add_argument(
        "--steady-only",
        action="store_true",
        help="only the steady climb against the baseline commit (issue 32)",
    )
    p.add_argument(
        "--floor-only",
        action="store_true",
        help="only the update's linear-algebra time (issues 10 and 11)",
    )
    args = p.parse_args()
    if args.markdown is not None:
        try:  # before the bench's minutes of work
            check_writable(args.markdown, "benchmarks page")
        except ValueError as exc:
            print(f"run_bench: {exc}", file=sys.stderr)
            return 2
    if args.airframe_only:
        _single_threaded()
        print(json.dumps({"airframe_inputs": airframe_inputs(1000)}, indent=2))
        return 0
    if args.steady_only:
        print(json.dumps({"steady_against_baseline": steady_against_baseline(300, 12)}, indent=2))
        return 0
    if args.floor_only:
        _single_threaded()
        print(json.dumps({"linalg_floor": linalg_floor(300)}, indent=2))
        return 0
    if args.robust_only:
        _single_threaded()
        print(json.dumps({"robust": robust(10, 300), "targets": {"robust_over_plain": 2.0}}))
        return 0
    if args.measured_only:
        _single_threaded()
        print(json.dumps({"measured_modes": measured_modes(1000)}, indent=2))
        return 0
    if args.panels_only:
        out = {
            "panels_per_process": panels_per_process("climb"),
            "panels_per_process_fixed": panels_per_process("fixed"),
            "targets": {"panels_per_process_at_100_hz": 10},
        }
        print(json.dumps(out, indent=2))
        return 0
    if args.damped_only:
        _single_threaded()
        print(json.dumps({"damped": damped(10, 300)}, indent=2))
        return 0
    if args.thermal_only:
        _single_threaded()
        out = {"thermal": thermal(1000, 20), "targets": THERMAL_TARGETS}
        print(json.dumps(out, indent=2))
        return 0
    sizes = (10, 20) if args.quick else (10, 20, 30)
    result: dict = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "numba": importlib.metadata.version("numba"),
        },
        "core_full_order": [core(n) for n in sizes],
        # The online engine runs as the node runs it: OpenBLAS limited to one thread.
        "blas_threads_limited": _single_threaded(),
        "online": [
            online(10, 500 if args.quick else 3000, 20 if args.quick else 60),
            online(20, 300 if args.quick else 1000, 0),
        ],
        "robust": robust(10, 300 if args.quick else 1000),
        "thermal": thermal(300 if args.quick else 1000, 10 if args.quick else 20),
        "damped": damped(10, 100 if args.quick else 300),
        "precompute_memory": [memory(n) for n in sizes],
        "online_random_panels": online_random_panels(10 if args.quick else 40, 50),
        # Issues 10 and 11: the update's time inside LAPACK and numpy.linalg alone.
        "linalg_floor": linalg_floor(100 if args.quick else 300),
        # Issue 29: the model check and the data margin beside an update, in one process.
        "measured_modes": measured_modes(300 if args.quick else 1000),
        # Issue 32: the compiled disc kernel per sample and at start-up.
        "disc_kernel": disc_kernel(300 if args.quick else 2000),
        # Issue 31: the yaw and load inputs beside the plain update, on one engine.
        "airframe_inputs": airframe_inputs(300 if args.quick else 1000),
    }
    if not args.quick:
        result["node_latency"] = node_latency(args.node_duration)
        # Issue 32: the headline on a steady climb; the fixed condition beside it.
        result["panels_per_process"] = panels_per_process("climb")
        result["panels_per_process_fixed"] = panels_per_process("fixed")
        result["steady_against_baseline"] = steady_against_baseline(300, 12)
    result["targets"] = {
        "update_median_ms_10x10": 0.5,
        "update_p99_ms_10x10": 2.0,
        "update_median_ms_20x20": 1.0,
        "update_median_ms_every_random_panel": 1.0,
        "full_over_reduced_ratio_aim": 200,
        "robust_over_plain_ratio": 2.0,
        "panels_per_process_at_100_hz": 10,
        "airframe_with_over_without_ratio": 1.2,
        "steady_median_over_baseline_median": 0.15,
        "steady_p99_over_baseline_median": 0.5,
        "random_panel_steady_median_over_baseline_median": 0.2,
        **THERMAL_TARGETS,
    }
    print(json.dumps(result, indent=2))
    if args.markdown is not None:
        write_page(result, args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
