"""Seeded random modal flutter problems (importable from tests as ``random_problems``).

``random_modal_problem(seed)`` returns ``(kappa, a_hat, lambda_max, kappa_max)`` for the
undamped problem ``diag(kappa) + lambda a_hat``: ``kappa`` ascending and positive,
``n = kappa.size`` in 4..24, ``kappa_max`` a float (``inf``: no trust window).

Base problem (every seed). A simply supported rectangular orthotropic plate in
piston-theory flow: modes ``(m, s)`` (streamwise, spanwise half-waves) with

    kappa_ms = c (pi^4 (d1 m^4 + 2 d3 m^2 s^2 r^2 + d2 s^4 r^4) - N pi^2 (m^2 + s^2 r^2))

(aspect ratio ``r``, bending ratios ``d1 = 1, d2, d3``, a uniform in-plane thermal
compression ``N`` up to 90 % of buckling, overall scale ``c``), so ``kappa`` spreads from
~1e1 to ~1e5 like plate modes (added high modes below reach ~1e6). ``a_hat`` has the
piston-theory structure ``a_(ms),(ps) = g 4 m p / (m^2 - p^2)`` for ``m + p`` odd and the
same ``s`` (antisymmetric, strongest between streamwise neighbours; zero between
spanwise families), plus a smaller symmetric part (up to 30 % of it, same-``s`` pairs, as
other edge conditions and Ritz enrichment give) and a small diagonal (a few % drift of
``kappa`` over the onset range).
``lambda_max`` is a few times the base onset estimate ``min |dkappa| / (2 sqrt(-a_ij a_ji))``.

Families (``seed % 10``; ``FAMILIES``; extras at random on top):

0 ``plate``: the base plate; in half the seeds ``kappa_max`` is the last structural mode
  and 1-4 stiff "enrichment" modes with dense coupling sit above it (as in production).
1 ``degenerate``: square isotropic plate: exactly degenerate, exactly uncoupled pairs
  ``(m, s) / (s, m)`` (equal ``kappa`` to the last bit; any complex part is round-off).
2 ``near-degenerate``: as 1 but one or two degenerate pairs split by 1e-6..1e-3 relative
  and weakly antisymmetrically coupled: they coalesce early but their ``|Im mu| / |mu|``
  stays below a quarter of the tolerance up to ``lambda_max``: never an onset.
3 ``crossing``: spanwise families drift apart (family-dependent diagonal) so uncoupled
  eigenvalues cross, plus 1-3 uncoupled spectator modes whose eigenvalues cross the
  onset pair, one of them aimed at the onset pair's coalescence region.
4 ``bubble``: an added uncoupled 2x2 pair whose diagonals cross: it turns complex,
  significant (peak ``|Im| / |mu|`` 3-10 x the tolerance) and real again within 0.5-2 %
  of ``lambda``, below the plate's onset; the onset is the bubble's start (closed form).
5 ``quiet-bubble``: the same with the peak at 5-30 % of the tolerance: must not count; in
  some seeds a significant bubble follows later.
6 ``passing``: an added nearly degenerate, moderately coupled pair coalesces at
  ``lambda_c`` and reaches significance only at 1.5-4 x ``lambda_c``; meanwhile its real
  part drifts and uncoupled spectators cross it (a complex pair passing real
  eigenvalues). The onset is ``lambda_c``, far below where the tolerance is passed.
7 ``no-onset``: ``lambda_max`` 15-60 % of the onset estimate (or, in some seeds, a
  symmetric-only ``a_hat`` that never flutters): not found.
8 ``window``: an added strongly coupled high pair would flutter first but lies above
  ``kappa_max`` (excluded); in some seeds ``kappa_max`` is so low that nothing counts.
9 ``dense``: generic dense ``a_hat`` (antisymmetric coupling decaying with mode distance,
  symmetric part, diagonal) on plate-like ``kappa``.

Random extras in any family: a crossing spectator (25 %), weak mixing of added modes
with the plate (30 % of the seeds that add modes: avoided crossings / tiny bubbles
instead of exact crossings). ``lambda_max`` is moved away (by 15 % steps) from a
significance change within +-3 % of it, so ``found`` is never a near tie.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CLOSED_FORM_CASES",
    "FAMILIES",
    "N_PROBLEMS",
    "ClosedFormCase",
    "bubble_block",
    "family",
    "problem_ids",
    "random_modal_problem",
    "two_by_two_coalescences",
]

N_PROBLEMS = 300
FAMILIES = (
    "plate",
    "degenerate",
    "near-degenerate",
    "crossing",
    "bubble",
    "quiet-bubble",
    "passing",
    "no-onset",
    "window",
    "dense",
)
TOL = 1e-2  # the imag_tolerance the families are designed around
N_MAX = 24


def problem_ids() -> list[str]:
    """pytest ids ``seed0 .. seed299``."""
    return [f"seed{s}" for s in range(N_PROBLEMS)]


def family(seed: int) -> str:
    return FAMILIES[seed % len(FAMILIES)]


def _plate(
    rng: np.random.Generator, n: int, square: bool
) -> tuple[NDArray, NDArray, NDArray, float]:
    """Lowest ``n`` plate modes: ``kappa`` (ascending), ``a_hat``, spanwise index ``s``,
    and the aerodynamic scale ``g``."""
    if square:
        r, d2, d3 = 1.0, 1.0, 1.0
    else:
        r = float(np.exp(rng.uniform(np.log(0.4), np.log(2.5))))
        d2 = float(10 ** rng.uniform(-0.7, 0.7))
        d3 = float(rng.uniform(0.3, 1.2) * np.sqrt(d2))
    m, s = np.meshgrid(np.arange(1, 15), np.arange(1, 15), indexing="ij")
    m, s = m.ravel(), s.ravel()
    if square:  # symmetric in (m, s) to the last bit: exact degeneracy
        lo, hi = np.minimum(m, s), np.maximum(m, s)
        bend = np.pi**4 * ((lo**4 + hi**4) + 2.0 * (lo * lo * hi * hi))
        geo = np.pi**2 * (lo * lo + hi * hi)
    else:
        bend = np.pi**4 * (m**4 + 2.0 * d3 * m**2 * s**2 * r**2 + d2 * s**4 * r**4)
        geo = np.pi**2 * (m**2 + s**2 * r**2)
    frac = rng.uniform(0.0, 0.9) if rng.random() < 0.5 else 0.0
    n_load = frac * np.min(bend / geo)
    scale = float(10 ** rng.uniform(-0.4, 0.3))
    kap = scale * (bend - n_load * geo)
    order = np.argsort(kap, kind="stable")
    # The lowest n modes, but none above 1.2e5 (at least 4).
    order = order[: max(min(n, int(np.sum(kap <= 1.2e5))), 4)]
    kappa, m, s = kap[order], m[order], s[order]
    n = kappa.size
    g = float(10 ** rng.uniform(-0.3, 0.3))
    mi, mj = m[:, None], m[None, :]
    same = (s[:, None] == s[None, :]) & ((mi + mj) % 2 == 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        anti = np.where(same, 4.0 * mi * mj / (mi * mi - mj * mj), 0.0)
    a = g * anti
    # Smaller symmetric part between same-s modes (streamwise neighbours mostly).
    eps_s = rng.uniform(0.0, 0.3)
    near = (s[:, None] == s[None, :]) & (np.abs(mi - mj) <= 3) & (mi != mj)
    sym = np.triu(rng.standard_normal((n, n)) * near, 1)
    a += eps_s * g * (sym + sym.T)
    return kappa, a, s, g


def _estimate(kappa: NDArray, a: NDArray) -> float:
    """Two-mode coalescence estimate (``inf`` if no pair has ``a_ij a_ji < 0``)."""
    p = a * a.T
    iu = np.triu_indices(kappa.size, 1)
    neg = p[iu] < 0.0
    if not np.any(neg):
        return float("inf")
    dk = np.abs(kappa[iu[1]] - kappa[iu[0]])[neg]
    return float(np.min(dk / (2.0 * np.sqrt(-p[iu][neg]))))


def _add_diagonal(rng: np.random.Generator, kappa: NDArray, a: NDArray, lam: float) -> None:
    """Small diagonal: each kappa drifts by up to a few % over [0, lam]."""
    eps_d = rng.uniform(0.0, 0.04)
    a[np.diag_indices_from(a)] += eps_d * kappa / lam * rng.standard_normal(kappa.size)


def _extend(a: NDArray, k: NDArray, blocks: list[tuple[NDArray, NDArray]]) -> tuple:
    """Append uncoupled blocks ``(kappa_b, a_b)`` to ``(k, a)``."""
    for kb, ab in blocks:
        n0, nb = k.size, kb.size
        big = np.zeros((n0 + nb, n0 + nb))
        big[:n0, :n0] = a
        big[n0:, n0:] = ab
        a, k = big, np.concatenate([k, kb])
    return k, a


def bubble_block(
    lam_b: float,
    re_b: float,
    peak: float,
    width: float,
    k1_frac: float = 0.6,
    t_ratio: float = 1.0,
    swap: bool = False,
) -> tuple[NDArray, NDArray, tuple[float, float]]:
    """2x2 block ``(kappa, a_hat, (l1, l2))`` that is complex exactly on ``[l1, l2]``
    (``l1 l2 = lam_b^2``, ``l2 - l1 = width lam_b``), peak ``|Im mu| / Re mu`` about
    ``peak``, its diagonals crossing (at the harmonic mean of ``l1, l2``) at ``re_b``.

    Discriminant ``c (lam - l1)(lam - l2)`` with ``c = dk^2 / (l1 l2)``; so
    ``da = a22 - a11 = -c (l1 + l2) / (2 dk)`` and ``a12 a21 = (c - da^2) / 4 < 0``; peak
    ``Im = dk width / 4``, so ``dk = 4 peak re_b / width``. ``k1 = k1_frac re_b``; the
    upper diagonal falls steeply (``dk`` is several times ``re_b``) and crosses other
    eigenvalues. ``t_ratio`` splits ``a12 a21`` unevenly (``swap`` exchanges them)."""
    dk = 4.0 * peak * re_b / width
    h = 0.5 * width * lam_b
    l1 = -h + np.sqrt(h * h + lam_b * lam_b)
    l2 = l1 + 2.0 * h
    c = dk * dk / (l1 * l2)
    da = -c * (l1 + l2) / (2.0 * dk)
    p = (c - da * da) / 4.0
    lam_x = -dk / da
    k1 = re_b * k1_frac
    a11 = (re_b - k1) / lam_x
    t = np.sqrt(-p) * t_ratio
    a12, a21 = (p / t, t) if swap else (t, p / t)
    a = np.array([[a11, a12], [a21, a11 + da]])
    return np.array([k1, k1 + dk]), a, (float(l1), float(l2))


def _bubble_block(
    rng: np.random.Generator, kappa: NDArray, lam_b: float, peak: float
) -> tuple[NDArray, NDArray]:
    """Random :func:`bubble_block` near ``lam_b``: width 0.5-2 %, ``re_b`` log-uniform in
    the plate's range (``dk`` kept below 2e5), uncoupled from the plate."""
    width = rng.uniform(0.005, 0.02)
    ratio = 4.0 * peak / width  # dk / re_b
    top = max(min(kappa[-1], 2e5 / ratio), kappa[0])
    re_b = float(np.exp(rng.uniform(np.log(kappa[0]), np.log(top))))
    k1_frac = rng.uniform(0.3, 0.9)
    t_ratio = np.exp(rng.uniform(-0.5, 0.5))
    swap = bool(rng.random() < 0.5)
    kb, ab, _ = bubble_block(lam_b, re_b, peak, width, k1_frac, t_ratio, swap)
    return kb, ab


