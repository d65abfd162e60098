"""Shim for colcon's ament_python build; all other metadata lives in pyproject.toml."""

import xml.etree.ElementTree as ET
from glob import glob
from pathlib import Path

from setuptools import setup

PACKAGE = "flutter_monitor"
HERE = Path(__file__).resolve().parent


def package_xml_version() -> str:
    """Return the version in package.xml: the one place that holds the version."""
    version = ET.parse(HERE / "package.xml").getroot().findtext("version")
    if not version:
        raise RuntimeError("package.xml has no <version>")
    return version.strip()


setup(
    # Kept here, not in pyproject.toml: see the comment on `dynamic` there.
    python_requires=">=3.10",
    version=package_xml_version(),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", sorted(glob("config/*.yaml"))),
    ],
)
