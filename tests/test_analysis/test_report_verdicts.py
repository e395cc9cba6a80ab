"""The report's simulation verdicts are functions of the measured values it prints: feed altered
measurements to the deciding function and the verdict moves."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from analysis import report as R
from hybrid import EventKind


def test_certificate_verdict_follows_rates_and_status() -> None:
    two, one, below = (2.0, 2.0), (1.0, 1.0), (0.9, 0.9)  # enclosures (lo, hi) of the exact rates
    assert R.certificate_verdict("certified", 1.9, two, one) == "confirmed"
    assert R.certificate_verdict("certified", 1.9, two, one, "certified") == "confirmed"
    assert R.certificate_verdict("certified", 1.9, two, one, "inconclusive") == "not_checkable"
    assert R.certificate_verdict("inconclusive", None, two, one) == "not_checkable"
    assert R.certificate_verdict("certified", 0.5, two, one) == "not_checkable"  # the bound does not separate
    assert R.certificate_verdict("certified", 0.5, below, one) == "contradicted"  # exact rate below the baseline


@pytest.mark.parametrize(("crossing", "verdict"), [(None, "confirmed"), ("-+", "refined"), ("+-", "contradicted")])
def test_midpoint_verdict_follows_the_measured_sliding(crossing: str | None, verdict: str) -> None:
    assert R.midpoint_verdict(crossing) == verdict


def _event(t: float, ff_before: float) -> SimpleNamespace:
    return SimpleNamespace(t=t, kind=EventKind.SWITCH, mode_before=SimpleNamespace(feedforward=ff_before))


def test_sliding_crossing_is_read_from_the_switch_before_the_sliding() -> None:
    sliding = SimpleNamespace(t=0.2)
    minus_plus = SimpleNamespace(sliding=sliding, events=[_event(0.1, 1000.0), _event(0.2, 1080.0)])
    plus_minus = SimpleNamespace(sliding=sliding, events=[_event(0.1, 1080.0), _event(0.2, 1000.0)])
    assert R._sliding_crossing(minus_plus, 1000.0) == "-+"
    assert R._sliding_crossing(plus_minus, 1000.0) == "+-"
    assert R._sliding_crossing(SimpleNamespace(sliding=None, events=[]), 1000.0) is None


def test_mass_impact_verdict_follows_the_velocities() -> None:
    assert R.mass_impact_verdict([0.1, 0.08, 0.05], [0.1, 0.07, 0.04]) == "confirmed"
    assert R.mass_impact_verdict([0.1, 0.11, 0.05], [0.1, 0.07, 0.04]) == "contradicted"
    assert R.mass_impact_verdict([0.1, 0.08, 0.05], [0.1, 0.1, 0.04]) == "contradicted"


def test_duration_verdict_follows_the_measured_time() -> None:
    assert R.duration_verdict(1.0, 1000.0) == "contradicted"  # the paper's first phase: 1 ms, printed 1000 ms
    assert R.duration_verdict(990.0, 1000.0) == "confirmed"
    assert R.duration_verdict(1.0, 1.05) == "confirmed"


def test_fig13_verdict_follows_peaks_and_sliding_times() -> None:
    assert R.fig13_verdict([1500.0, 1400.0, 1300.0], [None, 0.3, 0.1]) == "confirmed"
    assert R.fig13_verdict([1500.0, 1400.0, 1300.0], [None, 0.1, 0.3]) == "refined"  # slides later
    assert R.fig13_verdict([1500.0, 1400.0, 1300.0], [None, None, None]) == "refined"  # never slides
    assert R.fig13_verdict([1500.0, 1600.0, 1300.0], [None, 0.3, 0.1]) == "contradicted"


def test_summary_counts_every_verdict_word() -> None:
    claims = [R.Claim("a", "", "", "", v) for v in ("confirmed", "confirmed", "editorial", "not_checkable")]
    text = R._claim_summary(claims)
    assert text == "Claims: 2 confirmed, 0 contradicted, 0 refined, 1 not checkable, 1 editorial."
