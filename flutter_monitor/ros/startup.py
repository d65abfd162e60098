"""The node's start-up phase lines on stderr (``FLUTTER_MONITOR_TRACE_STARTUP=1``).

With ``FLUTTER_MONITOR_TRACE_STARTUP=1`` in the environment, the node writes one line
``flutter_monitor startup: <phase>`` to stderr as it enters each phase of its start-up,
so that a test or a supervisor can act at a known moment. Imports nothing but :mod:`os`
and :mod:`sys`: :mod:`flutter_monitor.entry` loads it before the heavy imports.
"""

from __future__ import annotations

import os
import sys

__all__ = ["TRACE_STARTUP_ENV", "startup_phase"]

#: Environment variable that turns on the start-up phase lines (:func:`startup_phase`).
TRACE_STARTUP_ENV = "FLUTTER_MONITOR_TRACE_STARTUP"


def startup_phase(phase: str) -> None:
    """Announce a start-up phase on stderr when :data:`TRACE_STARTUP_ENV` is ``1``.

    Phases of the node, in order: ``stop-handlers`` (installed; the heavy imports
    follow), ``imported``, ``configured`` (the YAML file loaded and checked) and
    ``precomputing`` (the FE matrices and the certified reduced model being built).
    """
    if os.environ.get(TRACE_STARTUP_ENV) == "1":
        sys.stderr.write(f"flutter_monitor startup: {phase}\n")
        sys.stderr.flush()
