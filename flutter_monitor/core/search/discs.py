"""Gershgorin discs of one sample of the certified search.

At a sample ``lambda_j`` the search diagonalises ``H = X diag(mu) X^-1`` (LAPACK ``dgeev``)
and bounds the eigenvalues of ``H(lambda_j + h)`` by discs whose centres and radii are
polynomials in ``h``: the first-order similarity and a bound on its second-order remainder
(:func:`_rates`). The *reach* of a sample is the largest ``|h|`` over which every disc is
safe (:func:`_disc_parts`, :func:`_combine`). By default the disc data come from the compiled
kernel (:mod:`~flutter_monitor.core.search.disc_kernel`); the NumPy functions here stay the
reference. The method and its guarantee: :mod:`~flutter_monitor.core.search.flutter`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgeev as _dgeev
from scipy.linalg.lapack import dgetrf as _dgetrf
from scipy.linalg.lapack import dgetri as _dgetri
from scipy.linalg.lapack import zgetrf as _zgetrf
from scipy.linalg.lapack import zgetri as _zgetri

__all__ = ["load_disc_kernel"]


#: Relative gap below which two eigenvalues are "close": their coupling stays first order.
_CLOSE = 0.05


#: Largest ``|h| ||E||_inf`` of the first-order similarity (Neumann factor 4/3).
_NEUMANN = 0.25


@dataclass(frozen=True)
class _Sample:
    """Eigen-decomposition of ``H(lam)`` and its Gershgorin disc data (module docstring).

    ``mu`` ``(n,)`` eigenvalues, the disc centres at ``h = 0``; ``b`` ``(n, n)``
    ``X^-1 A_hat X``; ``nu`` round-off radius; ``a`` ``(n,)`` first-order and ``g``
    ``(n,)`` second-order radius rates; ``h_e`` the largest ``|h|`` of the expansion;
    ``reach`` the certified ``|h|`` and ``limiting`` the disc that sets it; ``h12``
    ``(n,)`` and ``h3m`` ``(n, n)`` the per-disc and pairwise reaches of
    :func:`_disc_parts` (:func:`_safe_reaches` combines them). For the reuse of the
    sample at another problem (:mod:`~flutter_monitor.core.search.search_state`) it keeps
    ``f_d`` ``(n,)`` (the second-order centre rates), the balanced eigenvectors ``x`` and
    their inverse ``xi`` ``(n, n)`` and the first-order similarity ``e`` ``(n, n)``; there
    ``nu`` may be one radius per disc, ``(n,)``.
    """

    lam: float
    mu: NDArray
    b: NDArray
    nu: float | NDArray
    a: NDArray
    g: NDArray
    h_e: float
    reach: float
    limiting: int
    h12: NDArray
    h3m: NDArray
    f_d: NDArray | None = None
    x: NDArray | None = None
    xi: NDArray | None = None
    e: NDArray | None = None

    def discs(self, h: float) -> tuple[NDArray, NDArray]:
        """Centres and radii of the discs at ``lambda = lam + h``."""
        ah = abs(h)
        return self.mu + h * np.diag(self.b), self.nu + ah * self.a + ah * ah * self.g

    def moving_discs(self, h: float) -> tuple[NDArray, NDArray]:
        """Centres and radii of the discs with moving centres at ``lambda = lam + h``.

        Centres ``mu + h B_ii + h^2 F_ii``, radii ``nu + |h| a + h^2 (g - |F_ii|)``: the
        discs whose pairwise disjointness :func:`_disc_parts` bounds (module docstring).
        """
        assert self.f_d is not None
        ah = abs(h)
        centres = self.mu + h * np.diag(self.b) + h * h * self.f_d
        return centres, self.nu + ah * self.a + ah * ah * (self.g - np.abs(self.f_d))


def _eig(h: NDArray, vectors: bool = True) -> tuple[NDArray, NDArray | None]:
    """Compute eigenvalues ``(n,)`` and complex right eigenvectors ``(n, n)`` of a real matrix.

    LAPACK ``dgeev``, unpacked from its real storage of conjugate pairs (real
    eigenvectors when the spectrum is real).
    """
    wr, wi, vr = _geev(h, vectors)
    mu = wr + 1j * wi
    if not vectors:
        return mu, None
    if not wi.any():
        return mu, vr  # a real spectrum: real eigenvectors (real arithmetic downstream)
    return mu, _pair_vectors(wi, vr)


def _geev(h: NDArray, vectors: bool) -> tuple[NDArray, NDArray, NDArray]:
    """LAPACK ``dgeev`` of a real matrix: ``wr``, ``wi`` ``(n,)`` and its real storage ``vr``."""
    wr, wi, _, vr, info = _dgeev(h, compute_vl=0, compute_vr=int(vectors))
    if info != 0:
        raise np.linalg.LinAlgError(f"dgeev failed (info={info})")
    return wr, wi, vr


def _pair_vectors(wi: NDArray, vr: NDArray) -> NDArray:
    """Complex eigenvectors ``(n, n)`` from ``dgeev``'s real storage ``vr`` of conjugate pairs."""
    first = np.flatnonzero(wi > 0.0)
    x = vr.astype(complex)
    re, im = vr[:, first], vr[:, first + 1]
    x[:, first] = re + 1j * im
    x[:, first + 1] = re - 1j * im
    return x


