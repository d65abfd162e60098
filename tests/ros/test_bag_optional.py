"""The core and the CLI work without the optional ``rosbags`` package."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

SCRIPT = """
import sys
sys.modules["rosbags"] = None  # as if not installed: any import of it fails
import flutter_monitor, flutter_monitor.cli
import flutter_monitor.ros.update_policy, flutter_monitor.ros.health
from flutter_monitor import FlutterMonitor, FlightCondition
try:
    import flutter_monitor.ros.replay  # the ROS layer, when rclpy is there
except ImportError as exc:
    assert "rosbags" not in str(exc), exc
code = flutter_monitor.cli.main(["bag", "in", "--config", "c.yaml", "--output", "out"])
print("exit", code)
"""


def test_core_and_cli_import_without_rosbags() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("exit 2")
    assert "needs the rosbags package" in proc.stderr and "Traceback" not in proc.stderr
