"""Console entry points that stop cleanly on SIGINT/SIGTERM from their first line.

Importing the node (numpy, scipy, rclpy) takes 0.5-1 s. Without these entry points a
``SIGINT`` or ``SIGTERM`` in that window ends the process by the signal (exit code -2 or
-15, and a ``KeyboardInterrupt`` traceback for SIGINT). Here both signals are turned into
``KeyboardInterrupt`` *before* the heavy imports, and the node's ``main`` treats it as a
stop request: exit code 0. Once ``rclpy.init`` has run, rclpy's own handlers shut the
context down (and chain to this one), so the behaviour is the same at every moment of the
node's life. What is left unguarded is the interpreter's own start-up (about 50 ms on
the development machine) before this module runs.

This module imports nothing but :mod:`signal` and :mod:`sys` at import time.
"""

from __future__ import annotations

import signal
import sys

__all__ = ["cli_main", "install_stop_handlers", "node_main"]

#: Commands of ``flutter-monitor`` for which a stop request is a normal end (exit 0).
_LONG_RUNNING = ("node", "run")


def install_stop_handlers() -> None:
    """Make SIGINT and SIGTERM raise :class:`KeyboardInterrupt` in the main thread."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.default_int_handler)


def node_main() -> int:
    """``flutter_monitor_node``: :func:`flutter_monitor.node.main`, signal-safe from the start."""
    install_stop_handlers()
    try:
        from .node import main
    except KeyboardInterrupt:  # stopped while importing: nothing to clean up
        return 0
    return main()


def cli_main() -> int:
    """``flutter-monitor``: :func:`flutter_monitor.cli.main`, signal-safe from the start.

    A stop request ends ``node`` and ``run`` with code 0 and any other command with 130
    (the shell's code for an interrupted command).
    """
    install_stop_handlers()
    command = sys.argv[1] if len(sys.argv) > 1 else ""
    try:
        from .cli import main

        return main()
    except KeyboardInterrupt:
        if command in _LONG_RUNNING:
            return 0
        sys.stderr.write("flutter-monitor: interrupted\n")
        return 130
