"""The exact engine against closed-form oracles (the paper's parameter set unless said)."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from conftest import paper_scenario
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid import (
    Environment,
    EventKind,
    EventLimitError,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    ScenarioError,
    StiffnessSwitching,
    Surface,
    build_automaton,
    simulate,
)

M, B, K, FF = 10.0, 20.0, 1.0e5, 1000.0  # contact: B = B_d + B_e, K = K_d + K_e
SIGMA = -B / (2 * M)
OMEGA = math.sqrt(K / M - SIGMA**2)


def test_constant_mass_matches_closed_form_step_response() -> None:
    """From rest at the surface: x(t) = x_inf (1 - e^{sigma t}(cos wt - sigma/w sin wt))."""
    traj = simulate(paper_scenario())
    assert traj.events == ()
    t = np.linspace(0.0, 0.5, 5001)
    s = traj.sample(t)
    x_inf = FF / K
    x_ref = x_inf * (1 - np.exp(SIGMA * t) * (np.cos(OMEGA * t) - SIGMA / OMEGA * np.sin(OMEGA * t)))
    assert np.max(np.abs(s["position"] - x_ref)) < 1e-15 * 1e3
    # force peaks: f' = K_e v + B_e a = A e^{sigma t}((K_e + B_e sigma) sin wt + B_e w cos wt) = 0,
    # maxima at t = (pi - atan(B_e w / (K_e + B_e sigma)) + 2 pi j) / w
    Ke, Be = 1.0e5, 10.0
    t1 = (math.pi - math.atan(Be * OMEGA / (Ke + Be * SIGMA))) / OMEGA
    expected = [t1 + 2 * math.pi * j / OMEGA for j in range(20) if t1 + 2 * math.pi * j / OMEGA < 0.5]
    assert [p.t for p in traj.peaks] == pytest.approx(expected, abs=1e-13)
    s = traj.sample(np.array(expected))
    assert [p.force for p in traj.peaks] == pytest.approx(list(s["force"]), rel=1e-13)


def _feedforward_recursion(ff_min: float, ff_max: float, n: int) -> list[tuple[float, float, bool]]:
    """Closed form of the ff-switched run: the mode changes only the equilibrium, so the
    velocity zeros stay at k pi / w and the force at the k-th one is
    f_k = ff_k - (f_{k-1} - ff_k) rho, rho = exp(sigma pi / w). Returns (t_k, f_k, sliding_k)."""
    rho = math.exp(SIGMA * math.pi / OMEGA)
    f, ff, out = 0.0, ff_min, []
    for k in range(1, n + 1):
        f = ff - (f - ff) * rho
        nxt = ff_max if k % 2 else ff_min  # + to - at odd k: switch to ff_max
        sliding = (nxt - f > 0) if k % 2 else (nxt - f < 0)  # (63) / (68) with K_d = 0
        out.append((k * math.pi / OMEGA, f, sliding))
        if sliding:
            break
        ff = nxt
    return out


@pytest.mark.parametrize("ff_max,expected_switches", [(1200.0, 5), (2000.0, 1)])
def test_fig9_sliding_regime_matches_closed_form(ff_max: float, expected_switches: int) -> None:
    traj = simulate(paper_scenario(FeedforwardSwitching(1000.0, ff_max)))
    switches = [e for e in traj.events if e.kind is EventKind.SWITCH]
    oracle = _feedforward_recursion(1000.0, ff_max, 20)
    assert len(switches) == len(oracle) == expected_switches
    for e, (t_k, f_k, sliding_k) in zip(switches, oracle, strict=True):
        assert e.surface is Surface.VELOCITY
        assert e.t == pytest.approx(t_k, abs=1e-13)
        assert e.force == pytest.approx(f_k, rel=1e-11)
        assert e.predicted_sliding is sliding_k
        assert e.filippov_sliding is sliding_k
    assert traj.sliding is not None and traj.sliding.t == pytest.approx(oracle[-1][0], abs=1e-13)
    assert traj.events[-1].kind is EventKind.SLIDING_START
    if ff_max == 1200.0:  # the paper: "the third peak, after approximately 150 milliseconds"
        assert len(traj.peaks) == 3 and 0.14 < traj.sliding.t < 0.16
    # on the sliding set the state rests: velocity 0 and constant force until the end
    s = traj.sample(np.linspace(traj.sliding.t, 0.5, 50))
    assert np.all(s["velocity"] == 0.0) and np.ptp(s["force"]) == 0.0
    assert traj.final.force == pytest.approx(oracle[-1][1], rel=1e-11)


def test_start_on_surfaces_does_not_retrigger() -> None:
    """At rest on x = x_e and xdot = 0 at t = 0: the run leaves both the way the flow goes."""
    traj = simulate(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)))
    assert traj.events[0].t == pytest.approx(math.pi / OMEGA, abs=1e-13)
    traj = simulate(paper_scenario(MassSwitching(10.0, 20.0)))
    assert traj.segments[0].mode.mass == 20.0  # xdot*xddot > 0 right after t = 0: m_max
    assert traj.events[0].surface is Surface.ACCELERATION and traj.events[0].t > 1e-3
    times = [e.t for e in traj.events]
    assert min(np.diff(times)) > 1e-3  # no doubled events


def test_mass_law_transitions_follow_tables_1_to_4() -> None:
    """In the paper's (underdamped) run every xddot zero switches to m_min (Tables 1-2) and
    every xdot zero to m_max (Tables 3-4). The static table also lists m_min -> m_max on
    xddot = 0, which needs a velocity extremum of the sign opposite to the velocity: it
    does not happen while the mode oscillates, but it can in an overdamped mode."""
    sc = paper_scenario(MassSwitching(10.0, 20.0))
    for e in simulate(sc).events:
        expected = ("max", "min") if e.surface is Surface.ACCELERATION else ("min", "max")
        assert (e.mode_before.mass_state, e.mode_after.mass_state) == expected
    auto = build_automaton(sc)
    contact = {(tr.source.mass_state, tr.surface, tr.target.mass_state)
               for tr in auto.transitions if tr.source.contact and tr.target.contact}
    assert contact == {("max", Surface.ACCELERATION, "min"), ("min", Surface.VELOCITY, "max"),
                       ("min", Surface.ACCELERATION, "max"), ("max", Surface.VELOCITY, "min")}
    mode = next(m for m in auto.modes if m.contact and m.mass_state == "min")
    flow = auto.flow(mode)
    assert np.array_equal(flow.A, [[0.0, 1.0], [-1.0e4, -2.0]]) and np.array_equal(flow.b, [0.0, 100.0])


_stable = dict(
    m_min=st.floats(0.5, 20.0), ratio=st.floats(1.0, 10.0), B=st.floats(0.0, 200.0),
    Ke=st.floats(1.0e3, 1.0e6), ff=st.floats(10.0, 2000.0),
    v0=st.floats(-0.9, 0.9).filter(lambda v: v == 0.0 or abs(v) > 1e-6),  # amplitudes above rounding of x
)


@settings(max_examples=40, deadline=None)
@given(**_stable)
def test_energy_never_increases_under_the_mass_law(m_min, ratio, B, Ke, ff, v0) -> None:
    """E = 1/2 M(t) xdot^2 + 1/2 K (x - x_inf)^2: dE/dt = -B xdot^2 in a mode, and the mass
    drops only where xdot*xddot changes sign to negative, so E never increases."""
    m_max = m_min * ratio
    v0 *= ff / Ke * math.sqrt(Ke / m_max)  # amplitude below x_inf: the run stays in contact
    sc = Scenario(Impedance(m_min, B / 2, 0.0, ff), Environment(Ke, B / 2, 0.0),
                  (MassSwitching(m_min, m_max),), 0.2, ff / Ke, v0)
    traj = simulate(sc)
    assert all(e.kind is EventKind.SWITCH for e in traj.events)  # stays in contact
    t = np.union1d(np.linspace(0.0, 0.2, 3001), [e.t for e in traj.events])
    s = traj.sample(t)
    x_inf = ff / Ke
    energy = 0.5 * s["mass"] * s["velocity"] ** 2 + 0.5 * Ke * (s["position"] - x_inf) ** 2
    # the sampled positions are absolute: (x - x_inf)^2 carries their rounding, ~ Ke |x - x_inf| ulp(x)
    rounding = 8 * Ke * np.max(np.abs(s["position"] - x_inf)) * np.spacing(x_inf)
    assert np.all(np.diff(energy) <= 1e-10 * energy[0] + rounding)
    assert all(e.predicted_sliding is False and e.filippov_sliding is False for e in traj.events)


@settings(max_examples=60, deadline=None)
@given(ff_min=st.one_of(st.just(0.0), st.floats(1.0, 1500.0)), spread=st.floats(0.0, 1500.0),
       Kd=st.one_of(st.just(0.0), st.floats(1.0, 5.0e4)), xe=st.floats(-0.01, 0.01), Bd=st.floats(0.0, 50.0),
       policy=st.sampled_from(["allow", "skip"]))
def test_filippov_verdict_agrees_with_the_general_prediction(ff_min, spread, Kd, xe, Bd, policy) -> None:
    """(63)/(68) in general form (any K_d, x_e) against the Filippov vector-field test, and both
    against what the run does: after a crossing the velocity has the new sign, after a sliding
    verdict the state rests. (Forces and stiffnesses of physical size here; rounding-level
    regimes are the reliability suite's.)"""
    sc = Scenario(Impedance(10.0, Bd, Kd, ff_min), Environment(1.0e5, 10.0, xe),  # law (56) sets the feedforward
                  (FeedforwardSwitching(ff_min, ff_min + spread, policy),), 0.3, xe, 0.0)
    traj = simulate(sc)
    for e in traj.events:
        if e.kind is not EventKind.SWITCH:
            continue
        assert e.predicted_sliding is e.filippov_sliding, e
        if not e.filippov_sliding:
            later = traj.sample(min(e.t + 1e-5, 0.3))["velocity"][0]
            assert np.sign(later) == e.direction or abs(later) < 1e-12
        elif policy == "allow":
            assert traj.sliding is not None and traj.sliding.t == e.t
        else:
            assert e.action == "skipped"
    if policy == "skip":  # it prevents every sliding regime but one the run starts in
        assert traj.sliding is None or traj.sliding.t == 0.0


def test_readjust_policies_set_ff_max_by_their_formula() -> None:
    for policy, formula in (("readjust-paper", lambda f: (f - 1000.0) / 2),
                            ("readjust-midpoint", lambda f: (f + 1000.0) / 2)):
        traj = simulate(paper_scenario(FeedforwardSwitching(1000.0, 1200.0, policy)))
        acted = [e for e in traj.events if e.action == "readjusted"]
        assert acted, policy
        for e in acted:
            assert e.predicted_sliding is True
            assert e.mode_after.feedforward == pytest.approx(formula(e.force), rel=1e-15)


def test_free_motion_approach_reaches_the_surface_at_the_exact_time() -> None:
    """M xddot + B_d xdot = ff from rest at x0 < x_e: x(t) = x0 + v t - v (1 - e^{-bt})/b."""
    sc = Scenario(Impedance(5.0, 2000.0, 0.0, 100.0), Environment(1.0e5, 10.0, 0.0), (), 1.0, -0.02, 0.0)
    traj = simulate(sc)
    contact = [e for e in traj.events if e.kind is EventKind.CONTACT]
    assert len(contact) == 1
    mp.mp.dps = 40
    vinf, b = mp.mpf(100) / 2000, mp.mpf(2000) / 5
    t_ref = mp.findroot(lambda t: -mp.mpf("0.02") + vinf * t - vinf * (1 - mp.exp(-b * t)) / b, 0.4)
    assert abs(contact[0].t - float(t_ref)) < 1e-13
    assert traj.final.force == pytest.approx(100.0, rel=1e-9)  # f_inf = ff for K_d = 0 (eq. 21)


@pytest.mark.parametrize("contact", ["linear", "unilateral"])
def test_contact_loss_and_reimpact(contact: str) -> None:
    """Eq. (69) as printed drives the robot off the surface; separation happens where the
    contact model says, and the force is continuous there for the unilateral model."""
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0, contact),
                  (FeedforwardSwitching(1000.0, 1200.0, "readjust-paper"),), 0.5, 0.0, 0.0)
    traj = simulate(sc)
    seps = [e for e in traj.events if e.kind is EventKind.SEPARATION]
    hits = [e for e in traj.events if e.kind is EventKind.CONTACT]
    assert seps and hits
    for e in seps:
        if contact == "linear":
            assert e.position == 0.0 and e.surface is Surface.CONTACT
        else:
            assert e.surface is Surface.FORCE and e.position > 0.0
            assert abs(1.0e5 * e.position + 10.0 * e.velocity) < 1e-9 * 1.0e5 * abs(e.position) + 1e-9
    s = traj.sample(np.array([e.t for e in seps]))
    assert np.all(s["force"] == 0.0)


