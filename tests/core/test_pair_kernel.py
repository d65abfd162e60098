"""The steady update's compiled onset (``pair_kernel``) against its Python reference.

* Its ``dgeev`` (SciPy's LAPACK routine called from compiled code) returns the bits of
  ``discs._geev`` on seeded matrices, with and without eigenvectors.
* At every refresh of a kept certificate, on the bench's steady climb, a seeded random
  walk and step changes, on the default and immovable-edge panels (and seeded random
  panels, in the slow tier): the compiled onset (``pair_roots._onset``) equals the Python
  reference (``compiled=False``) on the same certificate and problem, the same decision
  (``None`` included), ``lambda_cr``, slope, the pair's eigenvalues and eigenvectors, to
  the bit, and the same count of eigenproblems. The same on variants of each certificate
  that take the other branches: the pair's significance checked at ``A``, a two-point
  start, a predicted onset off by 1e-3 and by 30 %, reaches that hold no point, and the
  pair samples' ranges tried in the other order.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from cached import monitor, random_monitor
from climb import steady_climb
from random_panels import panel_id

from flutter_monitor.core.config.schema import load_config
from flutter_monitor.core.config.sections import MeshConfig
from flutter_monitor.core.online.reduced import CertificationError
from flutter_monitor.core.online.report import FlightCondition
from flutter_monitor.core.search import discs, pair_kernel, pair_roots, steady
from flutter_monitor.core.search import search_state as ss
from flutter_monitor.validation.study import map_panel

REPO = Path(__file__).resolve().parents[2]
DEFAULT_YAML = REPO / "config" / "flutter_monitor.yaml"


@pytest.mark.parametrize("n", [2, 8, 13, 24], ids=lambda n: f"n{n}")
@pytest.mark.parametrize("seed", range(4), ids=lambda s: f"seed{s}")
def test_compiled_dgeev_equals_scipy(seed, n):
    rng = np.random.default_rng(seed)
    k = np.diag(np.sort(rng.uniform(1.0, 50.0, n))) + 0.1 * rng.normal(size=(n, n))
    a_hat = rng.normal(size=(n, n))
    lam = float(rng.uniform(0.0, 10.0))
    buf = (np.empty((n, n)), np.empty(n), np.empty(n), np.empty((n, n)), np.empty(4 * n))
    ints, chars = np.zeros(6, dtype=np.int32), np.zeros(2, dtype=np.int8)
    for vectors in (False, True):
        info = pair_kernel._geev(k, a_hat, lam, vectors, *buf, ints, chars)
        wr, wi, vr = discs._geev(k + lam * a_hat, vectors)
        assert info == 0
        np.testing.assert_array_equal(buf[1], wr)
        np.testing.assert_array_equal(buf[2], wi)
        if vectors:
            np.testing.assert_array_equal(buf[3].T, vr)  # stored by columns


def _same(ref, got) -> bool:
    """Whether two onsets are the same to the bit (``None`` or the four values)."""
    if ref is None or got is None:
        return ref is None and got is None
    (l1, s1, m1, x1), (l2, s2, m2, x2) = ref, got
    return (
        l1 == l2
        and (s1 == s2 or (s1 != s1 and s2 != s2))
        and np.array_equal(m1, m2)
        and x1.dtype == x2.dtype
        and np.array_equal(x1, x2)
    )


def _variants(kept, lam_a, check_a, w, a):
    """The certificate as kept, and variants that take the other branches of the onset."""
    yield "as kept", kept, check_a, w, a
    yield "check A", kept, True, w, a
    two = copy.copy(kept)
    two.slope = float("nan")
    yield "two points", two, check_a, w, a
    for name, off in (("off 1e-3", 1e-3), ("off 30%", 0.3)):
        far = copy.copy(kept)
        far.lam_cr_prev = kept.lam_cr * (1.0 + off)
        yield name, far, check_a, w, a
    yield "no range", kept, check_a, (w[0], 1e-9 * w[1]), (a[0], 1e-9 * a[1])
    yield "swapped", kept, check_a, a, w


def _recorder(monkeypatch, strict: bool) -> dict[str, int]:
    """Compare the two onsets at every refresh; count the decisions by variant."""
    counts: dict[str, int] = {}
    onset = pair_roots._onset

    def both(kept, srch, lam_a, check_a, w, a, compiled=True):
        e0 = srch.evaluations
        for name, kv, ca, wv, av in _variants(kept, lam_a, check_a, w, a):
            srch.evaluations = e0
            ref = onset(kv, srch, lam_a, ca, wv, av, compiled=False)
            e_ref = srch.evaluations - e0
            srch.evaluations = e0
            got = onset(kv, srch, lam_a, ca, wv, av, compiled=True)
            e_got = srch.evaluations - e0
            assert _same(ref, got), (name, ref, got)
            # The kernel decides by itself (same count), or hands over to the reference.
            assert e_got == e_ref or (not strict and e_got > e_ref), (name, e_ref, e_got)
            key = f"{name}: {'none' if ref is None else 'found'}"
            counts[key] = counts.get(key, 0) + 1
        srch.evaluations = e0
        return onset(kept, srch, lam_a, check_a, w, a, compiled)

    monkeypatch.setattr(steady, "_onset", both)
    return counts


def _monitor(which: str):
    cfg = replace(load_config(DEFAULT_YAML), mesh=MeshConfig(10, 10))
    return monitor(map_panel(cfg) if which == "immovable" else cfg)


def _sequence(mon, n: int, seed: int) -> list[FlightCondition]:
    """A steady climb (the bench's), a seeded random walk about it, then steps of 50 °C."""
    env = mon.certificate.envelope
    rng = np.random.default_rng(seed)
    out = steady_climb(mon, n)
    t = np.array([out[-1].t_leading_c, out[-1].t_trailing_c])
    for _ in range(n):
        step = rng.normal(0.0, 0.3, 2)
        if env.contains(*(t + step)):
            t = t + step
        out.append(FlightCondition(3.0, 5e4, float(t[0]), float(t[1])))
    lo = env.t_min_c
    for tt in ((lo, lo), (lo + 50.0, lo + 50.0), (lo + 50.0, lo)):
        if env.contains(*tt):
            out.extend(FlightCondition(2.5, 4e4 + 10.0 * k, *tt) for k in range(4))
    return out


def _run(mon, conds, monkeypatch, strict: bool) -> dict[str, int]:
    counts = _recorder(monkeypatch, strict)
    mon.search_state = ss.SearchState(reuse_samples=True)
    try:
        for c in conds:
            mon.update(c)
    finally:
        mon.search_state = ss.SearchState()
    return counts


@pytest.mark.parametrize("which", ["default", "immovable"])
def test_compiled_onset_equals_the_reference(which, monkeypatch):
    mon = _monitor(which)
    counts = _run(mon, _sequence(mon, 60, 7), monkeypatch, strict=True)
    refreshes = counts.get("as kept: found", 0) + counts.get("as kept: none", 0)
    assert counts.get("as kept: found", 0) >= 60, counts
    # The variants reach the other decision too.
    assert counts.get("no range: none", 0) == refreshes, counts
    print(which, counts)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(24), ids=[panel_id(s) for s in range(24)])
def test_compiled_onset_equals_the_reference_on_random_panels(seed, monkeypatch):
    mon = random_monitor(seed)
    if isinstance(mon, CertificationError):
        pytest.skip(f"not certifiable (start-up stops): {str(mon)[:120]}")
    _run(mon, _sequence(mon, 20, seed), monkeypatch, strict=False)