def _spectator(kappa0: float, target: float, lam_hit: float) -> tuple[NDArray, NDArray]:
    """Uncoupled mode at ``kappa0`` reaching ``target`` at ``lam_hit``."""
    return np.array([kappa0]), np.array([[(target - kappa0) / lam_hit]])


def _mix(rng: np.random.Generator, a: NDArray, n_base: int, kappa: NDArray, lam: float) -> None:
    """Weak coupling of the added modes with the plate: where they cross a plate mode
    the crossing becomes an avoided crossing or a tiny bubble whose ``|Im| <= c lam``
    stays below ``1e-2 TOL`` of the smallest kappa (never significant)."""
    n = kappa.size
    if n == n_base:
        return
    eps = 10 ** rng.uniform(-4, -2) * TOL
    typical = eps * float(np.min(kappa)) / lam
    block = typical * rng.standard_normal((n - n_base, n_base)) / 3.0
    a[n_base:, :n_base] += block
    a[:n_base, n_base:] += -block.T * rng.uniform(0.5, 1.5)


def _significant_at(kappa: NDArray, a: NDArray, lam: float, kmax: float) -> bool:
    mu = np.linalg.eigvals(np.diag(kappa) + lam * a)
    return bool(np.any((np.abs(mu.imag) > TOL * np.abs(mu)) & (mu.real <= kmax)))


