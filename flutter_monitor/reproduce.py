"""``flutter-monitor reproduce``: the paper's Tables 1-8 and Figs 4-6, side by side with ours.

Every table is written as Markdown and CSV under ``<out>/validation/`` with the
paper's number, ours and the difference ``100 (ours - paper) / paper`` [%];
``<out>/validation.md`` embeds them with the figures and explains where the
paper differs (:mod:`flutter_monitor.validation_notes`).

All results come from the full-order path (:func:`flutter_monitor.analysis.flutter_analysis`
and :func:`~flutter_monitor.analysis.natural_modes`) on the paper's 10 x 10 mesh;
the temperature tables use :class:`~flutter_monitor.thermal.UniformField` and
:class:`~flutter_monitor.thermal.LinearField` (Eq 13), and Tables 7 and 8 add the
online engine's λcr (:class:`~flutter_monitor.monitor.FlutterMonitor`, reduced
basis) as a cross-check. Nondimensional groups are Eq 32: ``lambda = 2 q a^3 / (beta D)`` and
``kappa = omega^2 rho t a^4 / D``, ``a`` the panel length along the flow and
``D = E1 t^3 / (12 (1 - nu12 nu21))`` at 20 °C.

Beyond the paper, :func:`stability_map` draws the flutter-buckling stability map after
Dowell: λcr of the default panel with immovable in-plane edges against the temperature
rise over its buckling rise, uniform and with a gradient, and the monitor's answer past
buckling.

``fast=True`` computes only Tables 3 and 7 on an 8 x 8 mesh and the loci figure
(for the tests).
"""

from __future__ import annotations

import csv
import dataclasses as dc
import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .analysis import FlutterAnalysis, flutter_analysis, natural_modes, thermal_buckling_factor
from .config import PanelConfig, ThermalConfig, load_config
from .materials import PlyMaterial
from .model import PanelModel
from .monitor import FlightCondition, FlutterMonitor
from .thermal import LinearField, TemperatureField, UniformField

__all__ = [
    "PAPER",
    "MapCurve",
    "Study",
    "Table",
    "reproduce_main",
    "run_tables",
    "stability_map",
]

log = logging.getLogger(__name__)

#: The paper's published numbers (Kazancı and Mecitoğlu 2016, CITATION.cff; Tables 1-8).
PAPER: dict[str, Any] = {
    "table1": {
        "present": (31.05, 51.88, 63.01, 63.17, 78.59),
        "sb_ie": (33.82, 46.35, 63.84, 65.39, 73.96),
        "sb_series": (33.71, 46.14, 62.22, 62.36, 71.19),
    },
    "table2": {
        5: (76.088, 148.274, 153.716, 228.161, 257.721, 272.151),
        7: (76.106, 149.176, 155.225, 227.436, 259.907, 274.006),
        10: (76.131, 150.027, 156.483, 227.467, 263.132, 278.121),
        "ansys": (77.340, 157.33, 157.33, 234.17, 280.48, 282.06),
    },
    "table3": {
        4: (368.75, 1287.05),
        6: (343.75, 1232.39),
        8: (343.75, 1234.02),
        12: (344.53, 1235.92),
    },
    "table4": {0.5: (264.06, 247.05), 1.0: (343.75, 1234.02), 2.0: (711.71, 3792.65)},
    "table5": {
        20.0: (261.089, 1641.667, 1646.729, 4177.175, 6526.139, 6559.975),
        100.0: (239.249, 1511.595, 1516.705, 3827.375, 6028.622, 6062.69),
        180.0: (217.409, 1381.466, 1386.641, 3477.543, 5530.555, 5564.951),
        300.0: (184.647, 1186.115, 1191.431, 2952.711, 4781.943, 4817.054),
    },
    "table6": {
        (200.0, 100.0): (204.634, 1302.134, 1306.963, 3272.929, 5217.969, 5247.757),
        (300.0, 150.0): (236.135, 1492.871, 1497.051, 3777.107, 5956.214, 5981.742),
        (400.0, 200.0): (184.051, 1182.298, 1185.969, 2942.539, 4765.942, 4786.305),
    },
    "table7": {
        20.0: (343.75, 1234.02),
        100.0: (317.18, 1134.28),
        180.0: (289.84, 1031.26),
        300.0: (248.49, 881.04),
    },
    "table8": {
        (200.0, 100.0): (270.31, 969.63),
        (300.0, 150.0): (312.51, 1117.23),
        (400.0, 200.0): (247.65, 878.62),
    },
}

