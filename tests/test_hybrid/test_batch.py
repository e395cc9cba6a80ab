"""One kernel called two ways: a row of ``simulate_batch`` is the run of ``simulate``, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import EXAMPLES, paper_scenario
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybrid import (
    BatchResult,
    Environment,
    EventKind,
    EventLimitError,
    FeedforwardSwitching,
    HybridModelError,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    StiffnessSwitching,
    Trajectory,
    load_scenario,
    simulate,
    simulate_batch,
    simulate_grid,
    simulate_sampled,
)
from hybrid.grid import SURFACES

T_TOL = 1e-12  # s


def assert_same_run(res: BatchResult, i: int, traj: Trajectory) -> None:
    """One kernel called two ways: the row of the batch is the run of ``simulate``, bit for bit --
    events (every field, the modes and verdicts included), segments, peaks, sliding, final state,
    settling time."""
    assert res.events(i) == traj.events
    row = res[i]
    assert row.events == traj.events and row.segments == traj.segments
    assert row.to_dict() == traj.to_dict()
    peak = res.first_peak(i)
    assert (peak is None) == (not traj.peaks)
    if peak is not None:
        assert peak == traj.peaks[0]
    assert res.sliding(i) == traj.sliding
    assert res.final(i) == traj.final
    s_batch, s_run = res.settling_times(0.05)[i], traj.settling_time(0.05)
    assert s_batch == s_run or (math.isnan(s_batch) and math.isnan(s_run))


# -- random batches of the paper's families (section 3.2.1 and 3.2.4 parameter sets) ---------------
@st.composite
def paper_family(draw: st.DrawFn) -> list[Scenario]:
    """A batch of mixed structures: the mass law (39), the feedforward law (56) under every sliding
    policy (often sliding), the stiffness law (52), several, or none; linear or unilateral contact;
    from rest on the surface, or with a velocity that loses contact, or approaching in free motion."""
    n = draw(st.integers(1, 6))
    out = []
    for _ in range(n):
        laws = draw(st.sampled_from(["mass", "feedforward", "both", "none", "stiffness", "all"]))
        contact = draw(st.sampled_from(["linear", "unilateral"]))
        policy = draw(st.sampled_from(["allow", "skip", "readjust-paper", "readjust-midpoint"]))
        Bd, Be = draw(st.floats(5.0, 40.0)), draw(st.floats(2.0, 40.0))
        Ke = 10.0 ** draw(st.floats(4.0, 6.0))
        ff = draw(st.floats(500.0, 2000.0))
        switching: list = []
        if laws in ("mass", "both", "all"):
            m_min = draw(st.floats(1.0, 20.0))
            switching.append(MassSwitching(m_min, m_min * draw(st.floats(1.0, 5.0))))
        if laws in ("stiffness", "all"):
            k_min = draw(st.floats(0.0, 1e4))
            switching.append(StiffnessSwitching(k_min, k_min + draw(st.floats(0.0, 5e4))))
        if laws in ("feedforward", "both", "all"):
            ff_min = draw(st.floats(400.0, 1500.0))
            spread = draw(st.floats(0.0, 1000.0))
            switching.append(FeedforwardSwitching(ff_min, ff_min + spread, policy))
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
    res = simulate_batch(batch, errors="record")
    for i, sc in enumerate(batch):
        if res.status[i] != "ok":  # the same failure, with the same message
            with pytest.raises((EventLimitError, HybridModelError)) as err:
                simulate(sc)
            assert str(err.value) == res.status[i]
            continue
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
                                  "full_task_switching", "fig11_skip", "fig12_readjust_midpoint",
                                  "fig12_readjust_paper"])
def test_examples_equal_simulate(name: str) -> None:
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    res = simulate_batch([sc])
    traj = simulate(sc)
    assert_same_run(res, 0, traj)
    assert res.segment_counts[0] == len(traj.segments)
    n = len(traj.segments)
    assert res.segment_t0[0, :n].tolist() == [s.t0 for s in traj.segments]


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


def test_every_feature_runs_in_one_batch() -> None:
    """Mixed structures in one batch (the stiffness law, the skip and readjust policies, unilateral
    contact), each row equal to its own ``simulate``: the features the old batch engine refused."""
    scs = [paper_scenario(StiffnessSwitching(0.0, 5.0e4), v0=0.5),
           paper_scenario(FeedforwardSwitching(1000.0, 1200.0, "skip"), v0=0.5),
           paper_scenario(FeedforwardSwitching(1000.0, 1200.0, "readjust-midpoint"), v0=0.5),
           Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0, "unilateral"),
                    (MassSwitching(10.0, 20.0),), 0.3, 0.0, -1.0),
           paper_scenario(MassSwitching(10.0, 20.0))]
    res = simulate_batch(scs)
    assert res.ok.all()
    for i, sc in enumerate(scs):
        assert_same_run(res, i, simulate(sc))
    kinds = {e.kind for i in range(len(scs)) for e in res.events(i)}
    assert {EventKind.CONTACT, EventKind.SWITCH, EventKind.SLIDING_START} <= kinds


def test_event_limit_is_raised_or_recorded() -> None:
    scs = [paper_scenario(MassSwitching(10.0, 20.0)), paper_scenario(MassSwitching(10.0, 20.0), duration=0.02)]
    with pytest.raises(EventLimitError, match="v=0|a=0"):
        simulate_batch(scs, max_events=5)
    res = simulate_batch(scs, max_events=5, errors="record")
    assert res.status[1] == "ok" and "more than 5 events" in res.status[0]
    assert not res.ok[0] and math.isnan(res.final_position[0]) and not math.isnan(res.final_position[1])


def test_unsupported_input_raises_one_line() -> None:
    from hybrid import Sampling

    with pytest.raises(ValueError, match=r"scenarios: expected at least one Scenario, got an empty sequence"):
        simulate_batch([])
    sampled = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0), (MassSwitching(10.0, 20.0),),
                       0.01, sampling=Sampling(1.0e4, 10.0))
    with pytest.raises(ValueError, match=r"scenarios\[0\]: expected a scenario without simulation.sample_rate"):
        simulate_batch([sampled])


def test_settings_are_checked() -> None:
    sc = [paper_scenario()]
    with pytest.raises(ValueError, match=r"max_events: expected an integer from 1 to 2\*\*62, got 0"):
        simulate_batch(sc, max_events=0)
    with pytest.raises(ValueError, match='errors: expected "raise" or "record", got \'ignore\''):
        simulate_batch(sc, errors="ignore")
    with pytest.raises(ValueError, match="record: expected True or False, got 1"):
        simulate_batch(sc, record=1)
    with pytest.raises(ValueError, match=r"settling_band: expected a number in \(0, 1\), got 2"):
        simulate_batch(sc, settling_band=2)
    with pytest.raises(TypeError, match=r"scenarios\[0\]: expected a Scenario, got dict"):
        simulate_batch([{}])


def test_a_max_events_beyond_64_bits_is_bad_input() -> None:
    """Every engine refuses a max_events the kernels cannot count to (it was an OverflowError from numba)."""
    sc = paper_scenario()
    sampled = Scenario(sc.impedance, sc.environment, (), 0.01, sampling=Sampling(1000.0, 5.0))
    runs = (lambda n: simulate(sc, max_events=n), lambda n: simulate_batch([sc], max_events=n),
            lambda n: simulate_grid(sc, {"impedance.damping": np.array([10.0])}, max_events=n),
            lambda n: simulate_sampled(sampled, max_events=n))
    for run in runs:
        for n in (2**62 + 1, 10**30):
            with pytest.raises(ValueError, match=rf"max_events: expected an integer from 1 to 2\*\*62, got {n}"):
                run(n)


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


def test_the_magnitude_check_sees_only_the_parameters_the_run_uses() -> None:
    """Under law (39) the impedance's mass is replaced (and under law (52) its stiffness): a value of it
    at the end of double precision changes nothing, while the same value in the law is refused."""
    from hybrid import ScenarioError, StiffnessSwitching

    law = (MassSwitching(10.0, 20.0), StiffnessSwitching(0.0, 100.0))
    used = paper_scenario(*law)
    unused = Scenario(Impedance(1e-300, 10.0, 1e300, 1000.0), used.environment, law, used.duration)
    assert simulate(unused).events == simulate(used).events
    assert simulate_batch([unused]).status == ("ok",)
    with pytest.raises(ScenarioError, match="double precision"):
        simulate(Scenario(used.impedance, used.environment, (MassSwitching(1e-300, 20.0), law[1]), used.duration))


def test_recorded_tables_beyond_the_memory_available_are_refused_with_the_way_out(monkeypatch) -> None:
    """record=True pads every run to the longest: tables that do not fit are refused before they are
    allocated, with the size and what to pass instead (not numpy's bare MemoryError)."""
    import hybrid.engine

    sc = paper_scenario(MassSwitching(10.0, 20.0))
    events = len(simulate(sc).events)
    assert hybrid.engine.available_memory() > 2**20  # this machine answers (MemAvailable, or the free pages)
    monkeypatch.setattr(hybrid.engine, "available_memory", lambda: 4096)
    with pytest.raises(MemoryError, match=rf"record=True: .* 2 runs, each as long as the longest \({events} events\)"
                                          r".*pass record=False"):
        simulate_batch([sc, sc])
    assert simulate_batch([sc, sc], record=False).ok.all()  # the summaries need no padded tables
