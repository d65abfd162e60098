"""The coalescing pair of a kept certificate read at given ``lambda``, and its bracketed root.

Helpers of :mod:`~flutter_monitor.core.search.steady`: at a point ``lambda`` of the flutter
problem ``K_f + lambda A_f``, one ``dgeev`` gives the eigenvalues, and the pair is the two
nearest the centres the kept samples predict there (closed under conjugation). The onset
``lambda_cr`` is the zero of the pair's discriminant (real pair below, complex above),
bracketed from the last value by secant steps and finished by the fresh search's root
finder (:func:`~flutter_monitor.core.search.march._root`) to the same tolerance
(:func:`_onset`). This Python code is the reference of the compiled kernel that the
update runs (:mod:`~flutter_monitor.core.search.pair_kernel`), and runs where that kernel
cannot decide.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import discs, march
from .kept import _Kept

__all__: list[str] = []


class _OutOfRange(Exception):
    """A point of the root's search lies outside every pair sample's range."""


#: Secant steps from the last ``lambda_cr`` before a bracket must be found.
_BRACKET_STEPS = 6


def _pick(mu: NDArray, c0: complex, c1: complex) -> tuple[int, int]:
    """Pick the pair among ``mu`` nearest the centres ``c0``, ``c1`` (``march._pick_pair``).

    Each centre's nearest eigenvalue, when they are two and closed under conjugation
    (then the matched distance is the least of all pairs); else :func:`march._pick_pair`.
    """
    ml = mu.tolist()
    n = len(ml)
    i = min(range(n), key=lambda k: abs(ml[k] - c0))
    j = min(range(n), key=lambda k: abs(ml[k] - c1))
    if i == j:  # near the coalescence: the two nearest the centres' middle
        mid = 0.5 * (c0 + c1)
        i, j = sorted(range(n), key=lambda k: abs(ml[k] - mid))[:2]
    if i != j:
        mi, mj = complex(ml[i]), complex(ml[j])
        if (mi.imag == 0.0 and mj.imag == 0.0) or mi == mj.conjugate():
            return i, j
    p = march._pick_pair(mu, np.array([c0, c1]))
    return int(p[0]), int(p[1])


def _centres_at(lam: float, ranges: tuple) -> tuple[complex, complex]:
    """Return the pair's first-order disc centres at ``lam`` (the pair sample holding it)."""
    for _, lam_s, r_s, (m_i, b_i, m_j, b_j) in ranges:
        h = lam - lam_s
        if abs(h) <= r_s:
            return m_i + h * b_i, m_j + h * b_j
    raise _OutOfRange


def _pairs_at(
    kept: _Kept,
    srch: march._Search,
    lams: list[float],
    ranges: tuple,
    seen: dict[float, tuple[NDArray, NDArray]] | None = None,
) -> NDArray:
    """Compute the pair's eigenvalues ``(m, 2)`` at ``lams`` (LAPACK ``dgeev``).

    At each point the pair is the one nearest the first-order centres of the pair discs
    of the pair sample whose range holds it (:func:`_pick`). With ``seen`` the last point
    is solved with eigenvectors, and its pair's eigenvalues ``(2,)`` and eigenvectors
    ``(n, 2)`` are stored there under its ``lambda``.
    """
    srch.evaluations += len(lams)
    out = np.empty((len(lams), 2), dtype=complex)
    last = len(lams) - 1
    for k, lam in enumerate(lams):
        vectors = seen is not None and k == last
        wr, wi, vr = discs._geev(srch.diag + lam * srch.a_hat, vectors)
        mu = wr + 1j * wi
        i, j = _pick(mu, *_centres_at(lam, ranges))
        out[k, 0], out[k, 1] = mu[i], mu[j]
        if vectors and seen is not None:
            seen[lam] = (out[k].copy(), _two_vectors(wi, vr, i, j))
    return out


