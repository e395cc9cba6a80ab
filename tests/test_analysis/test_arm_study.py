"""The arm's payload study (P15 section 2): its rows against the runs they summarise."""

from __future__ import annotations

import dataclasses

import pytest

pytest.importorskip("pinocchio")

from analysis.arm_study import payload_rows  # noqa: E402
from hybrid import simulate_sampled  # noqa: E402
from hybrid.arm import ModelError, load_arm_task, simulate_arm_sampled  # noqa: E402


def test_the_payload_rows_are_the_runs() -> None:
    """No payload: gamma and the gain are 1 and the scaled 1-DOF loop is the nominal one; with 20 %
    of lambda the row's first peak is the loaded run's, above the unloaded one, and the loop with
    the masses over the gain (inertia only, no weight) stays within 2 % of the unloaded peak."""
    zero, loaded = payload_rows("panda", (0.0, 0.2))
    task = load_arm_task("example:arm_panda_1khz")
    assert zero["gamma"] == pytest.approx(1.0, abs=1e-12) and zero["gain"] == pytest.approx(1.0, abs=1e-12)
    assert zero["scaled_peak_N"] == pytest.approx(simulate_sampled(task.scenario).peaks[0].force, rel=1e-9)
    run = simulate_arm_sampled(dataclasses.replace(task, model_error=ModelError(
        payload=0.2 * task.scenario.sampling.robot_mass)))
    assert loaded["peak_N"] == run.peaks[0].force and loaded["peak_N"] > 1.3 * zero["peak_N"]
    assert abs(loaded["scaled_peak_N"] - zero["scaled_peak_N"]) < 0.02 * zero["scaled_peak_N"]
    assert loaded["gamma"] < loaded["gain"] < 1.0
