"""The search's certificate carried across updates (``search_state``) changes its cost only.

* The enlarged discs of a sample kept from one problem enclose the eigenvalues of another
  (a perturbed problem with a full stiffness, in the same basis), checked against a dense
  scan, on seeded random modal problems: the claim the reuse rests on.
* On recorded sequences (the demo flight at 100 Hz, a seeded random walk, step changes of
  50 °C and of Mach 1), every update with the state equals a stateless search on the same
  online problem: the same ``found``, ``certified`` and modes, ``lambda_cr`` to 1e-9
  relative, the same frequencies; on the default panel, the immovable-edge panel and
  seeded random panels (those in the slow tier).
* An update on the same problem as the last one repeats its result with no eigenproblem.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from cached import monitor, random_monitor
from climb import steady_climb
from random_panels import panel_id
from random_problems import N_PROBLEMS, TOL, family, problem_ids, random_modal_problem
from scipy.linalg import expm

from flutter_monitor.core.config.schema import load_config
from flutter_monitor.core.config.sections import MeshConfig
from flutter_monitor.core.flight.profile import load_profile
from flutter_monitor.core.online.monitor import FlutterMonitor
from flutter_monitor.core.online.reduced import CertificationError
from flutter_monitor.core.online.report import FlightCondition
from flutter_monitor.core.online.report_values import report_values
from flutter_monitor.core.search import discs, march
from flutter_monitor.core.search import flutter as fl
from flutter_monitor.core.search import search_state as ss
from flutter_monitor.validation.study import map_panel

REPO = Path(__file__).resolve().parents[2]
DEFAULT_YAML = REPO / "config" / "flutter_monitor.yaml"
PROFILE = REPO / "config" / "flight_profile.yaml"
RTOL = 1e-9
#: Relative points ``h / reach`` of the dense scan of the enlarged discs.
H_POINTS = np.array([-1.0, -0.6, -0.2, 0.0, 0.3, 0.7, 1.0])


def _perturbed(seed: int, size: float) -> tuple:
    """A random modal problem, and the same one perturbed by ``size`` (a full stiffness).

    Returns ``(kappa, a_hat, k_2, a_2, lambda_max, kappa_max)``: the second problem ``k_2 +
    lambda a_2`` in the same coordinates, ``k_2`` symmetric and full (its natural modes
    rotated by ``size``), as the online problems of a fixed basis at two temperatures.
    """
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    n = kappa.size
    rng = np.random.default_rng(1000 + seed)
    skew = rng.normal(size=(n, n)) * size
    phi = expm(skew - skew.T)
    k2 = (phi * (kappa * (1.0 + size * rng.uniform(-1.0, 1.0, n)))) @ phi.T
    a2 = a_hat * (1.0 + size * rng.uniform(-1.0, 1.0, (n, n)))
    return kappa, a_hat, 0.5 * (k2 + k2.T), a2, lambda_max, kappa_max


@pytest.mark.parametrize("seed", range(0, N_PROBLEMS, 3), ids=problem_ids()[::3])
def test_enlarged_discs_enclose_the_new_spectrum(seed):
    kappa, a_hat, k2, a2, lambda_max, kappa_max = _perturbed(seed, 1e-5)
    ref = ss._Reference(np.diag(kappa), a_hat)
    now = ss._Reference(k2, a2)
    lams = np.sort(np.random.default_rng(seed).uniform(0.0, lambda_max, 5))
    samples = [discs._expand(np.diag(kappa), a_hat, float(lam), TOL, kappa_max) for lam in lams]
    kept = [(s, ref) for s in samples if s is not None]
    origin: dict = {}
    big = ss._enlarged(kept, now, TOL, kappa_max, origin)
    h_new = k2
    for s in big:
        scale = float(np.max(np.abs(s.mu)))
        slack = 1e-9 * scale
        f_d = s.f_d
        bd = s.b.diagonal()
        for h in H_POINTS * s.reach:
            z = np.linalg.eigvals(h_new + (s.lam + h) * a2)
            c1, r1 = s.discs(h)
            inside = np.abs(z[:, None] - c1[None, :]) <= r1[None, :] + slack
            assert inside.any(axis=1).all(), (s.lam, h)
            c2 = s.mu + h * bd + h * h * f_d
            r2 = s.nu + abs(h) * s.a + h * h * (s.g - np.abs(f_d))
            inside2 = np.abs(z[:, None] - c2[None, :]) <= r2[None, :] + slack
            assert inside2.any(axis=1).all(), (s.lam, h)
            # The reach's claim: no significant eigenvalue of the new problem.
            sig = (np.abs(z.imag) > TOL * np.abs(z)) & (z.real <= kappa_max)
            assert not sig.any(), (s.lam, h, z[sig])
        assert origin[id(s)][0].lam == s.lam
    # With no change at all, every sample keeps its reach exactly.
    same = ss._enlarged(kept, ref, TOL, kappa_max, {})
    assert len(same) == sum(s.reach > 0.0 for s, _ in kept)


@pytest.mark.parametrize("seed", range(N_PROBLEMS), ids=problem_ids())
def test_reused_search_equals_a_fresh_one(seed):
    """A state carried from a problem to perturbed ones with full stiffnesses, and on."""
    state = ss.SearchState(reuse_samples=True)
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    seq = [(kappa, a_hat)]
    for size in (1e-6, 1e-4, 1e-3, 0.0):
        _, _, k2, a2, _, _ = _perturbed(seed, size)
        seq.append((k2, a2))
    seq.append(seq[-1])  # the same problem again: repeated
    kinds = []
    natural = np.eye(kappa.size)[np.argsort(kappa, kind="stable")]  # names of both forms
    for k, a in seq:
        res, kind = state.search(k, a, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
        kinds.append(kind)
        ref = fl.coalescence_boundary(k, a, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
        assert (res.found, res.certified) == (ref.found, ref.certified)
        # Where the modes cross at the exceptional point the pair's span there is one
        # vector to round-off, so its two names are not defined (either may come out).
        assert res.modes == ref.modes or family(seed) == "crossing", (res, ref)
        if ref.found:
            assert res.lambda_cr == pytest.approx(ref.lambda_cr, rel=RTOL, abs=1e-12)
    assert kinds[0] is ss.UpdateKind.FRESH and kinds[-1] is ss.UpdateKind.REPEATED
    assert state.last_evaluations == 0


@pytest.mark.parametrize("seed", range(0, N_PROBLEMS, 6), ids=problem_ids()[::6])
def test_certificate_is_stacked_only_for_a_search_at_the_same_a(seed):
    """``A`` moving every update (a flow-angle input): no stacking, the stateless answers.

    Alternating two piston-theory matrices, every search is fresh and equals a stateless
    one exactly, eigenproblems included (no certificate was stacked for it). Back at one
    ``A`` twice in a row, the kept certificate is stacked and reused as before: the same
    answer to the root's tolerance.
    """
    kappa, a_hat, k2, a2, lambda_max, kappa_max = _perturbed(seed, 1e-4)
    natural = np.eye(kappa.size)[np.argsort(kappa, kind="stable")]
    k1 = np.diag(kappa)
    state = ss.SearchState()
    for k, a in [(k1, a_hat), (k2, a2), (k1, a_hat), (k2, a2)]:
        res, kind = state.search(k, a, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
        ref = fl.coalescence_boundary(k, a, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
        assert kind is ss.UpdateKind.FRESH
        assert res == ref
    k3 = 0.5 * (k2 + k2.T) * (1.0 + 1e-7)  # the same A again: the certificate is stacked
    res, kind = state.search(k3, a2, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
    ref = fl.coalescence_boundary(k3, a2, lambda_max, TOL, kappa_max=kappa_max, natural=natural)
    assert (res.found, res.certified) == (ref.found, ref.certified)
    if ref.found:
        assert res.lambda_cr == pytest.approx(ref.lambda_cr, rel=RTOL, abs=1e-12)


def _demo(n: int | None) -> list[FlightCondition]:
    prof = replace(load_profile(PROFILE), rate_hz=100.0)
    conds = [c for _, c in prof.samples()]
    return conds if n is None else conds[:: max(1, len(conds) // n)][:n]


def _walk(mon: FlutterMonitor, n: int, seed: int) -> list[FlightCondition]:
    """A seeded random walk inside the envelope: about 0.3 °C, 0.01 Mach, 1 % q a step."""
    env = mon.certificate.envelope
    rng = np.random.default_rng(seed)
    t = np.array([0.6 * env.t_min_c + 0.4 * env.t_max_c] * 2)
    mach, q, out = 2.5, 3e4, []
    for _ in range(n):
        step = rng.normal(0.0, 0.3, 2)
        if env.contains(*(t + step)):
            t = t + step
        mach = float(np.clip(mach + rng.normal(0.0, 0.01), 1.3, 5.0))
        q = float(np.clip(q * (1.0 + rng.normal(0.0, 0.01)), 1e4, 2e5))
        out.append(FlightCondition(mach, q, float(t[0]), float(t[1])))
    return out


def _steps(mon: FlutterMonitor, n: int) -> list[FlightCondition]:
    """Steps of 50 °C (both edges, then one) and of Mach 1, each held for a few updates."""
    env = mon.certificate.envelope
    lo = env.t_min_c
    temps = [(lo, lo), (lo + 50, lo + 50), (lo + 50, lo), (lo, lo), (lo + 100, lo + 50)]
    temps = [tt for tt in temps if env.contains(*tt)]
    out = []
    for k in range(n):
        t_le, t_te = temps[(k // 4) % len(temps)]
        mach = 2.0 + ((k // 6) % 2)
        out.append(FlightCondition(mach, 3e4 + 100.0 * k, t_le, t_te))
    return out


def _same_as_stateless(mon: FlutterMonitor, conds: list[FlightCondition]) -> dict[str, int]:
    """Run ``conds`` with the monitor's state; each update against a stateless one."""
    state = ss.SearchState(reuse_samples=True)
    kinds: dict[str, int] = {}
    for c in conds:
        mon.search_state = state
        r = mon.update(c)
        mon.search_state = None
        f = mon.update(c)
        where = f"{c}: {r.search_kind} {r.lambda_cr!r} against {f.lambda_cr!r}"
        kinds[r.search_kind] = kinds.get(r.search_kind, 0) + 1
        assert (r.status, r.flutter_found, r.search_certified) == (
            f.status,
            f.flutter_found,
            f.search_certified,
        ), where
        if r.coalescing_modes != f.coalescing_modes:
            # The names come from the pair's span at lambda_cr, which at the exceptional
            # point is one vector to round-off: a change of lambda_cr within the root's
            # tolerance (1e-16 to 3e-11 seen on random panels) may rename the pair. Only a
            # lambda_cr equal to that tolerance may carry other names.
            assert r.lambda_cr == pytest.approx(f.lambda_cr, rel=RTOL), where
            kinds["renamed"] = kinds.get("renamed", 0) + 1
        if f.flutter_found:
            assert r.lambda_cr == pytest.approx(f.lambda_cr, rel=RTOL, abs=1e-12), where
        np.testing.assert_allclose(r.frequencies_hz, f.frequencies_hz, rtol=RTOL)
        np.testing.assert_allclose(r.natural_frequencies_hz, f.natural_frequencies_hz, rtol=RTOL)
        assert r.search_eigenproblems >= 0 and f.search_kind in ("fresh", "")  # "": no search
    mon.search_state = ss.SearchState()  # the default: shared engines stay as built
    return kinds


