"""The batched engine against the scalar one: event by event, first peak, sliding, final state."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import EXAMPLES, paper_scenario
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybrid import (
    Environment,
    EventKind,
    EventLimitError,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    SlidingMode,
    StiffnessSwitching,
    Trajectory,
    load_scenario,
    simulate,
)
from hybrid.batch import SURFACES, BatchResult, simulate_batch

T_TOL = 1e-12  # s
REL = 1e-9


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= REL * max(abs(a), abs(b)) + 1e-12 * scale


def assert_same_run(res: BatchResult, i: int, traj: Trajectory) -> None:
    """Event by event (count, kinds, surfaces, modes, verdicts; times to 1e-12 s, states to 1e-9
    relative), then the first peak, the sliding onset and the final state."""
    ours, theirs = res.events(i), traj.events
    assert [(e.kind, e.surface) for e in ours] == [(e.kind, e.surface) for e in theirs]
    v_scale = max([abs(e.velocity) for e in theirs] + [abs(traj.scenario.initial_velocity), 1e-3])
    x_scale = max([abs(e.position) for e in theirs] + [abs(traj.final.position), 1e-3])
    f_scale = max([abs(e.force) for e in theirs] + [abs(traj.final.force), 1.0])
    for a, b in zip(ours, theirs, strict=True):
        assert a.mode_before == b.mode_before
        if isinstance(b.mode_after, SlidingMode):
            assert (a.mode_after.minus, a.mode_after.plus, a.mode_after.contact) == \
                (b.mode_after.minus, b.mode_after.plus, b.mode_after.contact)
            assert _close(a.mode_after.equivalent_feedforward, b.mode_after.equivalent_feedforward, f_scale)
        else:
            assert a.mode_after == b.mode_after
        assert (a.direction, a.predicted_sliding, a.predicted_by, a.filippov_sliding, a.action) == \
            (b.direction, b.predicted_sliding, b.predicted_by, b.filippov_sliding, b.action)
        assert abs(a.t - b.t) <= T_TOL
        assert (a.t_error_bound is None) == (b.t_error_bound is None)
        if b.t_error_bound is not None:  # simulate's a-posteriori bound, from rounding-level terms
            assert a.t_error_bound == pytest.approx(b.t_error_bound, rel=1e-6)
        assert _close(a.position, b.position, x_scale), (a, b)
        assert _close(a.velocity, b.velocity, v_scale), (a, b)
        assert _close(a.force, b.force, f_scale), (a, b)
    peak = res.first_peak(i)
    assert (peak is None) == (not traj.peaks)
    if peak is not None:
        assert abs(peak.t - traj.peaks[0].t) <= T_TOL
        assert _close(peak.force, traj.peaks[0].force, f_scale)
    sliding = res.sliding(i)
    assert (sliding is None) == (traj.sliding is None)
    if sliding is not None:
        assert abs(sliding.t - traj.sliding.t) <= T_TOL
        assert _close(sliding.position, traj.sliding.position, x_scale)
        assert _close(sliding.force, traj.sliding.force, f_scale)
    final = res.final(i)
    assert final.t == traj.final.t
    assert _close(final.position, traj.final.position, x_scale)
    assert _close(final.velocity, traj.final.velocity, v_scale)
    assert _close(final.force, traj.final.force, f_scale)


# -- random batches of the paper's families (section 3.2.1 and 3.2.4 parameter sets) ---------------
@st.composite
def paper_family(draw: st.DrawFn) -> list[Scenario]:
    """A batch of one structure: the mass law (39), the feedforward law (56) (policy "allow", often
    sliding), both, or none; linear or unilateral contact; from rest on the surface, or with a
    velocity that loses contact, or approaching in free motion."""
    laws = draw(st.sampled_from(["mass", "feedforward", "both", "none"]))
    contact = draw(st.sampled_from(["linear", "unilateral"]))
    n = draw(st.integers(1, 6))
    out = []
    for _ in range(n):
        Bd, Be = draw(st.floats(5.0, 40.0)), draw(st.floats(2.0, 40.0))
        Ke = 10.0 ** draw(st.floats(4.0, 6.0))
        ff = draw(st.floats(500.0, 2000.0))
        switching: list = []
        if laws in ("mass", "both"):
            m_min = draw(st.floats(1.0, 20.0))
            switching.append(MassSwitching(m_min, m_min * draw(st.floats(1.0, 5.0))))
        if laws in ("feedforward", "both"):
            ff_min = draw(st.floats(400.0, 1500.0))
            spread = draw(st.floats(0.0, 1000.0))
            switching.append(FeedforwardSwitching(ff_min, ff_min + spread))
            ff = ff_min + draw(st.floats(0.0, 1.0)) * spread  # the force reference lies in the band
            ff = min(max(ff, ff_min), ff_min + spread)
        start = draw(st.sampled_from(["rest", "rebound", "approach"]))
        x0, v0 = 0.0, 0.0
        if start == "rebound":  # leaves the surface at once or after the first oscillation
            v0 = draw(st.sampled_from([-1.0, 1.0])) * draw(st.floats(0.01, 1.5))
        elif start == "approach":
            x0, v0 = -draw(st.floats(1e-4, 0.01)), draw(st.floats(0.0, 0.5))
        out.append(Scenario(Impedance(draw(st.floats(2.0, 20.0)), Bd, 0.0, ff), Environment(Ke, Be, 0.0, contact),
                            tuple(switching), draw(st.floats(0.02, 0.5)), x0, v0))
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(batch=paper_family())
def test_batch_equals_simulate_event_by_event(batch: list[Scenario]) -> None:
    res = simulate_batch(batch)
    assert res.ok.all()
    for i, sc in enumerate(batch):
        assert_same_run(res, i, simulate(sc))


def test_random_batches_cover_sliding_mass_and_contact_loss() -> None:
    """The family of the property test does reach the cases it is meant to: sliding on xdot = 0,
    mass switches, separations and re-impacts (a fixed sample, checked like the property)."""
    rng = np.random.default_rng(7)
    batches = {"mass": [], "feedforward": []}
    for law in batches:
        for _ in range(40):
            m_min = rng.uniform(1, 20)
            ff_min = rng.uniform(400, 1500)
            sw = (MassSwitching(m_min, m_min * rng.uniform(1, 5)),) if law == "mass" else \
                (FeedforwardSwitching(ff_min, ff_min + rng.uniform(0, 1000)),)
            ff = rng.uniform(500, 2000)
            if law == "feedforward":  # the force reference lies in the band (law (56) sets the feedforward)
                ff = min(max(ff, sw[0].ff_min), sw[0].ff_max)
            batches[law].append(Scenario(Impedance(10.0, rng.uniform(5, 40), 0.0, ff),
                                         Environment(10 ** rng.uniform(4, 6), rng.uniform(2, 40), 0.0),
                                         sw, 0.5, 0.0, rng.choice([0.0, rng.uniform(-1.5, 1.5)])))
    seen = set()
    for law, scs in batches.items():
        res = simulate_batch(scs)
        for i, sc in enumerate(scs):
            traj = simulate(sc)
            assert_same_run(res, i, traj)
            seen |= {(law, e.kind) for e in traj.events}
    assert {("feedforward", EventKind.SLIDING_START), ("mass", EventKind.SWITCH), ("mass", EventKind.SEPARATION),
            ("mass", EventKind.CONTACT), ("feedforward", EventKind.SEPARATION)} <= seen


@pytest.mark.parametrize("name", ["paper_mass", "fig05c_mmin1", "fig06c_mmax50", "fig09b_ffmax1200",
                                  "fig09c_ffmax2000", "fig10_allow", "fig13c_ffmin600", "full_task",
                                  "full_task_switching"])
def test_examples_equal_simulate(name: str) -> None:
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    res = simulate_batch([sc])
    traj = simulate(sc)
    assert_same_run(res, 0, traj)
    assert res.segment_counts[0] == len(traj.segments)
    n = len(traj.segments)
    assert np.allclose(res.segment_t0[0, :n], [s.t0 for s in traj.segments], rtol=0, atol=T_TOL)


def test_fig10_sliding_onset_and_verdicts() -> None:
    """Fig. 10: the switch at the third peak is predicted by (63) and caught by Filippov."""
    res = simulate_batch([load_scenario(EXAMPLES / "fig10_allow.toml")])
    events = res.events(0)
    assert events[-1].kind is EventKind.SLIDING_START and events[-2].predicted_by == "(63)"
    assert events[-2].predicted_sliding is True and events[-2].filippov_sliding is True
    assert res.sliding_t[0] == pytest.approx(0.15708748725022134, abs=T_TOL)
    assert res.final_velocity[0] == 0.0 and res.final_force[0] == res.sliding_force[0]


def test_stepping_equals_stepping() -> None:
    """Without the cycle fast-forward the batch equals ``simulate(..., fast_forward=False)``."""
    scs = [load_scenario(EXAMPLES / f"{n}.toml") for n in ("paper_mass", "fig05c_mmin1", "fig06c_mmax50")]
    res = simulate_batch(scs, fast_forward=False)
    for i, sc in enumerate(scs):
        assert_same_run(res, i, simulate(sc, fast_forward=False))


def test_a_run_does_not_depend_on_its_batch() -> None:
    """Every number of a run is the same, bit for bit, alone or among others (so chunked sweeps do
    not depend on how the grid is cut)."""
    rng = np.random.default_rng(3)
    scs = [paper_scenario(MassSwitching(m, 2 * m), v0=v) for m, v in zip(rng.uniform(1, 20, 12),
                                                                         rng.choice([0.0, -1.0, 0.8], 12),
                                                                         strict=True)]
    together = simulate_batch(scs)
    for i in (0, 5, 11):
        alone = simulate_batch([scs[i]])
        n = together.counts[i]
        assert alone.counts[0] == n
        for name in ("t", "position", "velocity", "force"):
            assert np.array_equal(getattr(alone, name)[0, :n], getattr(together, name)[i, :n])
        for name in ("first_peak_t", "first_peak_force", "final_position", "final_velocity", "final_force"):
            assert getattr(alone, name)[0] == getattr(together, name)[i]


def test_force_extrema_contain_the_peaks() -> None:
    sc = load_scenario(EXAMPLES / "paper_mass.toml")
    res = simulate_batch([sc], extrema=True)
    traj = simulate(sc)
    n = res.extrema_counts[0]
    kinds, times = res.extrema_kind[0, :n], res.extrema_t[0, :n]
    assert np.all(np.diff(times) > 0) and set(np.unique(kinds)) == {-1, 1}
    assert np.allclose(times[kinds == 1], [p.t for p in traj.peaks], rtol=0, atol=T_TOL)
    assert np.allclose(res.extrema_force[0, :n][kinds == 1], [p.force for p in traj.peaks], rtol=1e-9)


def test_event_limit_is_raised_or_recorded() -> None:
    scs = [paper_scenario(MassSwitching(10.0, 20.0)), paper_scenario(MassSwitching(10.0, 20.0), duration=0.02)]
    with pytest.raises(EventLimitError, match="v=0|a=0"):
        simulate_batch(scs, max_events=5)
    res = simulate_batch(scs, max_events=5, errors="record")
    assert res.status[1] == "ok" and "more than 5 events" in res.status[0]
    assert not res.ok[0] and math.isnan(res.final_position[0]) and not math.isnan(res.final_position[1])


@pytest.mark.parametrize("scenarios,match", [
    ([paper_scenario(MassSwitching(10.0, 20.0)), paper_scenario(FeedforwardSwitching(1000.0, 1200.0))],
     r"scenarios\[1\]: expected the structure of scenarios\[0\] \(laws mass, linear contact\), got laws feedforward"),
    ([paper_scenario(StiffnessSwitching(0.0, 5.0e4))], r"scenarios\[0\]\.switching: .*stiffness law \(52\)"),
    ([paper_scenario(FeedforwardSwitching(1000.0, 1200.0, "skip"))],
     r'scenarios\[0\]\.switching\.feedforward\.sliding: expected "allow".*got "skip"'),
    ([], r"scenarios: expected at least one Scenario, got an empty sequence"),
])
def test_unsupported_batches_raise_one_line(scenarios: list, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        simulate_batch(scenarios)


def test_settings_are_checked() -> None:
    sc = [paper_scenario()]
    with pytest.raises(ValueError, match="max_events: expected an integer >= 1, got 0"):
        simulate_batch(sc, max_events=0)
    with pytest.raises(ValueError, match='errors: expected "raise" or "record", got \'ignore\''):
        simulate_batch(sc, errors="ignore")
    with pytest.raises(ValueError, match="extrema: expected True or False, got 1"):
        simulate_batch(sc, extrema=1)
    with pytest.raises(TypeError, match=r"scenarios\[0\]: expected a Scenario, got dict"):
        simulate_batch([{}])


def test_codes_name_the_surfaces() -> None:
    res = simulate_batch([paper_scenario(MassSwitching(10.0, 20.0))])
    first = res.events(0)[0]
    assert SURFACES[res.surface[0, 0]] is first.surface and res.kind[0, 0] == 0
    assert res.mode(0, int(res.mode_after[0, 0])) == first.mode_after


def test_magnitudes_beyond_double_precision_are_bad_input_as_in_simulate() -> None:
    from hybrid import ScenarioError

    big = Scenario(Impedance(10.0, 10.0, 0.0, 1.0e200), Environment(1.0e5, 10.0), (MassSwitching(10.0, 20.0),), 0.5)
    res = simulate_batch([big, paper_scenario(MassSwitching(10.0, 20.0))], errors="record")
    with pytest.raises(ScenarioError) as err:
        simulate(big)
    assert res.status == (str(err.value), "ok")
    with pytest.raises(ScenarioError, match="double precision"):
        simulate_batch([big])
