"""The certified flutter search's certificate, carried from one update to the next.

A fresh search (:func:`~flutter_monitor.core.search.flutter.coalescence_boundary`) proves its
onset from about twenty eigen-decompositions of ``H(lambda) = K + lambda A``. Between two
updates of a steady flight the problem changes little, and so :class:`SearchState` keeps
the samples that proved the last answer, stacked
(:class:`~flutter_monitor.core.search.kept._Kept`): their eigenvalues ``mu``, balanced
eigenvectors ``X``, ``X^-1``, first-order similarity ``|E_s|`` and disc data, each with the
stiffness it was expanded on (its *reference*). They are the *below* samples that certify
``[0, c_B]``, and, when an onset was found, two *pair* samples with the coalescing pair
exempt: ``A``, where it is significant, and ``W``, whose discs hold it where
``lambda_cr`` lies.

**The exact change.** The online problem of every update lives in the same fixed basis
(:class:`~flutter_monitor.core.online.online_basis.OnlineModel`), so the new problem is the
reference's plus the exact change

    H_now(lambda) = H_ref(lambda) + D_0 + lambda D_1,
    D_0 = K_now - K_ref,   D_1 = A_now - A_ref

(``D_1 = 0`` online: the piston-theory matrix of the fixed basis does not depend on the
temperatures). At a sample ``lambda_j`` with ``G(lambda) = X^-1 (D_0 + lambda D_1) X = G_c +
h G_1`` (``h = lambda - lambda_j``), the discs of the sample's transformed matrix ``(I + h
E_s)^-1 X^-1 H X (I + h E_s)`` gain the row sums of ``(I + h E_s)^-1 G (I + h E_s) = G + h
(I + h E_s)^-1 (G E_s - E_s G)``, so by ``|(I + h E_s)^-1 - I| <= 1/3`` (``|h| |E_s| <=
1/4``, the sample's own limit ``h_e``) disc ``i`` grows by at most

    rho_0,i + |h| rho_1,i + h^2 rho_2,i,   rho_0 = rows |G_c|,
    rho_1 = rows |G_1| + C + max(C) / 3,   C = |G_c| rows|E_s| + |E_s| rows|G_c|,
    rho_2 = D + max(D) / 3,                D = |G_1| rows|E_s| + |E_s| rows|G_1|,

its own row of the change, not one shared radius (only the second-order commutator part
shares a third of its largest row). The enlarged discs are the sample's discs for the new
problem; their reaches are computed again with the new trust window.

**The update** (:func:`~flutter_monitor.core.search.steady._refresh`): one compiled call
(:func:`~flutter_monitor.core.search.disc_kernel.enlarged_reaches`) enlarges every kept
sample's discs by its own change and returns its reach at the new problem (the pair
exempt for ``A`` and ``W``). The update is *reused* when (1) the below samples' ranges
chain from ``0`` up to the pair samples' ranges; (2) ``W``'s point lies in ``A``'s range
and the pair is significant at ``A`` (by its enlarged discs, else one eigenvalue
problem); (3) ``lambda_cr`` is bracketed, inside the pair samples' ranges, by two points
where the pair's discriminant ``Re((mu_a - mu_b)^2)`` is positive (real) and not
(complex), found by a Newton step from the last onset and slope, then secant steps, and
narrowed to the root's tolerance by :func:`~flutter_monitor.core.search.march._root`,
the fresh search's. The pair is read at every point from the pair sample's discs whose
range holds it. Otherwise the update searches afresh (``"fresh"``), and keeps that
search's certificate.

Re-anchoring keeps the certificate ahead of its headroom, a few samples per update: a
link of the below chain that would break within a few updates shrinking like the last
gets its more shrunk sample expanded again at the current problem (or, when both are
nearly fresh, a new sample in its overlap); a break re-anchors every shrunk sample below
the pair at once and closes a gap under the pair's range with one new sample; the pair
samples are moved with the onset and expanded again together when their reach has shrunk
or the onset nears the edge of ``W``'s range, their pair read from the old pair samples'
enlarged discs (valid at the current problem).

**Guarantee: exactly that of a fresh search.** Every enlarged disc encloses the new
problem's eigenvalues as a fresh sample's disc does (Gershgorin on a similar matrix), and
every re-anchored sample is a fresh sample of the current problem. So a reused update
certifies what a fresh search certifies: no significant eigenvalue on ``[0, c_B]``
(below ``lambda_max`` when none is found); on the pair samples' ranges, which reach down
to ``c_B``, only the pair can be significant, and it is significant at ``A``, so it is
the onset's pair; it is the same pair on both pair samples (expanded on one reference
with ``W``'s point in ``A``'s range, their pair discs disjoint from all others all along
the change); and ``lambda_cr`` is a zero of its discriminant, real below and complex
above, bracketed to the root's tolerance as a fresh search brackets it (like a fresh
search's, next to where the pair was followed: the zero next to the last onset; where the
pair turns complex, real and complex again below its first significance the two could
pick different zeros, which the recorded sequences do not show). The result equals a
fresh search's on the same problem: the same ``found``, ``certified`` (a reused update is
always certified: an uncertified fresh answer keeps no certificate) and modes,
``lambda_cr`` to the root's tolerance (``1e-10`` relative, so two answers within
``2e-10``). Only the number of eigenproblems differs, and ``lambda_significant``, which
for a reused update is ``A``'s point (where the pair is significant), not a fresh
search's scan point.

An update whose problem is identical to the last one (the temperatures unchanged, only
``q`` or Mach moved: the undamped onset depends on the stiffness alone) takes the last
result, with no eigenproblem.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from . import discs, march, problem, steady
from .result import FlutterResult

__all__ = ["SearchState", "UpdateKind"]


class UpdateKind(str, enum.Enum):
    """How an update's flutter search was certified."""

    FRESH = "fresh"  #: a search from nothing (the kept certificate did not prove the answer)
    REUSED = "reused"  #: the kept certificate, enlarged, a few samples re-anchored
    REPEATED = "repeated"  #: the same problem as the last update: its result


