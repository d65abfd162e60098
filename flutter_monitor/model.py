"""The panel's finite-element operators, assembled once (paper Eq 25-27).

:class:`PanelModel` holds, on the free dofs of the edge conditions:

* the stiffness per material component ``p`` in ``(Q11, Q12, Q22, Q66)`` and
  temperature zone (each half of each element column), so that the
  temperature-dependent stiffness is a linear combination (Eq 10-13);
* the consistent mass ``M`` (Eq 16);
* the piston-theory aerodynamic stiffness ``A = int N_w dN_w/dx dA`` (Eq 19);
* the aerodynamic damping matrix ``C_a = int N_w N_w dA`` (Eq 17-18);
* geometric stiffness and thermal loads for in-plane prestress.

Nondimensional groups (Eq 32): ``lambda = 2 q a^3 / (beta D_ref)`` and
``kappa = omega^2 rho t a^4 / D_ref`` with ``D_ref = E1 t^3 / (12 (1 - nu12
nu21))`` at the first table temperature. The aeroelastic problem is

    (K + lambda (D_ref / a^3) A) phi = omega^2 M phi.
"""

from __future__ import annotations

import logging
from functools import cached_property

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg  # noqa: F401  (sp.linalg.spsolve)
from numpy.typing import NDArray

from .assembly import Assembler
from .boundary import constrained_dofs
from .config import PanelConfig
from .element import HermiteRectangle
from .laminate import layup_matrices, reduced_stiffness, thermal_resultant_matrices
from .mesh import RectMesh
from .thermal import TemperatureField

__all__ = ["PanelModel"]

log = logging.getLogger(__name__)