def test_event_limit_names_the_surface() -> None:
    with pytest.raises(EventLimitError, match="v=0|a=0"):
        simulate(paper_scenario(MassSwitching(10.0, 20.0)), max_events=5)
    with pytest.raises(ValueError, match="max_events"):
        simulate(paper_scenario(), max_events=0)


def test_dense_output_is_continuous_across_events() -> None:
    traj = simulate(paper_scenario(MassSwitching(1.0, 50.0)))
    for seg, nxt in zip(traj.segments, traj.segments[1:], strict=False):
        x, v = seg.flow.state(seg.x0, seg.v0, seg.t1 - seg.t0)
        assert x == pytest.approx(nxt.x0, abs=1e-15) and v == pytest.approx(nxt.v0, abs=1e-12)


def test_stiffness_law_is_analysis_only_and_runs() -> None:
    law = StiffnessSwitching(0.0, 5.0e4)
    assert law.analysis_only
    traj = simulate(paper_scenario(law))
    assert any(e.surface in (Surface.STIFFNESS, Surface.VELOCITY) for e in traj.events)
    assert traj.final.t == 0.5


def test_json_document_has_the_documented_keys() -> None:
    doc = simulate(paper_scenario(FeedforwardSwitching(1000.0, 1200.0))).to_dict()
    assert set(doc) == {"scenario", "events", "peaks", "sliding", "final"}
    required = {"t", "kind", "surface", "mode_before", "mode_after", "position", "velocity", "force",
                "predicted_sliding", "filippov_sliding"}
    assert all(required <= set(e) for e in doc["events"])
    assert {e["kind"] for e in doc["events"]} == {"switch", "sliding_start"}
    assert set(doc["sliding"]) == {"t", "position", "force"}
    assert set(doc["final"]) == {"t", "position", "velocity", "force"}


