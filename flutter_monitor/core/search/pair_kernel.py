"""The steady update's onset on the pair's discriminant, compiled (numba).

The refresh of a kept certificate (:func:`~flutter_monitor.core.search.steady._refresh`)
locates ``lambda_cr`` again on the coalescing pair's discriminant: at each point LAPACK
``dgeev`` of ``H = K + lambda A_hat``, the pair nearest the first-order centres of the
pair sample whose range holds the point (:func:`~flutter_monitor.core.search.pair_roots._pick`),
its discriminant ``Re((mu_a - mu_b)^2)``, a Newton or secant step bracketed by two points a
fraction of the root's tolerance apart
(:func:`~flutter_monitor.core.search.pair_roots._bracketed`), and the fresh search's root
finder to its tolerance (:func:`~flutter_monitor.core.search.march._root`). In Python
that is a few ``dgeev`` calls wrapped in some hundred small calls; :func:`pair_onset` does
all of it in one compiled call, ``dgeev`` included.

It evaluates the same expressions in the same order as those Python functions, which
stay the reference (``tests/core/test_pair_kernel.py`` compares the two on seeded
problems; they agree to the bit where the same LAPACK routine runs on the same matrix):
``dgeev`` is SciPy's own (``scipy.linalg.cython_lapack``, the routine behind
``scipy.linalg.lapack.dgeev``, with the same workspace), called on the matrix in column
order. Where the reference would fall back on
:func:`~flutter_monitor.core.search.march._pick_pair` (the centres' nearest eigenvalues
are not a pair closed under conjugation), where ``dgeev`` fails or an eigenvalue is not
finite, the kernel does not decide (:attr:`Onset.UNDECIDED`) and the caller runs the
Python reference; it never returns another answer.

Compilation as for :mod:`~flutter_monitor.core.search.disc_kernel` (eager signature, numba's
on-disk cache, the GIL released): :func:`~flutter_monitor.core.search.discs.load_disc_kernel`
imports this module at start-up. ``dgeev``'s address is registered with LLVM under
:data:`_DGEEV` at import, before the cached code is linked (a cached function may not hold
a raw address: it changes between processes).
"""

from __future__ import annotations

import math
from enum import IntEnum

import llvmlite.binding as llvm
import numba
import numpy as np
from numba.extending import get_cython_function_address
from numpy.typing import NDArray

__all__ = ["Onset", "pair_onset"]

#: The symbol under which SciPy's ``dgeev`` is linked into the compiled code.
_DGEEV = "flutter_monitor_scipy_dgeev"
llvm.add_symbol(_DGEEV, get_cython_function_address("scipy.linalg.cython_lapack", "dgeev"))
_dgeev = numba.types.ExternalFunction(_DGEEV, numba.types.void(*([numba.types.voidptr] * 14)))

#: Secant steps from the last ``lambda_cr`` before a bracket must be found
#: (``pair_roots._BRACKET_STEPS``).
_BRACKET_STEPS = 6
#: The step beside the predicted onset that gives the first secant (``pair_roots._STEP_RTOL``).
_STEP_RTOL = 1e-7
#: The root's tolerance, relative (``march._root``'s default, ``pair_roots._ROOT_RTOL``).
_ROOT_RTOL = 1e-10
#: Iterations of ``march._root``.
_ROOT_ITERATIONS = 100
#: Points one call may evaluate: two first, two per bracket step, the root's and one more.
_CAPACITY = 2 + 2 * _BRACKET_STEPS + _ROOT_ITERATIONS + 2


class Onset(IntEnum):
    """What :func:`pair_onset` decided."""

    #: ``lambda_cr`` located, with the pair's eigenvalues and eigenvectors there.
    FOUND = 0
    #: No proof (the pair not significant at ``A``, a point outside both pair samples'
    #: ranges, or no bracket): the reference returns ``None`` there too.
    NONE = 1
    #: The kernel cannot decide: run the Python reference.
    UNDECIDED = 2