class PanelModel:
    """Offline finite-element model of one panel.

    Parameters
    ----------
    config : the panel configuration (geometry, layup, material, mesh, edges)
    inplane : in-plane edge conditions of the dynamic problem: ``"natural"`` (the S/C/F
        rules of :mod:`flutter_monitor.boundary`, default) or ``"immovable"`` (``u = v = 0``
        on every supported edge), e.g. to study their effect on the B coupling
    """

    def __init__(self, config: PanelConfig, inplane: str = "natural") -> None:
        self.config = config
        plate = config.plate
        self.mesh = RectMesh(plate.length_m, plate.width_m, config.mesh.nx, config.mesh.ny)
        self.element = HermiteRectangle(self.mesh.hx, self.mesh.hy)
        self.material = config.material
        self.layup = layup_matrices(plate.layup_deg, plate.thickness_m)  # (4, 6, 6)
        self.thermal_layup = thermal_resultant_matrices(plate.layup_deg, plate.thickness_m)
        self.fixed_dofs = constrained_dofs(self.mesh, plate.boundary, inplane)
        self.free_dofs = np.setdiff1d(np.arange(self.mesh.n_dofs), self.fixed_dofs)
        self.assembler = self._assembler(self.free_dofs)
        self.rho_t = self.material.density_kg_m3 * plate.thickness_m  # kg/m²
        self.d_ref = self.material.reference_rigidity_factor() * plate.thickness_m**3 / 12.0
        self._columns = self.mesh.element_ij[:, 0]
        self._ke_zone = self.element.zone_stiffness(self.layup)  # (2, 4, 48, 48)

    # ----------------------------------------------------------------- helpers
    def _assembler(self, free: NDArray) -> Assembler:
        numbering = -np.ones(self.mesh.n_dofs, dtype=np.int64)
        numbering[free] = np.arange(free.size)
        return Assembler(numbering[self.mesh.element_dofs], int(free.size))

    @property
    def n_free(self) -> int:
        """Number of free dofs."""
        return int(self.free_dofs.size)

    @property
    def length_m(self) -> float:
        return self.config.plate.length_m

    @property
    def omega_ref(self) -> float:
        """``sqrt(D_ref / (rho t a^4))`` [rad/s]: ``omega = omega_ref sqrt(kappa)``."""
        return float(np.sqrt(self.d_ref / (self.rho_t * self.length_m**4)))

    def lambda_from_q(self, q_pa: float, beta: float) -> float:
        """``lambda = 2 q a^3 / (beta D_ref)`` (Eq 32) for dynamic pressure [Pa]."""
        return 2.0 * q_pa * self.length_m**3 / (beta * self.d_ref)

    def q_from_lambda(self, lam: float, beta: float) -> float:
        """Dynamic pressure [Pa] of ``lambda``: ``q = lambda beta D_ref / (2 a^3)``."""
        return lam * beta * self.d_ref / (2.0 * self.length_m**3)

    def zone_q(self, field: TemperatureField) -> NDArray:
        """Ply reduced stiffnesses at the column edges, shape ``(4, nx, 2)`` [Pa]."""
        t = field.column_edges(self.mesh.nx)
        return reduced_stiffness(self.material.properties(t))

    # --------------------------------------------------------------- operators
    @cached_property
    def mass(self) -> sp.csr_matrix:
        """Consistent mass on the free dofs [kg]."""
        return self.assembler.assemble_shared(
            self.rho_t * self.element.mass, np.ones(self.mesh.n_elements)
        )

    @cached_property
    def aero(self) -> sp.csr_matrix:
        """Piston-theory matrix ``int N_w dN_w/dx dA`` on the free dofs [m] (Eq 19)."""
        return self.assembler.assemble_shared(
            self.element.aero_stiffness, np.ones(self.mesh.n_elements)
        )

    @cached_property
    def aero_damping(self) -> sp.csr_matrix:
        """``int N_w N_w dA`` on the free dofs [m²] (Eq 17-18)."""
        return self.assembler.assemble_shared(
            self.element.aero_damping, np.ones(self.mesh.n_elements)
        )

    def stiffness_component(self, column: int, half: int, component: int) -> sp.csr_matrix:
        """Stiffness of one material component in one temperature zone [m² units of 1/Pa·N/m].

        The zone is half ``half`` (0 left, 1 right) of element column ``column``;
        ``component`` indexes ``(Q11, Q12, Q22, Q66)``. Multiplying by ``Q_p`` [Pa]
        and summing over zones and components gives the stiffness (N/m).
        """
        weights = (self._columns == column).astype(float)
        return self.assembler.assemble_shared(self._ke_zone[half, component], weights)

    def element_stiffness(self, field: TemperatureField) -> NDArray:
        """Element stiffness matrices at ``field``, shape ``(48, 48, n_elements)``."""
        q = self.zone_q(field)[:, self._columns, :]  # (4, e, 2)
        return np.einsum("hpab,peh->abe", self._ke_zone, q, optimize=True)

    def stiffness(self, field: TemperatureField) -> sp.csr_matrix:
        """Stiffness on the free dofs at the temperature field [N/m]."""
        return self.assembler.assemble(self.element_stiffness(field))

    def geometric_stiffness(self, n_field: NDArray) -> sp.csr_matrix:
        """Geometric stiffness for in-plane forces ``(3, n_elements, nq)`` [N/m]."""
        return self.assembler.assemble(self.element.geometric_stiffness(n_field))

    # ----------------------------------------------------------- projections
    def element_values(self, vectors: NDArray) -> NDArray:
        """Gather free-dof vectors ``(n_free, r)`` per element: ``(n_elements, 48, r)``."""
        full = np.zeros((self.mesh.n_dofs, vectors.shape[1]))
        full[self.free_dofs] = vectors
        return full[self.mesh.element_dofs]

    def projected_zone_stiffness(self, basis: NDArray) -> NDArray:
        """``V^T K_(column, half, p) V`` for every zone and component: ``(nx, 2, 4, r, r)``."""
        ve = self.element_values(basis)  # (e, 48, r)
        nx = self.mesh.nx
        r = basis.shape[1]
        out = np.zeros((nx, 2, 4, r, r))
        kv = np.einsum("hpab,ebs->ehpas", self._ke_zone, ve, optimize=True)
        per_el = np.einsum("ear,ehpas->ehprs", ve, kv, optimize=True)
        np.add.at(out, self._columns, per_el)
        return out

    # ------------------------------------------------------------- prestress
    def _quad_temperatures(self, field: TemperatureField) -> NDArray:
        """Temperature at each element's Gauss points, shape ``(n_elements, nq)``."""
        t = field.column_edges(self.mesh.nx)[self._columns]  # (e, 2)
        xi = self.element.xi
        return t[:, :1] * (1.0 - xi) + t[:, 1:] * xi

    @cached_property
    def _membrane(self) -> tuple[NDArray, Assembler]:
        free = np.setdiff1d(
            np.arange(self.mesh.n_dofs),
            constrained_dofs(self.mesh, self.config.plate.boundary, "immovable"),
        )
        return free, self._assembler(free)

    def thermal_inplane_forces(self, field: TemperatureField) -> NDArray:
        """In-plane forces ``(Nx, Ny, Nxy)`` at the Gauss points from thermal strain [N/m].

        With ``thermal.inplane_edges = "free"`` the panel expands without stress
        and the forces are zero (the paper's case). With ``"immovable"`` a
        linear membrane solve, with every S or C edge held in-plane, gives the
        forces relative to the stress-free temperature. Shape ``(3, n_elements, nq)``.
        """
        n_el, nq = self.mesh.n_elements, self.element.xi.size
        if self.config.thermal.inplane_edges == "free":
            return np.zeros((3, n_el, nq))
        tq = self._quad_temperatures(field)
        props = self.material.properties(tq)
        q = reduced_stiffness(props)  # (4, e, q)
        eps = self.material.thermal_strain(tq, self.config.stress_free_temperature_c)
        resultants = np.einsum("pmk,peq,meq->keq", self.thermal_layup, q, eps)
        c = np.einsum("pkl,peq->kleq", self.layup, q)
        free, asm = self._membrane
        k = asm.assemble(self.element.stiffness(c))
        f = asm.assemble_vector(self.element.thermal_load(resultants))
        u = np.zeros(self.mesh.n_dofs)
        u[free] = sp.linalg.spsolve(k.tocsc(), f)
        ue = u[self.mesh.element_dofs].T  # (48, e)
        nm = self.element.membrane_resultants(c, ue) - resultants
        return nm[:3]