#: Srinivasan & Babu's ply (paper, Numerical Results), for Table 1's frequency ratios.
SB_MATERIAL = PlyMaterial(
    temperatures_c=(20.0, 180.0),
    e1_pa=(213.8e9, 213.8e9),
    e2_pa=(18.6e9, 18.6e9),
    g12_pa=(5.165e9, 5.165e9),
    nu12=(0.28, 0.28),
    density_kg_m3=1920.0,
)

_DEFAULT_CONFIG = Path(__file__).resolve().parents[1] / "config" / "flutter_monitor.yaml"


def pct(ours: float, paper: float) -> float:
    """Difference of ours from the paper's value [%]."""
    return 100.0 * (ours - paper) / paper


def cross_ply(n_layers: int) -> tuple[float, ...]:
    """Antisymmetric cross-ply ``[0/90]_(n/2)`` from ``z = -t/2`` up [deg]."""
    return tuple([0.0, 90.0] * (n_layers // 2))


@dc.dataclass
class Table:
    """One output table: ``rows`` of values under ``columns``; ``key`` names the files."""

    key: str
    title: str
    columns: list[str]
    rows: list[list[Any]]
    digits: int = 2

    def _fmt(self, col: str, v: Any) -> str:
        if isinstance(v, (float, np.floating)):
            if not np.isfinite(v):
                return "–"
            return f"{v:+.2f}" if col.startswith("diff") else f"{v:.{self.digits}f}"
        return str(v)

    def markdown(self) -> str:
        """GitHub Markdown table with a bold title line."""
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.columns) + " |"]
        lines.append("|" + "|".join("---" for _ in self.columns) + "|")
        for r in self.rows:
            lines.append(
                "| "
                + " | ".join(self._fmt(c, v) for c, v in zip(self.columns, r, strict=True))
                + " |"
            )
        return "\n".join(lines) + "\n"

    def write(self, folder: Path) -> None:
        """Write ``<key>.md`` and ``<key>.csv`` (full precision) into ``folder``."""
        (folder / f"{self.key}.md").write_text(self.markdown())
        with open(folder / f"{self.key}.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for r in self.rows:
                w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in r])

    def column(self, name: str) -> list[Any]:
        """Values of one column."""
        i = self.columns.index(name)
        return [r[i] for r in self.rows]


