"""The map of a box certificate of the sampled loop (``certify --plot``, the report's figure)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from analysis.errors import OutputError
from analysis.figures import box_map, sampled_box_figure


def _doc() -> dict:
    cells = [{"stiffness": ["10000/1", "20000/1"], "damping": ["0/1", "50/1"], "status": "certified", "rate": 3.5},
             {"stiffness": ["20000/1", "40000/1"], "damping": ["0/1", "50/1"], "status": "certified", "rate": 7.0},
             {"stiffness": ["10000/1", "40000/1"], "damping": ["50/1", "100/1"], "status": "not certified",
              "reason": "diverges in simulation at K_e = 2e4 N/m, B_e = 75 N s/m"}]
    return {"cells": cells, "environment_box": {"stiffness": [1e4, 4e4], "damping": [0.0, 100.0]},
            "sample_rate": 1000.0, "robot_mass": 20.0, "rate": 3.5, "covered_fraction": 0.5}


def test_the_map_is_written_in_the_format_of_its_extension(tmp_path: Path) -> None:
    for ext, magic in ((".png", b"\x89PNG"), (".svg", b"<?xml"), (".pdf", b"%PDF")):
        path = box_map(_doc(), tmp_path / f"map{ext}")
        assert path.read_bytes().startswith(magic)
    with pytest.raises(OutputError):
        box_map(_doc(), tmp_path / "map.txt")


def test_the_report_figure_has_the_cells_as_csv(tmp_path: Path) -> None:
    fig = sampled_box_figure(tmp_path, _doc())
    rows = list(csv.DictReader(fig.csv.open()))
    assert [r["certified_norm"] for r in rows] == ["1", "1", "0"]
    assert float(rows[1]["rate_per_s"]) == 7.0 and float(rows[2]["stiffness_hi_N_per_m"]) == 4e4
    assert "3 cells" in fig.caption and fig.png.exists()
