"""The brute-force onset oracle (tests/oracle.py) against closed forms.

2x2 problems ``[[k1 + lam a11, lam a12], [lam a21, k2 + lam a22]]`` coalesce at the roots
of ``(k2 - k1 + lam (a22 - a11))^2 + 4 lam^2 a12 a21``; embedded in larger problems as
uncoupled blocks (with spectator modes crossing them) the roots stay exact.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracle import brute_force_onset
from random_problems import (
    CLOSED_FORM_CASES,
    TOL,
    bubble_block,
    random_modal_problem,
    two_by_two_coalescences,
)


def _close(x: float, ref: float, rtol: float, floor: float) -> bool:
    return abs(x - ref) <= max(rtol * abs(ref), floor)


@pytest.mark.parametrize("case", CLOSED_FORM_CASES, ids=[c.name for c in CLOSED_FORM_CASES])
def test_closed_form_cases(case):
    res = brute_force_onset(case.kappa, case.a_hat, case.lambda_max, TOL, case.kappa_max)
    assert res.found == case.found
    if not case.found:
        assert np.isnan(res.lambda_cr) and np.isnan(res.lambda_significant)
        return
    assert _close(res.lambda_cr, case.lambda_cr, 1e-10, 1e-12 * case.lambda_max), res
    assert res.lambda_significant >= res.lambda_cr
    if np.isfinite(case.kappa_cr):
        assert _close(res.kappa_cr, case.kappa_cr, 1e-8, 0.0), res
    if np.isfinite(case.lambda_significant):
        assert _close(res.lambda_significant, case.lambda_significant, 1e-10, 0.0), res
    # At least ~3600 grid points below the onset (the documented resolution).
    assert res.lambda_significant / res.step >= 3599


@pytest.mark.parametrize(
    "peak, width, significant",
    [
        (3 * TOL, 0.005, True),
        (10 * TOL, 0.005, True),
        (3 * TOL, 0.02, True),
        (0.3 * TOL, 0.01, False),
        (0.05 * TOL, 0.02, False),
    ],
    ids=["3tol-0.5pct", "10tol-0.5pct", "3tol-2pct", "quiet-0.3tol", "quiet-0.05tol"],
)
@pytest.mark.parametrize("lam_b", [0.37, 12.0, 450.0], ids=["lam0.37", "lam12", "lam450"])
def test_bubble_counts_only_when_significant(peak, width, significant, lam_b):
    """A bubble turns complex at l1 and back at l2; the onset is l1 iff its peak
    |Im| / |mu| passes the tolerance. A second, coupled pair at 3 lam_b is the onset
    otherwise (its lower mode is crossed by the bubble's steeply falling diagonal)."""
    kb, ab, (l1, l2) = bubble_block(lam_b, 300.0, peak, width, k1_frac=0.4)
    assert abs((l2 - l1) / lam_b - width) < 1e-12
    roots = two_by_two_coalescences(kb[0], kb[1], ab)
    assert np.allclose(roots, [l1, l2], rtol=1e-10)
    t = 300.0 / (2.0 * 3.0 * lam_b)  # pair (200, 500) coalesces at 3 lam_b
    kappa = np.concatenate([kb, [200.0, 500.0]])
    a = np.zeros((4, 4))
    a[:2, :2] = ab
    a[2, 3], a[3, 2] = t, -t
    order = np.argsort(kappa)
    kappa, a = kappa[order], a[np.ix_(order, order)]
    res = brute_force_onset(kappa, a, 10.0 * lam_b)
    expected = l1 if significant else 3.0 * lam_b
    assert res.found
    assert abs(res.lambda_cr / expected - 1) < 1e-10, (res, expected)


@pytest.mark.parametrize("seed", range(6), ids=[f"rand2x2-{s}" for s in range(6)])
def test_random_two_by_two(seed):
    """Random 2x2 with a single coalescence (leading coefficient < 0): complex ever after."""
    rng = np.random.default_rng(seed)
    k1 = float(rng.uniform(10.0, 1000.0))
    k2 = k1 * float(rng.uniform(1.05, 5.0))
    a = rng.normal(size=(2, 2)) * 0.05
    t = float(rng.uniform(0.5, 3.0))
    a[0, 1], a[1, 0] = t * rng.uniform(0.5, 2.0), -t * rng.uniform(0.5, 2.0)
    if rng.random() < 0.5:
        a = a.T.copy()
    roots = two_by_two_coalescences(k1, k2, a)
    assert roots.size == 1
    res = brute_force_onset(np.array([k1, k2]), a, 20.0 * roots[0])
    assert res.found and abs(res.lambda_cr / roots[0] - 1) < 1e-10
    re = 0.5 * (k1 + k2 + roots[0] * (a[0, 0] + a[1, 1]))
    assert abs(res.kappa_cr / re - 1) < 1e-8


def test_explicit_step_and_kappa_order_do_not_matter():
    """Same answer with an explicit coarser step, and with the modes permuted (kappa not
    ascending): identity is followed by continuity, not by position."""
    case = next(c for c in CLOSED_FORM_CASES if c.name == "spectators-cross-pair")
    ref = brute_force_onset(case.kappa, case.a_hat, case.lambda_max)
    coarse = brute_force_onset(case.kappa, case.a_hat, case.lambda_max, step=0.5)
    assert coarse.step == 0.5 and abs(coarse.lambda_cr / ref.lambda_cr - 1) < 1e-10
    for seed in (0, 19):  # small random problems: a plate and a dense one
        kappa, a, lam_max, kmax = random_modal_problem(seed)
        ref = brute_force_onset(kappa, a, lam_max, kappa_max=kmax)
        perm = np.random.default_rng(seed).permutation(kappa.size)
        res = brute_force_onset(kappa[perm], a[np.ix_(perm, perm)], lam_max, kappa_max=kmax)
        assert ref.found and res.found
        assert abs(res.lambda_cr / ref.lambda_cr - 1) < 1e-9
        assert abs(res.lambda_significant / ref.lambda_significant - 1) < 1e-9


def test_not_found_scans_the_whole_range():
    case = next(c for c in CLOSED_FORM_CASES if c.name == "lambda-max-below-onset")
    res = brute_force_onset(case.kappa, case.a_hat, case.lambda_max)
    assert not res.found and res.step == case.lambda_max / 4000
    # Just above the onset's significance point it is found.
    res = brute_force_onset(case.kappa, case.a_hat, 150.03)
    assert res.found and abs(res.lambda_cr / 150.0 - 1) < 1e-10
