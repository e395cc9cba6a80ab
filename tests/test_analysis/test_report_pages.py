"""The report as a reader sees it (P10 section 4): nothing shortened, headings on one line, the paper's
order of figures, a unit after every value in a legend, one naming convention for every CSV column,
heatmaps that say what their grey cells are, and a navigation bar in report.html."""

from __future__ import annotations

import csv
import html
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from conftest import Reproduced, legend_texts

from analysis.cli import main
from analysis.columns import check_columns
from analysis.figures import Figure
from analysis.report import Claim, Report, render_html, render_markdown

ROOT = Path(__file__).resolve().parents[2]
FF = ROOT / "examples" / "fig09b_ffmax1200.toml"
MASS = ROOT / "examples" / "paper_mass.toml"

# -- 1. never shortened ---------------------------------------------------------------------------------
LONG = ("The first sentence says what the claim is about, in plain words. " + " ".join(
    f"Then clause number {i} adds a detail about the velocity on the horizontal axis." for i in range(8))
    + " The last words are these: the sentence holds only if the velocity is on the horizontal axis.")


def test_a_600_character_claim_is_in_full_in_both_pages(tmp_path: Path) -> None:
    assert len(LONG) > 600
    measured = LONG.replace("claim", "measurement")
    rep = Report(tmp_path, claims=[Claim("[long] (algebra)", "(1)", LONG, measured, "refined")],
                 tables={"A table": (["eq.", "note"], [["1", LONG]])})
    md, page = render_markdown(rep), render_html(rep)
    for text in (LONG, measured):
        assert text in md
        assert html.escape(text) in page
    row = next(line for line in md.splitlines() if line.startswith("| [long]"))
    assert LONG in row and measured in row  # one table row: the cell is whole
    # folded, not cut: the first sentence is the summary, the full text follows it
    summary = "The first sentence says what the claim is about, in plain words."
    assert f"<details><summary>{summary}</summary>{LONG}</details>" in md
    assert f"<details><summary><span>{summary}</span></summary>{html.escape(LONG)}</details>" in page
    assert "…" not in md + page


def test_every_statement_and_note_of_the_derivations_is_in_full(report_dir: Path) -> None:
    """The report used to cut them at 240 / 300 / 160 characters, mid-word ("on the horizonta")."""
    md = (report_dir / "report.md").read_text(encoding="utf-8")
    page = (report_dir / "report.html").read_text(encoding="utf-8")
    doc = json.loads((report_dir / "derivations" / "errata.json").read_text(encoding="utf-8"))
    texts = [c["statement"] for c in doc["claims"]] + [c["note"] for c in doc["claims"] if c.get("note")]
    texts += [e["note"] for e in doc["equations"] if e.get("category") in ("mathematical", "notation")]
    assert max(len(t) for t in texts) > 300
    for text in texts:
        one_line = " ".join(text.split())
        assert one_line.replace("|", "\\|") in md, one_line[:80]
        assert html.escape(one_line) in page, one_line[:80]


# -- 2. headings on one line ------------------------------------------------------------------------------
def test_no_heading_runs_on_to_the_next_line(report_dir: Path) -> None:
    lines = (report_dir / "report.md").read_text(encoding="utf-8").splitlines()
    headings = [i for i, line in enumerate(lines) if line.startswith("#")]
    assert len(headings) > 20
    for i in headings:
        assert i + 1 == len(lines) or lines[i + 1] == "", f"heading continued: {lines[i]!r} / {lines[i + 1]!r}"
    fig4 = next(lines[i] for i in headings if lines[i].startswith("### Fig. 4"))
    assert fig4.endswith("start (0, 0.1)")  # the whole caption, on the heading's line


def test_a_caption_with_a_newline_gives_one_heading_line(tmp_path: Path) -> None:
    fig = Figure("fig04", tmp_path / "fig04.png", tmp_path / "fig04.csv", "Fig. 4: the first line,\nthe second")
    rep = Report(tmp_path, figures=[fig], tables={"A title\nin two lines": (["a"], [["1"]])})
    md = render_markdown(rep)
    assert "### Fig. 4: the first line, the second\n\n" in md and "## A title in two lines\n\n" in md


# -- 3. the paper's order ------------------------------------------------------------------------------------
PAPER_ORDER = [2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 12, 13, 14, 15, 16, 17]