def _monitor(which: str) -> FlutterMonitor:
    cfg = replace(load_config(DEFAULT_YAML), mesh=MeshConfig(10, 10))
    return monitor(map_panel(cfg) if which == "immovable" else cfg)


SEQUENCES = ("demo", "walk", "steps")


@pytest.mark.parametrize("which", ["default", "immovable"])
@pytest.mark.parametrize("sequence", SEQUENCES)
def test_updates_equal_stateless_ones(which, sequence):
    mon = _monitor(which)
    conds = {
        "demo": lambda: _demo(60),
        "walk": lambda: _walk(mon, 80, seed=3),
        "steps": lambda: _steps(mon, 40),
    }[sequence]()
    kinds = _same_as_stateless(mon, conds)
    if sequence == "walk":  # a steady sequence reuses its certificate
        assert kinds.get("reused", 0) >= 0.9 * len(conds), kinds


@pytest.mark.parametrize("which", ["default", "immovable"])
def test_same_temperatures_repeat_the_result_with_no_eigenproblem(which):
    """Only Mach and q move: the online problem and the search's result are the last ones."""
    mon = _monitor(which)
    mon.search_state = ss.SearchState()
    env = mon.certificate.envelope
    t = env.t_min_c + 0.3 * (env.t_max_c - env.t_min_c)
    c = FlightCondition(2.5, 3e4, t, t - 0.2 * env.gradient_max_c)
    first = mon.update(c)
    again = mon.update(replace(c, mach=3.0, dynamic_pressure_pa=5e4))
    assert first.search_eigenproblems > 0
    assert again.search_kind == "repeated" and again.search_eigenproblems == 0
    assert again.lambda_cr == first.lambda_cr and again.coalescing_modes == first.coalescing_modes
    assert report_values(again)["search_kind"] == "repeated"
    assert report_values(again)["search_eigenproblems"] == 0
    # Against an update from nothing (no kept problem, no kept search) at that condition.
    mon.search_state = None
    mon._thermal = ((float("nan"), float("nan")), float("nan"), None)
    ref = mon.update(replace(c, mach=3.0, dynamic_pressure_pa=5e4))
    assert ref.search_kind == "fresh" and ref.search_eigenproblems > 0
    assert again.lambda_cr == pytest.approx(ref.lambda_cr, rel=RTOL)
    assert again.margin == pytest.approx(ref.margin, rel=RTOL)
    assert again.coalescing_modes == ref.coalescing_modes
    np.testing.assert_allclose(again.frequencies_hz, ref.frequencies_hz, rtol=1e-12)
    assert again.thermal_buckling_factor == ref.thermal_buckling_factor
    mon.search_state = ss.SearchState()


