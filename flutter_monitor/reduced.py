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

from .analysis import krylov_vectors, m_orthonormalize, natural_modes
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

    def stiffness(self, zone_q: NDArray) -> NDArray:
        """Reduced stiffness in kappa units for zone stiffnesses ``(4, nx, 2)`` [Pa]."""
        coef = np.ascontiguousarray(np.transpose(zone_q, (1, 2, 0))).ravel()
        r = self.size
        return (coef @ self.k_zone).reshape(r, r)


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