class Study:
    """Builds panel variants of a base configuration and caches their analyses."""

    def __init__(self, base: PanelConfig, mesh: int = 10, online: bool = False) -> None:
        self.base = base
        self.mesh = mesh
        self.online = online
        self._monitor: FlutterMonitor | None = None
        self._models: dict[Any, PanelModel] = {}
        self._analyses: dict[Any, FlutterAnalysis] = {}
        #: The flutter-buckling map (:func:`stability_map`), once computed.
        self.map_curves: list[MapCurve] = []

    def panel(
        self, *, mesh: int | None = None, material: PlyMaterial | None = None, **plate: Any
    ) -> PanelConfig:
        """Return the base panel with ``plate`` fields replaced and an ``n x n`` mesh."""
        n = self.mesh if mesh is None else mesh
        return dc.replace(
            self.base,
            plate=dc.replace(self.base.plate, **plate),
            mesh=dc.replace(self.base.mesh, nx=n, ny=n),
            material=self.base.material if material is None else material,
        )

    def model(self, cfg: PanelConfig, inplane: str = "natural") -> PanelModel:
        """Return the cached model; ``inplane="immovable"``: ``u = v = 0`` on supported edges."""
        key = (cfg, inplane)
        if key not in self._models:
            m = PanelModel(cfg, inplane=inplane)
            self._models[key] = m
        return self._models[key]

    def flutter(
        self, cfg: PanelConfig, field: TemperatureField | None = None, inplane: str = "natural"
    ) -> FlutterAnalysis:
        """Return the cached full-order flutter analysis (default field: uniform 20 °C)."""
        field = UniformField(20.0) if field is None else field
        key = (cfg, field, inplane)
        if key not in self._analyses:
            t0 = time.perf_counter()
            self._analyses[key] = flutter_analysis(self.model(cfg, inplane), field)
            log.debug("flutter analysis %s in %.2f s", key[1:], time.perf_counter() - t0)
        return self._analyses[key]

    def online_lambda_cr(self, t_le: float, t_te: float) -> float:
        """λcr from the online engine (reduced basis) at edge temperatures [°C].

        λcr does not depend on the flight point, so Mach 3 and 40 kPa are used.
        """
        if self._monitor is None:
            self._monitor = FlutterMonitor(self.panel())
        return self._monitor.update(FlightCondition(3.0, 40e3, t_le, t_te)).lambda_cr

    def frequencies_hz(self, cfg: PanelConfig, n: int = 6) -> np.ndarray:
        """Lowest ``n`` natural frequencies at 20 °C [Hz]."""
        m = self.model(cfg)
        kappa, _ = natural_modes(m, UniformField(20.0), n + 2)
        return m.omega_ref * np.sqrt(kappa[:n]) / (2.0 * np.pi)


# ----------------------------------------------------------------------------- tables
def table1(s: Study) -> Table:
    """Table 1 cannot be reproduced (no geometry); compare geometry-free ratios ``f_n / f_1``."""
    p = PAPER["table1"]
    ours = {
        lay: s.frequencies_hz(
            s.panel(
                material=SB_MATERIAL,
                length_m=1.0,
                width_m=1.0,
                thickness_m=0.01,
                boundary="CCCC",
                layup_deg=lay,
            ),
            5,
        )
        for lay in ((0.0, 90.0), (45.0, -45.0))
    }
    rows = []
    for i in range(5):
        rows.append(
            [
                i + 1,
                p["present"][i],
                p["sb_ie"][i],
                p["sb_series"][i],
                p["present"][i] / p["present"][0],
                p["sb_ie"][i] / p["sb_ie"][0],
                p["sb_series"][i] / p["sb_series"][0],
                ours[(0.0, 90.0)][i] / ours[(0.0, 90.0)][0],
                ours[(45.0, -45.0)][i] / ours[(45.0, -45.0)][0],
            ]
        )
    cols = [
        "mode",
        "paper Hz",
        "S&B IE Hz",
        "S&B series Hz",
        "paper f/f1",
        "S&B IE f/f1",
        "S&B series f/f1",
        "ours [0/90] f/f1",
        "ours [45/-45] f/f1",
    ]
    return Table(
        "table1", "Table 1 (not reproducible): frequency ratios, CCCC square", cols, rows, 3
    )


def table2(s: Study) -> tuple[Table, Table]:
    """Two-layer [0/90] CCCC plate, a = b = 1 m, t = 0.01 m: frequencies [Hz] vs mesh."""
    p = PAPER["table2"]
    plate: dict[str, Any] = {
        "length_m": 1.0,
        "width_m": 1.0,
        "thickness_m": 0.01,
        "boundary": "CCCC",
    }
    ours = {
        n: s.frequencies_hz(s.panel(mesh=n, layup_deg=(0.0, 90.0), **plate)) for n in (5, 7, 10)
    }
    uncoupled = s.frequencies_hz(s.panel(mesh=10, layup_deg=cross_ply(32), **plate))
    cols = ["mode"]
    for n in (5, 7, 10):
        cols += [f"paper {n}x{n}", f"ours {n}x{n}", f"diff {n}x{n} %"]
    rows = []
    for i in range(6):
        r: list[Any] = [i + 1]
        for n in (5, 7, 10):
            r += [p[n][i], float(ours[n][i]), pct(float(ours[n][i]), p[n][i])]
        rows.append(r)
    t2 = Table("table2", "Table 2: two-layer [0/90] CCCC plate, frequencies [Hz]", cols, rows, 3)
    cols_b = [
        "mode",
        "ANSYS 10x10",
        "ours [0/90] (B ≠ 0)",
        "diff %",
        "ours B → 0 ([0/90]16, same D)",
        "diff B→0 %",
    ]
    rows_b = [
        [
            i + 1,
            p["ansys"][i],
            float(ours[10][i]),
            pct(float(ours[10][i]), p["ansys"][i]),
            float(uncoupled[i]),
            pct(float(uncoupled[i]), p["ansys"][i]),
        ]
        for i in range(6)
    ]
    t2b = Table(
        "table2_ansys", "Table 2, ANSYS column: with and without B coupling", cols_b, rows_b, 3
    )
    return t2, t2b