@pytest.mark.parametrize("name", ["paper_mass", "fig05c_mmin1", "fig06c_mmax50", "full_task_switching"])
def test_fast_forward_equals_stepping_event_by_event(name: str) -> None:
    """The cycle fast-forward (exact by linearity and the scale invariance of law (39)) gives
    the same events as computing each event from its predecessor."""
    from hybrid import load_scenario

    sc = load_scenario(f"examples/{name}.toml")
    fast, slow = simulate(sc), simulate(sc, fast_forward=False)
    assert len(fast.events) == len(slow.events) and len(fast.segments) == len(slow.segments)
    for a, b in zip(fast.events, slow.events, strict=True):
        assert (a.kind, a.surface, a.mode_after, a.direction) == (b.kind, b.surface, b.mode_after, b.direction)
        assert a.t == pytest.approx(b.t, abs=1e-14)
        assert a.velocity == pytest.approx(b.velocity, rel=1e-9, abs=1e-15)
        assert a.position == pytest.approx(b.position, rel=1e-13, abs=1e-17)
    assert fast.final.position == pytest.approx(slow.final.position, rel=1e-13)
    assert fast.final.velocity == pytest.approx(slow.final.velocity, rel=1e-9, abs=1e-15)
    assert [p.t for p in fast.peaks] == pytest.approx([p.t for p in slow.peaks], abs=1e-13)