@dataclass(frozen=True)
class _Reference:
    """An online problem ``stiffness + lambda a_hat`` (both ``(n, n)``) in the fixed basis."""

    stiffness: NDArray
    a_hat: NDArray


@dataclass(frozen=True)
class _Settings:
    """The search's arguments that a reused certificate must share."""

    lambda_max: float
    tol: float
    max_evaluations: int


class SearchState:
    """The certificate of the last search, kept for the next one (module docstring).

    Lifetime: one per online engine (one panel), created empty; each :meth:`search`
    replaces its content by the certificate of the answer it returns. :meth:`reset`
    forgets it (the next search is fresh). Not thread-safe: one engine, one caller.

    ``reuse_samples`` (on by default) reuses the kept certificate at a changed problem
    (``"reused"`` updates); off, the state only repeats the result of an unchanged problem
    and every other update is a fresh search (the off switch; the same answers).

    Attributes
    ----------
    last_kind : how the last search was certified (``None`` before the first)
    last_evaluations : its eigenproblems
    """

    def __init__(self, reuse_samples: bool = True) -> None:
        self.reuse_samples = bool(reuse_samples)
        self._kept: steady._Kept | None = None
        #: The last fresh search's cover, result and search, stacked into ``_kept`` only
        #: when a search at the same ``A`` could reuse it (:meth:`_kept_for`).
        self._pending: tuple[march._Cover | None, FlutterResult, march._Search] | None = None
        self._settings: _Settings | None = None
        self._last: tuple[_Reference, NDArray, float, FlutterResult] | None = None
        self.last_kind: UpdateKind | None = None
        self.last_evaluations = 0

    def reset(self) -> None:
        """Forget the certificate: the next search starts from nothing."""
        self._kept = None
        self._pending = None
        self._settings = None
        self._last = None

    @property
    def samples(self) -> int:
        """Number of samples kept for the next search (stacking them if not yet done)."""
        self._stack_pending()
        return 0 if self._kept is None else int(self._kept.lam.size)

    def _stack_pending(self) -> int:
        """Stack the pending fresh search's certificate at its problem (:func:`~.steady._build`).

        Returns the eigenproblems the stacking solved (``0`` when nothing was pending).
        """
        if self._pending is None:
            return 0
        cover, res, srch = self._pending
        self._pending = None
        before = srch.evaluations
        self._kept = steady._build(cover, res, srch)
        return srch.evaluations - before

    def _kept_for(self, a_hat: NDArray, settings: _Settings) -> tuple[steady._Kept | None, int]:
        """Return the kept certificate if a search at ``a_hat`` with ``settings`` may reuse it.

        A fresh search's certificate is stacked here, at the first later search with the
        same settings and ``A``, not when it ends: where ``A`` moves with every update
        (a flow-angle input) it is never reused, and its stacking (which may expand a
        sample again) is saved. The certificate is the same either way (built from the
        same samples at the same problem). Returns it and the eigenproblems the stacking
        solved.
        """
        if settings != self._settings:
            return None, 0
        pending_a = None if self._pending is None else self._pending[2].a_hat
        if pending_a is not None and not (pending_a is a_hat or np.array_equal(pending_a, a_hat)):
            return None, 0
        spent = self._stack_pending()
        kept = self._kept
        if kept is None or not (kept.a_hat is a_hat or np.array_equal(kept.a_hat, a_hat)):
            return None, spent
        return kept, spent

    def search(
        self,
        kappa: NDArray,
        a_hat: NDArray,
        lambda_max: float,
        imag_tolerance: float = 1e-2,
        kappa_max: float | None = None,
        natural: NDArray | None = None,
        max_evaluations: int = 2000,
        hint: float | Callable[[], float | None] | None = None,
    ) -> tuple[FlutterResult, UpdateKind]:
        """Certified onset of ``K + lambda a_hat``, reusing the last certificate.

        The arguments are those of
        :func:`~flutter_monitor.core.search.flutter.coalescence_boundary` (same checks and
        errors; ``kappa`` the ``(n,)`` diagonal or the full ``(n, n)`` stiffness ``K``),
        every problem in the same basis. Returns the result (the guarantee of the module
        docstring) and how it was certified. ``hint`` is used only by a fresh search; it may be
        a function that returns it, called only then (a reused update needs no guess).
        """
        kappa, a_hat, lam_max, kmax = problem._checked_problem(
            kappa, a_hat, lambda_max, kappa_max, matrix_ok=True
        )
        tol = problem._checked_tolerance(imag_tolerance)
        if natural is None:
            natural = problem._basis_order(kappa)
        stiffness = np.diag(kappa) if kappa.ndim == 1 else kappa
        settings = _Settings(lam_max, tol, int(max_evaluations))
        now = _Reference(stiffness, a_hat)
        last = self._last
        if (
            last is not None
            and settings == self._settings
            and last[2] == kmax
            and np.array_equal(last[0].stiffness, stiffness)
            and np.array_equal(last[0].a_hat, a_hat)
            and np.array_equal(last[1], natural)
        ):
            res = replace(last[3], evaluations=0)
            return self._done(res, UpdateKind.REPEATED)
        srch = march._Search(kappa, a_hat, tol, kmax, int(max_evaluations))
        kept, wasted = self._kept_for(a_hat, settings)
        if kept is not None:
            reused = steady._refresh(kept, srch, lam_max, natural)
            if reused is not None:
                if wasted:  # the stacking's (module docstring of _kept_for)
                    reused = replace(reused, evaluations=reused.evaluations + wasted)
                self._settings = settings
                self._last = (now, natural, kmax, reused)
                return self._done(reused, UpdateKind.REUSED)
            wasted += srch.evaluations
            srch = march._Search(kappa, a_hat, tol, kmax, int(max_evaluations))
        guess = hint() if callable(hint) else hint
        res, cover = march._fresh(srch, lam_max, natural, guess)
        self._kept = None
        self._pending = (cover, res, srch) if self.reuse_samples else None
        if srch.evaluations + wasted != res.evaluations:  # a stacking's and a failed reuse's
            res = replace(res, evaluations=srch.evaluations + wasted)
        self._settings = settings
        self._last = (now, natural, kmax, res)
        return self._done(res, UpdateKind.FRESH)

    def _done(self, res: FlutterResult, kind: UpdateKind) -> tuple[FlutterResult, UpdateKind]:
        self.last_kind = kind
        self.last_evaluations = res.evaluations
        return res, kind