#: :class:`Onset` as the compiled code's constants.
_FOUND, _NONE, _UNDECIDED = int(Onset.FOUND), int(Onset.NONE), int(Onset.UNDECIDED)

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _geev(k_now, a_hat, lam, vectors, a, wr, wi, vr, work, ints, chars):
    """``dgeev`` of ``k_now + lam a_hat`` into ``wr``, ``wi`` and (``vectors``) ``vr``.

    ``a`` and ``vr`` ``(n, n)`` C-ordered buffers holding column-ordered matrices
    (``vr[j]`` is eigenvector column ``j``); ``work`` ``(4 n,)`` (SciPy's default
    workspace). Returns LAPACK's ``info``.
    """
    n = k_now.shape[0]
    for i in range(n):
        for j in range(n):
            a[j, i] = k_now[i, j] + lam * a_hat[i, j]
    chars[0] = 78  # 'N': no left eigenvectors
    chars[1] = 86 if vectors else 78  # 'V' or 'N'
    ints[0] = n
    ints[1] = n
    ints[2] = 1
    ints[3] = n if vectors else 1
    ints[4] = work.size
    ints[5] = 0
    _dgeev(
        chars[0:1].ctypes,
        chars[1:2].ctypes,
        ints[0:1].ctypes,
        a.ctypes,
        ints[1:2].ctypes,
        wr.ctypes,
        wi.ctypes,
        work.ctypes,  # vl is not referenced with jobvl 'N'
        ints[2:3].ctypes,
        vr.ctypes,
        ints[3:4].ctypes,
        work.ctypes,
        ints[4:5].ctypes,
        ints[5:6].ctypes,
    )
    return ints[5]


@_jit
def _nearest(wr, wi, c, skip):
    """Index of the eigenvalue nearest ``c`` (the first of equals), ``skip`` excluded."""
    best = math.inf
    k_best = -1
    for k in range(wr.size):
        if k == skip:
            continue
        d = abs(complex(wr[k], wi[k]) - c)
        if k_best < 0 or d < best:
            best, k_best = d, k
    return k_best


@_jit
def _pick(wr, wi, c0, c1):
    """``pair_roots._pick`` of ``wr + i wi``: ``(i, j)``, or ``(-1, -1)`` where it falls back."""
    i = _nearest(wr, wi, c0, -1)
    j = _nearest(wr, wi, c1, -1)
    if i == j:  # near the coalescence: the two nearest the centres' middle
        mid = 0.5 * (c0 + c1)
        i = _nearest(wr, wi, mid, -1)
        j = _nearest(wr, wi, mid, i)
    if i != j and ((wi[i] == 0.0 and wi[j] == 0.0) or (wr[i] == wr[j] and wi[i] == -wi[j])):
        return i, j
    return -1, -1


@_jit
def _centres(lam, s_lam, mu, bdiag, pair, rows, s_reach):
    """``pair_roots._centres_at``: the range holding ``lam`` (``-1`` if none) and its centres.

    The ranges are those of samples ``rows``, in order: ``s_lam[s] -+ s_reach[r]`` for
    ``s = rows[r]``, with the discs of its pair ``pair[s]``.
    """
    for r in range(rows.size):
        s = rows[r]
        h = lam - s_lam[s]
        if abs(h) <= s_reach[r]:
            i, j = pair[s, 0], pair[s, 1]
            m_i, b_i, m_j, b_j = mu[s, i], bdiag[s, i], mu[s, j], bdiag[s, j]
            c0 = complex(m_i.real + h * b_i.real, m_i.imag + h * b_i.imag)
            c1 = complex(m_j.real + h * b_j.real, m_j.imag + h * b_j.imag)
            return r, c0, c1
    return -1, 0j, 0j