def _quad_reach(g: NDArray, a: NDArray, c: NDArray) -> NDArray:
    """Largest ``h >= 0`` with ``g h^2 + a h <= c`` (``g, a >= 0``); ``-inf`` where ``c < 0``."""
    cp = np.maximum(c, 0.0)
    out = 2.0 * cp / np.maximum(a + np.sqrt(a * a + 4.0 * g * cp), 1e-300)
    out[c < 0.0] = -np.inf
    return out


def _inverse(x: NDArray) -> NDArray | None:
    """``x^-1`` by LAPACK ``getrf``/``getri`` (``None`` if singular)."""
    getrf, getri = (_zgetrf, _zgetri) if x.dtype.kind == "c" else (_dgetrf, _dgetri)
    lu, piv, info = getrf(x)
    if info != 0:
        return None
    xi, info = getri(lu, piv, overwrite_lu=1)
    return xi if info == 0 else None


def _similarity(h: NDArray, h1: NDArray, close_rel: float = _CLOSE) -> tuple | None:
    """Diagonalise ``h`` and bound the eigenvalues of ``h + t h1`` near ``t = 0``.

    :func:`_bounds` without the centres' second-order rates.
    """
    out = _bounds(h, h1, close_rel)
    return None if out is None else out[:6]


def _bounds(h: NDArray, h1: NDArray, close_rel: float = _CLOSE) -> tuple | None:
    """:func:`_bounds_full` without its similarity ``(x, xi, e)``."""
    out = _bounds_full(h, h1, close_rel)
    return None if out is None else out[:7]


def _bounds_full(h: NDArray, h1: NDArray, close_rel: float = _CLOSE) -> tuple | None:
    """Diagonalise ``h`` and bound the eigenvalues of ``h + t h1`` near ``t = 0``.

    The first-order similarity of the module docstring, for any real matrices ``h`` and
    ``h1`` ``(n, n)``: every eigenvalue of ``h + t h1`` lies, for ``|t| <= h_e``, in one of
    the discs ``|z - mu_i - t b_i| <= nu + |t| a_i + t^2 g_i``, and also in ``|z - mu_i -
    t b_i - t^2 f_i| <= nu + |t| a_i + t^2 (g_i - |f_i|)``. Eigenvalues closer than
    ``close_rel`` (relative) keep their coupling first order (``a``). Returns ``(mu, b_full,
    nu, a, g, h_e, f, (x, xi, e))`` with ``b_full = X^-1 h1 X`` ``(n, n)`` (``b_i`` its
    diagonal), ``f`` ``(n,)`` the diagonal of the second-order remainder ``F``, the
    balanced eigenvectors ``x``, their inverse ``xi`` and the first-order similarity ``e``
    ``(n, n)``, or ``None`` for a numerically defective ``h``.
    """
    eig = _decomposed(h)
    if eig is None:
        return None
    ok, x, xi = _balance(*eig)
    mu = eig[0]
    if not ok:
        return None
    b, nu, a_near, g, h_e, f_d, e = _rates(mu, x, xi, h, h1, close_rel)
    return mu, b, float(nu), a_near, g, float(h_e), f_d, (x, xi, e)