@pytest.mark.slow
@pytest.mark.parametrize("which", ["default", "immovable"])
def test_whole_demo_flight_equals_stateless_updates(which):
    _same_as_stateless(_monitor(which), _demo(None))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(24), ids=[panel_id(s) for s in range(24)])
def test_random_panel_updates_equal_stateless_ones(seed):
    mon = random_monitor(seed)
    if isinstance(mon, CertificationError):
        pytest.skip(f"not certifiable (start-up stops): {str(mon)[:120]}")
    _same_as_stateless(mon, _walk(mon, 40, seed) + _steps(mon, 16) + _demo(16))


def _kept_of(samples: list, stiffness: np.ndarray, pairs: list, a_hat: np.ndarray):
    """The samples stacked as the state keeps them (below samples only, then pair ones)."""
    from flutter_monitor.core.search import kept

    cols = kept._columns(samples)
    refs = np.broadcast_to(stiffness, (len(samples), *stiffness.shape)).copy()
    pair = np.array(pairs, dtype=np.int64)
    return kept._Kept(cols, refs, pair, len(samples), len(samples), a_hat, False, np.nan)


@pytest.mark.parametrize("exempt", [False, True], ids=["below", "pair-exempt"])
@pytest.mark.parametrize("seed", range(0, N_PROBLEMS, 2), ids=problem_ids()[::2])
def test_compiled_enlargement_equals_numpy(seed, exempt):
    """The kernel's enlarged reaches equal the NumPy reference's, the pair exempt or not."""
    from flutter_monitor.core.search.disc_kernel import enlarged_reaches

    kappa, a_hat, k2, _, lambda_max, kappa_max = _perturbed(seed, 1e-5)
    lams = np.sort(np.random.default_rng([seed, 7]).uniform(0.0, lambda_max, 6))
    ref_k = np.diag(kappa)
    samples = [discs._expand(ref_k, a_hat, float(lam), TOL, kappa_max) for lam in lams]
    samples = [s for s in samples if s is not None]
    pairs = []
    for s in samples:  # the pair: the two eigenvalues nearest the most complex one
        i = int(np.argmax(np.abs(s.mu.imag)))
        near = np.array([s.mu[i], s.mu[i].conjugate()])
        pairs.append(tuple(int(v) for v in march._pick_pair(s.mu, near)))
    if not exempt:
        pairs = [(-1, -1)] * len(samples)
    kept = _kept_of(samples, ref_k, pairs, a_hat)
    reach, sig = enlarged_reaches(*kept.arrays(), k2, kept.pair, TOL, kappa_max)
    d0 = np.stack([k2 - ref_k] * len(samples))
    big = ss._enlarge(samples, d0, None, TOL, kappa_max, keep_all=True)
    assert [k for k, _ in big] == list(range(len(samples)))
    for k, b in big:
        p = np.array(pairs[k]) if exempt else None
        want = discs._reach(b, p) if exempt else b.reach
        scale = 1e-12 * max(b.lam, 1.0)
        if math.isinf(want):
            assert reach[k] == want, (k, reach[k], want)
        else:
            assert reach[k] == pytest.approx(want, rel=1e-8, abs=scale), (k, reach[k], want)
        if exempt and sig[k]:
            # Flagged significant: the new problem's eigenvalues in the pair's discs are.
            z = np.linalg.eigvals(k2 + b.lam * a_hat)
            c, r = b.mu[p], np.asarray(b.nu)[p]
            inside = z[np.any(np.abs(z[:, None] - c[None, :]) <= r[None, :], axis=1)]
            assert inside.size >= 2
            assert np.all(np.abs(inside.imag) > TOL * np.abs(inside)), inside


@pytest.mark.parametrize("which", ["default", "immovable"])
def test_steady_climb_reuses_its_certificate_and_equals_stateless_updates(which):
    """The climb of the bench: nearly every update from the kept certificate, each equal."""
    mon = _monitor(which)
    conds = steady_climb(mon, 200)
    kinds = _same_as_stateless(mon, conds)
    assert kinds.get("reused", 0) >= 0.9 * len(conds), kinds


@pytest.mark.parametrize("which", ["default", "immovable"])
def test_reuse_switched_off_searches_afresh(which):
    """``reuse_samples=False``: every changed problem is searched from nothing (same answers)."""
    mon = _monitor(which)
    state = ss.SearchState(reuse_samples=False)
    kinds = set()
    for c in steady_climb(mon, 6):
        mon.search_state = state
        r = mon.update(c)
        kinds.add(r.search_kind)
        mon.search_state = None
        f = mon.update(c)
        assert r.lambda_cr == pytest.approx(f.lambda_cr, rel=RTOL)
        assert r.search_eigenproblems == f.search_eigenproblems
    mon.search_state = ss.SearchState()
    assert kinds == {"fresh"} and state.samples == 0
