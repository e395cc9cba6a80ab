"""The noise study's verdicts (Fig. 8, "a few sampling periods") are functions of the values it prints:
feed altered measurements and the verdict, and the prose, move."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import mpmath
import numpy as np
import pytest

from analysis import noise_study as N
from analysis.report import Report
from hybrid import simulate
from hybrid.sampled import Stability


def test_noise_verdict_needs_every_part() -> None:
    assert N.noise_verdict(0.001, [0.002, 0.01, 0.08], 60.0, 700.0) == "confirmed"
    assert N.noise_verdict(0.03, [0.002, 0.01, 0.08], 60.0, 700.0) == "contradicted"  # the first peak moves
    assert N.noise_verdict(-0.03, [0.002, 0.01, 0.08], 60.0, 700.0) == "contradicted"
    assert N.noise_verdict(0.001, [0.002, 0.01, 0.005], 60.0, 700.0) == "contradicted"  # does not accumulate
    assert N.noise_verdict(0.001, [0.01, 0.01], 60.0, 700.0) == "contradicted"
    assert N.noise_verdict(0.001, [0.002], 60.0, 700.0) == "contradicted"  # one peak: nothing to accumulate
    assert N.noise_verdict(0.001, [0.002, 0.01, 0.08], 700.0, 700.0) == "contradicted"  # no better than none


def test_sampling_verdict_follows_the_stability_table() -> None:
    rates = (1.0e3, 1.0e4, 1.0e5)
    assert N.sampling_verdict(dict.fromkeys(rates, True), True) == "confirmed"
    assert N.sampling_verdict(dict.fromkeys(rates, True), False) == "refined"
    assert N.sampling_verdict({1.0e3: False, 1.0e4: True, 1.0e5: True}, True) == "contradicted"


def test_peak_deviation_is_the_share_of_the_peak_height() -> None:
    t = np.linspace(0.0, 1.0, 11)
    ideal = 1000.0 + 100.0 * np.cos(2 * np.pi * t)  # peaks at t = 0 (1100 N) and t = 1
    forces = np.array([ideal + 5.0, ideal - 15.0])  # mean |difference| 10 N at every peak
    share = N.peak_deviation(t, forces, np.array([0.0, 1.0]), np.array([1100.0, 1100.0]), 1000.0)
    assert share == pytest.approx([0.1, 0.1])  # 10 N of a 100 N height


def _rms_g(density_ug: float, band: float) -> str:
    """(49) in mpmath, N0 sqrt(1.6 B), printed as the study prints it."""
    with mpmath.workdps(30):
        return f"{float(mpmath.mpf(density_ug) * 1e-6 * mpmath.sqrt(mpmath.mpf('1.6') * band)):.4g}"


def _run(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> dict:
    monkeypatch.setattr(N.F, "noise_figure", lambda *args, **kw: None)
    rep = Report(tmp_path, live_progress=False)
    N.noise_study(rep, quick=True)
    return {c.where: c for c in rep.claims}


def _recomputed(measured: str) -> str:
    """The Fig. 8 verdict from the numbers of its own row."""
    change = float(re.search(r"\(([+-]\d+\.\d+) %, limit", measured).group(1)) / 100
    shares = re.search(r"final force: ([\d. /]+) \(", measured).group(1)
    deviation = [float(x) / 100 for x in shares.split(" / ")]
    noisy = float(re.search(r"N ideal, (\d+\.\d+) \+-", measured).group(1))
    none = float(re.search(r"the (\d+\.\d+) N without switching", measured).group(1))
    return N.noise_verdict(change, deviation, noisy, none)


def test_noise_rows_as_computed(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    claims = _run(monkeypatch, tmp_path)
    fig8 = claims["3.2.2.2, Fig. 8"]
    assert f"({_rms_g(350, 1.0e6)} g r.m.s., eq. (49))" in fig8.measured  # N0 = 350 ug/sqrt(Hz), B = 1 MHz
    assert fig8.verdict == _recomputed(fig8.measured)
    assert "(grows)" in fig8.measured and fig8.verdict == "confirmed"
    few = claims["1, 5"]
    assert few.verdict == "refined"
    assert "is stable at 1, 10 and 100 kHz (table); but a mass below" in few.measured
    assert "(unstable)" in few.measured  # Fig. 5c at 1 kHz: what makes it refined


def test_noise_rows_follow_altered_inputs(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Another noise density, runs whose difference from the ideal does not accumulate, and a paper set that
    is unstable at 1 kHz: the printed level, the Fig. 8 verdict and the sampling verdict all move."""
    real_noise, real_mc, real_stability = N.AccelerometerNoise, N.noise_monte_carlo, N.sampled_stability

    def no_accumulation(scenario: object, seeds: list, **kw: object) -> object:
        mc = real_mc(scenario, seeds, **kw)
        exact = simulate(replace(scenario, sampling=None, noise=None))
        ideal = exact.sample(mc.t)["force"]
        forces = np.array([ideal + 0.01 * (ideal - exact.final.force) for _ in mc.seeds])  # 1 % at every peak
        return replace(mc, force=forces)

    def unstable_at_1khz(scenario: object) -> list:
        modes = real_stability(scenario)
        if scenario.sampling.rate == 1.0e3 and scenario.switching[0].m_min == 10.0:  # the paper's set
            return [replace(m, status=Stability.UNSTABLE) for m in modes]
        return modes

    monkeypatch.setattr(N, "AccelerometerNoise", lambda axis, band, seed: real_noise(axis, band, seed, 280.0))
    monkeypatch.setattr(N, "noise_monte_carlo", no_accumulation)
    monkeypatch.setattr(N, "sampled_stability", unstable_at_1khz)
    claims = _run(monkeypatch, tmp_path)
    fig8 = claims["3.2.2.2, Fig. 8"]
    assert f"({_rms_g(280, 1.0e6)} g r.m.s., eq. (49))" in fig8.measured
    assert fig8.verdict == _recomputed(fig8.measured) == "contradicted"
    assert "(is not monotone)" in fig8.measured or "(falls)" in fig8.measured
    few = claims["1, 5"]
    assert few.verdict == "contradicted"
    assert "is stable at 10 and 100 kHz, not at 1 kHz (table); Fig. 5c" in few.measured