def test_figures_are_in_the_papers_order_then_ours(report_dir: Path) -> None:
    md = (report_dir / "report.md").read_text(encoding="utf-8")
    figures = md.split("\n## Figures\n", 1)[1].split("\n## ", 1)[0]
    captions = re.findall(r"^### (.*)$", figures, flags=re.M)
    numbers = [int(m.group(1)) for c in captions if (m := re.match(r"Fig\. (\d+)", c))]
    assert numbers == PAPER_ORDER
    ours = captions[len(numbers):]
    assert ours and not any(c.startswith("Fig. ") for c in ours)  # ours come after all of the paper's
    md_images = re.findall(r"^!\[[^\]]*\]\(([^)]+)\.png\)$", figures, flags=re.M)
    page = (report_dir / "report.html").read_text(encoding="utf-8")
    html_images = re.findall(r"\(data: ([^)]+)\.csv\)</figcaption>", page)
    assert md_images == html_images and md_images[:3] == ["fig02_ellipses", "fig03_ellipses",
                                                          "fig04_quadrant_switching"]


# -- 4. units in the legends -----------------------------------------------------------------------------------
UNIT = r"(?:kg|N|N/m|N s/m|m/s|m|mm|ms|s|1/s|Hz|MHz|kHz|\(normalised\))"
VALUE = re.compile(r"=\s*([-+]?\d[\d.]*(?:e[-+]?\d+)?)")


def values_without_unit(text: str) -> list[str]:
    """The ``= number`` of ``text`` that no unit follows."""
    return [m.group(0) for m in VALUE.finditer(text)
            if not re.match(rf"\s+{UNIT}(?=$|[\s:,;)])", text[m.end():])]


def test_the_unit_check_can_fail() -> None:
    assert values_without_unit("a) m_min = 10") == ["= 10"]
    assert values_without_unit("E = 0.5, alpha = 2.5 1/s") == ["= 0.5"]
    assert values_without_unit("m_min = 10 kg, ff_max = 1000 N, K_e = 1e+05 N/m, E = 1 (normalised)") == []


def test_every_value_in_a_legend_of_the_report_has_a_unit(reproduced: Reproduced) -> None:
    legends = reproduced.legends
    assert len(legends) == 18, sorted(legends)  # every figure of the report has a legend, all were read
    assert "a) m_min = 10 kg" in legends["Fig. 5: force when switching m_min (m_max = 10 kg)"]
    assert "b) ff_max = 1200 N" in legends["Fig. 9: force when switching ff_max (ff_min = 1000 N)"]
    bad = {title: values_without_unit(t) for title, texts in legends.items() for t in texts if values_without_unit(t)}
    assert not bad


def test_the_trajectory_plot_legends(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import matplotlib.pyplot as plt

    from analysis.plotting import plot_trajectory
    from hybrid import load_scenario, simulate
    from hybrid.scenario import Scenario

    seen: dict[str, list[str]] = {}
    real = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: (seen.update(legend_texts(fig)), real(fig)))
    sc = load_scenario(FF)
    plot_trajectory(simulate(Scenario(sc.impedance, sc.environment, sc.switching, 0.2)), tmp_path / "t.png")
    assert seen and not [t for texts in seen.values() for t in texts if values_without_unit(t)]


# -- 5. CSV columns --------------------------------------------------------------------------------------------
CSV_COLUMN = re.compile(r"^[a-z][a-z0-9]*(?:_(?:[a-z0-9]+|N|Hz))*$")
"""snake_case, the unit as suffix (SI symbols in their own case): time_s, force_N, velocity_m_per_s."""


def header(path: Path) -> list[str]:
    with path.open(newline="", encoding="utf-8") as fh:
        return next(csv.reader(fh))


def test_every_csv_column_follows_one_convention(report_dir: Path, tmp_path: Path) -> None:
    assert main(["sweep", str(FF), "--vary", "switching.feedforward.max=1000:2000:3", "--vary",
                 "switching.feedforward.min=800:1200:2", "--out", str(tmp_path / "ff"), "--quiet"]) == 0
    assert main(["sweep", str(MASS), "--vary", "switching.mass.max=20:30:2", "--vary", "environment.damping=5:20:2",
                 "--metric", "certified_rate", "--metric", "settling_time", "--sectors", "8",
                 "--out", str(tmp_path / "mass"), "--quiet"]) == 0
    files = sorted(report_dir.rglob("*.csv")) + sorted(tmp_path.rglob("*.csv"))
    assert len(files) == 18 + 2
    names = {}
    for path in files:
        names[path.name] = head = header(path)
        assert all(CSV_COLUMN.match(n) for n in head), (path.name, head)
        check_columns(head)  # and each has a unit suffix, _norm, or is a named unitless column
    assert names["fig05_force.csv"] == ["time_s", "force_m_min_10_N", "force_m_min_5_N", "force_m_min_1_N"]
    assert "velocity_m_max_20_m_per_s" in names["fig14_rebound_mmax.csv"]
    sweeps = [header(tmp_path / d / "sweep.csv") for d in ("ff", "mass")]
    assert sweeps[0] == ["switching_feedforward_max_N", "switching_feedforward_min_N", "first_peak_N",
                         "sliding_time_s", "settling_time_s", "final_force_error", "status"]
    assert sweeps[1] == ["switching_mass_max_kg", "environment_damping_N_s_per_m", "certified_rate_per_s",
                         "settling_time_s", "status", "certified_rate_note"]  # the README's column keeps its name


