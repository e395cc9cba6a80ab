"""The report's simulation verdicts are functions of the measured values it prints: feed altered
measurements to the deciding function and the verdict moves."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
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


# --- Figs. 5, 6, 16: both halves of each claim, from the values printed -----------------------------------


def test_fig05_verdict_needs_both_peaks_and_settling() -> None:
    assert R.fig05_verdict([1969.0, 1680.0, 1296.0], [0.5, 0.2, 0.05]) == "confirmed"
    assert R.fig05_verdict([1969.0, 1680.0, 1296.0], [0.5, 0.6, 0.05]) == "contradicted"  # slower at 5 kg
    assert R.fig05_verdict([1969.0, 1680.0, 1296.0], [0.5, 0.2, None]) == "contradicted"  # never settles
    assert R.fig05_verdict([1969.0, 1990.0, 1296.0], [0.5, 0.2, 0.05]) == "contradicted"


def test_fig06_verdict_reads_peaks_rates_and_settling() -> None:
    def iv(*rates: float) -> list[tuple[float, float]]:  # tight enclosures of the given rates
        return [(r * (1 - 1e-15), r * (1 + 1e-15)) for r in rates]

    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, 0.5], iv(16.0, 9.8, 1.0)) == "confirmed"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.5, 0.3, 0.2], iv(1.0, 9.8, 16.0)) == "contradicted"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.5, 0.3, 0.2], iv(16.0, 9.8, 1.0)) == "contradicted"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, 0.5], iv(1.0, 9.8, 16.0)) == "contradicted"
    assert R.fig06_verdict([1969.0, 2000.0, 1437.0], [0.2, 0.3, 0.5], iv(16.0, 9.8, 1.0)) == "contradicted"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, None], iv(16.0, 9.8, 1.0)) == "confirmed"
    # the rate's trend decided by the enclosures, not by their floats: overlapping enclosures of a falling
    # pair of floats leave it undecided (so do two enclosures of one rate); a rate provably rising contradicts
    overlapping = [(15.0, 17.0), (9.0, 15.5), (0.9, 1.1)]
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, 0.5], overlapping) == "not_checkable"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, 0.5], iv(16.0, 16.0, 1.0)) == "not_checkable"
    assert R.fig06_verdict([1969.0, 1688.0, 1437.0], [0.2, 0.3, 0.5], [(15.0, 17.0), (17.0, 18.0), (0.9, 1.1)]) \
        == "contradicted"

def test_fig16_verdict_checks_the_velocity_and_refuses_a_non_monotone_time() -> None:
    assert R.fig16_verdict([0.1, 0.07, 0.04, 0.03], [4.0, 3.0, 2.0, 1.0]) == "confirmed"
    assert R.fig16_verdict([0.1, 0.07, 0.04, 0.03], [1.0, 2.0, 3.0, 4.0]) == "contradicted"  # the paper's case
    assert R.fig16_verdict([0.03, 0.04, 0.07, 0.1], [4.0, 3.0, 2.0, 1.0]) == "contradicted"  # velocity grows
    assert R.fig16_verdict([0.1, 0.07, 0.04, 0.03], [2.0, 1.0, 3.0, 0.5]) == "contradicted"  # not monotone


def test_trend_words() -> None:
    assert [R.trend(v) for v in ([3, 2, 1], [1, 2, None], [1, 3, 2])] == ["falls", "grows", "is not monotone"]


def _peak(t: float) -> SimpleNamespace:
    return SimpleNamespace(t=t, force=1000.0 + t)


def _switch(t: float, kind: EventKind = EventKind.SWITCH) -> SimpleNamespace:
    return SimpleNamespace(t=t, kind=kind, mode_after=SimpleNamespace(feedforward=t))


def test_the_third_peak_is_read_from_the_peaks_not_an_event_index() -> None:
    """Switches at the peaks and at the minima, a contact event among them: the third peak's switch is the
    first switch after it, whatever its index."""
    traj = SimpleNamespace(peaks=[_peak(1.0), _peak(3.0), _peak(5.0), _peak(7.0)],
                           events=[_switch(0.5, EventKind.CONTACT), _switch(1.01), _switch(2.0), _switch(3.01),
                                   _switch(4.0), _switch(5.01), _switch(6.0)])
    assert R.switch_after_peak(traj, 3).t == 5.01
    assert R.switch_after_peak(traj, 1).t == 1.01
    assert R.switch_after_peak(SimpleNamespace(peaks=[_peak(1.0)], events=traj.events), 3) is None
    no_switch = SimpleNamespace(peaks=traj.peaks, events=[_switch(1.01), _switch(3.01), _switch(7.5)])
    assert R.switch_after_peak(no_switch, 3) is None  # the switch after the 4th peak is not the 3rd's


# --- the report's own rows: the verdict is recomputed from the numbers it prints, and follows them ----------


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", text)]


def _force_claims(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, order: Callable[[list], list]) -> dict:
    """The claims of the force studies, with the cases of each figure in ``order`` (no figure drawn)."""
    from analysis import figures as F
    from analysis.studies import paper_case
    from hybrid import simulate

    def cases(out: Path, name: str) -> tuple[str, dict]:
        labels = [(label, law) for label, law, _ in F.PAPER_FORCE_CASES[name][1]]
        trajs = [simulate(paper_case(law, duration=0.5)) for _, law in labels]
        if name in ("fig05", "fig06"):
            trajs = order(trajs)
        return name, {label: traj for (label, _), traj in zip(labels, trajs, strict=True)}

    monkeypatch.setattr(F, "force_cases", cases)
    rep = R.Report(tmp_path)
    R._force_studies(rep)
    return {c.where: c for c in rep.claims}


@pytest.mark.parametrize("order", ["as in the paper", "reversed"])
def test_fig05_fig06_report_verdicts_follow_the_printed_peaks_and_settling(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path, order: str) -> None:
    claims = _force_claims(monkeypatch, tmp_path, (lambda t: t) if order == "as in the paper" else
                           (lambda t: t[::-1]))
    fig5 = claims["Fig. 5"]
    peaks, settling = fig5.measured.split("5% settling")
    p5 = _numbers(peaks)[:3]
    s5 = _numbers(settling)
    assert fig5.verdict == ("confirmed" if p5[0] > p5[1] > p5[2] and s5[0] > s5[1] > s5[2] else "contradicted")
    fig6 = claims["Fig. 6"]
    head, rates, settle, _ = re.split(r"decay rate|settling time|half period", fig6.measured)
    p6, r6, s6 = _numbers(head)[:3], _numbers(rates)[:3], _numbers(settle)[1:4]  # settle starts with "5%"
    slower = r6[0] > r6[1] > r6[2] and s6[0] < s6[1] < s6[2]
    assert fig6.verdict == ("confirmed" if p6[0] > p6[1] > p6[2] and slower else "contradicted")
    if order == "reversed":  # the peaks now grow: neither claim may stand
        assert fig5.verdict == fig6.verdict == "contradicted"
    else:
        assert fig5.verdict == "confirmed"  # the paper's Fig. 5 cases: lower peaks, faster settling


def _fig16_claim(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, order: Callable[[list], list]) -> R.Claim:
    from analysis import figures as F
    from analysis import studies
    from analysis.studies import rebound_study

    # the 50-digit closed form (20 s of sympy) only sets the run's length and the table's comparison column;
    # the verdict reads the simulated velocities and times
    monkeypatch.setattr(studies, "_closed_form", lambda kind, m1, ff1, m2, ff2, v0, B: (0.0, 0.1, 1.0, 1.0))

    def study(kind: str, values: tuple) -> list:
        rows = rebound_study(kind, values)
        return order(rows) if kind == "ff_min" else rows

    monkeypatch.setattr(R, "rebound_study", study)
    monkeypatch.setattr(F, "rebound_figure", lambda *args, **kw: None)
    rep = R.Report(tmp_path)
    R._rebound_studies(rep)
    return next(c for c in rep.claims if c.where == "Fig. 16")


@pytest.mark.parametrize("order", ["as in the paper", "reversed"])
def test_fig16_report_verdict_follows_the_printed_velocities_and_times(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path, order: str) -> None:
    """Reversed, the time falls with ff_min but the velocity grows: a check of the time alone would confirm."""
    claim = _fig16_claim(monkeypatch, tmp_path, (lambda r: r) if order == "as in the paper" else (lambda r: r[::-1]))
    velocity, time = claim.measured.split(" m/s, time ")
    v, t = _numbers(velocity), _numbers(time)[:4]
    assert claim.verdict == ("confirmed" if v == sorted(v, reverse=True) and len(set(v)) == 4
                             and t == sorted(t, reverse=True) and len(set(t)) == 4 else "contradicted")
    assert claim.verdict == "contradicted"  # as the paper's values: the time grows; reversed: the velocity grows
    assert ("the time grows" if order == "as in the paper" else "the velocity grows") in claim.measured


def test_fig09_verdict_reads_the_peak_counts_and_the_sliding_time() -> None:
    assert R.fig09_verdict(3, 157.1, 1, True) == "confirmed"
    assert R.fig09_verdict(3, 200.0, 1, True) == "contradicted"  # not "about 150 ms"
    assert R.fig09_verdict(2, 157.1, 1, True) == "contradicted"
    assert R.fig09_verdict(3, None, 1, True) == "contradicted"  # no sliding at 1200 N
    assert R.fig09_verdict(3, 157.1, 1, False) == "contradicted"
    assert R.fig09_verdict(3, 157.1, 2, True) == "contradicted"


def test_fig09_row_prints_what_decides_it(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """The row's peak counts and sliding time give its verdict; 5 pi / omega_d is computed from the contact
    (here in plain floats from the scenario of the run)."""
    claims = _force_claims(monkeypatch, tmp_path, lambda t: t)
    row = claims["Fig. 9, (63)"]
    first, second = row.measured.split("; 2000 N: ")
    sliding_ms, peaks_1200 = (float(x) for x in re.search(r"from (\d+\.\d+) ms at .* after (\d+) peaks",
                                                              first).groups())
    peaks_2000 = int(re.search(r"after (\d+) peak", second).group(1))
    assert row.verdict == R.fig09_verdict(int(peaks_1200), sliding_ms, peaks_2000, "sliding from" in second)
    omega = (1.0e5 / 10.0 - (20.0 / 20.0) ** 2) ** 0.5  # K_e / M_d - ((B_d + B_e) / 2 M_d)^2 of the paper's set
    assert f"5 pi / omega_d = {5 * 3.141592653589793 / omega * 1e3:.2f} ms" in first
