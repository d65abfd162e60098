"""The search's first guess (``hint``) changes its speed, never its answer.

* Stacked expansions (``flutter._expand_batch``) equal one-at-a-time ones
  (``flutter._expand``, whose disc claims ``test_disc_enclosure`` checks against a dense
  scan) on seeded random modal problems.
* With a hint, good or bad, the search equals the brute-force oracle (as in
  ``test_search_oracle``) and the search without a hint: the same ``found``,
  certificate and modes, ``lambda_cr`` to ``1e-9``.
* The monitor's reduced model is calibrated (``onset_ratio``), and its hinted online
  search equals an unhinted one on the same online problem.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from oracle import OracleResult, brute_force_onset
from random_problems import N_PROBLEMS, TOL, family, problem_ids, random_modal_problem

from flutter_monitor import FlightCondition, FlutterMonitor
from flutter_monitor.core import flutter as fl
from flutter_monitor.core.flutter import coalescence_boundary
from flutter_monitor.core.thermal import LinearField

DEFAULT_YAML = Path(__file__).resolve().parents[2] / "config" / "flutter_monitor.yaml"

#: Hints as multiples of the onset (of ``lambda_max / 2`` when there is none): exact (an
#: exceptional point), close on either side, far off, and nearly zero.
HINT_FACTORS = (1.0, 0.98, 1.02, 0.7, 1.3, 3.0, 0.05)
RTOL_ORACLE = 1e-6  # as test_search_oracle
RTOL_PLAIN = 1e-9  # the root's tolerance is 1e-10


@functools.cache
def _oracle(seed: int) -> OracleResult:
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    return brute_force_onset(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max)


@pytest.mark.parametrize("seed", range(0, N_PROBLEMS, 4), ids=problem_ids()[::4])
def test_stacked_expansions_equal_single_ones(seed):
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    diag = np.diag(kappa)
    lams = np.sort(np.random.default_rng(seed).uniform(0.0, lambda_max, 9))
    stacked = fl._expand_batch(diag, a_hat, lams, TOL, kappa_max)
    assert len(stacked) == lams.size
    for lam, sb in zip(lams, stacked, strict=True):
        s = fl._expand(diag, a_hat, float(lam), TOL, kappa_max)
        assert (s is None) == (sb is None), lam
        if s is None:
            continue
        assert sb.lam == s.lam
        order, order_b = np.lexsort((s.mu.imag, s.mu.real)), np.lexsort((sb.mu.imag, sb.mu.real))
        scale = float(np.max(np.abs(s.mu)))
        np.testing.assert_allclose(sb.mu[order_b], s.mu[order], rtol=0, atol=1e-10 * scale)
        assert (sb.mu.dtype.kind == "c") == bool(np.any(s.mu.imag))
        if math.isfinite(s.reach):
            assert sb.reach == pytest.approx(s.reach, rel=1e-8, abs=1e-12 * max(lam, 1.0))
        else:
            assert sb.reach == s.reach
        assert sb.h_e == pytest.approx(s.h_e, rel=1e-8)
        assert (fl._pair(sb, TOL, kappa_max) is None) == (fl._pair(s, TOL, kappa_max) is None)


@pytest.mark.parametrize("seed", range(N_PROBLEMS), ids=problem_ids())
def test_hinted_search_matches_oracle_and_plain_search(seed):
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    ref = _oracle(seed)
    plain = coalescence_boundary(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max)
    factor = HINT_FACTORS[seed % len(HINT_FACTORS)]
    base = ref.lambda_cr if ref.found and ref.lambda_cr > 0.0 else 0.5 * lambda_max
    res = coalescence_boundary(
        kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max, hint=factor * base
    )
    where = f"family={family(seed)} n={kappa.size} hint={factor}x\n  oracle: {ref}\n  {res}"
    assert res.found == ref.found, where
    if ref.found:
        assert abs(res.lambda_cr - ref.lambda_cr) <= max(
            RTOL_ORACLE * ref.lambda_cr, 1e-9 * lambda_max
        ), where
    assert (res.found, res.certified, res.modes) == (plain.found, plain.certified, plain.modes)
    if plain.found:
        assert res.lambda_cr == pytest.approx(plain.lambda_cr, rel=RTOL_PLAIN, abs=1e-12), where


@pytest.mark.parametrize("hint", [math.nan, math.inf, -1.0, 0.0], ids=str)
def test_unusable_hint_is_ignored(hint):
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(3)
    plain = coalescence_boundary(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max)
    res = coalescence_boundary(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max, hint=hint)
    assert res == plain


@functools.cache
def _monitor(path: str) -> FlutterMonitor:
    return FlutterMonitor.from_yaml(path)


def test_monitor_hint_is_calibrated_and_does_not_change_the_onset():
    mon = _monitor(str(DEFAULT_YAML))
    red = mon.reduced
    assert red is not None
    # lambda_cr over the two-mode estimate: a panel property, positive and of order one.
    assert 0.3 < red.onset_ratio < 3.0
    cfg = mon.config.flutter
    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(6):
        t_le = float(rng.uniform(20.0, 250.0))
        t_te = t_le + float(rng.uniform(-60.0, 60.0))
        prob = red.online_problem(mon.model.zone_q(LinearField(t_le, t_te)))
        hinted = red.flutter(prob, cfg)
        plain = coalescence_boundary(
            prob.kappa_f,
            prob.a_f,
            cfg.lambda_max,
            cfg.imag_tolerance,
            kappa_max=prob.kappa_max,
            natural=prob.natural_f,
        )
        assert (hinted.found, hinted.certified, hinted.modes) == (
            plain.found,
            plain.certified,
            plain.modes,
        )
        assert hinted.found
        assert hinted.lambda_cr == pytest.approx(plain.lambda_cr, rel=RTOL_PLAIN)
        ratios.append(plain.lambda_cr / fl.two_mode_estimate(prob.kappa_f, prob.a_f))
        # And the monitor's own update reports that onset.
        rep = mon.update(FlightCondition(3.0, 5e4, t_le, t_te))
        assert rep.lambda_cr == pytest.approx(plain.lambda_cr, rel=RTOL_PLAIN)
    # The calibration is the median of such ratios over the envelope's validation fields.
    assert red.onset_ratio == pytest.approx(float(np.median(ratios)), rel=0.05)