def _enlarged(
    samples: list[tuple[discs._Sample, _Reference]],
    now: _Reference,
    tol: float,
    kmax: float,
    origin: dict[int, tuple[discs._Sample, _Reference]],
) -> list[discs._Sample]:
    """Enlarge the kept samples' discs for the problem ``now`` (module docstring).

    All samples in stacked calls, whatever their references. Only samples with a positive
    reach are returned, ascending; ``origin`` maps each one (by ``id``) to its unenlarged
    sample and reference.
    """
    group = [s for s, _ in samples]
    d0 = np.stack([now.stiffness - ref.stiffness for _, ref in samples])
    same_a = all(np.array_equal(now.a_hat, ref.a_hat) for _, ref in samples)
    d1 = None if same_a else np.stack([now.a_hat - ref.a_hat for _, ref in samples])
    out = []
    for k, big in _enlarge(group, d0, d1, tol, kmax):
        out.append(big)
        origin[id(big)] = samples[k]
    out.sort(key=lambda s: s.lam)
    return out


def _enlarge(
    group: list[discs._Sample],
    d0: NDArray,
    d1: NDArray | None,
    tol: float,
    kmax: float,
    keep_all: bool = False,
) -> list[tuple[int, discs._Sample]]:
    """Enlarge the discs of samples by their changes ``D_0 + lambda D_1`` ``(k, n, n)``.

    ``d1`` ``None``: ``D_1 = 0`` (the online problems' piston-theory matrix is fixed), so
    ``G_1 = 0`` and only ``rho_0`` and the commutator part ``C`` of ``rho_1`` remain.
    Returns ``(index, enlarged sample)`` for the samples whose enlarged reach is positive
    (with ``keep_all`` for every sample). The NumPy reference of the compiled
    :func:`~flutter_monitor.core.search.disc_kernel.enlarged_reaches`.
    """
    lam = np.array([s.lam for s in group])
    x = np.stack([s.x for s in group])  # type: ignore[misc]
    xi = np.stack([s.xi for s in group])  # type: ignore[misc]
    e_abs = np.abs(np.stack([s.e for s in group]))  # type: ignore[misc]
    gc = xi @ d0 @ x
    if d1 is not None:
        g1 = xi @ d1 @ x
        gc = gc + lam[:, None, None] * g1
    a_gc = np.abs(gc)
    rho0 = a_gc.sum(axis=-1)
    e_rows = e_abs.sum(axis=-1)
    c = np.einsum("kij,kj->ki", a_gc, e_rows) + np.einsum("kij,kj->ki", e_abs, rho0)
    rho1 = c + c.max(axis=-1, keepdims=True) / 3.0
    rho2 = np.zeros_like(rho1)
    if d1 is not None:
        a_g1 = np.abs(g1)
        r1 = a_g1.sum(axis=-1)
        d = np.einsum("kij,kj->ki", a_g1, e_rows) + np.einsum("kij,kj->ki", e_abs, r1)
        rho1 = rho1 + r1
        rho2 = d + d.max(axis=-1, keepdims=True) / 3.0
    mu = np.stack([s.mu for s in group]).astype(complex)
    bdiag = np.stack([s.b.diagonal() for s in group]).astype(complex)
    f_d = np.stack([s.f_d for s in group]).astype(complex)  # type: ignore[misc]
    nu = np.array([s.nu for s in group], dtype=float)[:, None] + rho0
    a = np.stack([s.a for s in group]) + rho1
    g = np.stack([s.g for s in group]) + rho2
    with np.errstate(all="ignore"):
        h12, h3m = discs._disc_parts(mu, bdiag, nu, a, g, f_d, tol, kmax)
        safe = discs._combine(mu, h12, h3m)
    worst = safe.argmin(axis=-1)
    h_e = np.array([s.h_e for s in group])
    reach = np.minimum(h_e, safe[np.arange(len(group)), worst])
    out = []
    for k in range(len(group)) if keep_all else np.flatnonzero(reach > 0.0):
        s = group[k]
        big = replace(
            s,
            nu=nu[k],
            a=a[k],
            g=g[k],
            reach=float(reach[k]),
            limiting=int(worst[k]),
            h12=h12[k],
            h3m=h3m[k],
        )
        out.append((int(k), big))
    return out