@_jit
def _quadratic_step(xs, ds, m):
    """``march._quadratic_step`` of the three newest of ``xs[:m]``, ``ds[:m]`` (NaN for none)."""
    x0, x1, x2 = xs[m - 3], xs[m - 2], xs[m - 1]
    y0, y1, y2 = ds[m - 3], ds[m - 2], ds[m - 1]
    if x0 == x1 or x1 == x2 or x0 == x2:
        return math.nan
    f01 = (y1 - y0) / (x1 - x0)
    f12 = (y2 - y1) / (x2 - x1)
    c2 = (f12 - f01) / (x2 - x0)
    bq = f12 + c2 * (x2 - x1)
    disc = bq * bq - 4.0 * c2 * y2
    if disc >= 0.0:
        sq = math.sqrt(disc)
        den = bq + sq if bq >= 0 else bq - sq
        if den != 0.0:
            return x2 - 2.0 * y2 / den
    return math.nan


def _signature() -> tuple:
    """Argument types of :func:`pair_onset` (any memory layout of the matrices)."""
    t = numba.types
    f1, f2 = t.Array(t.float64, 1, "A"), t.Array(t.float64, 2, "A")
    c2 = t.Array(t.complex128, 2, "A")
    i1, i2 = t.Array(t.int64, 1, "A"), t.Array(t.int64, 2, "A")
    f8 = t.float64
    return (f2, f2, f1, c2, c2, i2, i1, f1, f8, f8, f8, t.boolean, f8, f8)


