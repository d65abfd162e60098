"""The kept certificate as stacked arrays, and its update at a changed stiffness.

:class:`~flutter_monitor.core.search.kept._Kept` holds the samples of the last certified search (see
:mod:`~flutter_monitor.core.search.search_state`, whose docstring states the guarantee) in
stacked arrays: per sample ``s`` its ``lambda_s``, eigenvalues ``mu`` ``(k, n)``, balanced
eigenvectors ``X`` and ``X^-1`` ``(k, n, n)``, ``|E_s|`` and the disc data, and the
stiffness it was expanded on (its reference). Samples of two kinds:

* *below* samples (no exempt pair): their discs show that no eigenvalue is significant on
  ``lambda_s -+ reach``; chained up from ``lambda = 0`` they certify ``[0, c_B]``;
* *pair* samples (the coalescing pair exempt): ``A``, where the pair is significant, and
  ``W``, on whose discs ``lambda_cr`` is located. On their ranges the pair's discs are
  disjoint from all others, so only the pair can be significant there. They are expanded
  on the same reference with ``W``'s point in ``A``'s range, where both hold the same pair;
  enlarged by the same change, each pair's discs stay disjoint from the others all along
  the change, so they still hold the same pair.

:func:`_refresh` re-proves the answer at a new stiffness: one compiled call enlarges every
sample's discs by its own rows of the exact change and returns their reaches
(:func:`~flutter_monitor.core.search.disc_kernel.enlarged_reaches`); the below chain must
meet the pair's range, the pair must still be significant at ``A`` (by ``A``'s enlarged
discs, else one eigenvalue problem), and ``lambda_cr`` is found again on the pair's
discriminant from the last one: a Newton step with the last slope, then two points a
fraction of the root's tolerance either side of the estimate (secant or quadratic steps
again where they do not bracket it), narrowed by
:func:`~flutter_monitor.core.search.march._root` (a fresh search's root finder and
tolerance); the pair is read at each point from the discs of the pair sample whose range
holds it. That root is one compiled call
(:func:`~flutter_monitor.core.search.pair_kernel.pair_onset`, ``dgeev`` included), whose
Python reference (:func:`~flutter_monitor.core.search.pair_roots._onset` with
``compiled=False``) runs where the kernel cannot decide. It returns ``None`` where any of
this fails (the caller then searches afresh).

Re-anchoring, before the headroom runs out, a few samples per update: a link of the
below chain that would break within :data:`_HEADROOM_UPDATES` updates shrinking like the
last gets its more shrunk sample expanded again at the current problem, or a new sample
in its overlap where the link is thin by itself, taking the most shrunk other samples
with it up to :data:`_REANCHOR_PER_UPDATE` in one stacked call; a break re-anchors the
shrunk samples at once and a gap under the pair's range gets one new sample. The pair
samples are moved with the onset and expanded again together when their reach has
shrunk or the onset nears the edge of ``W``'s range, their pair read from the old pair
samples' enlarged discs, which are valid at the current problem.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import discs, march
from .kept import _columns, _Kept
from .pair_roots import _onset
from .result import FlutterResult

__all__ = []

#: A link of the below chain is re-anchored ahead of time when its overlap would be gone
#: after this many updates that shrink its samples as the last one did.
_HEADROOM_UPDATES = 1.5

#: A weak link whose two samples keep this share of their reference reaches gets a new
#: sample in its overlap (up to :data:`_MAX_BELOW` below samples) instead.
_FRESH_SHARE = 0.9
_MAX_BELOW = 40

#: A weak link whose overlap at its samples' reference reaches is below this share of the
#: smaller reach is thin by itself: it gets a new sample in its overlap, not a re-anchor.
_THIN = 0.5

#: Below samples expanded again together ahead of time (a batch: :func:`_batch`).
_REANCHOR_PER_UPDATE = 4

#: The pair samples are expanded again when a reach falls below this share of its
#: reference reach, or the onset comes nearer than it (relative) to an end of ``W``'s range.
_PAIR_HEADROOM = 0.6


def _expanded(
    srch: march._Search, lams: NDArray, exempt: list[tuple[complex, complex]] | None = None
) -> tuple[dict[str, NDArray], NDArray] | None:
    """Expand ``srch``'s problem at ``lams`` ``(m,)`` in stacked calls, as columns.

    With ``exempt`` (one pair of first-order centres per point) each sample's pair is the
    one nearest them, exempt from its reach. Returns the columns and the pairs ``(m, 2)``
    (``-1`` without ``exempt``), or ``None`` where a sample fails (a defective one).
    """
    from .disc_kernel import disc_stack

    srch.evaluations += lams.size
    hs = srch.diag + lams[:, None, None] * srch.a_hat
    if lams.size == 1:  # LAPACK directly (NumPy's stacked wrappers cost more for one)
        try:
            eig = discs._decomposed(hs[0])
        except np.linalg.LinAlgError:
            return None
        if eig is None:
            return None
        mu, x, xi = (v.astype(complex)[None] for v in eig)
    else:
        try:
            mu, x = np.linalg.eig(hs)
            xi = np.linalg.inv(x)
        except np.linalg.LinAlgError:
            return None
        mu, x, xi = mu.astype(complex), x.astype(complex), xi.astype(complex)
    out = disc_stack(mu, x, xi, hs, srch.a_hat, discs._CLOSE, srch.tol, srch.kmax)
    ok, x, xi, b, nu, a, g, h_e, f_d, e, h12, h3m, safe = out
    if not ok.all():
        return None
    pairs = np.full((lams.size, 2), -1, dtype=np.int64)
    if exempt is None:
        reach = np.minimum(h_e, safe.min(axis=-1))
    else:
        reach = np.empty(lams.size)
        for k, near in enumerate(exempt):
            p = march._pick_pair(mu[k], np.array(near))
            if p.size != 2:
                return None
            pairs[k] = p
            reach[k] = min(float(h_e[k]), float(discs._combine(mu[k], h12[k], h3m[k], p).min()))
    cols = {
        "lam": lams,
        "mu": mu,
        "x": x,
        "xi": xi,
        "e_abs": np.abs(e),
        "bdiag": np.einsum("kii->ki", b),
        "f_d": f_d,
        "nu": nu,
        "a": a,
        "g": g,
        "h_e": h_e,
        "reach0": reach,
    }
    return cols, pairs


def _build(cover: march._Cover | None, res: FlutterResult, srch: march._Search) -> _Kept | None:
    """Stack the certificate of a certified search's cover (``None`` if it has none).

    Only a certified answer is kept: its below samples, and when found its significant
    sample ``A`` and the sample ``W`` on which ``lambda_cr`` was located, with their pairs.
    Where ``W``'s point is not in ``A``'s range (the pair was followed through other
    samples), ``A`` is expanded again where the pair was first significant, with the pair
    read from ``W``'s discs (one more eigenproblem, counted in ``srch``).
    """
    stiffness, a_hat = srch.diag, srch.a_hat
    if cover is None or not res.certified:
        return None
    top = math.inf if cover.sig is None else cover.sig[0].lam
    below = sorted(
        (s for s in cover.kept if s.lam < top and s.x is not None and s.reach > 0.0),
        key=lambda s: s.lam,
    )
    if not below or below[0].lam != 0.0:
        return None
    samples = list(below)
    pairs = [(-1, -1)] * len(below)
    nb = len(below)
    iw = nb
    if res.found:
        if cover.sig is None or not cover.ends:
            return None
        s_a, p_a, r_a = cover.sig
        s_w, p_w = cover.ends[-1]
        if p_a.size != 2 or p_w.size != 2 or s_a.x is None or s_w.x is None:
            return None
        samples.append(s_a)
        pairs.append((int(p_a[0]), int(p_a[1])))
        if s_w is not s_a:
            samples.append(s_w)
            pairs.append((int(p_w[0]), int(p_w[1])))
            iw = nb + 1
    cols = _columns(samples)
    pair = np.array(pairs, dtype=np.int64)
    for s in range(nb, len(samples)):  # the pair samples' reaches with their pair exempt
        p = pair[s]
        cols["reach0"][s] = discs._reach(samples[s], p)
    k = len(samples)
    refs = np.broadcast_to(stiffness, (k, *stiffness.shape)).copy()
    kept = _Kept(cols, refs, pair, nb, iw, a_hat, bool(res.found), float(res.lambda_cr))
    if iw != nb and abs(kept.lam[iw] - kept.lam[nb]) > kept.reach0[nb]:
        lam_s = float(res.lambda_significant)
        if not abs(lam_s - kept.lam[iw]) <= kept.reach0[iw]:
            return None
        got = _expanded(srch, np.array([lam_s]), [kept.centres(iw, lam_s)])
        if got is None:
            return None
        new, p = got
        mu_p = new["mu"][0, p[0]]
        significant = (np.abs(mu_p.imag) > srch.tol * np.abs(mu_p)) & (mu_p.real <= srch.kmax)
        r_a = float(new["reach0"][0])
        if not (significant.any() and abs(kept.lam[iw] - lam_s) <= r_a):
            return None
        kept.put(np.array([nb]), new, stiffness)
        kept.pair[nb] = p[0]
    return kept


def _chain(lam: list[float], reach: list[float], target: float) -> tuple[float, int]:
    """``[0, c]`` covered by the ranges ``lam -+ reach`` (ascending), and where it ends.

    Returns ``c`` and the index of the first sample that does not extend it, or once ``c``
    reaches ``target`` of the first not needed (``len(lam)`` when all are).
    """
    cert = 0.0
    for j, (lj, rj) in enumerate(zip(lam, reach, strict=True)):
        if cert >= target:
            return cert, j
        if rj <= 0.0 or lj - rj > cert:
            return cert, j
        cert = max(cert, lj + rj)
    return cert, len(lam)


def _refresh(
    kept: _Kept, srch: march._Search, lam_max: float, natural: NDArray, compiled: bool = True
) -> FlutterResult | None:
    """Prove the answer at ``srch``'s problem from the kept certificate (module docstring).

    Returns the result, ``kept`` updated for the next update, or ``None`` when the kept
    certificate does not prove it (then a fresh search must run). ``compiled=False``
    locates the onset with the Python reference only (``pair_roots._onset``).
    """
    from .disc_kernel import enlarged_reaches

    k_now, tol, kmax = srch.diag, srch.tol, srch.kmax
    reach, sig = enlarged_reaches(  # type: ignore[call-arg]
        *kept.arrays(), np.ascontiguousarray(k_now), kept.pair, tol, kmax
    )
    nb = kept.nb
    reach_l = reach.tolist()
    if not kept.found:
        target = lam_max
    else:
        ia, iw = nb, kept.iw
        lam_a, r_a = float(kept.lam[ia]), reach_l[ia]
        lam_w, r_w = float(kept.lam[iw]), reach_l[iw]
        if r_a <= 0.0 or r_w <= 0.0 or abs(lam_w - lam_a) > r_a:
            return None
        target = lam_a - r_a if iw == ia else min(lam_a - r_a, lam_w - r_w)
    sig_a = bool(sig[nb]) if kept.found else False
    if not _below_holds(kept, srch, reach, reach_l, target):
        return None
    ia, iw = kept.nb, kept.iw  # moved by a sample inserted below
    if not kept.found:
        return march._not_found(srch, lam_max, True)
    onset = _onset(kept, srch, lam_a, not sig_a, (iw, r_w), (ia, r_a), compiled)
    if onset is None:
        return None
    lam_cr, slope, mu_cr, x_cr = onset
    res = march._result(srch, lam_cr, mu_cr, x_cr, natural, lam_max, True, lam_a)
    kept.lam_cr_prev, kept.lam_cr, kept.slope = kept.lam_cr, lam_cr, slope
    if (
        min(r_a / kept.reach0[ia], r_w / kept.reach0[iw]) < _PAIR_HEADROOM
        or min(lam_cr - (lam_w - r_w), lam_w + r_w - lam_cr) < _PAIR_HEADROOM * r_w
    ):
        _move_pair(kept, srch, (lam_a, r_a), (lam_w, r_w))
    return res


def _below_holds(
    kept: _Kept, srch: march._Search, reach: NDArray, reach_l: list[float], target: float
) -> bool:
    """Whether the below chain reaches ``target``; re-anchor it where its headroom is low.

    Where the chain breaks, the samples on either side and every shrunk sample below the
    target are expanded again at once (one stacked call; a sample lower in the chain may
    reach past the break), and the chain is checked again. Ahead of time, each link whose
    overlap is less than :data:`_HEADROOM_UPDATES` times its two samples' shrinking in the
    last update gets its more shrunk sample expanded again, with the most shrunk others up
    to :data:`_REANCHOR_PER_UPDATE` (:func:`_batch`: re-anchored in batches, most updates
    expand none and fewer chains break), or where both are nearly fresh or the link is
    thin even at their reference reaches (:data:`_THIN`) a new sample in its overlap.
    ``reach`` is updated for the samples expanded.
    """
    nb = kept.nb
    lam_l = kept.lam[:nb].tolist()
    c_b, j = _chain(lam_l, reach_l[:nb], target)
    if c_b < target:
        # The samples either side of the break and every shrunk one below the target (a
        # sample lower in the chain, fresh again, may reach past the break), in one
        # stacked call.
        idx = set(_shrunk(kept, reach, target)) | {i for i in (j - 1, j) if 0 <= i < nb}
        if not _reanchor(kept, srch, reach, reach_l, sorted(idx)):
            return False
        c_b, j = _chain(lam_l, reach_l[:nb], target)
        kept.last[:nb] = reach[:nb]
        return c_b >= target or _filled(kept, srch, reach, c_b, target)
    # The links used, in plain Python (a few dozen numbers): overlap against shrinking.
    last = kept.last[:nb].tolist()
    kept.last[:nb] = reach[:nb]
    shrink = [
        v - w if v - w > 0.0 and math.isfinite(v - w) else 0.0
        for v, w in zip(last, reach_l[:nb], strict=True)
    ]
    if j < 2:
        return True
    weak = [
        w
        for w in range(j - 1)
        if (lam_l[w] + reach_l[w]) - (lam_l[w + 1] - reach_l[w + 1])
        < _HEADROOM_UPDATES * (shrink[w] + shrink[w + 1])
    ]
    if not weak:
        return True
    lam = kept.lam[:nb]
    r = reach[:nb]
    with np.errstate(invalid="ignore", divide="ignore"):
        share = r / kept.reach0[:nb]
    redo: set[int] = set()
    insert = -1
    r0 = kept.reach0[:nb]
    for w in weak:
        pair_share = share[w : w + 2]
        fresh_overlap = (lam[w] + r0[w]) - (lam[w + 1] - r0[w + 1])
        if pair_share.min() >= _FRESH_SHARE or fresh_overlap < _THIN * min(r0[w], r0[w + 1]):
            insert = w if insert < 0 else insert
        else:
            redo.add(w + int(np.argmin(pair_share)))
    if redo:
        must = sorted(redo)[:_REANCHOR_PER_UPDATE]
        _reanchor(kept, srch, reach, reach_l, _batch(must, _shrunk(kept, reach, target)))
    if insert >= 0 and kept.nb < _MAX_BELOW:
        # Both nearly fresh: the link is weak by itself, and a sample in its overlap
        # strengthens it for good.
        mid = 0.5 * (lam[insert] + r[insert] + lam[insert + 1] - r[insert + 1])
        got = _expanded(srch, np.array([mid]))
        if got is not None:
            kept.insert(insert + 1, got[0], srch.diag)
    return True


def _shrunk(kept: _Kept, reach: NDArray, target: float) -> list[int]:
    """Return the below samples under ``target`` that have lost a share of their reach.

    Those keeping less than :data:`_FRESH_SHARE` of their reference reach, the most
    shrunk first.
    """
    nb = kept.nb
    with np.errstate(invalid="ignore", divide="ignore"):
        share = reach[:nb] / kept.reach0[:nb]
    idx = np.flatnonzero((kept.lam[:nb] < target) & ~(share >= _FRESH_SHARE))
    return idx[np.argsort(share[idx], kind="stable")].tolist()


def _batch(must: list[int], shrunk: list[int]) -> list[int]:
    """Return ``must`` with the first of ``shrunk``, up to :data:`_REANCHOR_PER_UPDATE`.

    Ascending. Samples re-anchored together cost one stacked call, and re-anchoring them
    in batches leaves most updates with none.
    """
    room = max(_REANCHOR_PER_UPDATE - len(must), 0)
    return sorted(set(must) | set([i for i in shrunk if i not in must][:room]))


def _filled(kept: _Kept, srch: march._Search, reach: NDArray, c_b: float, target: float) -> bool:
    """Close the chain's gap ``(c_b, target)`` with one new sample at its middle.

    Below samples in the gap that no longer reach anything are dropped first. Returns
    whether the new sample closes the gap.
    """
    if kept.nb >= _MAX_BELOW:
        return False
    nb = kept.nb
    lam = kept.lam[:nb]
    dead = np.flatnonzero((lam > c_b) & (lam < target) & ~(reach[:nb] > 0.0))
    mid = 0.5 * (c_b + target)
    got = _expanded(srch, np.array([mid]))
    if got is None:
        return False
    cols, _ = got
    r_m = float(cols["reach0"][0])
    if not (r_m > 0.0 and mid - r_m <= c_b and mid + r_m >= target):
        return False
    kept.delete(dead)
    kept.insert(int(np.searchsorted(kept.lam[: kept.nb], mid)), cols, srch.diag)
    return True


def _reanchor(
    kept: _Kept, srch: march._Search, reach: NDArray, reach_l: list[float], idx: list[int]
) -> bool:
    """Expand the below samples ``idx`` again at the current problem."""
    if not idx:
        return False
    idx_a = np.array(idx, dtype=np.intp)
    got = _expanded(srch, kept.lam[idx_a].copy())
    if got is None:
        return False
    cols, _ = got
    kept.put(idx_a, cols, srch.diag)
    for i, r in zip(idx_a.tolist(), cols["reach0"].tolist(), strict=True):
        reach[i] = r
        reach_l[i] = r
        kept.last[i] = r
    return True


def _move_pair(
    kept: _Kept, srch: march._Search, a_now: tuple[float, float], w_now: tuple[float, float]
) -> None:
    """Expand the pair samples again at the current problem, moved with the onset.

    Each new sample's pair is read from the old one's enlarged discs (valid at the current
    problem, so they hold the pair there): the new points must lie in the old ranges. The
    new samples must again hold ``W``'s point in ``A``'s range with the pair significant at
    ``A``; else the old ones are kept.
    """
    ia, iw = kept.nb, kept.iw
    shift = kept.lam_cr - kept.anchored
    (lam_a, r_a), (lam_w, r_w) = a_now, w_now
    new_a, new_w = lam_a + shift, lam_w + shift
    if abs(shift) > r_a or (iw != ia and abs(shift) > r_w) or not new_w > 0.0:
        return
    pts = [new_a] if iw == ia else [new_a, new_w]
    near = [kept.centres(ia, new_a)] + ([] if iw == ia else [kept.centres(iw, new_w)])
    got = _expanded(srch, np.array(pts), near)
    if got is None:
        return
    cols, pairs = got
    ra = float(cols["reach0"][0])
    rw = float(cols["reach0"][-1])
    mu_p = cols["mu"][0, pairs[0]]
    significant = np.any((np.abs(mu_p.imag) > srch.tol * np.abs(mu_p)) & (mu_p.real <= srch.kmax))
    if not (ra > 0.0 and rw > 0.0 and abs(new_w - new_a) <= ra and significant):
        return
    idx = np.arange(ia, iw + 1)
    kept.put(idx, cols, srch.diag)
    kept.pair[idx] = pairs
    kept.anchored = kept.lam_cr
