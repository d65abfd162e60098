"""Flutter-boundary search on a modal aeroelastic problem (paper Eq 27-31).

In M-orthonormal structural modes the undamped problem of Eq 30-31 reads

    (diag(kappa) + lambda A_hat) x = mu x,

with ``kappa`` the nondimensional natural frequencies (Eq 32) and ``A_hat =
rho t a Phi^T A Phi`` the modal piston-theory matrix. For real ``lambda`` the
eigenvalues ``mu`` are real or complex-conjugate pairs. Flutter onset is the
smallest ``lambda`` at which two real ``mu`` coalesce and turn complex.

How the onset is decided (robust to round-off and degenerate pairs):

1. **Significance test.** An eigenvalue counts as complex only when
   ``|Im mu| > imag_tolerance * |mu|`` (default ``1e-2``). Since the growth
   rate over the frequency of a complex pair is ``Im mu / (2 Re mu)``, this
   asks for an instability stronger than a modal damping ratio of
   ``imag_tolerance / 2 = 0.5 %`` would absorb. Round-off in an exactly
   degenerate, uncoupled pair (the (1,2)/(2,1) modes of a square plate, the
   degenerate pairs of a +-45 degree plate) gives ``|Im mu| ~ 1e-13 |mu|``
   and never triggers an onset; nor does the weak coalescence of a nearly
   degenerate, weakly coupled pair: modes 7 and 8 of an SCSC square
   [0/90]4 plate coalesce at lambda ~ 211 but their ``|Im mu| / |mu|`` stays
   near ``1e-3`` up to the main (1,2) flutter at ~ 457, where it jumps past
   ``0.2``. Such weak instabilities are absorbed by any structural damping.
   The coalescence that does pass the test is reported at the point where the
   pair turned complex, not where it passed the threshold.
2. **Trust window.** Only eigenvalues with ``Re mu <= kappa_max`` (the
   highest structural mode the basis holds exactly) are examined, so that
   poorly resolved Ritz values of the enrichment vectors cannot create an
   onset.
3. **Scan.** ``lambda`` is scanned from 0 on a grid whose step follows the
   two-mode coalescence estimate of every mode pair (the first chunk ends at
   twice the smallest estimate), in chunks of doubling length up to
   ``lambda_max``; each chunk is one batched eigenvalue call.
4. **No missed crossing.** For every adjacent pair ``k`` of sorted
   eigenvalues the signed discriminant ``d_k = Re((mu_(k+1) - mu_k)^2)``
   (positive for a real pair, ``-4 Im^2`` for a complex pair) is analytic
   in ``lambda`` through a coalescence. Where ``d_k`` has a local minimum
   on the grid whose parabolic fit dips clearly below zero, the interval is
   rescanned finely, so a complex bubble between grid points is not missed;
   two eigenvalues that merely cross (uncoupled modes) stay real on the fine
   grid and give no onset.
5. **Root.** In the first interval with a significant complex pair, the
   zero of ``d_k`` (the coalescence itself) is located by safeguarded
   quadratic interpolation to ``1e-9`` relative. If the pair was already
   weakly complex at the interval's start, the onset reported is where
   ``|Im mu| / |mu|`` reaches the tolerance.

With damping the problem is quadratic, solved in state space, and the onset
is where the largest growth rate ``Re s`` crosses zero.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgeev as _dgeev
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

    For modes ``i, j`` with coupling product ``p = a_ij a_ji < 0`` the 2x2 problem
    (diagonal aerodynamic terms neglected) coalesces at
    ``lambda = |kappa_j - kappa_i| / (2 sqrt(-p))``.
    """
    p = a_hat * a_hat.T
    iu = _triu(kappa.size)
    pu = p[iu]
    neg = pu < 0.0
    if not np.any(neg):
        return float("inf")
    dk = np.abs(kappa[iu[1]] - kappa[iu[0]])[neg]
    return float(np.min(dk / (2.0 * np.sqrt(-pu[neg]))))


@functools.lru_cache(maxsize=16)
def _triu(n: int) -> tuple[NDArray, NDArray]:
    return np.triu_indices(n, 1)


@functools.lru_cache(maxsize=16)
def _fractions(n: int) -> NDArray:
    return np.arange(n + 1) / n


def _discriminants(mu: NDArray) -> NDArray:
    diff = mu[..., 1:] - mu[..., :-1]
    return (diff * diff).real