def test_fast_forward_does_not_apply_when_a_guard_could_fire() -> None:
    """Contact loss possible (amplitude reaches x = x_e): the run is stepped throughout and
    still matches the stepped run."""
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                  (MassSwitching(10.0, 20.0),), 0.5, 0.0, 1.5)
    fast, slow = simulate(sc), simulate(sc, fast_forward=False)
    assert any(e.kind is EventKind.SEPARATION for e in slow.events)
    assert [(e.kind, e.surface) for e in fast.events] == [(e.kind, e.surface) for e in slow.events]
    assert [e.t for e in fast.events] == pytest.approx([e.t for e in slow.events], abs=1e-14)


def test_simulate_reads_a_path_or_an_example_name_and_names_what_it_expects() -> None:
    """``simulate("example:paper_mass")`` raised a raw AttributeError (P12): a str or a path is read
    as :func:`hybrid.load_scenario` reads it; anything else is a TypeError saying what is expected."""
    from pathlib import Path

    from hybrid import load_example, load_scenario

    ref = simulate(load_example("paper_mass"))
    by_name = simulate("example:paper_mass")
    by_path = simulate(Path(__file__).resolve().parents[2] / "examples" / "paper_mass.toml")
    for traj in (by_name, by_path):
        assert traj.scenario == load_scenario("example:paper_mass")
        assert [e.t for e in traj.events] == [e.t for e in ref.events] and traj.final == ref.final
    with pytest.raises(ScenarioError, match="example: expected the name of an embedded example"):
        simulate("example:nope")
    for bad in (42, None, {"impedance": {}}, b"example:paper_mass"):
        with pytest.raises(TypeError, match=r"^system: expected a Scenario, a HybridAutomaton, a scenario file path "
                                            r"or 'example:NAME', got "):
            simulate(bad)


