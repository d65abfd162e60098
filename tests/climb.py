"""The steady climb of the reuse tests and of ``bench/compare_commits.py`` (one definition).

``steady_climb(mon, n)``: ``n`` flight conditions inside ``mon``'s certified envelope. The
leading-edge temperature rises through 30 % of the envelope's span from 10 % above its
bottom, the trailing edge falls behind it by up to half the allowed gradient (a fraction
of a degree per update at ``n = 300`` on the default panel), Mach from 2 to 3 and ``q``
from 30 to 50 kPa.
"""

from __future__ import annotations

from flutter_monitor.core.online.report import FlightCondition

__all__ = ["steady_climb"]


def steady_climb(mon, n: int) -> list[FlightCondition]:  # noqa: ANN001
    """Return ``n`` conditions of the steady climb inside ``mon``'s envelope (module doc)."""
    env = mon.certificate.envelope
    span = env.t_max_c - env.t_min_c
    out = []
    for k in range(n):
        f = k / max(n - 1, 1)
        t_le = env.t_min_c + 0.1 * span + 0.3 * span * f
        t_te = t_le - min(0.2 * span, env.gradient_max_c) * 0.5 * f
        out.append(FlightCondition(2.0 + f, 3e4 + 2e4 * f, t_le, t_te))
    return out