class _Problem:
    """``diag(kappa) + lam A_hat`` with evaluation counting."""

    def __init__(self, kappa: NDArray, a_hat: NDArray, tol: float, kappa_max: float) -> None:
        self.kappa_max = kappa_max
        self.a_hat = a_hat
        self.diag = np.diag(kappa)
        self.tol = tol
        self.evaluations = 0
        self.last = np.sort(kappa.astype(complex))

    def eig(self, lams: NDArray) -> NDArray:
        """Sorted eigenvalues at each of ``lams``, shape ``(m, n)``."""
        self.evaluations += lams.size
        if lams.size == 1:
            # One matrix: call LAPACK directly (the batched wrapper costs more than geev).
            wr, wi, _, _, info = _dgeev(
                lams[0] * self.a_hat + self.diag, compute_vl=0, compute_vr=0, overwrite_a=1
            )
            if info != 0:
                raise np.linalg.LinAlgError(f"dgeev failed (info={info})")
            mu = np.sort(wr + 1j * wi)[None, :]
        else:
            mats = lams[:, None, None] * self.a_hat + self.diag
            mu = np.sort(np.linalg.eigvals(mats), axis=-1)
        self.last = mu[-1]
        return mu

    def complex_rows(self, mu: NDArray) -> NDArray:
        """``(m, n)`` mask of eigenvalues that count as (significantly) complex."""
        return (np.abs(mu.imag) > self.tol * np.abs(mu)) & (mu.real <= self.kappa_max)

    def disc(self, lam: float, k: int) -> float:
        """Signed discriminant ``d_k`` of sorted pair ``k`` at ``lam``."""
        return float(_discriminants(self.eig(np.array([lam]))[0])[k])

    def excess(self, lam: float, k: int) -> float:
        """``max(|Im mu| / |mu|)`` of pair ``k`` minus the tolerance, at ``lam``."""
        mu = self.eig(np.array([lam]))[0][k : k + 2]
        return float(np.max(np.abs(mu.imag) / np.abs(mu))) - self.tol


def _dips(lams: NDArray, d: NDArray) -> list[tuple[float, float]]:
    """Intervals around strict local minima of ``d[j, k]`` (over j) whose parabola through
    the three points dips clearly below zero."""
    out: list[tuple[float, float]] = []
    if lams.size < 3:
        return out
    d0, d1, d2 = d[:-2], d[1:-1], d[2:]
    local = (d1 < d0) & (d1 < d2)
    if not np.any(local):
        return out
    x0, x1, x2 = lams[:-2, None], lams[1:-1, None], lams[2:, None]
    # Divided differences of the parabola through the three points.
    f01 = (d1 - d0) / (x1 - x0)
    f12 = (d2 - d1) / (x2 - x1)
    a = (f12 - f01) / (x2 - x0)
    with np.errstate(divide="ignore", invalid="ignore"):
        xm = 0.5 * (x0 + x1) - f01 / (2.0 * a)
        dm = d0 + f01 * (xm - x0) + a * (xm - x0) * (xm - x1)
    deep = local & (a > 0) & (xm > x0) & (xm < x2) & (dm < -1e-9 * np.maximum(d0, d2))
    for j in np.flatnonzero(np.any(deep, axis=1)):
        out.append((float(lams[j]), float(lams[j + 2])))
    return out


def _first_complex(
    prob: _Problem, lo: float, mu_lo: NDArray, hi: float, n: int, depth: int
) -> tuple[NDArray, NDArray, int] | None:
    """Scan ``(lo, hi]`` in ``n`` steps; return ``(lams, mu, j)`` with row ``j`` the first
    complex one (``lams``/``mu`` include ``lo`` as row 0), or ``None``."""
    lams = lo + (hi - lo) * _fractions(n)
    mu = np.vstack([mu_lo[None, :], prob.eig(lams[1:])])
    rows = np.flatnonzero(prob.complex_rows(mu).any(axis=1))
    first = int(rows[0]) if rows.size else lams.size
    if depth > 0:
        d = _discriminants(mu[:first])
        for a, b in _dips(lams[:first], d):
            ia = int(np.searchsorted(lams, a))
            hit = _first_complex(prob, a, mu[ia], b, 4, depth - 1)
            if hit is not None:
                return hit
    if rows.size:
        return lams, mu, first
    return None


