"""The source paper's reproduction: paper values, study, tables, figures and report.

``flutter-monitor reproduce --out docs`` (:func:`reproduce_main`) recomputes the paper's
Tables 1-8 and Figs 4-6 with the full-order path and writes ``docs/validation.md``.
The modules build on each other without a cycle::

    paper -> study -> tables -> figures (plots) -> report -> reproduce
"""

from __future__ import annotations

from .paper import PAPER, SB_MATERIAL, cross_ply, pct
from .report import validation_markdown
from .reproduce import reproduce_main
from .study import MapCurve, Study, stability_map
from .tables import Table, run_tables

__all__ = [
    "PAPER",
    "SB_MATERIAL",
    "MapCurve",
    "Study",
    "Table",
    "cross_ply",
    "pct",
    "reproduce_main",
    "run_tables",
    "stability_map",
    "validation_markdown",
]
