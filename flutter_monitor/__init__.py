"""flutter_monitor: supersonic flutter margin of a laminated composite panel.

The numerical core (no ROS) implements the source paper's model: CLPT
laminate (Eq 6-11), temperature-dependent plies (Eq 12-13), piston theory
(Eq 17-19) and the aeroelastic eigenproblem (Eq 25-32), discretised with
conforming Bogner-Fox-Schmit plate elements.

Public API::

    from flutter_monitor import FlutterMonitor, FlightCondition
    mon = FlutterMonitor.from_yaml("config/flutter_monitor.yaml")
    rep = mon.update(FlightCondition(mach=3.0, dynamic_pressure_pa=40e3,
                                     t_leading_c=180.0, t_trailing_c=90.0))
"""

from .analysis import FlutterAnalysis, flutter_analysis, natural_modes
from .config import ConfigError, MonitorConfig, PanelConfig, load_config
from .flutter import FlutterResult
from .model import PanelModel
from .monitor import FlightCondition, FlutterMonitor, MonitorReport, Status
from .thermal import ColumnField, LinearField, UniformField

__all__ = [
    "ColumnField",
    "ConfigError",
    "FlightCondition",
    "FlutterAnalysis",
    "FlutterMonitor",
    "FlutterResult",
    "LinearField",
    "MonitorConfig",
    "MonitorReport",
    "PanelConfig",
    "PanelModel",
    "Status",
    "UniformField",
    "flutter_analysis",
    "load_config",
    "natural_modes",
]

__version__ = "0.1.0"