def _root(
    f: Callable[[float], float],
    xs: list[float],
    ds: list[float],
    a: float,
    b: float,
    rtol: float = 1e-9,
) -> float:
    """Zero of ``f`` in ``[a, b]`` (``f(a) > 0 > f(b)``) by safeguarded interpolation.

    ``xs``, ``ds`` are known samples (the bracket ends among them). ``f = d_k`` is
    analytic with a simple zero at a coalescence, so quadratic interpolation
    through the three newest samples converges superlinearly; secant and
    bisection steps keep it inside the bracket. Stops when the next step is
    below ``rtol`` relative.
    """
    fa = ds[xs.index(a)]
    fb = ds[xs.index(b)]
    tol = rtol * max(abs(b), 1e-300)
    for _ in range(60):
        cand = None
        if len(xs) >= 3:
            (x0, x1, x2), (y0, y1, y2) = xs[-3:], ds[-3:]
            if x0 != x1 and x1 != x2 and x0 != x2:
                f01 = (y1 - y0) / (x1 - x0)
                f12 = (y2 - y1) / (x2 - x1)
                c2 = (f12 - f01) / (x2 - x0)
                # y = y2 + bq (x - x2) + c2 (x - x2)^2: zero nearest x2
                bq = f12 + c2 * (x2 - x1)
                disc = bq * bq - 4.0 * c2 * y2
                if disc >= 0.0:
                    sq = np.sqrt(disc)
                    den = bq + sq if bq >= 0 else bq - sq
                    if den != 0.0:
                        cand = x2 - 2.0 * y2 / den
        if cand is None or not (a < cand < b):
            cand = a - fa * (b - a) / (fb - fa)
            if not (a < cand < b):
                cand = 0.5 * (a + b)
        if abs(cand - xs[-1]) <= tol or b - a <= tol:
            return float(cand)
        fc = f(cand)
        xs.append(cand)
        ds.append(fc)
        if fc > 0.0:
            a, fa = cand, fc
        elif fc < 0.0:
            b, fb = cand, fc
        else:
            return float(cand)
    return 0.5 * (a + b)


def coalescence_boundary(
    kappa: NDArray,
    a_hat: NDArray,
    lambda_max: float,
    imag_tolerance: float = 1e-2,
    kappa_max: float | None = None,
    n_grid: int = 8,
) -> FlutterResult:
    """Smallest ``lambda`` where two eigenvalues of ``diag(kappa) + lambda A_hat`` coalesce
    into a significantly complex pair (see the module docstring).

    Parameters
    ----------
    kappa : ``(n,)`` nondimensional natural frequencies (Ritz values), ascending
    a_hat : ``(n, n)`` modal piston-theory matrix
    lambda_max : search limit
    imag_tolerance : ``|Im mu| / |mu|`` above which a pair counts as complex
    kappa_max : trust window; eigenvalues with larger real part are ignored (default: all)
    n_grid : grid points per scan chunk
    """
    kappa = np.asarray(kappa, dtype=float)
    kmax = float("inf") if kappa_max is None else float(kappa_max)
    prob = _Problem(kappa, np.asarray(a_hat, dtype=float), imag_tolerance, kmax)
    est = two_mode_estimate(kappa, prob.a_hat)
    # The two-mode estimate is typically 10-30% low; the first chunk reaches twice it.
    hi = min(lambda_max, 2.0 * est) if np.isfinite(est) else lambda_max / 4.0
    lo, mu_lo = 0.0, np.sort(kappa.astype(complex))
    hit = None
    while lo < lambda_max:
        hit = _first_complex(prob, lo, mu_lo, hi, n_grid, 1)
        if hit is not None:
            break
        lo, hi = hi, min(lambda_max, 2.0 * hi)
        mu_lo = prob.last
    if hit is None:
        return FlutterResult(False, float("nan"), float("nan"), None, lambda_max, prob.evaluations)
    lams, mu, j = hit
    cplx = prob.complex_rows(mu[j : j + 1])[0]
    pairs = np.flatnonzero(cplx[:-1] & cplx[1:])
    if j == 0 or pairs.size == 0:
        k = int(pairs[0]) if pairs.size else int(np.argmax(cplx))
        k = min(k, kappa.size - 2)
        lam_cr = float(lams[j])
        mu_cr = mu[j]
    else:
        best: tuple[float, int] | None = None
        for k in pairs:
            k = int(k)
            d = _discriminants(mu[: j + 1])[:, k]
            if d[j - 1] > 0.0:
                # Real at the interval start: the onset is the coalescence itself.
                i0 = max(j - 2, 0)
                while i0 < j - 1 and d[i0] <= 0.0:
                    i0 += 1
                xs = [float(x) for x in lams[i0 : j + 1]]
                ds = [float(x) for x in d[i0 : j + 1]]
                root = _root(lambda x, k=k: prob.disc(x, k), xs, ds, xs[-2], xs[-1])
            elif j >= 2 and d[j - 2] > 0.0:
                # Coalesced in the previous interval (e.g. on a grid point): report the
                # coalescence itself.
                xs = [float(lams[j - 2]), float(lams[j - 1])]
                ds = [float(d[j - 2]), float(d[j - 1])]
                root = (
                    _root(lambda x, k=k: prob.disc(x, k), xs, ds, xs[0], xs[1])
                    if ds[1] < 0.0
                    else xs[1]
                )
            else:
                # Long weakly complex: the onset is where it becomes significant.
                ea = prob.excess(float(lams[j - 1]), k)
                eb = prob.excess(float(lams[j]), k)
                xs, ds = [float(lams[j - 1]), float(lams[j])], [-ea, -eb]
                root = (
                    _root(lambda x, k=k: -prob.excess(x, k), xs, ds, xs[0], xs[1])
                    if ea < 0.0 < eb
                    else float(lams[j - 1])
                )
            if best is None or root < best[0]:
                best = (root, k)
        assert best is not None
        lam_cr, k = best
        # The last evaluation lies within the root tolerance of lam_cr (for a single pair).
        mu_cr = prob.last if pairs.size == 1 else prob.eig(np.array([lam_cr]))[0]
    kappa_cr = float(0.5 * (mu_cr[k].real + mu_cr[k + 1].real))
    return FlutterResult(
        True, float(lam_cr), kappa_cr, (k + 1, k + 2), lambda_max, prob.evaluations
    )


