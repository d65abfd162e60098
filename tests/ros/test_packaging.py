"""colcon (ament_python) build of the package into a temporary directory."""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PKG = "flutter_monitor"


def _colcon() -> str:
    """The colcon executable next to this interpreter, else on PATH."""
    local = Path(sys.executable).with_name("colcon")
    if local.exists():
        return str(local)
    found = shutil.which("colcon")
    if found is None:
        pytest.fail("colcon not installed; install the 'colcon' extra (make test does)")
    return found


@pytest.mark.slow
def test_colcon_build_installs_ament_layout(tmp_path: Path) -> None:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    proc = subprocess.run(
        [
            _colcon(),
            "build",
            "--base-paths",
            str(REPO),
            "--build-base",
            str(tmp_path / "build"),
            "--install-base",
            str(tmp_path / "install"),
            "--event-handlers",
            "console_direct-",
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr

    prefix = tmp_path / "install" / PKG
    for exe in ("flutter_monitor_node", "flutter-monitor"):
        path = prefix / "lib" / PKG / exe
        assert path.is_file(), f"missing {path}"
        assert os.access(path, os.X_OK), f"not executable: {path}"
    assert (prefix / "share" / PKG / "package.xml").is_file()
    for name in ("flutter_monitor.yaml", "demo_panel.yaml", "flight_profile.yaml"):
        assert (prefix / "share" / PKG / "config" / name).is_file(), name
    assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / PKG).is_file()

    site = glob.glob(str(prefix / "lib" / "python3*" / "site-packages"))
    assert len(site) == 1, site
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [site[0], env.get("PYTHONPATH")]))
    helped = subprocess.run(
        [str(prefix / "lib" / PKG / "flutter-monitor"), "--help"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert helped.returncode == 0, helped.stdout + helped.stderr
