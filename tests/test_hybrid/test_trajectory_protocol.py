"""One result type family: every engine's result is a ``TrajectoryLike``, with one peak finder and
one (exact) settling-time definition, checked against dense sampling of its own output."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from conftest import paper_scenario

from hybrid import (
    Environment,
    Impedance,
    MassSwitching,
    SampledDataWarning,
    Sampling,
    Scenario,
    TrajectoryLike,
    simulate,
    simulate_batch,
    simulate_grid,
    simulate_sampled,
)

BAND = 0.05


def _sampled(rate: float = 20_000.0, duration: float = 0.3) -> object:
    """The paper's mass case (section 3.2.1) under a sample-and-hold controller at ``rate``."""
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                  (MassSwitching(1.0, 10.0),), duration, 0.0, 0.0, sampling=Sampling(rate, 10.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SampledDataWarning)
        return simulate_sampled(sc)


def _results() -> dict[str, object]:
    sc = paper_scenario(MassSwitching(1.0, 10.0), duration=0.3)
    grid = simulate_grid(sc, {"impedance.damping": np.array([10.0, 20.0])})
    return {"simulate": simulate(sc), "sampled": _sampled(), "batch row": simulate_batch([sc])[0],
            "grid row": grid[1]}


@pytest.fixture(scope="module")
def results() -> dict[str, object]:
    return _results()


@pytest.mark.parametrize("name", ["simulate", "sampled", "batch row", "grid row"])
def test_every_result_is_trajectory_like(results: dict[str, object], name: str) -> None:
    traj = results[name]
    assert isinstance(traj, TrajectoryLike)
    doc = traj.to_dict()
    assert {"scenario", "events", "peaks", "final"} <= set(doc)
    assert len(doc["peaks"]) == len(traj.peaks)


def test_a_dict_is_not_trajectory_like() -> None:
    """The protocol is a real check, not one every object passes."""
    assert not isinstance({"events": ()}, TrajectoryLike)


def _dense_settling(traj: object, n: int = 400_001) -> tuple[float, float]:
    """The settling time read off a dense sample of the run's own output (the oracle), and the grid step."""
    t = np.linspace(0.0, traj.scenario.duration, n)
    f = traj.sample(t)["force"]
    f_end = traj.final.force
    out = np.flatnonzero(np.abs(f - f_end) > BAND * abs(f_end))
    return (float(t[out[-1]]) if out.size else 0.0), float(t[1] - t[0])


@pytest.mark.parametrize("name", ["simulate", "sampled", "grid row"])
def test_settling_time_is_exact_against_dense_sampling(results: dict[str, object], name: str) -> None:
    """The exact settling time is never earlier than the last sampled excursion out of the band, and
    no more than one grid step later (a sampled grid can only miss the excursion's end)."""
    traj = results[name]
    exact = traj.settling_time(BAND)
    dense, step = _dense_settling(traj)
    assert exact > 0.01  # the paper's case rings: the check is not vacuous
    assert dense - 1e-12 <= exact <= dense + step + 1e-12


def test_three_entries_give_one_settling_time(results: dict[str, object]) -> None:
    """simulate, a batch row and the batch's columnar settling times are one definition."""
    sc = results["simulate"].scenario
    batch = simulate_batch([sc], settling_band=BAND)
    s = results["simulate"].settling_time(BAND)
    assert batch.settling_times(BAND)[0] == s == results["batch row"].settling_time(BAND)


@pytest.mark.parametrize("name", ["simulate", "sampled"])
def test_peaks_are_local_maxima_of_the_sampled_force(results: dict[str, object], name: str) -> None:
    """Every reported peak is a local maximum of the force of the run's own dense output, and no
    larger force is found between consecutive samples near it."""
    traj = results[name]
    assert traj.peaks
    for p in traj.peaks[:20]:
        h = np.linspace(-2e-6, 2e-6, 401)
        near = traj.sample(np.clip(p.t + h, 0.0, traj.scenario.duration))["force"]
        assert math.isclose(float(traj.sample(p.t)["force"][0]), p.force, rel_tol=1e-9, abs_tol=1e-9)
        assert near.max() <= p.force * (1 + 1e-9) + 1e-9


def test_largest_dense_force_is_a_reported_peak(results: dict[str, object]) -> None:
    """The global maximum of the sampled force is (within the grid) one of the peaks: none is missed."""
    for name in ("simulate", "sampled"):
        traj = results[name]
        t = np.linspace(0.0, traj.scenario.duration, 200_001)
        f = traj.sample(t)["force"]
        top = max(p.force for p in traj.peaks)
        assert top >= f.max() - 1e-9
        assert top <= f.max() * (1 + 1e-3)


@pytest.mark.parametrize("name", ["simulate", "sampled", "grid row"])
def test_one_band_check_on_every_result(results: dict[str, object], name: str) -> None:
    """numpy's numbers are numbers; anything else is named as given (a string stays quoted)."""
    traj = results[name]
    assert traj.settling_time(np.float32(0.25)) == traj.settling_time(float(np.float32(0.25)))
    for bad, shown in ((1.5, "1.5"), (True, "True"), ("0.1", "'0.1'"), (float("nan"), "nan"), (0.0, "0.0")):
        with pytest.raises(ValueError, match=rf"^band: expected a number in \(0, 1\), got {shown}$"):
            traj.settling_time(bad)


def test_counts_accept_numpy_integers_and_name_the_rest() -> None:
    sc = paper_scenario(MassSwitching(1.0, 10.0), duration=0.3)
    assert simulate(sc, max_events=np.int64(500)).events == simulate(sc, max_events=500).events
    assert simulate_grid(sc, {"impedance.damping": np.array([10.0])}, max_events=np.uint16(500)).ok.all()
    for bad, shown in ((0, "0"), (2.0, "2.0"), ("9", "'9'"), (2**63, str(2**63))):
        with pytest.raises(ValueError, match=rf"^max_events: expected an integer from 1 to 2\*\*62, got {shown}$"):
            simulate(sc, max_events=bad)
