"""Console entry points: what counts as a stop request (``flutter_monitor.entry``)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from flutter_monitor.entry import is_stop_request


def _raised(make):
    try:
        make()
    except BaseException as exc:  # noqa: BLE001 - the test inspects what was raised
        return exc
    raise AssertionError("nothing raised")


def _import_error_from_interrupt():
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as e:
        raise ImportError("initialization failed") from e


def _import_error_during_interrupt():
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt:
        raise ImportError("initialization failed")  # noqa: B904 - implicit context on purpose


def _value_error():
    raise ValueError("bad")


def _plain_interrupt():
    raise KeyboardInterrupt


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (_plain_interrupt, True),
        (_import_error_from_interrupt, True),
        (_import_error_during_interrupt, True),
        (_value_error, False),
    ],
    ids=["interrupt", "c-extension-init-cause", "c-extension-init-context", "other-error"],
)
def test_is_stop_request(make, expected) -> None:
    assert is_stop_request(_raised(make)) is expected


def test_entry_module_imports_nothing_heavy() -> None:
    """The handlers must be in place before numpy, scipy and rclpy load."""
    code = (
        "import sys, flutter_monitor.entry; "
        "print(sorted(m for m in ('numpy', 'scipy', 'rclpy', 'yaml') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
