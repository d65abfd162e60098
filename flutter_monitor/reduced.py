"""Offline reduced basis for the online monitor (paper Eq 27-31, projected).

The basis ``V`` (``n_free x r``, M-orthonormal) spans the lowest structural
modes of the full model at training temperature fields that cover the
configured envelope: uniform fields from ``t_min_c`` to ``t_max_c`` and
linear leading-to-trailing gradients up to ``gradient_max_c``. A proper
orthogonal decomposition (in the M inner product) of those snapshots keeps
the directions that carry them.

Every operator is projected once:

* stiffness per temperature zone and material component, already divided by
  ``omega_ref^2`` so that it is in ``kappa`` units: ``(nx * 2 * 4, r * r)``;
* piston-theory matrix in ``lambda`` units: ``rho t a V^T A V``;
* aerodynamic damping ``V^T C_a V`` [m²].

Online, the reduced stiffness is one matrix-vector product with the zone
coefficients ``Q_p(T)``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from scipy.linalg.lapack import dsygvd as _dsygvd

from .analysis import SingularPanelError, krylov_vectors, m_orthonormalize, natural_modes
from .config import ReducedConfig
from .model import PanelModel
from .thermal import LinearField, TemperatureField, UniformField

__all__ = ["ReducedModel", "build_reduced_model", "training_fields"]

log = logging.getLogger(__name__)


def training_fields(cfg: ReducedConfig) -> list[TemperatureField]:
    """Temperature fields whose modes form the snapshots."""
    lo, hi, g = cfg.t_min_c, cfg.t_max_c, cfg.gradient_max_c
    mid = 0.5 * (lo + hi)
    fields: list[TemperatureField] = [UniformField(lo), UniformField(mid), UniformField(hi)]
    if g > 0:
        for centre in (lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo)):
            fields += [
                LinearField(centre + 0.5 * g, centre - 0.5 * g),
                LinearField(centre - 0.5 * g, centre + 0.5 * g),
            ]
    return fields


@dataclass(frozen=True)
class ReducedModel:
    """Projected operators of a :class:`PanelModel` on an M-orthonormal basis.

    Attributes
    ----------
    basis : ``(n_free, r)`` M-orthonormal basis vectors
    k_zone : ``(nx * 2 * 4, r * r)`` zone/component stiffness in kappa units per Pa
    a_hat : ``(r, r)`` piston-theory matrix in lambda units
    c_aero : ``(r, r)`` aerodynamic damping ``V^T C_a V`` [m²]
    """

    basis: NDArray
    k_zone: NDArray
    a_hat: NDArray
    c_aero: NDArray

    @property
    def size(self) -> int:
        return int(self.basis.shape[1])

    def online_bases(
        self, zone_q: NDArray, n_flutter: int, n_freq: int, extra: NDArray | None = None
    ) -> tuple[NDArray, tuple[NDArray, NDArray], tuple[NDArray, NDArray]]:
        """Online step: reduced natural kappa ``(r,)``, flutter basis and frequency basis.

        Both bases are the lowest modes ``Phi_m`` of the reduced stiffness (plus
        ``extra``, e.g. geometric stiffness, in kappa units) enriched with
        ``K^-1 A Phi_m``: ``m = n_flutter`` for the flutter search, returned as
        ``(Ritz kappa (2m,), vectors (r, 2m))`` (K-diagonal), and ``m = max(n_flutter,
        n_freq)`` for the reported aeroelastic frequencies, returned as ``(K_w (2m, 2m),
        vectors)``. Vectors are orthonormal (the reduced mass is the identity). The work
        is done in the modal coordinates of the reduced stiffness, where ``K = diag(kappa)``.

        Raises :class:`~flutter_monitor.analysis.SingularPanelError` if the reduced
        stiffness is not positive definite.
        """
        kr = self.stiffness(zone_q)
        if extra is not None:
            kr = kr + extra
        kappa, modes = np.linalg.eigh(kr)
        if kappa[0] <= 1e-8 * abs(kappa[-1]):
            raise SingularPanelError(
                f"reduced stiffness not positive definite (lowest kappa {kappa[0]:.3g})"
            )
        p, nf = n_flutter, max(n_flutter, n_freq)
        krylov = (modes.T @ (self.a_hat @ modes[:, :nf])) / kappa[:, None]
        kappa_f, wf = _ritz_enriched(kappa, krylov[:, :p], p)
        kappa_w, ww = _ritz_enriched(kappa, krylov, nf)
        return kappa, (kappa_f, modes @ wf), (np.diag(kappa_w), modes @ ww)

    def stiffness(self, zone_q: NDArray) -> NDArray:
        """Reduced stiffness in kappa units for zone stiffnesses ``(4, nx, 2)`` [Pa]."""
        coef = np.ascontiguousarray(np.transpose(zone_q, (1, 2, 0))).ravel()
        r = self.size
        return (coef @ self.k_zone).reshape(r, r)


def _ritz_enriched(kappa: NDArray, krylov: NDArray, m: int) -> tuple[NDArray, NDArray]:
    """Rayleigh-Ritz on ``[e_1..e_m, krylov]`` in modal coordinates (``K = diag(kappa)``).

    ``krylov`` is ``(r, m)``. Returns Ritz values ``(2m,)`` and vectors ``(r, 2m)`` that
    are orthonormal and K-diagonal (one generalised symmetric eigensolve).
    """
    r = krylov.shape[0]
    w = np.zeros((r, 2 * m))
    w[:m, :m] = np.eye(m)
    w[m:, m:] = krylov[m:]  # part orthogonal to e_1..e_m
    k = (w.T * kappa) @ w
    g = w.T @ w
    vals, psi, info = _dsygvd(k, g, overwrite_a=1, overwrite_b=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"dsygvd failed (info={info})")
    return vals, w @ psi


def build_reduced_model(model: PanelModel, cfg: ReducedConfig | None = None) -> ReducedModel:
    """Snapshot, compress and project (offline).

    Snapshots at each training field: the lowest ``snapshot_modes`` structural
    modes and two Krylov blocks ``(K^-1 A)^j Phi`` of the lowest
    ``flutter_modes`` of them, which carry the aerodynamic coupling to all
    higher modes (see :func:`flutter_monitor.analysis.flutter_analysis`).
    """
    cfg = model.config.reduced if cfg is None else cfg
    snaps = []
    for field in training_fields(cfg):
        k = model.stiffness(field)
        _, modes = natural_modes(model, field, cfg.snapshot_modes, prestress=False)
        lu = spla.splu(k.tocsc())
        snaps += krylov_vectors(lu, model.aero, modes[:, : cfg.flutter_modes], 2)
        snaps.append(modes)
    s = np.hstack(snaps)
    v = m_orthonormalize(model.mass, s, drop=1e-12)
    if v.shape[1] > cfg.max_size:
        # Keep the dominant POD directions of the (M-normalised) snapshots.
        norms = np.sqrt(np.einsum("ij,ij->j", s, model.mass @ s))
        x = s / norms
        coeff = v.T @ (model.mass @ x)
        u, sv, _ = np.linalg.svd(coeff, full_matrices=False)
        v = v @ u[:, : cfg.max_size]
    r = v.shape[1]
    log.debug("reduced basis: %d snapshots -> %d vectors", s.shape[1], r)
    kz = model.projected_zone_stiffness(v) / model.omega_ref**2  # (nx, 2, 4, r, r)
    kz = 0.5 * (kz + np.swapaxes(kz, -1, -2))
    a_hat = model.rho_t * model.length_m * (v.T @ (model.aero @ v))
    c_aero = v.T @ (model.aero_damping @ v)
    return ReducedModel(v, kz.reshape(-1, r * r), a_hat, c_aero)