def damped_eigenvalues(
    kappa: NDArray, a_hat: NDArray, g_hat: NDArray, zeta: float, lam: float
) -> NDArray:
    """State-space eigenvalues ``s`` (nondimensional, ``s_dim = omega_ref s``), shape ``(2n,)``.

    Solves ``s^2 x + s (lam G_hat + C_s) x + (K + lam A_hat) x = 0``; ``G_hat`` is the
    modal aerodynamic damping per unit ``lambda``. ``kappa`` is either the diagonal
    ``(n,)`` of a K-diagonal basis or a full ``(n, n)`` stiffness; the structural damping
    ``C_s = 2 zeta sqrt(K)`` (modal viscous damping ratio ``zeta``).
    """
    kappa = np.asarray(kappa, dtype=float)
    if kappa.ndim == 1:
        k0 = np.diag(kappa)
        cs = np.diag(2.0 * zeta * np.sqrt(np.maximum(kappa, 0.0)))
    else:
        k0 = kappa
        w, v = np.linalg.eigh(0.5 * (kappa + kappa.T))
        cs = (v * (2.0 * zeta * np.sqrt(np.maximum(w, 0.0)))) @ v.T
    n = k0.shape[0]
    k = k0 + lam * a_hat
    c = lam * g_hat + cs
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
    kappa_max: float | None = None,
) -> FlutterResult:
    """Smallest ``lambda`` where the largest growth rate ``Re s`` turns positive.

    A growth rate counts as positive above ``1e-9 sqrt(max kappa)``, so the
    marginal ``Re s = 0`` of the undamped structure at ``lambda = 0`` is no onset.
    """
    kappa = np.asarray(kappa, dtype=float)
    diag = np.diag(kappa) if kappa.ndim == 2 else kappa
    tol = 1e-9 * float(np.sqrt(np.max(np.abs(diag))))
    kmax = float("inf") if kappa_max is None else float(kappa_max)
    counter = [0]

    def growth(lam: float) -> float:
        counter[0] += 1
        s = damped_eigenvalues(kappa, a_hat, g_hat, zeta, lam)
        s = s[np.abs(s) ** 2 <= kmax]  # trust window, as for the undamped search
        return float(np.max(s.real)) - tol

    est = two_mode_estimate(diag, a_hat)
    hi = min(lambda_max, 2.0 * est) if np.isfinite(est) else lambda_max
    grid = np.concatenate(
        [
            np.linspace(0.0, hi, n_grid + 1)[1:],
            np.linspace(hi, lambda_max, n_grid + 1)[1:] if hi < lambda_max else [],
        ]
    )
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
            return FlutterResult(
                True, float(root), float(abs(unstable) ** 2), None, lambda_max, counter[0]
            )
        prev = lam
    return FlutterResult(False, float("nan"), float("nan"), None, lambda_max, counter[0])
