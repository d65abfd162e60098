"""Shim for colcon's ament_python build; all other metadata lives in pyproject.toml."""

from glob import glob

from setuptools import setup

PACKAGE = "flutter_monitor"

setup(
    # Kept here, not in pyproject.toml: see the comment on `dynamic` there.
    python_requires=">=3.10",
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", sorted(glob("config/*.yaml"))),
    ],
)