@numba.njit(_signature(), cache=True, error_model="numpy", nogil=True)
def pair_onset(
    k_now: NDArray,
    a_hat: NDArray,
    s_lam: NDArray,
    mu: NDArray,
    bdiag: NDArray,
    pair: NDArray,
    rows: NDArray,
    s_reach: NDArray,
    x0: float,
    slope: float,
    lam_a: float,
    check_a: bool,
    tol: float,
    kmax: float,
) -> tuple:
    """Locate ``lambda_cr`` on the pair's discriminant from the predicted onset ``x0``.

    The Python reference is the root block of ``steady._refresh``: with ``check_a`` the
    pair's significance at ``lam_a`` (one eigenproblem), then
    ``pair_roots._bracketed`` from ``[x0]`` (a Newton step with the last ``slope < 0``) or
    ``[x0, x0 (1 + 1e-7)]``, which ends in ``march._root``, and the pair's eigenvectors
    at the bracket's upper end (else at ``lambda_cr``).

    Parameters
    ----------
    k_now, a_hat : ``(n, n)`` the problem ``H = k_now + lambda a_hat``
    s_lam : ``(k,)`` the kept samples' points; ``mu``, ``bdiag`` ``(k, n)`` their disc
        centres and first-order centre rates; ``pair`` ``(k, 2)`` their pairs
    rows, s_reach : ``(r,)`` the pair samples and their reaches at ``k_now``, in the order
        their ranges are tried (``W`` then ``A``)
    x0, slope : the predicted onset and the discriminant's last slope (NaN for none)
    lam_a : the significant sample's point (the bracket stays below it)
    check_a : whether the pair's significance at ``lam_a`` is to be checked
    tol, kmax : the significance tolerance and the trust window

    Returns
    -------
    ``(status, evaluations, lambda_cr, slope, mu, x, real)``: an :class:`Onset`, the
    eigenproblems solved (as the reference counts them), ``lambda_cr``, the
    discriminant's slope across the bracket, the pair's eigenvalues ``(2,)`` and
    eigenvectors ``(n, 2)`` (complex) at the point of the reference, and whether the
    reference's eigenvectors are real there (a real spectrum). Only with
    :attr:`Onset.FOUND` are the last five set.
    """
    n = k_now.shape[0]
    a = np.empty((n, n))
    wr = np.empty(n)
    wi = np.empty(n)
    vr = np.empty((n, n))
    work = np.empty(4 * n)
    ints = np.zeros(6, dtype=np.int32)
    chars = np.zeros(2, dtype=np.int8)
    xs = np.empty(_CAPACITY)
    ds = np.empty(_CAPACITY)
    # The pair at the upper point of each bracket step (the reference's ``seen``).
    up_lam = np.full(_BRACKET_STEPS, math.nan)
    up_mu = np.zeros((_BRACKET_STEPS, 2), dtype=np.complex128)
    up_x = np.zeros((_BRACKET_STEPS, n, 2), dtype=np.complex128)
    up_real = np.zeros(_BRACKET_STEPS, dtype=np.bool_)
    mu_out = np.zeros(2, dtype=np.complex128)
    x_out = np.zeros((n, 2), dtype=np.complex128)
    und, none = _UNDECIDED, _NONE
    evals = 0

    # One point: (status, i, j) with the pair in wr, wi (and vr); status 0 found.
    def at(lam, vectors):
        if _geev(k_now, a_hat, lam, vectors, a, wr, wi, vr, work, ints, chars) != 0:
            return und, -1, -1
        for k in range(n):
            if not (math.isfinite(wr[k]) and math.isfinite(wi[k])):
                return und, -1, -1
        r, c0, c1 = _centres(lam, s_lam, mu, bdiag, pair, rows, s_reach)
        if r < 0:
            return none, -1, -1
        if not (math.isfinite(abs(c0)) and math.isfinite(abs(c1))):
            return und, -1, -1
        i, j = _pick(wr, wi, c0, c1)
        if i < 0:
            return und, -1, -1
        return 0, i, j

    def disc(i, j):
        dr, di = wr[i] - wr[j], wi[i] - wi[j]
        return dr * dr - di * di

    def two_vectors(i, j, out):
        """``pair_roots._two_vectors`` (complex); whether the spectrum is real."""
        real = True
        for k in range(n):
            real = real and wi[k] == 0.0
        for c in range(2):
            t = i if c == 0 else j
            for r in range(n):
                if real or wi[t] == 0.0:
                    out[r, c] = vr[t, r]
                elif wi[t] > 0.0:
                    out[r, c] = complex(vr[t, r], vr[t + 1, r])
                else:
                    out[r, c] = complex(vr[t - 1, r], -vr[t, r])
        return real

    if check_a:
        evals += 1
        st, i, j = at(lam_a, False)
        if st != 0:
            return st, evals, math.nan, math.nan, mu_out, x_out, False
        sig = False
        for t in (i, j):
            z = complex(wr[t], wi[t])
            sig = sig or (abs(z.imag) > tol * abs(z) and z.real <= kmax)
        if not sig:
            return none, evals, math.nan, math.nan, mu_out, x_out, False
    m = 1 if slope < 0.0 else 2
    xs[0] = x0
    if m == 2:
        xs[1] = x0 * (1.0 + _STEP_RTOL)
    evals += m
    for p in range(m):
        st, i, j = at(xs[p], False)
        if st != 0:
            return st, evals, math.nan, math.nan, mu_out, x_out, False
        ds[p] = disc(i, j)
    ups = 0
    for _ in range(_BRACKET_STEPS):
        # pair_roots._bracketed: the next estimate, and two points about it.
        if m == 1:
            x1 = xs[0] - ds[0] / slope
        elif m >= 3:
            x1 = _quadratic_step(xs, ds, m)
            if x1 != x1:  # pair_roots._quadratic_zero's secant, unless points coincide
                if xs[m - 3] == xs[m - 2] or xs[m - 2] == xs[m - 1] or xs[m - 3] == xs[m - 1]:
                    return none, evals, math.nan, math.nan, mu_out, x_out, False
                f12 = (ds[m - 1] - ds[m - 2]) / (xs[m - 1] - xs[m - 2])
                if f12 == 0.0:
                    return none, evals, math.nan, math.nan, mu_out, x_out, False
                x1 = xs[m - 1] - ds[m - 1] / f12
        else:
            if ds[1] == ds[0]:
                return none, evals, math.nan, math.nan, mu_out, x_out, False
            x1 = xs[1] - ds[1] * (xs[1] - xs[0]) / (ds[1] - ds[0])
        half = 0.4 * _ROOT_RTOL * x1
        lo_p, hi_p = x1 - half, x1 + half
        if not (0.0 < lo_p and hi_p < lam_a):
            return none, evals, math.nan, math.nan, mu_out, x_out, False
        evals += 2
        st, i, j = at(lo_p, False)
        if st != 0:
            return st, evals, math.nan, math.nan, mu_out, x_out, False
        xs[m] = lo_p
        ds[m] = disc(i, j)
        st, i, j = at(hi_p, True)
        if st != 0:
            return st, evals, math.nan, math.nan, mu_out, x_out, False
        xs[m + 1] = hi_p
        ds[m + 1] = disc(i, j)
        up_lam[ups] = hi_p
        up_mu[ups, 0] = complex(wr[i], wi[i])
        up_mu[ups, 1] = complex(wr[j], wi[j])
        up_real[ups] = two_vectors(i, j, up_x[ups])
        ups += 1
        m += 2
        order = np.argsort(xs[:m], kind="mergesort")  # stable, as sorted()
        for q in range(m - 1):
            lo_i, hi_i = order[q], order[q + 1]
            if not (ds[lo_i] > 0.0 >= ds[hi_i]):
                continue
            ra, rb = xs[lo_i], xs[hi_i]
            # march._root on [ra, rb]: the bracket ends' values at their first occurrence.
            fa = math.nan
            fb = math.nan
            for q2 in range(m - 1, -1, -1):
                if xs[q2] == ra:
                    fa = ds[q2]
                if xs[q2] == rb:
                    fb = ds[q2]
            aa, bb = ra, rb
            rtol = _ROOT_RTOL
            tol_r = rtol * max(abs(aa), 1e-9 * abs(bb), 1e-300)
            root = math.nan
            for _it in range(_ROOT_ITERATIONS):
                cand = _quadratic_step(xs, ds, m) if m >= 3 else math.nan
                if cand != cand or not (aa < cand < bb):
                    cand = aa - fa * (bb - aa) / (fb - fa) if fb != fa else 0.5 * (aa + bb)
                    if not (aa < cand < bb):
                        cand = 0.5 * (aa + bb)
                if bb - aa <= tol_r or (m > 2 and abs(cand - xs[m - 1]) <= 0.1 * tol_r):
                    root = cand
                    break
                evals += 1
                st, i, j = at(cand, False)
                if st != 0:
                    return st, evals, math.nan, math.nan, mu_out, x_out, False
                fc = disc(i, j)
                xs[m] = cand
                ds[m] = fc
                m += 1
                if fc > 0.0:
                    aa, fa = cand, fc
                else:
                    bb, fb = cand, fc
                if bb - aa <= tol_r:
                    root = 0.5 * (aa + bb)
                    break
            if root != root:
                root = 0.5 * (aa + bb)
            new_slope = (ds[hi_i] - ds[lo_i]) / (rb - ra)
            # The pair's eigenvectors at the bracket's upper end, else at lambda_cr.
            for u in range(ups - 1, -1, -1):
                if up_lam[u] == rb:
                    mu_out[:] = up_mu[u]
                    x_out[:, :] = up_x[u]
                    return _FOUND, evals, root, new_slope, mu_out, x_out, up_real[u]
            evals += 1
            st, i, j = at(root, True)
            if st != 0:
                return st, evals, math.nan, math.nan, mu_out, x_out, False
            mu_out[0] = complex(wr[i], wi[i])
            mu_out[1] = complex(wr[j], wi[j])
            real = two_vectors(i, j, x_out)
            return _FOUND, evals, root, new_slope, mu_out, x_out, real
    return none, evals, math.nan, math.nan, mu_out, x_out, False
