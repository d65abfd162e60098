"""Flutter-boundary search on a modal aeroelastic problem (paper Eq 27-31).

In M-orthonormal structural modes the undamped problem of Eq 30-31 reads

    (diag(kappa) + lambda A_hat) x = mu x,

with ``kappa`` the nondimensional natural frequencies (Eq 32) and ``A_hat =
rho t a Phi^T A Phi`` the modal piston-theory matrix. For real ``lambda`` the
eigenvalues ``mu`` are real or complex-conjugate pairs. Flutter onset is the
smallest ``lambda`` at which two real ``mu`` coalesce and turn complex.

How the onset is decided (robust to round-off and degenerate pairs):

1. **Complexity test.** An eigenvalue counts as complex only when
   ``|Im mu| > imag_tolerance * max|mu|``. Round-off in an exactly
   degenerate, uncoupled pair (e.g. the (1,2)/(2,1) modes of a square plate)
   gives ``|Im mu| ~ 1e-15 max|mu|`` and so never triggers an onset.
2. **Scan.** ``lambda`` is scanned from 0 on a grid whose step follows the
   two-mode coalescence estimate of every mode pair, in chunks up to
   ``lambda_max``; each chunk is one batched eigenvalue call.
3. **No missed crossing.** For every adjacent pair ``k`` of sorted
   eigenvalues the signed discriminant ``d_k = Re((mu_(k+1) - mu_k)^2)``
   (positive for a real pair, ``-4 Im^2`` for a complex pair) is analytic
   in ``lambda`` through a coalescence. Where ``d_k`` has a local minimum
   on the grid whose parabolic fit dips to zero or below, the interval is
   rescanned finely, so a narrow complex bubble between grid points is not
   missed; two eigenvalues that merely cross (uncoupled modes) stay real on
   the fine grid and give no onset.
4. **Root.** In the first interval with a complex pair, Brent's method on
   ``d_k`` locates ``lambda_cr`` to ``1e-10`` relative.

With damping the problem is quadratic, solved in state space, and the onset
is where the largest growth rate ``Re s`` crosses zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

__all__ = [
    "FlutterResult",
    "aeroelastic_eigenvalues",
    "coalescence_boundary",
    "damped_boundary",
    "damped_eigenvalues",
    "two_mode_estimate",
]


@dataclass(frozen=True)
class FlutterResult:
    """Outcome of a flutter search.

    Attributes
    ----------
    found : whether an onset lies below ``lambda_max``
    lambda_cr : nondimensional dynamic pressure at onset (``nan`` when not found)
    kappa_cr : ``Re mu`` (undamped) or ``|s|^2`` (damped) at onset
    modes : 1-based indices, in ascending order of ``Re mu`` just before onset, of the
        two modes that coalesce (``None`` when not found or for a single-mode onset)
    lambda_max : the search limit
    evaluations : eigenvalue problems solved
    """

    found: bool
    lambda_cr: float
    kappa_cr: float
    modes: tuple[int, int] | None
    lambda_max: float
    evaluations: int


def aeroelastic_eigenvalues(kappa: NDArray, a_hat: NDArray, lam: NDArray | float) -> NDArray:
    """Sorted eigenvalues ``mu`` of ``diag(kappa) + lam A_hat``.

    ``lam`` scalar gives shape ``(n,)``; an array of shape ``(m,)`` gives ``(m, n)``.
    Sorted by real part, then imaginary part.
    """
    lam_arr = np.asarray(lam, dtype=float)
    mats = lam_arr[..., None, None] * a_hat + np.diag(kappa)
    return np.sort(np.linalg.eigvals(mats), axis=-1)


def two_mode_estimate(kappa: NDArray, a_hat: NDArray) -> float:
    """Smallest two-mode coalescence ``lambda`` over all mode pairs (``inf`` if none).

    For modes ``i, j`` the 2x2 problem coalesces where
    ``((k_j - k_i) + lam (a_jj - a_ii))^2 + 4 lam^2 a_ij a_ji = 0``.
    """
    k = np.asarray(kappa)
    dk = k[None, :] - k[:, None]
    dd = np.diag(a_hat)[None, :] - np.diag(a_hat)[:, None]
    p = a_hat * a_hat.T
    # (dk + lam dd)^2 + 4 lam^2 p = 0 -> (dd^2 + 4p) lam^2 + 2 dk dd lam + dk^2 = 0
    qa = dd * dd + 4.0 * p
    qb = 2.0 * dk * dd
    qc = dk * dk
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = qb * qb - 4.0 * qa * qc
        r1 = (-qb + np.sqrt(disc)) / (2.0 * qa)
        r2 = (-qb - np.sqrt(disc)) / (2.0 * qa)
    roots = np.concatenate([r1.ravel(), r2.ravel()])
    iu = np.triu(np.ones_like(p, dtype=bool), 1).ravel()
    roots = np.concatenate([r1.ravel()[iu], r2.ravel()[iu]])
    roots = roots[np.isfinite(roots) & (roots > 0)]
    return float(roots.min()) if roots.size else float("inf")


def _complex_mask(mu: NDArray, tol: float) -> NDArray:
    scale = np.max(np.abs(mu), axis=-1, keepdims=True)
    return np.abs(mu.imag) > tol * scale


def _discriminants(mu: NDArray) -> NDArray:
    diff = mu[..., 1:] - mu[..., :-1]
    return (diff * diff).real


def _dips(lams: NDArray, d: NDArray) -> list[tuple[float, float]]:
    """Intervals around local minima of ``d[j, k]`` whose parabola through 3 points dips <= 0."""
    out: list[tuple[float, float]] = []
    for j in range(1, lams.size - 1):
        d0, d1, d2 = d[j - 1], d[j], d[j + 1]
        local = (d1 <= d0) & (d1 <= d2)
        if not np.any(local):
            continue
        x0, x1, x2 = lams[j - 1], lams[j], lams[j + 1]
        # Parabola through the three points; minimum value.
        den = (x0 - x1) * (x0 - x2) * (x1 - x2)
        a = (x2 * (d1 - d0) + x1 * (d0 - d2) + x0 * (d2 - d1)) / den
        b = (x2 * x2 * (d0 - d1) + x1 * x1 * (d2 - d0) + x0 * x0 * (d1 - d2)) / den
        c = d1 - a * x1 * x1 - b * x1
        with np.errstate(divide="ignore", invalid="ignore"):
            xm = np.where(a > 0, -b / (2 * a), x1)
            dm = np.where(a > 0, c - b * b / (4 * a), d1)
        inside = (xm > x0) & (xm < x2)
        if np.any(local & inside & (dm <= 0.0)):
            out.append((float(x0), float(x2)))
    return out


def _scan_interval(
    kappa: NDArray, a_hat: NDArray, lo: float, hi: float, n: int, tol: float, depth: int,
    counter: list[int],
) -> tuple[float, float, NDArray] | None:
    """First sub-interval of ``[lo, hi]`` (n steps) ending in a complex pair, or ``None``.

    Returns ``(lam_real, lam_complex, complex_pair_indices)``.
    """
    lams = np.linspace(lo, hi, n + 1)
    mu = aeroelastic_eigenvalues(kappa, a_hat, lams)
    counter[0] += lams.size
    cplx = _complex_mask(mu, tol)
    rows = np.flatnonzero(np.any(cplx, axis=1))
    first = int(rows[0]) if rows.size else lams.size
    if first == 0:
        return (lo, lo, np.flatnonzero(cplx[0, :-1] & cplx[0, 1:]))
    # Look for narrow bubbles in the real part before the first complex point.
    if depth > 0 and first >= 3:
        d = _discriminants(mu[:first])
        for a, b in _dips(lams[:first], d):
            hit = _scan_interval(kappa, a_hat, a, b, 16, tol, depth - 1, counter)
            if hit is not None:
                return hit
    if rows.size:
        j = first
        pairs = np.flatnonzero(cplx[j, :-1] & cplx[j, 1:])
        return (float(lams[j - 1]), float(lams[j]), pairs)
    return None


def coalescence_boundary(
    kappa: NDArray,
    a_hat: NDArray,
    lambda_max: float,
    imag_tolerance: float = 1e-7,
    n_grid: int = 12,
) -> FlutterResult:
    """Smallest ``lambda`` where two eigenvalues of ``diag(kappa) + lambda A_hat`` coalesce.

    Parameters
    ----------
    kappa : ``(n,)`` nondimensional natural frequencies, ascending
    a_hat : ``(n, n)`` modal piston-theory matrix
    lambda_max : search limit
    imag_tolerance : relative size of ``Im mu`` that counts as complex
    n_grid : grid points per scan chunk
    """
    kappa = np.asarray(kappa, dtype=float)
    counter = [0]
    est = two_mode_estimate(kappa, a_hat)
    step_hi = min(lambda_max, 1.5 * est) if np.isfinite(est) else lambda_max / 4.0
    lo, hi = 0.0, step_hi
    hit = None
    while lo < lambda_max:
        hit = _scan_interval(kappa, a_hat, lo, hi, n_grid, imag_tolerance, 2, counter)
        if hit is not None:
            break
        lo, hi = hi, min(lambda_max, hi + max(hi - lo, 0.5 * hi))
    if hit is None:
        return FlutterResult(False, float("nan"), float("nan"), None, lambda_max, counter[0])
    lam_a, lam_b, pairs = hit
    if lam_b <= lam_a:
        mu0 = aeroelastic_eigenvalues(kappa, a_hat, lam_a)
        k = int(pairs[0]) if pairs.size else 0
        return FlutterResult(True, lam_a, float(mu0[k].real), (k + 1, k + 2), lambda_max,
                             counter[0])

    best: tuple[float, int] | None = None
    for k in pairs:
        k = int(k)

        def f(lam: float, k: int = k) -> float:
            counter[0] += 1
            return float(_discriminants(aeroelastic_eigenvalues(kappa, a_hat, lam))[k])

        fa, fb = f(lam_a), f(lam_b)
        if not (fa > 0.0 and fb < 0.0):
            continue
        root = brentq(f, lam_a, lam_b, xtol=1e-12 * lam_b, rtol=1e-12, maxiter=100)
        if best is None or root < best[0]:
            best = (root, k)
    if best is None:
        # Complex at lam_b but no clean sign change: report the bracket end.
        k = int(pairs[0]) if pairs.size else 0
        best = (lam_b, k)
    lam_cr, k = best
    mu = aeroelastic_eigenvalues(kappa, a_hat, lam_cr)
    kappa_cr = float(0.5 * (mu[k].real + mu[k + 1].real))
    return FlutterResult(True, float(lam_cr), kappa_cr, (k + 1, k + 2), lambda_max, counter[0])


def damped_eigenvalues(
    kappa: NDArray, a_hat: NDArray, g_hat: NDArray, zeta: float, lam: float
) -> NDArray:
    """State-space eigenvalues ``s`` (nondimensional, ``s_dim = omega_ref s``), shape ``(2n,)``.

    Solves ``s^2 x + s (lam G_hat + diag(2 zeta sqrt(kappa))) x + (diag(kappa) + lam A_hat) x
    = 0``; ``G_hat`` is the modal aerodynamic damping per unit ``lambda``.
    """
    n = kappa.size
    k = np.diag(kappa) + lam * a_hat
    c = lam * g_hat + np.diag(2.0 * zeta * np.sqrt(np.maximum(kappa, 0.0)))
    state = np.zeros((2 * n, 2 * n))
    state[:n, n:] = np.eye(n)
    state[n:, :n] = -k
    state[n:, n:] = -c
    s = np.linalg.eigvals(state)
    return s[np.argsort(np.abs(s.imag))]


def damped_boundary(
    kappa: NDArray,
    a_hat: NDArray,
    g_hat: NDArray,
    zeta: float,
    lambda_max: float,
    n_grid: int = 24,
) -> FlutterResult:
    """Smallest ``lambda`` where the largest growth rate ``Re s`` turns positive.

    A growth rate counts as positive above ``1e-9 sqrt(max kappa)``, so the
    marginal ``Re s = 0`` of the undamped structure at ``lambda = 0`` is no onset.
    """
    kappa = np.asarray(kappa, dtype=float)
    tol = 1e-9 * float(np.sqrt(np.max(np.abs(kappa))))
    counter = [0]

    def growth(lam: float) -> float:
        counter[0] += 1
        return float(np.max(damped_eigenvalues(kappa, a_hat, g_hat, zeta, lam).real)) - tol

    est = two_mode_estimate(kappa, a_hat)
    hi = min(lambda_max, 2.0 * est) if np.isfinite(est) else lambda_max
    grid = np.concatenate([np.linspace(0.0, hi, n_grid + 1)[1:],
                           np.linspace(hi, lambda_max, n_grid + 1)[1:] if hi < lambda_max else []])
    prev = 0.0
    for lam in grid:
        if growth(lam) > 0.0:
            lo = prev
            if lo == 0.0:
                lo = 1e-9 * lam
                if growth(lo) > 0.0:
                    return FlutterResult(True, 0.0, float("nan"), None, lambda_max, counter[0])
            root = brentq(growth, lo, lam, xtol=1e-12 * lam, rtol=1e-12, maxiter=100)
            s = damped_eigenvalues(kappa, a_hat, g_hat, zeta, root)
            unstable = s[np.argmax(s.real)]
            return FlutterResult(True, float(root), float(abs(unstable) ** 2), None, lambda_max,
                                 counter[0])
        prev = lam
    return FlutterResult(False, float("nan"), float("nan"), None, lambda_max, counter[0])
