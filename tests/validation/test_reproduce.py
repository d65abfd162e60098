"""``flutter-monitor reproduce --fast``: files, and agreement with the paper's Tables 3 and 7.

The paper's values (Kazancı and Mecitoğlu 2016, CITATION.cff; Tables 3 and 7) are written
out here, not taken from :data:`flutter_monitor.validation.reproduce.PAPER`, so a typo there cannot
hide a regression. The fast subset uses an 8 x 8 mesh, so the tolerance is 3 % for Table 3
at 6, 8 and 12 layers and for all of Table 7 (docs/validation.md: within 0.88 % and
1.05 % on the paper's 10 x 10 mesh).
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from flutter_monitor.cli import main

TOL_PCT = 3.0

TABLE3 = {6: (343.75, 1232.39), 8: (343.75, 1234.02), 12: (344.53, 1235.92)}
TABLE7 = {
    20: (343.75, 1234.02),
    100: (317.18, 1134.28),
    180: (289.84, 1031.26),
    300: (248.49, 881.04),
}


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(d), "--fast"]) == 0
    return d


def _rows(out: Path, key: str) -> dict[str, dict[str, float]]:
    with open(out / "validation" / f"{key}.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        first = reader.fieldnames[0]
        return {r[first]: {k: float(v) for k, v in r.items() if k != first} for r in reader}


@pytest.mark.parametrize(
    "name",
    [
        "validation.md",
        "validation/table3.md",
        "validation/table3.csv",
        "validation/table7.md",
        "validation/table7.csv",
    ],
)
def test_files_written(out: Path, name: str) -> None:
    p = out / name
    assert p.is_file() and p.stat().st_size > 100


def test_loci_figure(out: Path) -> None:
    pytest.importorskip("matplotlib")
    p = out / "validation" / "fig_loci.png"
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert p.stat().st_size < 150_000


def test_page_embeds_tables(out: Path) -> None:
    md = (out / "validation.md").read_text()
    assert "**Table 3: layers" in md and "**Table 7: flutter at uniform T" in md
    assert "(validation/table3.csv)" in md


@pytest.mark.parametrize("layers", sorted(TABLE3), ids=lambda n: f"{n}-layers")
@pytest.mark.parametrize("qty", [0, 1], ids=["lambda_cr", "kappa_cr"])
def test_table3_agrees(out: Path, layers: int, qty: int) -> None:
    row = _rows(out, "table3")[str(layers)]
    ours = row["ours λcr" if qty == 0 else "ours κcr"]
    paper = TABLE3[layers][qty]
    assert row["paper λcr" if qty == 0 else "paper κcr"] == pytest.approx(paper)
    assert abs(100 * (ours - paper) / paper) < TOL_PCT


@pytest.mark.parametrize("t_c", sorted(TABLE7), ids=lambda t: f"{t}C")
@pytest.mark.parametrize("qty", [0, 1], ids=["lambda_cr", "kappa_cr"])
def test_table7_agrees(out: Path, t_c: int, qty: int) -> None:
    row = _rows(out, "table7")[str(t_c)]
    ours = row["ours λcr" if qty == 0 else "ours κcr"]
    paper = TABLE7[t_c][qty]
    assert abs(100 * (ours - paper) / paper) < TOL_PCT


def test_table7_falls_with_temperature(out: Path) -> None:
    rows = _rows(out, "table7")
    lam = [rows[str(t)]["ours λcr"] for t in sorted(TABLE7)]
    assert lam == sorted(lam, reverse=True)


def test_four_layers_is_a_documented_difference(out: Path) -> None:
    """The paper's 368.75 is not reproduced: ours stays below the uncoupled limit (~348)."""
    row = _rows(out, "table3")["4"]
    assert 330.0 < row["ours λcr"] < 348.5
    assert row["ours λcr"] < _rows(out, "table3")["6"]["ours λcr"]
    assert row["diff λ %"] < -TOL_PCT
