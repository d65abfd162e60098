"""The coalescence search against the brute-force oracle on seeded random modal problems
(tests/random_problems.py: ten families, see its docstring) and on hand-made problems
with closed-form answers.

Agreement: the same ``found``; when found, ``lambda_cr`` within ``1e-6`` relative (absolute
``1e-9 lambda_max`` for an onset at or near 0). The oracle takes ~0.15 s a problem
(mostly one batched eigenvalue scan); its results are cached per seed in this process.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from oracle import OracleResult, brute_force_onset
from random_problems import (
    CLOSED_FORM_CASES,
    N_PROBLEMS,
    TOL,
    family,
    problem_ids,
    random_modal_problem,
)

from flutter_monitor.core.flutter import coalescence_boundary

RTOL = 1e-6
FLOOR = 1e-9  # times lambda_max


@functools.cache
def _oracle(seed: int) -> OracleResult:
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    return brute_force_onset(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max)


def _agree(res, found: bool, lambda_cr: float, lambda_max: float) -> bool:
    if res.found != found:
        return False
    if not found:
        return True
    return abs(res.lambda_cr - lambda_cr) <= max(RTOL * lambda_cr, FLOOR * lambda_max)


@pytest.mark.parametrize("seed", range(N_PROBLEMS), ids=problem_ids())
def test_search_matches_oracle(seed):
    kappa, a_hat, lambda_max, kappa_max = random_modal_problem(seed)
    ref = _oracle(seed)
    res = coalescence_boundary(kappa, a_hat, lambda_max, TOL, kappa_max=kappa_max)
    assert _agree(res, ref.found, ref.lambda_cr, lambda_max), (
        f"family={family(seed)} n={kappa.size} lambda_max={lambda_max!r} "
        f"kappa_max={kappa_max!r}\n  oracle: {ref}\n  search: {res}"
    )


@pytest.mark.parametrize("case", CLOSED_FORM_CASES, ids=[c.name for c in CLOSED_FORM_CASES])
def test_search_closed_form(case):
    res = coalescence_boundary(
        case.kappa, case.a_hat, case.lambda_max, TOL, kappa_max=case.kappa_max
    )
    assert _agree(res, case.found, case.lambda_cr, case.lambda_max), (
        f"expected found={case.found} lambda_cr={case.lambda_cr!r}\n  search: {res}"
    )
    if case.found and np.isfinite(case.kappa_cr):
        # Loose: Re mu of a bubble pair moves fast with lambda.
        assert abs(res.kappa_cr - case.kappa_cr) <= 1e-4 * abs(case.kappa_cr), res