def _flutter_cols(label: str) -> list[str]:
    return [label, "paper λcr", "ours λcr", "diff λ %", "paper κcr", "ours κcr", "diff κ %"]


def _flutter_row(label: Any, paper: Sequence[float], fa: FlutterAnalysis) -> list[Any]:
    lam, kap = fa.flutter.lambda_cr, fa.flutter.kappa_cr
    return [label, paper[0], lam, pct(lam, paper[0]), paper[1], kap, pct(kap, paper[1])]


def table3(s: Study) -> Table:
    """λcr and κcr of [0/90]_(n/2) SSSS square plates, 4 to 12 layers (constant t)."""
    rows = [
        _flutter_row(n, PAPER["table3"][n], s.flutter(s.panel(layup_deg=cross_ply(n))))
        for n in (4, 6, 8, 12)
    ]
    return Table(
        "table3", "Table 3: layers (antisymmetric cross-ply, SSSS)", _flutter_cols("layers"), rows
    )


def table3_variants(s: Study) -> Table:
    """Tabulate the 4-layer plate under other in-plane conditions and layups (paper: 368.75)."""
    paper = PAPER["table3"][4]
    cases = [
        ("[0/90]2, in-plane natural (SS-1, default)", s.panel(layup_deg=cross_ply(4)), "natural"),
        ("[0/90]2, in-plane immovable (u = v = 0)", s.panel(layup_deg=cross_ply(4)), "immovable"),
        ("[0/90]16, B → 0 limit (same D)", s.panel(layup_deg=cross_ply(32)), "natural"),
        (
            "[0/90/90/0] symmetric (B = 0, D11 > D22)",
            s.panel(layup_deg=(0.0, 90.0, 90.0, 0.0)),
            "natural",
        ),
    ]
    rows = [_flutter_row(lbl, paper, s.flutter(cfg, inplane=ip)) for lbl, cfg, ip in cases]
    return Table(
        "table3_variants",
        "Table 3, 4 layers: B coupling and in-plane edges",
        _flutter_cols("case"),
        rows,
    )


def table4(s: Study) -> Table:
    """Aspect ratio a/b (a = 0.3 m along the flow, b varied) of the [0/90]4 SSSS plate."""
    rows = []
    for ar in (0.5, 1.0, 2.0):
        fa = s.flutter(s.panel(width_m=s.base.plate.length_m / ar))
        r = _flutter_row(ar, PAPER["table4"][ar], fa)
        r += [float(fa.kappa[0]), "+".join(map(str, fa.flutter.modes or ()))]
        rows.append(r)
    cols = _flutter_cols("a/b") + ["ours κ1", "coalescing modes"]
    return Table("table4", "Table 4: aspect ratio ([0/90]4, SSSS)", cols, rows)


def _kappa_table(key: str, title: str, fields: Mapping[Any, TemperatureField], s: Study) -> Table:
    cols = ["mode"]
    ours = {}
    for label, f in fields.items():
        ours[label] = s.flutter(s.panel(), f).kappa
        name = f"{label[0]:g}/{label[1]:g}" if isinstance(label, tuple) else f"{label:g} °C"
        cols += [f"paper {name}", f"ours {name}", f"diff {name} %"]
    rows = []
    for i in range(6):
        r: list[Any] = [i + 1]
        for label in fields:
            pv = PAPER[key][label][i]
            r += [pv, float(ours[label][i]), pct(float(ours[label][i]), pv)]
        rows.append(r)
    return Table(key, title, cols, rows, 3)