def _two_vectors(wi: NDArray, vr: NDArray, i: int, j: int) -> NDArray:
    """Eigenvectors ``i`` and ``j`` ``(n, 2)`` from ``dgeev``'s real storage (``discs._eig``'s).

    Real where the spectrum is real (as ``discs._eig`` returns them), else complex.
    """
    if not wi.any():
        return vr[:, [i, j]]
    out = np.empty((vr.shape[0], 2), dtype=complex)
    for c, t in enumerate((i, j)):
        if wi[t] == 0.0:
            out[:, c] = vr[:, t]
        elif wi[t] > 0.0:
            out[:, c] = vr[:, t] + 1j * vr[:, t + 1]
        else:
            out[:, c] = vr[:, t - 1] - 1j * vr[:, t]
    return out


def _members(
    kept: _Kept, srch: march._Search, lam: float, ranges: tuple, vectors: bool = False
) -> tuple[NDArray, NDArray | None]:
    """Compute the pair's eigenvalues ``(2,)`` (and eigenvectors ``(n, 2)``) at ``lam``."""
    srch.evaluations += 1
    mu, x = discs._eig(srch.diag + lam * srch.a_hat, vectors)
    i, j = _pick(mu, *_centres_at(lam, ranges))
    return mu[[i, j]], (None if x is None else x[:, [i, j]])


def _bracketed(
    pairs, xs: list[float], ds: list[float], lam_a: float, slope: float
) -> tuple[float, float, float] | None:
    """Locate ``lambda_cr`` and the discriminant's slope there from points about the last onset.

    ``xs`` one point (a Newton step with the last ``slope``) or two and ``ds`` the pair's
    discriminant there. The zero of their secant (of the quadratic through the newest
    three, later) is
    bracketed by two points a fraction of the root's tolerance either side, in one stacked
    call (``pairs``); where they do not bracket it, the newest points step again. Then
    :func:`march._root` on the bracket, the same root finder and tolerance as a fresh
    search's: it is already that narrow, or it narrows it. ``pairs`` raises
    :class:`_OutOfRange` at a point outside every pair sample's range. ``None`` when no
    bracket is found below ``lam_a``. Returns ``lambda_cr``, the slope and the bracket's
    upper (complex) end, where ``pairs`` solved the eigenvectors too.
    """
    for _ in range(_BRACKET_STEPS):
        x1: float | None
        if len(xs) == 1:
            x1 = xs[0] - ds[0] / slope
        else:
            x1 = _quadratic_zero(xs, ds) if len(xs) >= 3 else _secant_zero(xs, ds)
        if x1 is None:
            return None
        half = 0.4 * _ROOT_RTOL * x1
        pts = [x1 - half, x1 + half]
        if not (0.0 < pts[0] and pts[1] < lam_a):
            return None
        got = pairs(pts, vectors=True)
        d = got[:, 0] - got[:, 1]
        xs = xs + pts
        ds = ds + (d * d).real.tolist()
        order = sorted(range(len(xs)), key=lambda i: xs[i])
        for i, k in zip(order[:-1], order[1:], strict=True):
            if ds[i] > 0.0 >= ds[k]:
                a, b = xs[i], xs[k]
                lam_cr = march._root(lambda lam: march._disc_value(pairs([lam])[0]), xs, ds, a, b)
                return float(lam_cr), (ds[k] - ds[i]) / (b - a), b
    return None