def test_a_name_outside_the_convention_is_refused(tmp_path: Path) -> None:
    from analysis.figures import write_csv

    for bad in ("t [s]", "Force_N", "a) m_min = 10", "first_peak", "x.y_s"):
        with pytest.raises(ValueError, match="CSV column"):
            write_csv(tmp_path / "x.csv", {bad: [1.0]})
    assert header(write_csv(tmp_path / "x.csv", {"time_s": [0.0], "force_N": [1.0]})) == ["time_s", "force_N"]


# -- 6. heatmaps and their grey cells ---------------------------------------------------------------------------
def test_a_heatmap_says_what_its_grey_cells_are(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    from analysis.sweep import NAN_GREY, Axis, sweep
    from hybrid import load_scenario

    figs: dict[str, object] = {}
    real = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: (figs.__setitem__(fig.axes[0].get_title(), fig), real(fig)))
    base = load_scenario(FF)
    # ff_max = 900 N leaves the force reference (1000 N) outside the band: invalid; small ff_min: no sliding
    res = sweep(base, [Axis("switching.feedforward.max", 900.0, 2000.0, 12),
                       Axis("switching.feedforward.min", 0.0, 1000.0, 5)], progress=False)
    res.write_heatmaps(tmp_path)
    def titled(metric: str) -> object:  # a title names the metric with its unit, then the base scenario
        return next(fig for title, fig in figs.items() if title.split(" [")[0].split(",")[0] == metric)

    legend = titled("sliding_time").axes[0].get_legend()
    text = "\n".join(t.get_text() for t in legend.get_texts())
    assert text.startswith("grey (NaN):")
    # ff_max = 900 N: the reference 1000 N is outside the band, the field at fault is named
    assert "invalid parameter set, impedance.feedforward (CSV column status): " in text and "no sliding regime" in text
    invalid = sum(s.startswith("invalid: impedance.feedforward") for s in res.status)
    assert invalid == 4 and f"impedance.feedforward (CSV column status): {invalid} cells" in text
    # ff_min = 1000 > ff_max = 900: the law's own check comes first, and the legend says so
    assert "invalid parameter set, switching.feedforward.min (CSV column status): 1 cell" in text
    patch = legend.legend_handles[0]
    assert mcolors.to_hex(patch.get_facecolor()) == mcolors.to_hex(NAN_GREY)  # the patch is the cells' grey
    assert res.nan_reasons("first_peak") == [f"invalid parameter set, impedance.feedforward (CSV column status): "
                                             f"{invalid} cells",
                                             "invalid parameter set, switching.feedforward.min (CSV column status): "
                                             "1 cell",
                                             "no force peak in the run: 11 cells"]  # ff_min = 0: rests at 0 N
    figs.clear()
    ok = sweep(base, [Axis("switching.feedforward.max", 1200.0, 2000.0, 3),
                      Axis("switching.feedforward.min", 500.0, 1000.0, 2)], metrics=("first_peak",), progress=False)
    ok.write_heatmaps(tmp_path)
    assert titled("first_peak").axes[0].get_legend() is None  # no grey cell, nothing to explain


# -- 7. navigation ---------------------------------------------------------------------------------------------------
class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.ids: list[str] = []
        self.nav: list[str] = []
        self.in_nav = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.append(a["id"])
        if tag == "nav":
            self.in_nav = True
        elif tag == "a" and self.in_nav:
            self.nav.append(a.get("href") or "")

    def handle_endtag(self, tag: str) -> None:
        if tag == "nav":
            self.in_nav = False


def test_the_html_report_has_a_navigation_bar(report_dir: Path) -> None:
    page = _Page()
    page.feed((report_dir / "report.html").read_text(encoding="utf-8"))
    assert {"#claims", "#sliding-checks", "#certificates", "#figures"} <= set(page.nav)
    assert len(page.ids) == len(set(page.ids))  # ids are unique
    for href in page.nav:
        assert href.startswith("#") and href[1:] in page.ids, href