def _entry_points():
    from hybrid import sampled_stability, simulate_sampled
    from proofs import certify, find_min_sample_rate

    return {"certify": lambda s: certify(s, sectors=4), "find_min_sample_rate": find_min_sample_rate,
            "simulate_sampled": simulate_sampled, "sampled_stability": sampled_stability}


@pytest.mark.parametrize("name", ["certify", "find_min_sample_rate", "simulate_sampled", "sampled_stability"])
def test_every_entry_point_reads_a_path_or_an_example_and_refuses_anything_else(name: str, tmp_path) -> None:
    """P12, finding 8: these raised a raw AttributeError for "example:paper_mass" or 42. Now each reads a
    str or a path as load_scenario does (the same result as for the Scenario read), and anything
    else is a TypeError naming the argument and what is expected (the one helper of simulate)."""
    import warnings
    from pathlib import Path

    from hybrid import load_scenario

    call = _entry_points()[name]
    for bad in (42, None, b"example:paper_mass"):
        with pytest.raises(TypeError, match=r"^scenario: expected a Scenario, a scenario file path or "
                                            r"'example:NAME', got "):
            call(bad)
    with pytest.raises(ScenarioError, match="example: expected the name of an embedded example"):
        call("example:nope")
    text = (Path(__file__).resolve().parents[2] / "examples" / "paper_mass.toml").read_text()
    path = tmp_path / "sampled.toml"
    path.write_text(text.replace("[simulation]", "[simulation]\nsample_rate = 1.0e4\nrobot_mass = 20.0", 1))
    if name == "find_min_sample_rate":  # a full search is slow: the example is read, and has no sampled loop
        with pytest.raises(ValueError, match="needs a sampled loop"):
            call("example:paper_mass")
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        by_path, read = call(path), call(load_scenario(path))
    if name == "certify":
        assert by_path.status == read.status == "certified" and by_path.document["rays"] == read.document["rays"]
    elif name == "simulate_sampled":
        assert np.array_equal(by_path.positions, read.positions)
    else:
        assert by_path == read