def table5(s: Study) -> Table:
    """κ_i (not Hz: Table 5's heading is mislabelled) at uniform temperatures."""
    fields = {t: UniformField(t) for t in PAPER["table5"]}
    return _kappa_table("table5", "Table 5: κ_i = ω² ρ t a⁴ / D at uniform T", fields, s)


def table6(s: Study) -> Table:
    """κ_i at the linear leading/trailing-edge fields of Eq 13."""
    fields = {p: LinearField(*p) for p in PAPER["table6"]}
    return _kappa_table("table6", "Table 6: κ_i at linear T(x), T_L/T_T [°C]", fields, s)


def _temperature_table(
    s: Study, key: str, title: str, label: str, cases: dict[str, tuple[float, float]]
) -> Table:
    """Flutter at ``cases`` (label -> (T_L, T_T) [°C]); with ``s.online`` also the online engine."""
    cols = _flutter_cols(label)
    if s.online:
        cols += ["online λcr", "online vs ours %"]
    rows = []
    for name, (tl, tt) in cases.items():
        field = UniformField(tl) if tl == tt else LinearField(tl, tt)
        fa = s.flutter(s.panel(), field)
        r = _flutter_row(name, PAPER[key][tl if tl == tt else (tl, tt)], fa)
        if s.online:
            lam = s.online_lambda_cr(tl, tt)
            r += [lam, pct(lam, fa.flutter.lambda_cr)]
        rows.append(r)
    return Table(key, title, cols, rows)


def table7(s: Study) -> Table:
    """λcr and κcr at uniform temperatures."""
    cases = {f"{t:g}": (t, t) for t in PAPER["table7"]}
    return _temperature_table(s, "table7", "Table 7: flutter at uniform T [°C]", "T °C", cases)


def table8(s: Study) -> Table:
    """λcr and κcr at the linear fields of Eq 13."""
    cases = {f"{p[0]:g}/{p[1]:g}": p for p in PAPER["table8"]}
    title = "Table 8: flutter at linear T(x), T_L/T_T [°C]"
    return _temperature_table(s, "table8", title, "T_L/T_T", cases)