def _decomposed(h: NDArray) -> tuple[NDArray, NDArray, NDArray] | None:
    """Eigenvalues ``mu`` ``(n,)``, eigenvectors ``x`` and ``x^-1`` ``(n, n)`` of a real ``h``.

    LAPACK ``dgeev`` and ``getrf``/``getri``; real arrays (real arithmetic downstream) when
    the spectrum is real. ``None`` where an eigenvalue is not finite or ``x`` is singular.
    """
    wr, wi, vr = _geev(h, True)
    if not wi.any():
        mu, x = wr, vr
        if not math.isfinite(wr.sum()):
            return None
    else:
        mu = wr + 1j * wi
        if not math.isfinite(abs(mu.sum())):
            return None
        x = _pair_vectors(wi, vr)
    xi = _inverse(x)
    return None if xi is None else (mu, x, xi)


def _balance(mu: NDArray, x: NDArray, xi: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Balance an eigen-decomposition ``x diag(mu) xi`` and say where it can be bounded.

    Shapes ``(..., n)`` and ``(..., n, n)`` (one matrix or a stack). Rows of ``xi`` and
    columns of ``x`` get equal norms. Returns ``(ok, x, xi)``, ``ok`` false where the
    scaled eigenvector matrix is too ill-conditioned (or not finite).
    """
    real = mu.dtype.kind != "c"
    ax2 = x * x if real else x.real**2 + x.imag**2
    axi2 = xi * xi if real else xi.real**2 + xi.imag**2
    sc = np.sqrt(np.sqrt(axi2.sum(axis=-1) / ax2.sum(axis=-2)))
    x = x * sc[..., None, :]
    xi = xi / sc[..., :, None]
    axes = (-2, -1) if mu.ndim > 1 else None
    cond = np.abs(x).max(axis=axes) * np.abs(xi).max(axis=axes)
    ok = np.isfinite(cond) & (cond <= 1e12) & np.isfinite(mu).all(axis=-1)
    return ok, x, xi


def _rates(
    mu: NDArray, x: NDArray, xi: NDArray, h: NDArray, h1: NDArray, close_rel: float
) -> tuple:
    """Disc data of :func:`_bounds` from a balanced eigen-decomposition ``h = x diag(mu) xi``.

    Shapes ``(..., n)`` for ``mu`` and ``(..., n, n)`` for ``x``, ``xi`` and ``h`` (one
    matrix or a stack, :func:`_balance`); ``h1`` ``(n, n)``. Returns ``(b_full, nu, a, g,
    h_e, f, e)`` (``e`` the first-order similarity ``E``).
    """
    n = mu.shape[-1]
    mb = xi @ np.concatenate([h @ x, h1 @ x], axis=-1)
    m0, b = mb[..., :n], mb[..., n:]
    # Centres are the eigenvalues; everything else of X^-1 H X is round-off, radius nu.
    np.einsum("...ii->...i", m0)[...] -= mu  # a writable view of the diagonals
    # |(I + hE)^-1 - I| <= 1/3 and |(I + hE)^-1| |I + hE| <= 5/3 for |h| |E| <= 1/4.
    nu = (5.0 / 3.0) * np.abs(m0).sum(axis=-1).max(axis=-1)
    dc = mu[..., None, :] - mu[..., :, None]
    am = np.abs(mu)
    close = np.abs(dc) <= (0.5 * close_rel) * (am[..., :, None] + am[..., None, :])
    b_close = b * close  # the diagonal and the coupling of close eigenvalues
    dc[close] = 1.0
    e = (b - b_close) / dc
    f = b @ e - e @ b_close
    bd = b.diagonal(axis1=-2, axis2=-1)
    a_near = np.abs(b_close).sum(axis=-1) - np.abs(bd)
    f_rows = np.abs(f).sum(axis=-1)
    g = f_rows + f_rows.max(axis=-1, keepdims=True) / 3.0
    e_norm = np.abs(e).sum(axis=-1).max(axis=-1)
    h_e = np.divide(_NEUMANN, e_norm, out=np.full_like(e_norm, math.inf), where=e_norm > 0.0)
    return b, nu, a_near, g, h_e, f.diagonal(axis1=-2, axis2=-1).copy(), e


@functools.cache
def load_disc_kernel() -> Callable[..., tuple]:
    """Return the compiled disc kernel (:mod:`~flutter_monitor.core.search.disc_kernel`).

    The first call compiles it, or loads it from numba's cache, and the steady update's
    onset kernel with it (:mod:`~flutter_monitor.core.search.pair_kernel`); build them at
    start-up (:class:`~flutter_monitor.core.online.monitor.FlutterMonitor` does), not on
    the hot path. Raises ``ModuleNotFoundError`` when numba is not installed.
    """
    from . import pair_kernel  # noqa: F401  (compiled or loaded from the cache on import)
    from .disc_kernel import disc_stack

    return disc_stack


def _expand(
    diag: NDArray, a_hat: NDArray, lam: float, tol: float, kmax: float, compiled: bool = True
) -> _Sample | None:
    """Diagonalise ``H(lam) = diag + lam A_hat`` and bound its eigenvalues nearby.

    See the module docstring; ``None`` for a numerically defective sample. After LAPACK,
    the disc data come from the compiled kernel (:func:`load_disc_kernel`), or with
    ``compiled=False`` from the NumPy functions (``_balance``, ``_rates``,
    ``_disc_parts``, ``_combine``), the reference it is tested against.
    """
    h = diag + lam * a_hat
    if not compiled:
        sim = _bounds_full(h, a_hat)
        if sim is None:
            return None
        mu, b, nu, a_near, g, h_e, f_d, (x, xi, e) = sim
        h12, h3m = _disc_parts(mu, b.diagonal(), nu, a_near, g, f_d, tol, kmax)
        safe = _combine(mu, h12, h3m)
        return _sample_of(lam, mu, b, nu, a_near, g, h_e, h12, h3m, safe, f_d, x, xi, e)
    eig = _decomposed(h)
    if eig is None:
        return None
    mu, x, xi = eig
    out = load_disc_kernel()(mu[None], x[None], xi[None], h[None], a_hat, _CLOSE, tol, kmax)
    ok, x, xi, b, nu, a_near, g, h_e, f_d, e, h12, h3m, safe = (v[0] for v in out)
    if not ok:
        return None
    return _sample_of(lam, mu, b, nu, a_near, g, h_e, h12, h3m, safe, f_d, x, xi, e)


def _sample_of(
    lam: float,
    mu: NDArray,
    b: NDArray,
    nu: float,
    a: NDArray,
    g: NDArray,
    h_e: float,
    h12: NDArray,
    h3m: NDArray,
    safe: NDArray,
    f_d: NDArray,
    x: NDArray,
    xi: NDArray,
    e: NDArray,
) -> _Sample:
    """Build the :class:`_Sample` at ``lam`` from its disc data (its reach from ``safe``)."""
    worst = int(safe.argmin())
    reach = min(float(h_e), float(safe[worst]))
    return _Sample(
        float(lam), mu, b, float(nu), a, g, float(h_e), reach, worst, h12, h3m, f_d, x, xi, e
    )


def _expand_or_none(
    diag: NDArray, a_hat: NDArray, lam: float, tol: float, kmax: float, compiled: bool = True
) -> _Sample | None:
    """:func:`_expand`, with ``None`` where LAPACK fails on the sample."""
    try:
        return _expand(diag, a_hat, lam, tol, kmax, compiled)
    except np.linalg.LinAlgError:
        return None


def _expand_batch(
    diag: NDArray,
    a_hat: NDArray,
    lams: NDArray,
    tol: float,
    kmax: float,
    compiled: bool = True,
) -> list[_Sample | None]:
    """:func:`_expand` at each of ``lams`` ``(k,)``, in stacked calls.

    The same similarity, discs and reaches, one sample (or ``None``) per ``lambda``; the
    stacked eigen-decomposition is NumPy's (LAPACK ``geev`` per matrix), the disc data
    the compiled kernel's in one call (or with ``compiled=False`` NumPy's). Where a stacked
    call fails (a singular eigenvector matrix, no convergence) each sample is redone alone.
    """
    hs = diag + lams[:, None, None] * a_hat
    try:
        mu, x = np.linalg.eig(hs)
        xi = np.linalg.inv(x)
    except np.linalg.LinAlgError:
        return [_expand_or_none(diag, a_hat, float(lam), tol, kmax, compiled) for lam in lams]
    if compiled:
        parts = load_disc_kernel()(mu, x, xi, hs, a_hat, _CLOSE, tol, kmax)
        ok, x, xi, b, nu, a_near, g, h_e, f_d, e, h12, h3m, safe = parts
    else:
        ok, x, xi = _balance(mu, x, xi)
        with np.errstate(all="ignore"):  # in samples that ok rules out
            b, nu, a_near, g, h_e, f_d, e = _rates(mu, x, xi, hs, a_hat, _CLOSE)
            bdiag = np.einsum("kii->ki", b)
            h12, h3m = _disc_parts(mu, bdiag, nu, a_near, g, f_d, tol, kmax)
            safe = _combine(mu, h12, h3m)
    worst = safe.argmin(axis=-1)
    out: list[_Sample | None] = []
    for k in range(lams.size):
        if not ok[k]:
            out.append(None)
            continue
        mk, bk, fk = mu[k], b[k], f_d[k]
        if mk.dtype.kind == "c" and not mk.imag.any():  # a real spectrum in a complex stack
            mk, bk, fk = mk.real.copy(), bk.real.copy(), fk.real.copy()
        w = int(worst[k])
        out.append(
            _Sample(
                float(lams[k]),
                mk,
                bk,
                float(nu[k]),
                a_near[k],
                g[k],
                float(h_e[k]),
                min(float(h_e[k]), float(safe[k, w])),
                w,
                h12[k],
                h3m[k],
                fk,
                x[k],
                xi[k],
                e[k],
            )
        )
    return out


def _disc_parts(
    c: NDArray,
    bdiag: NDArray,
    nu: float | NDArray,
    a: NDArray,
    g: NDArray,
    f_d: NDArray,
    tol: float,
    kmax: float,
) -> tuple[NDArray, NDArray]:
    """Compute the safe reaches of each disc alone and of each pair of discs.

    Centres ``c``, centre rates ``bdiag`` (first order) and ``f_d`` (second order),
    radius rates ``a`` and ``g``, all ``(n,)``, round-off radius ``nu`` (the discs of
    :func:`_bounds`); or a stack of such discs, ``(k, n)`` and ``nu`` ``(k,)``, with
    results stacked the same way. ``nu`` of the shape of ``c`` is one radius per disc
    (a reused sample, :mod:`~flutter_monitor.core.search.search_state`). Returns ``h12``
    ``(n,)``, the largest ``|h|`` over which a disc lies beyond the window or cannot hold
    a significant eigenvalue (:func:`_safe_reaches` (1), (2)), and ``h3m`` ``(n, n)``,
    over which two discs stay disjoint (``inf`` on the diagonal).

    (1) uses the discs with linear centres. (2) and (3) use the moving centres ``c + h
    bdiag + h^2 f_d`` with radii ``nu + |h| a + h^2 (g - |f_d|)``: two discs stay
    disjoint while ``|c_i - c_j| - |h| |b_i - b_j| - h^2 |f_i - f_j|`` exceeds their radii;
    a disc whose centre stays real (``c``, ``bdiag`` and ``f_d`` real) holds no
    significant eigenvalue while ``(1 + tol) radius <= tol (|c| - |h| |b| - h^2 |f|)``,
    and any other disc while ``(1 + tol) (radius + |h| |b| + h^2 |f|) <= tol |c| - |Im c|``.
    """
    n = c.shape[-1]
    nu_c = np.asarray(nu)
    if nu_c.ndim != c.ndim:
        nu_c = nu_c[..., None]  # a scalar, or one per matrix of a stack
    bd = np.abs(bdiag)
    fd = np.abs(f_d)
    g_off = g - fd  # the radius rate around the moving centre
    k2 = 1.0 + tol
    if "c" in (c.dtype.kind, bdiag.dtype.kind, f_d.dtype.kind):
        on_axis = (c.imag == 0.0) & (bdiag.imag == 0.0) & (f_d.imag == 0.0)
        g2 = np.where(on_axis, k2 * g_off + tol * fd, k2 * g)
        a2 = np.where(on_axis, k2 * a + tol * bd, k2 * (a + bd))
    else:
        g2 = k2 * g_off + tol * fd
        a2 = k2 * a + tol * bd
    lead = c.shape[:-1]

    def pairwise(v: NDArray) -> NDArray:
        return v.reshape(*lead, n * n)

    # The three conditions in one call (elementwise): (1) and (2) per disc, (3) per pair.
    h = _quad_reach(
        np.concatenate(
            [
                g,
                g2,
                pairwise(
                    g_off[..., :, None]
                    + g_off[..., None, :]
                    + np.abs(f_d[..., :, None] - f_d[..., None, :])
                ),
            ],
            axis=-1,
        ),
        np.concatenate(
            [
                bd + a,
                a2,
                pairwise(
                    np.abs(bdiag[..., :, None] - bdiag[..., None, :])
                    + (a[..., :, None] + a[..., None, :])
                ),
            ],
            axis=-1,
        ),
        np.concatenate(
            [
                c.real - (kmax + nu_c),
                tol * np.abs(c) - np.abs(c.imag) - k2 * nu_c,
                pairwise(
                    np.abs(c[..., :, None] - c[..., None, :])
                    - (nu_c[..., :, None] + nu_c[..., None, :])
                ),
            ],
            axis=-1,
        ),
    )
    h3m = h[..., 2 * n :].reshape(*lead, n, n)
    np.einsum("...ii->...i", h3m)[...] = np.inf
    return np.maximum(h[..., :n], h[..., n : 2 * n]), h3m


def _combine(c: NDArray, h12: NDArray, h3m: NDArray, exempt: NDArray | None = None) -> NDArray:
    """Combine the parts of :func:`_disc_parts` into the safe reach of each disc, ``(n,)``.

    A real-centred disc is also safe while it is disjoint from all others; the discs of
    ``exempt`` (indices) need only stay disjoint from the others.
    """
    if exempt is not None:
        h3m = h3m.copy()
        h3m[exempt[:, None], exempt[None, :]] = np.inf
    iso = h3m.min(axis=-1)
    if exempt is None:
        if c.dtype.kind == "c":
            iso[c.imag != 0.0] = -np.inf
        safe = np.maximum(h12, iso)
    else:
        safe = np.maximum(
            h12, iso if c.dtype.kind != "c" else np.where(c.imag == 0.0, iso, -np.inf)
        )
        safe[exempt] = iso[exempt]
    safe[np.isnan(safe)] = -np.inf  # fail closed
    return safe


def _safe_reaches(s: _Sample, exempt: NDArray | None = None) -> NDArray:
    """Per disc of ``s``, the largest ``|h|`` over which it is safe, ``(n,)``.

    A disc is safe when (1) it lies beyond the trust window, or (2) it cannot hold a
    significant eigenvalue (``|Im z| <= tol |z|`` for every ``z`` in it, since ``|Im z|
    <= |Im c| + d`` and ``|z| >= |c| - d`` for a disc of centre ``c`` and radius ``d``),
    or (3) it is real-centred and disjoint from every other disc. The discs of ``exempt``
    (indices of a pair) need not be safe, but must stay disjoint from all the others.
    """
    return _combine(s.mu, s.h12, s.h3m, exempt)


def _reach(s: _Sample, exempt: NDArray) -> float:
    """Find the largest ``|h|`` over which every disc of ``s`` is safe.

    The discs of the pair ``exempt`` are not checked (:func:`_safe_reaches`).
    """
    return float(min(s.h_e, _safe_reaches(s, exempt).min()))


def _pair(s: _Sample, tol: float, kmax: float) -> NDArray | None:
    """Return the indices of the significant eigenvalues of ``s`` and their conjugates (or None)."""
    mu = s.mu
    sig = (np.abs(mu.imag) > tol * np.abs(mu)) & (mu.real <= kmax)
    if not sig.any():
        return None
    idx = set(np.flatnonzero(sig).tolist())
    for i in list(idx):
        idx.add(int(np.argmin(np.abs(mu - np.conj(mu[i])))))
    return np.array(sorted(idx))
