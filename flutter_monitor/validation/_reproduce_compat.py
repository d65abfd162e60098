"""The names of the pre-0.2 module ``flutter_monitor.reproduce``, from where they live now.

Only :mod:`flutter_monitor._compat` loads this module, as the deprecated path
``flutter_monitor.reproduce``: it gives that path every public name of the old module
(and of :mod:`flutter_monitor.validation`, which the path aliased in 0.2). New code
imports from :mod:`flutter_monitor.validation` or its modules :mod:`.study`,
:mod:`.tables`, :mod:`.figures` and :mod:`.reproduce`.
"""

from __future__ import annotations

from .figures import make_figures
from .paper import PAPER, SB_MATERIAL, cross_ply, pct
from .report import validation_markdown
from .reproduce import log, reproduce_main
from .study import (
    ASPECT,
    CONV_MESH,
    CONV_REF,
    MAP_ALPHA,
    MAP_BUCKLED,
    MAP_GRADIENT,
    MAP_RATIOS,
    TEMPS,
    MapCurve,
    Study,
    buckling_rise,
    map_field,
    map_panel,
    stability_map,
    uniform_sweep,
)
from .tables import (
    Table,
    map_table,
    run_tables,
    table1,
    table2,
    table3,
    table3_variants,
    table4,
    table5,
    table6,
    table6_8_order,
    table7,
    table8,
)

__all__ = [
    "ASPECT",
    "CONV_MESH",
    "CONV_REF",
    "MAP_ALPHA",
    "MAP_BUCKLED",
    "MAP_GRADIENT",
    "MAP_RATIOS",
    "PAPER",
    "SB_MATERIAL",
    "TEMPS",
    "MapCurve",
    "Study",
    "Table",
    "buckling_rise",
    "cross_ply",
    "log",
    "make_figures",
    "map_field",
    "map_panel",
    "map_table",
    "pct",
    "reproduce_main",
    "run_tables",
    "stability_map",
    "table1",
    "table2",
    "table3",
    "table3_variants",
    "table4",
    "table5",
    "table6",
    "table6_8_order",
    "table7",
    "table8",
    "uniform_sweep",
    "validation_markdown",
]