def _onset(
    kept: _Kept,
    srch: march._Search,
    lam_a: float,
    check_a: bool,
    w: tuple[int, float],
    a: tuple[int, float],
    compiled: bool = True,
) -> tuple[float, float, NDArray, NDArray] | None:
    """Locate ``lambda_cr`` again on the pair's discriminant, from the last onset.

    With ``check_a`` first the pair's significance at ``lam_a`` (by its eigenvalues).
    Then a Newton step with the last slope (else a secant from two points), bracketed and
    narrowed by :func:`_bracketed`, on the ranges of the pair samples ``w`` and ``a``
    (``(index, reach)``, ``W``'s tried first). Returns ``lambda_cr``, the discriminant's
    slope there, the pair's eigenvalues ``(2,)`` and eigenvectors ``(n, 2)``, or ``None``
    where the kept certificate does not prove it. The compiled kernel
    (:func:`~flutter_monitor.core.search.pair_kernel.pair_onset`) does it in one call,
    and this function's Python code (``compiled=False``), the reference, where the kernel
    cannot decide.
    """
    x0 = 2.0 * kept.lam_cr - kept.lam_cr_prev
    if compiled:
        from .pair_kernel import Onset, pair_onset

        status, n_eig, lam_cr, slope, mu_cr, x_cr, real = pair_onset(
            srch.diag,
            srch.a_hat,
            kept.lam,
            kept.mu,
            kept.bdiag,
            kept.pair,
            np.array((w[0], a[0])),
            np.array((w[1], a[1])),
            x0,
            kept.slope,
            lam_a,
            check_a,
            srch.tol,
            srch.kmax,
        )
        srch.evaluations += n_eig
        if status == Onset.FOUND:
            return lam_cr, slope, mu_cr, (x_cr.real.copy() if real else x_cr)
        if status == Onset.NONE:
            return None
    ranges = (_range(kept, *w), _range(kept, *a))
    seen: dict[float, tuple[NDArray, NDArray]] = {}

    def pairs(lams: list[float], vectors: bool = False) -> NDArray:
        """Read the pair's eigenvalues ``(len(lams), 2)`` from the pair samples' discs."""
        return _pairs_at(kept, srch, lams, ranges, seen if vectors else None)

    try:
        # The pair is still significant at A (found): by its discs, else its eigenvalues.
        if check_a:
            mu_p = pairs([lam_a])[0]
            tol, kmax = srch.tol, srch.kmax
            if not np.any((np.abs(mu_p.imag) > tol * np.abs(mu_p)) & (mu_p.real <= kmax)):
                return None
        # Newton-like: the onset extrapolated from the last two, and a point beside it.
        # With the last slope one point gives the first (Newton) step, else two.
        xs = [x0] if kept.slope < 0.0 else [x0, x0 * (1.0 + _STEP_RTOL)]
        got = pairs(xs)
        d = got[:, 0] - got[:, 1]
        root = _bracketed(pairs, xs, (d * d).real.tolist(), lam_a, kept.slope)
        if root is None:
            return None
        lam_cr, slope, b = root
        # The pair's eigenvectors at the bracket's complex end, within the root's tolerance
        # of lambda_cr (else at lambda_cr itself).
        mu_cr, x_vec = seen[b] if b in seen else _members(kept, srch, lam_cr, ranges, True)
    except _OutOfRange:
        return None
    assert x_vec is not None
    return lam_cr, slope, mu_cr, x_vec


def _range(kept: _Kept, s: int, reach: float) -> tuple:
    """Pair sample ``s``'s range and pair discs: ``(s, lambda_s, reach, (mu_i, b_i, mu_j, b_j))``.

    Python numbers: the pair's centres at ``lambda`` are ``mu + (lambda - lambda_s) b``.
    """
    i, j = int(kept.pair[s, 0]), int(kept.pair[s, 1])
    mu, b = kept.mu[s].tolist(), kept.bdiag[s].tolist()
    return s, float(kept.lam[s]), reach, (mu[i], b[i], mu[j], b[j])


def _secant_zero(xs: list[float], ds: list[float]) -> float | None:
    """Return the zero of the secant through the two newest points (``None`` if flat)."""
    (x0, x1), (y0, y1) = xs[-2:], ds[-2:]
    return x1 - y1 * (x1 - x0) / (y1 - y0) if y1 != y0 else None


#: The step beside the predicted onset that gives the first secant (relative).
_STEP_RTOL = 1e-7


#: The root's tolerance, relative (``march._root``'s default).
_ROOT_RTOL = 1e-10


def _quadratic_zero(xs: list[float], ds: list[float]) -> float | None:
    """Return the zero of the quadratic through the three newest points (else the secant's)."""
    step = march._quadratic_step(xs, ds)
    if step is not None or len(set(xs[-3:])) < 3:
        return step
    (x1, x2), (y1, y2) = xs[-2:], ds[-2:]
    f12 = (y2 - y1) / (x2 - x1)
    return x2 - y2 / f12 if f12 != 0.0 else None