def random_modal_problem(seed: int) -> tuple[NDArray, NDArray, float, float]:
    """``(kappa, a_hat, lambda_max, kappa_max)`` of problem ``seed`` (module docstring)."""
    rng = np.random.default_rng([20240611, seed])
    fam = family(seed)
    n_added = {"bubble": 2, "quiet-bubble": 4, "passing": 4, "window": 2}.get(fam, 0)
    extra_spec = int(rng.random() < 0.25)
    if fam == "crossing":
        extra_spec += int(rng.integers(1, 4))
    n_added += extra_spec
    n_enr = int(rng.integers(1, 5)) if fam == "plate" and rng.random() < 0.5 else 0
    n_base = int(rng.integers(max(4 - n_added, 3), N_MAX - n_added - n_enr + 1))
    square = fam in ("degenerate", "near-degenerate") or (fam == "plate" and rng.random() < 0.2)
    kappa, a, s, g = _plate(rng, n_base, square)
    if fam == "dense":
        n = kappa.size
        dist = np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
        decay = np.exp(-dist / rng.uniform(1.0, 4.0)) * (dist > 0)
        anti = np.triu(rng.standard_normal((n, n)), 1)
        a = g * 3.0 * decay * (anti - anti.T)
        sym = np.triu(rng.standard_normal((n, n)), 1)
        a += rng.uniform(0.0, 0.4) * g * 3.0 * decay * (sym + sym.T)
    lam_est = _estimate(kappa, a)
    if not np.isfinite(lam_est):  # a single spanwise family of one mode, say
        lam_est = float(kappa[-1] / g)
    if fam not in ("degenerate", "near-degenerate"):  # those keep a zero diagonal
        _add_diagonal(rng, kappa, a, lam_est)
    if fam == "crossing":
        # Spanwise families drift apart: uncoupled eigenvalues of different s cross.
        drift = rng.uniform(-0.5, 0.5, size=int(s.max()) + 1)
        spacing = np.median(np.diff(kappa)) if kappa.size > 1 else kappa[0]
        a[np.diag_indices_from(a)] += drift[s] * spacing / lam_est * rng.uniform(1, 4)
    lambda_max = lam_est * rng.uniform(1.5, 4.0)
    kappa_max = float("inf")
    blocks: list[tuple[NDArray, NDArray]] = []

    # Where the base onset pair sits (rough): the pair attaining the two-mode estimate.
    p = a * a.T
    iu = np.triu_indices(kappa.size, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        est_ij = np.where(
            p[iu] < 0, np.abs(kappa[iu[1]] - kappa[iu[0]]) / (2 * np.sqrt(-p[iu])), np.inf
        )
    k_on = int(np.argmin(est_ij))
    re_on = 0.5 * (kappa[iu[0][k_on]] + kappa[iu[1][k_on]])

    if fam == "near-degenerate":
        pairs = [
            (i, j)
            for i in range(kappa.size)
            for j in range(i + 1, kappa.size)
            if kappa[i] == kappa[j]
        ]
        rng.shuffle(pairs)
        for i, j in pairs[: int(rng.integers(1, 3))]:
            delta = 10 ** rng.uniform(-6, -3)
            kappa[j] = kappa[i] * (1.0 + delta)
            # Im ~ lam eps after coalescing: keep it below TOL / 4 of |mu| up to lambda_max.
            eps = rng.uniform(0.02, 0.25) * TOL * kappa[i] / (1.5 * lambda_max)
            a[i, j], a[j, i] = eps, -eps
    elif fam in ("bubble", "quiet-bubble"):
        peak = TOL * (rng.uniform(3.0, 10.0) if fam == "bubble" else rng.uniform(0.05, 0.3))
        lam_b = lam_est * rng.uniform(0.2, 0.85)
        blocks.append(_bubble_block(rng, kappa, lam_b, peak))
        if fam == "quiet-bubble":
            # A second bubble: significant in half the seeds (after the quiet one).
            big = rng.random() < 0.5
            peak2 = TOL * (rng.uniform(3.0, 8.0) if big else rng.uniform(0.05, 0.3))
            blocks.append(_bubble_block(rng, kappa, lam_b * rng.uniform(1.05, 1.5), peak2))
        lambda_max = max(lam_b * rng.uniform(1.1, 2.0), lam_est * rng.uniform(0.5, 1.5))
    elif fam == "passing":
        rho = rng.uniform(1.5, 4.0)  # lambda_s / lambda_c
        lam_c = lam_est * rng.uniform(0.1, 0.8) / rho  # significant before the plate
        k0 = float(np.exp(rng.uniform(np.log(kappa[0]), np.log(kappa[-1]))))
        t = TOL * k0 / (lam_c * np.sqrt(rho * rho - 1.0))
        delta = 2.0 * t * lam_c / k0
        drift = rng.uniform(-0.3, 0.3) * k0 / (rho * lam_c)  # Re moves by up to 30 %
        blocks.append((np.array([k0, k0 * (1.0 + delta)]), np.array([[drift, t], [-t, drift]])))
        re_mid = k0 * (1 + 0.5 * delta) + drift * 0.5 * (1 + rho) * lam_c
        for _ in range(2):  # spectators crossing Re P between lam_c and rho lam_c
            lam_hit = lam_c * rng.uniform(1.1, rho * 0.95)
            start = re_mid * rng.uniform(0.5, 1.5)
            blocks.append(_spectator(start, k0 + drift * lam_hit, lam_hit))
        lambda_max = lam_c * rho * rng.uniform(1.3, 3.0)
    elif fam == "no-onset":
        if rng.random() < 0.25:
            a = 0.5 * (a + a.T)  # symmetric: H symmetric, real spectrum for every lambda
            lambda_max = lam_est * rng.uniform(1.0, 5.0)
        else:
            lambda_max = lam_est * rng.uniform(0.15, 0.6)
    elif fam == "window":
        top = kappa[-1]
        k_hi = top * rng.uniform(1.5, 4.0)
        dk = k_hi * rng.uniform(0.05, 0.3)
        lam_hi = lam_est * rng.uniform(0.1, 0.5)  # coalesces well before the plate
        t = dk / (2.0 * lam_hi)
        blocks.append((np.array([k_hi, k_hi + dk]), np.array([[0.0, t], [-t, 0.0]])))
        if rng.random() < 0.25:
            kappa_max = float(kappa[0] * rng.uniform(0.3, 0.9))  # nothing in the window
        else:
            kappa_max = float(np.sqrt(top * k_hi))  # between the plate and the high pair
    elif fam == "plate" and n_enr:
        kappa_max = float(kappa[-1])
        k_enr = kappa[-1] * np.sort(10 ** rng.uniform(0.3, 1.0, size=n_enr))
        blocks.append((k_enr, np.zeros((n_enr, n_enr))))

    n_plate = kappa.size
    if extra_spec and fam != "passing":
        for _ in range(extra_spec):
            lam_hit = lam_est * rng.uniform(0.3, 1.3)
            target = re_on * rng.uniform(0.9, 1.1)
            start = target * np.exp(rng.uniform(-1.0, 1.0))
            blocks.append(_spectator(start, target, lam_hit))
    kappa, a = _extend(a, kappa, blocks)
    if fam == "plate" and n_enr:
        # Dense coupling of the enrichment modes with everything (Krylov-like).
        nz = np.abs(a[:n_plate, :n_plate])
        typical = float(np.median(nz[nz > 0])) if np.any(nz > 0) else 1.0
        e = kappa.size
        anti = rng.standard_normal((e, e)) * typical * rng.uniform(0.1, 0.5)
        mask = np.zeros((e, e), dtype=bool)
        mask[n_plate:, :] = True
        mask[:, n_plate:] = True
        a += np.where(mask, np.triu(anti, 1) - np.triu(anti, 1).T, 0.0)
    elif fam not in ("plate", "dense") and rng.random() < 0.3:
        _mix(rng, a, n_plate, kappa, 3.0 * lambda_max)

    # Ascending kappa (stable: exact degenerate pairs keep their order).
    order = np.argsort(kappa, kind="stable")
    kappa = np.ascontiguousarray(kappa[order])
    a = np.ascontiguousarray(a[np.ix_(order, order)])
    # found is never a near tie at lambda_max.
    sign = 0.87 if fam == "no-onset" else 1.15
    for _ in range(12):
        lo = _significant_at(kappa, a, 0.97 * lambda_max, kappa_max)
        hi = _significant_at(kappa, a, 1.03 * lambda_max, kappa_max)
        if lo == hi:
            break
        lambda_max *= sign
    assert 4 <= kappa.size <= N_MAX and np.all(kappa > 0) and np.all(np.diff(kappa) >= 0)
    return kappa, a, float(lambda_max), kappa_max


# ---------------------------------------------------------------------------------------
# Hand-made problems with closed-form answers (2x2 blocks, spectators).


def two_by_two_coalescences(k1: float, k2: float, a: NDArray) -> NDArray:
    """Real roots ``lambda >= 0`` (ascending) of the discriminant of the 2x2 problem
    ``[[k1 + lam a11, lam a12], [lam a21, k2 + lam a22]]``:
    ``(k2 - k1 + lam (a22 - a11))^2 + 4 lam^2 a12 a21 = 0``."""
    dk, da, p = k2 - k1, a[1, 1] - a[0, 0], a[0, 1] * a[1, 0]
    c2, c1, c0 = da * da + 4.0 * p, 2.0 * dk * da, dk * dk
    if c2 == 0.0:
        roots = np.array([-c0 / c1]) if c1 != 0.0 else np.array([])
    else:
        disc = c1 * c1 - 4.0 * c2 * c0
        if disc < 0.0:
            return np.array([])
        sq = np.sqrt(disc)
        q = -0.5 * (c1 + np.copysign(sq, c1))  # no cancellation
        roots = np.array([q / c2, c0 / q]) if q != 0.0 else np.array([0.0, 0.0])
    return np.sort(roots[roots >= 0.0])


@dataclass(frozen=True)
class ClosedFormCase:
    """A problem whose onset ``lambda_cr`` (``nan``: none below ``lambda_max``) is known
    in closed form; ``lambda_significant`` too where it is (else ``nan``)."""

    name: str
    kappa: NDArray
    a_hat: NDArray
    lambda_max: float
    kappa_max: float | None
    found: bool
    lambda_cr: float
    kappa_cr: float = float("nan")
    lambda_significant: float = float("nan")


def _blocks(*blocks: tuple[list[float] | NDArray, list[list[float]] | NDArray]):
    """Block-diagonal ``(kappa, a_hat)``, sorted by ``kappa``."""
    kappa = np.concatenate([np.asarray(k, dtype=float) for k, _ in blocks])
    a = np.zeros((kappa.size, kappa.size))
    i = 0
    for k, ab in blocks:
        nb = len(k)
        a[i : i + nb, i : i + nb] = ab
        i += nb
    order = np.argsort(kappa, kind="stable")
    return kappa[order], a[np.ix_(order, order)]


def _root(k1: float, k2: float, a: list[list[float]] | NDArray, which: int = 0) -> float:
    return float(two_by_two_coalescences(k1, k2, np.asarray(a, dtype=float))[which])


def _significant_2x2(k1: float, k2: float, t: float) -> float:
    """Where ``[[k1, lam t], [-lam t, k2]]`` turns significant: ``mu = kb +- i Im``,
    ``Im^2 = lam^2 t^2 - dk^2 / 4``, ``Im^2 = TOL^2 (kb^2 + Im^2)``."""
    im2 = TOL * TOL * (0.5 * (k1 + k2)) ** 2 / (1.0 - TOL * TOL)
    return float(np.sqrt((im2 + 0.25 * (k2 - k1) ** 2) / (t * t)))


def _bubble_re(kb: NDArray, ab: NDArray, lam: float) -> float:
    return float(0.5 * (kb[0] + kb[1] + lam * (ab[0, 0] + ab[1, 1])))


def _closed_form_cases() -> list[ClosedFormCase]:
    nan = float("nan")
    cases = []
    pair = ([100.0, 400.0], [[0.0, 1.0], [-1.0, 0.0]])  # coalesces at 150, Re 250
    lam_s = _significant_2x2(100.0, 400.0, 1.0)
    k, a = _blocks(pair)
    cases.append(ClosedFormCase("two-mode", k, a, 1000.0, None, True, 150.0, 250.0, lam_s))
    full = [[0.3, 2.0], [-1.5, -0.2]]
    r = _root(100.0, 400.0, full)
    cases.append(
        ClosedFormCase(
            "two-mode-diag-sym",
            *_blocks(([100.0, 400.0], full)),
            1000.0,
            None,
            True,
            r,
            0.5 * (500.0 + 0.1 * r),
        )
    )
    # Significant bubble: complex on [l1, l2], 1 % wide, peak |Im| / Re ~ 5 tol.
    kb, ab, (l1, _) = bubble_block(100.0, 200.0, 0.05, 0.01)
    k, a = _blocks((kb, ab))
    re1 = _bubble_re(kb, ab, l1)
    cases.append(ClosedFormCase("bubble-significant", k, a, 200.0, None, True, l1, re1))
    # Quiet bubble (peak ~ 0.2 tol): complex, never significant.
    kq, aq, _ = bubble_block(100.0, 200.0, 0.002, 0.01)
    cases.append(ClosedFormCase("bubble-quiet", *_blocks((kq, aq)), 200.0, None, False, nan))
    # Quiet bubble at 60, then the pair at 150 (the bubble's falling mode crosses the pair).
    kq, aq, _ = bubble_block(60.0, 300.0, 0.002, 0.01)
    cases.append(
        ClosedFormCase(
            "quiet-bubble-then-pair",
            *_blocks((kq, aq), pair),
            1000.0,
            None,
            True,
            150.0,
            250.0,
            lam_s,
        )
    )
    kb, ab, (l1, _) = bubble_block(80.0, 200.0, 0.05, 0.01)
    k, a = _blocks((kb, ab), pair)
    re1 = _bubble_re(kb, ab, l1)
    cases.append(ClosedFormCase("bubble-then-pair", k, a, 1000.0, None, True, l1, re1))
    # Spectators: one falls through the coalescence point (250 at lambda = 150), one rises
    # through the pair's lower member.
    k, a = _blocks(pair, ([1000.0], [[-5.0]]), ([50.0], [[2.0]]))
    cases.append(
        ClosedFormCase("spectators-cross-pair", k, a, 1000.0, None, True, 150.0, 250.0, lam_s)
    )
    # Passing: nearly degenerate pair coalesces at 50; its |Im| / |mu| passes the
    # tolerance near 150, its real part drifting up past two uncoupled spectators.
    t = 1e-2 * 1000.0 / (50.0 * np.sqrt(8.0))
    pp = [[1.0, t], [-t, 1.0]]
    kp = [1000.0, 1000.0 + 2.0 * t * 50.0]
    r = _root(kp[0], kp[1], pp)
    k, a = _blocks((kp, pp), ([1100.0], [[0.0]]), ([1300.0], [[-1.5]]))
    cases.append(ClosedFormCase("passing", k, a, 1000.0, None, True, r, 0.5 * (kp[0] + kp[1]) + r))
    # Degenerate at lambda = 0 and coupled: complex at once, onset 0.
    k, a = _blocks(([500.0, 500.0], [[0.0, 2.0], [-2.0, 0.0]]), ([2000.0], [[-1.0]]))
    ls0 = _significant_2x2(500.0, 500.0, 2.0)
    cases.append(ClosedFormCase("degenerate-at-zero", k, a, 1000.0, None, True, 0.0, 500.0, ls0))
    high = ([5000.0, 5200.0], [[0.0, 10.0], [-10.0, 0.0]])  # coalesces at 10, Re 5100
    k, a = _blocks(pair, high)
    cases.append(
        ClosedFormCase("window-excludes-high", k, a, 1000.0, 2000.0, True, 150.0, 250.0, lam_s)
    )
    ls_hi = _significant_2x2(5000.0, 5200.0, 10.0)
    cases.append(
        ClosedFormCase("window-includes-high", k, a, 1000.0, None, True, 10.0, 5100.0, ls_hi)
    )
    cases.append(ClosedFormCase("window-excludes-all", k, a, 1000.0, 50.0, False, nan))
    k, a = _blocks(([100.0, 400.0], [[2.0, 0.0], [0.0, -1.0]]))
    cases.append(ClosedFormCase("uncoupled-crossing", k, a, 1000.0, None, False, nan))
    k, a = _blocks(([100.0, 400.0], [[0.0, 1.0], [1.0, 0.0]]))
    cases.append(ClosedFormCase("symmetric-coupling", k, a, 1000.0, None, False, nan))
    k, a = _blocks(pair)
    cases.append(ClosedFormCase("lambda-max-below-onset", k, a, 140.0, None, False, nan))
    # Near-degenerate weak pair (coalesces at 1, |Im| / |mu| ~ 1e-5 lambda, never
    # significant below 1000) and a strong pair (1, 4) at (5000 - 100) / 10 = 490.
    weak = ([1000.0, 1000.02], [[0.0, 0.01], [-0.01, 0.0]])
    strong = ([100.0, 5000.0], [[0.0, 5.0], [-5.0, 0.0]])
    k, a = _blocks(weak, strong)
    ls_strong = _significant_2x2(100.0, 5000.0, 5.0)
    cases.append(
        ClosedFormCase("near-degenerate-weak", k, a, 5000.0, None, True, 490.0, 2550.0, ls_strong)
    )
    # The same pair strongly coupled: coalesces at 2e-4, significant only near 0.2.
    k, a = _blocks(([1000.0, 1000.02], [[0.0, 50.0], [-50.0, 0.0]]), strong)
    r = _root(1000.0, 1000.02, [[0.0, 50.0], [-50.0, 0.0]])
    ls_n = _significant_2x2(1000.0, 1000.02, 50.0)
    cases.append(
        ClosedFormCase("near-degenerate-strong", k, a, 5000.0, None, True, r, 1000.01, ls_n)
    )
    return cases


CLOSED_FORM_CASES = _closed_form_cases()
