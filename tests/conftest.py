"""Shared fixtures: the default panel."""

from __future__ import annotations

from pathlib import Path

import pytest

from flutter_monitor.core.config import PanelConfig, load_config

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_YAML = ROOT / "config" / "flutter_monitor.yaml"


@pytest.fixture(scope="session")
def default_panel() -> PanelConfig:
    return load_config(DEFAULT_YAML).panel