def uniform_sweep(s: Study, temps: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Our λcr and κ1 at uniform temperatures ``temps`` [°C]."""
    fas = [s.flutter(s.panel(), UniformField(float(t))) for t in temps]
    return (
        np.array([f.flutter.lambda_cr for f in fas]),
        np.array([f.kappa[0] for f in fas]),
    )


def table6_8_order(s: Study, temps: Sequence[float]) -> Table:
    """Do Tables 6/8 order as their mean temperatures? Equivalent uniform temperatures.

    ``T_eq`` is the uniform temperature at which *our* λcr (or κ1) equals the paper's
    value, by linear interpolation of our uniform sweep; uniform rows calibrate it.
    """
    lam_u, k1_u = uniform_sweep(s, temps)
    t = np.asarray(temps, dtype=float)

    def t_eq(v: float, curve: np.ndarray) -> float:
        return float(np.interp(v, curve[::-1], t[::-1], left=np.nan, right=np.nan))

    rows = []
    cases: list[tuple[str, tuple[float, float], float, float]] = [
        (f"uniform {tt:g}", (tt, tt), PAPER["table7"][tt][0], PAPER["table5"][tt][0])
        for tt in PAPER["table7"]
    ]
    cases += [
        (f"linear {p[0]:g}/{p[1]:g}", p, PAPER["table8"][p][0], PAPER["table6"][p][0])
        for p in PAPER["table8"]
    ]
    for label, (tl, tt), p_lam, p_k1 in cases:
        fa = s.flutter(s.panel(), LinearField(tl, tt) if tl != tt else UniformField(tl))
        rows.append(
            [
                label,
                0.5 * (tl + tt),
                p_lam,
                fa.flutter.lambda_cr,
                t_eq(p_lam, lam_u),
                p_k1,
                float(fa.kappa[0]),
                t_eq(p_k1, k1_u),
            ]
        )
    cols = [
        "field",
        "mean T °C",
        "paper λcr",
        "ours λcr",
        "T_eq of paper λ °C",
        "paper κ1",
        "ours κ1",
        "T_eq of paper κ1 °C",
    ]
    return Table(
        "table6_8_order",
        "Tables 6 and 8: which temperature do the paper's columns show?",
        cols,
        rows,
        1,
    )


def run_tables(s: Study, fast: bool) -> dict[str, Table]:
    """Compute the tables (fast: Tables 3 and 7 only)."""
    out: dict[str, Table] = {}
    builders: list[Any] = [table3, table7]
    if not fast:
        builders = [table1, table2, table3, table3_variants, table4, table5, table6, table7, table8]
    for b in builders:
        t0 = time.perf_counter()
        res = b(s)
        for t in res if isinstance(res, tuple) else (res,):
            out[t.key] = t
        log.info("%s done in %.1f s", b.__name__, time.perf_counter() - t0)
    if not fast:
        out["table6_8_order"] = table6_8_order(s, TEMPS)
        t0 = time.perf_counter()
        s.map_curves = stability_map(s)
        out["stability_map"] = map_table(s.map_curves, map_panel(s.panel()))
        log.info("stability map done in %.1f s", time.perf_counter() - t0)
    return out


TEMPS = tuple(float(t) for t in range(20, 321, 20))
ASPECT = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
CONV_MESH = (4, 6, 8, 10, 12, 16)
CONV_REF = 32


# ------------------------------------------------------------------ stability map (Dowell)
#: Ply expansion assumed for the stability map [1/°C] (the paper gives none): typical of a
#: glass/epoxy ply, along and across the fibres.
MAP_ALPHA = (7.0e-6, 22.0e-6)
#: The map's temperature rises, as fractions of each field's buckling rise.
MAP_RATIOS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 0.995)
#: Rises past buckling at which the monitor's answer is shown (ERROR, no margin).
MAP_BUCKLED = (1.05, 1.25)
#: Gradient shape of the map: leading-edge rise ``(1 + g/2) dT``, trailing ``(1 - g/2) dT``
#: (2: the trailing edge stays at the stress-free temperature). With SS edges the mirror
#: image (trailing edge hot) has the same boundary: ``A^T = -A`` for piston theory.
MAP_GRADIENT = 2.0


@dc.dataclass(frozen=True)
class MapCurve:
    """λcr against the mean rise for one field shape.

    ``gradient``: the shape's ``g`` (0 uniform); ``dt_cr``: its buckling mean rise [°C];
    ``ratios``, ``lambda_cr`` and ``kappa_1``: the flat-panel flutter boundary and the
    lowest structural kappa at ``ratio * dt_cr``; ``buckled``: ``(ratio, status, reason)``
    of the monitor past buckling.
    """

    gradient: float
    dt_cr: float
    ratios: tuple[float, ...]
    lambda_cr: tuple[float, ...]
    kappa_1: tuple[float, ...]
    buckled: tuple[tuple[float, str, str], ...]

    @property
    def label(self) -> str:
        """Name of the field shape, for the table and the figure legend."""
        if self.gradient == 0.0:
            return "uniform"
        g = self.gradient
        return f"linear, rise {1 + g / 2:g} ΔT at T_L, {1 - g / 2:g} ΔT at T_T"


def map_panel(base: PanelConfig) -> PanelConfig:
    """Return the map's panel: ``base`` with :data:`MAP_ALPHA` and immovable in-plane edges."""
    n = len(base.material.temperatures_c)
    mat = dc.replace(
        base.material, alpha1_per_c=(MAP_ALPHA[0],) * n, alpha2_per_c=(MAP_ALPHA[1],) * n
    )
    return dc.replace(base, material=mat, thermal=ThermalConfig("immovable"))


def map_field(cfg: PanelConfig, dt: float, gradient: float) -> TemperatureField:
    """Return the field of mean rise ``dt`` [°C] above stress-free and shape ``gradient``."""
    t0 = cfg.stress_free_temperature_c
    if gradient == 0.0:
        return UniformField(t0 + dt)
    return LinearField(t0 + dt * (1 + gradient / 2), t0 + dt * (1 - gradient / 2))


def buckling_rise(model: PanelModel, gradient: float, rtol: float = 1e-9) -> float:
    """Find the mean rise [°C] at which the field shape ``gradient`` buckles the panel.

    The fixed point of ``dT <- mu(dT) dT`` (``mu`` the buckling factor; moduli vary
    with T).
    """
    dt = 1.0
    for _ in range(20):
        mu = thermal_buckling_factor(model, map_field(model.config, dt, gradient))
        if not np.isfinite(mu):
            return float("inf")
        new = mu * dt
        if abs(new / dt - 1.0) < rtol:
            return float(new)
        dt = new
    return float(dt)


def stability_map(
    s: Study,
    gradients: Sequence[float] = (0.0, MAP_GRADIENT),
    ratios: Sequence[float] = MAP_RATIOS,
    buckled: Sequence[float] = MAP_BUCKLED,
) -> list[MapCurve]:
    """Compute the flutter-buckling map of the study's panel (:func:`map_panel`).

    Full-order path, and the monitor's status past buckling (``solver="full"``: the
    buckling check comes before, and is the same for, either solver).
    """
    cfg = map_panel(s.panel())
    model = s.model(cfg)
    monitor = FlutterMonitor(cfg, solver="full")
    curves = []
    for g in gradients:
        dt_cr = buckling_rise(model, g)
        fas = [s.flutter(cfg, map_field(cfg, r * dt_cr, g)) for r in ratios]
        lam = tuple(float(fa.flutter.lambda_cr) for fa in fas)
        kappa_1 = tuple(float(fa.kappa[0]) for fa in fas)
        past = []
        for r in buckled:
            f = map_field(cfg, r * dt_cr, g)
            t = f.column_edges(1)
            rep = monitor.update(FlightCondition(3.0, 40e3, float(t[0, 0]), float(t[0, 1])))
            past.append((float(r), rep.status.name, rep.reasons[0] if rep.reasons else ""))
        ratios_ = tuple(map(float, ratios))
        curves.append(MapCurve(float(g), dt_cr, ratios_, lam, kappa_1, tuple(past)))
    return curves


def map_table(curves: Sequence[MapCurve], cfg: PanelConfig) -> Table:
    """Tabulate the map's points: field, rise, edge temperatures, λcr or the monitor's status."""
    rows: list[list[Any]] = []
    for c in curves:
        for r, lam, k1 in zip(c.ratios, c.lambda_cr, c.kappa_1, strict=True):
            f = map_field(cfg, r * c.dt_cr, c.gradient).column_edges(1)
            rows.append([c.label, r, r * c.dt_cr, f[0, 0], f[0, 1], k1, lam, "flat"])
        nan = float("nan")
        for r, status, _ in c.buckled:
            f = map_field(cfg, r * c.dt_cr, c.gradient).column_edges(1)
            rows.append([c.label, r, r * c.dt_cr, f[0, 0], f[0, 1], nan, nan, f"buckled: {status}"])
    cols = [
        "field",
        "ΔT/ΔT_cr",
        "ΔT mean °C",
        "T_L °C",
        "T_T °C",
        "κ1",
        "λcr",
        "panel / monitor",
    ]
    return Table("stability_map", "Flutter-buckling map, immovable edges", cols, rows, 3)


# ---------------------------------------------------------------------------- figures
def make_figures(s: Study, folder: Path, fast: bool) -> dict[str, Path]:
    """Draw the figures into ``folder`` (fast: the loci only). Empty without matplotlib."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        log.warning("matplotlib is not installed: no figures (pip install '.[plot]')")
        return {}
    from . import plots

    figs: dict[str, Path] = {}
    base = s.panel()
    fa = s.flutter(base)
    figs["loci"] = plots.plot_loci(
        fa, folder / "fig_loci.png", title="[0/90]4 SSSS square plate, 20 °C (paper Fig 4)"
    )
    if fast:
        return figs
    figs["modes"] = plots.plot_mode_shapes(
        s.model(base), fa, folder / "fig_modes.png", title="Mode shapes at flutter (paper Fig 6)"
    )
    lam_ar = [s.flutter(s.panel(width_m=base.plate.length_m / r)).flutter.lambda_cr for r in ASPECT]
    p4 = PAPER["table4"]
    figs["aspect"] = plots.plot_aspect_ratio(
        ASPECT,
        lam_ar,
        folder / "fig_aspect_ratio.png",
        paper=(list(p4), [v[0] for v in p4.values()]),
    )
    lam_u, _ = uniform_sweep(s, TEMPS)
    pairs = list(PAPER["table8"])
    means = [0.5 * (a + b) for a, b in pairs]
    lam_lin = [s.flutter(base, LinearField(*p)).flutter.lambda_cr for p in pairs]
    p7 = PAPER["table7"]
    figs["temperature"] = plots.plot_temperature(
        [
            ("ours, uniform", TEMPS, lam_u, "-"),
            ("ours, linear T_L/T_T (at mean)", means, lam_lin, "o"),
            ("paper Table 7, uniform", list(p7), [v[0] for v in p7.values()], "ks"),
            (
                "paper Table 8, linear (at labelled mean)",
                means,
                [PAPER["table8"][p][0] for p in pairs],
                "rs",
            ),
        ],
        folder / "fig_temperature.png",
    )
    if s.map_curves:
        figs["stability_map"] = plots.plot_stability_map(
            s.map_curves,
            folder / "fig_stability_map.png",
            title="[0/90]4 SSSS, immovable in-plane edges: flutter-buckling map",
        )
    ref = s.flutter(s.panel(mesh=CONV_REF))
    conv = [s.flutter(s.panel(mesh=n)) for n in CONV_MESH]
    figs["convergence"] = plots.plot_convergence(
        CONV_MESH,
        [
            ("λcr", [pct(c.flutter.lambda_cr, ref.flutter.lambda_cr) / 100 for c in conv]),
            ("κcr", [pct(c.flutter.kappa_cr, ref.flutter.kappa_cr) / 100 for c in conv]),
            ("κ1", [pct(c.kappa[0], ref.kappa[0]) / 100 for c in conv]),
        ],
        folder / "fig_convergence.png",
        reference=f"[0/90]4 SSSS, 20 °C; reference {CONV_REF}x{CONV_REF}: "
        f"λcr = {ref.flutter.lambda_cr:.3f}",
    )
    return figs


# ------------------------------------------------------------------------------- main
def reproduce_main(out: str, fast: bool = False, config: str | Path | None = None) -> int:
    """Write ``<out>/validation.md`` and ``<out>/validation/`` (tables, figures); 0 on success."""
    from .validation_notes import validation_markdown

    t0 = time.perf_counter()
    base = load_config(config or _DEFAULT_CONFIG).panel
    s = Study(base, mesh=8 if fast else 10, online=not fast)
    root = Path(out)
    folder = root / "validation"
    folder.mkdir(parents=True, exist_ok=True)
    tables = run_tables(s, fast)
    for t in tables.values():
        t.write(folder)
    figs = make_figures(s, folder, fast)
    md = validation_markdown(s, tables, figs, fast)
    (root / "validation.md").write_text(md)
    agree = [
        abs(v)
        for key, cols, idx in (
            ("table3", ("diff λ %", "diff κ %"), slice(1, None)),
            ("table7", ("diff λ %", "diff κ %"), slice(None)),
        )
        for c in cols
        for v in tables[key].column(c)[idx]
    ]
    print(
        f"reproduce: {len(tables)} tables, {len(figs)} figures -> {root / 'validation.md'} "
        f"(Tables 3 [6-12 layers] and 7 within {max(agree):.2f}% of the paper; "
        f"{time.perf_counter() - t0:.0f} s)"
    )
    return 0
