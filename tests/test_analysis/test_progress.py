"""Live progress bars (tqdm on stderr): what they print, and that ``--quiet`` / ``enabled=False``
silences them; the Monte Carlo reports its samples as it goes."""

from __future__ import annotations

import functools
import io
from dataclasses import replace
from pathlib import Path

import pytest

import analysis.sweep as sweep_module
from analysis.progress import progress_bar
from analysis.sweep import Axis, sweep
from hybrid import AccelerometerNoise, Environment, Impedance, MassSwitching, Sampling, Scenario, load_scenario
from hybrid.sampled import noise_monte_carlo

ROOT = Path(__file__).resolve().parents[2]


def test_a_bar_shows_label_count_and_unit_and_is_silent_when_disabled() -> None:
    buf = io.StringIO()
    with progress_bar(40, "sweep", unit="points", stream=buf, delay=0.0) as bar:
        bar.update(40)
    text = buf.getvalue()
    assert "sweep" in text and "40/40" in text and "points" in text
    quiet = io.StringIO()
    with progress_bar(40, "sweep", unit="points", stream=quiet, delay=0.0, enabled=False) as bar:
        bar.update(40)
    assert quiet.getvalue() == ""


@pytest.mark.parametrize("progress", [True, False])
def test_sweep_drives_the_bar_to_the_number_of_points(monkeypatch: pytest.MonkeyPatch, progress: bool) -> None:
    buf = io.StringIO()
    monkeypatch.setattr(sweep_module, "progress_bar", functools.partial(progress_bar, stream=buf, delay=0.0))
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    sweep(base, [Axis("switching.mass.max", 10.0, 50.0, 6)], metrics=("first_peak",), chunk_size=2,
          progress=progress)
    if progress:
        assert "6/6" in buf.getvalue() and "points" in buf.getvalue()
    else:
        assert buf.getvalue() == ""


def test_monte_carlo_reports_every_block_up_to_the_last_sample() -> None:
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0), (MassSwitching(10.0, 20.0),), 0.05,
                  sampling=Sampling(2.0e5, 10.0), noise=AccelerometerNoise("z", 2.0e5, 0))
    calls: list[tuple[int, int]] = []
    mc = noise_monte_carlo(sc, [0, 1], progress=lambda done, total: calls.append((done, total)))
    n = len(mc.t)
    assert len(calls) == -(-n // 4096) > 1  # one call per block of 4096 samples
    assert [c[1] for c in calls] == [n] * len(calls)
    assert [c[0] for c in calls] == sorted({c[0] for c in calls}) and calls[-1][0] == n
    assert noise_monte_carlo(replace(sc), [0, 1]).force.tolist() == mc.force.tolist()  # the callback changes nothing
