"""Full-order analyses on a :class:`~flutter_monitor.model.PanelModel` (paper Eq 27-32).

* :func:`natural_modes`: the lowest structural modes at a temperature field,
  by shift-invert Lanczos on the sparse ``(K + K_G, M)`` pair.
* :func:`flutter_analysis`: the flutter boundary in the basis of
  ``flutter.n_modes`` such modes (converged modal truncation, see tests),
  searched with :mod:`flutter_monitor.flutter`.

This is the reference ("full") path; the online monitor's reduced path is
checked against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .flutter import FlutterResult, aeroelastic_eigenvalues, coalescence_boundary
from .model import PanelModel
from .thermal import TemperatureField

__all__ = [
    "FlutterAnalysis",
    "SingularPanelError",
    "beta_of_mach",
    "flutter_analysis",
    "modal_aero",
    "natural_modes",
    "thermal_buckling_factor",
]


class SingularPanelError(RuntimeError):
    """The stiffness is singular or indefinite (unsupported panel, or thermally buckled)."""


def beta_of_mach(mach: float, form: str = "prandtl") -> float:
    """Piston-theory ``beta``: ``sqrt(M^2 - 1)`` (``"prandtl"``) or ``M`` (``"mach"``, Eq 18-19)."""
    if not mach > 1.0:
        raise ValueError(f"Mach {mach!r} must be > 1: piston theory is supersonic only")
    return float(np.sqrt(mach * mach - 1.0)) if form == "prandtl" else float(mach)


def effective_stiffness(model: PanelModel, field: TemperatureField) -> sp.csr_matrix:
    """``K(T) + K_G(N_thermal(T))`` on the free dofs [N/m]."""
    k = model.stiffness(field)
    if model.config.thermal.inplane_edges != "free":
        k = k + model.geometric_stiffness(model.thermal_inplane_forces(field))
    return k


def natural_modes(
    model: PanelModel, field: TemperatureField, n_modes: int = 12, *, prestress: bool = True
) -> tuple[NDArray, NDArray]:
    """Lowest ``n_modes`` modes: ``kappa`` ``(n,)`` ascending and M-orthonormal modes ``(n_free, n)``.

    ``kappa = omega^2 rho t a^4 / D_ref`` (Eq 32).
    Raises :class:`SingularPanelError` if the stiffness is not positive definite.
    """
    k = effective_stiffness(model, field) if prestress else model.stiffness(field)
    n_modes = min(n_modes, model.n_free - 2)
    # Shift slightly below zero so that a singular K shows up as an eigenvalue, not a
    # failed factorisation.
    scale = float(abs(k.diagonal()).max() / abs(model.mass.diagonal()).max())
    sigma = -1e-8 * scale
    try:
        vals, vecs = spla.eigsh(k.tocsc(), k=n_modes, M=model.mass.tocsc(), sigma=sigma,
                                which="LM")
    except (RuntimeError, spla.ArpackError) as exc:
        raise SingularPanelError(f"modal solve failed: {exc}") from None
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    kappa = vals / model.omega_ref**2
    if kappa[0] <= 1e-8 * abs(kappa[-1]):
        raise SingularPanelError(
            f"stiffness is not positive definite (lowest kappa {kappa[0]:.3g}): the panel is "
            "unsupported or thermally buckled"
        )
    return kappa, vecs


def modal_aero(model: PanelModel, modes: NDArray) -> NDArray:
    """Nondimensional modal piston-theory matrix ``rho t a Phi^T A Phi``, ``(n, n)``."""
    return model.rho_t * model.length_m * (modes.T @ (model.aero @ modes))


def modal_aero_damping(model: PanelModel, modes: NDArray, mach: float, speed_of_sound: float,
                       form: str) -> NDArray:
    """Modal aerodynamic damping per unit ``lambda`` (nondimensional, Eq 17-18), ``(n, n)``.

    Dimensional damping is ``g_a C_a`` with ``g_a = lambda_bar (M^2 - 2) / ((M^2 - 1) V)``
    (Eq 17) or ``lambda_bar / V`` (``beta = M``, Eq 18), ``lambda_bar = lambda D_ref / a^3``.
    """
    v = mach * speed_of_sound
    factor = (mach * mach - 2.0) / ((mach * mach - 1.0) * v) if form == "prandtl" else 1.0 / v
    ca = modes.T @ (model.aero_damping @ modes)
    return (model.d_ref / model.length_m**3) * factor * ca / model.omega_ref


def thermal_buckling_factor(model: PanelModel, field: TemperatureField) -> float:
    """Factor on the thermal in-plane forces at which the panel buckles (``inf`` if none).

    Smallest ``mu > 0`` with ``(K + mu K_G) phi = 0``; ``mu <= 1`` means buckled.
    """
    if model.config.thermal.inplane_edges == "free":
        return float("inf")
    kg = model.geometric_stiffness(model.thermal_inplane_forces(field))
    if kg.count_nonzero() == 0 or abs(kg).max() == 0.0:
        return float("inf")
    k = model.stiffness(field)
    # -K_G phi = nu K phi; largest nu > 0 gives mu = 1 / nu.
    vals = spla.eigsh(-kg.tocsc(), k=1, M=k.tocsc(), which="LA", return_eigenvectors=False)
    nu = float(vals.max())
    return 1.0 / nu if nu > 0 else float("inf")


@dataclass(frozen=True)
class FlutterAnalysis:
    """Full-order result at one temperature field.

    ``kappa`` and ``natural_frequencies_hz`` are the lowest structural modes;
    ``flutter`` is the undamped coalescence boundary in lambda.
    """

    kappa: NDArray
    natural_frequencies_hz: NDArray
    flutter: FlutterResult
    modes: NDArray
    a_hat: NDArray

    def aeroelastic_kappa(self, lam: float) -> NDArray:
        """Eigenvalues ``mu`` of the aeroelastic problem at ``lam``, sorted, ``(n,)``."""
        return aeroelastic_eigenvalues(self.kappa, self.a_hat, lam)


def flutter_analysis(
    model: PanelModel, field: TemperatureField, n_modes: int | None = None
) -> FlutterAnalysis:
    """Natural frequencies and undamped flutter boundary at ``field`` (full-order path)."""
    cfg = model.config.flutter
    n = cfg.n_modes if n_modes is None else n_modes
    kappa, modes = natural_modes(model, field, n)
    a_hat = modal_aero(model, modes)
    result = coalescence_boundary(kappa, a_hat, cfg.lambda_max, cfg.imag_tolerance)
    freqs = model.omega_ref * np.sqrt(kappa) / (2.0 * np.pi)
    return FlutterAnalysis(kappa, freqs, result, modes, a_hat)
