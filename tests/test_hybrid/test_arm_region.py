"""The intervals of the arm's contact axis over a box of postures (P15 section 3, ``[robot.region]``).

Oracles: a uniform inertia scale ``s`` gives the plant ``D = s D_hat``, so ``gamma`` and the normal gain
are ``1/s`` everywhere, nothing couples and ``lambda = s lambda_hat``; a point payload ``m`` at the
end-effector point of the planar arm (a square task Jacobian) gives ``Lambda = Lambda_hat + m I``, so
``lambda = 1 / [(Lambda_hat + m I)^-1]_nn`` in closed form; the box's corners and q0 are grid
points (their values lie in the intervals without their margins); random postures of the box (not
the grid) lie in the intervals.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import need_robot_extra

need_robot_extra()

from analysis.cli import main  # noqa: E402
from hybrid import ScenarioError  # noqa: E402
from hybrid.arm import (  # noqa: E402
    AxisIntervals,
    ModelError,
    PostureRegion,
    arm_task_from_dict,
    axis_intervals,
    axis_ratios,
    load_robot,
    recheck_intervals,
    simulate_arm,
)

ROOT = Path(__file__).resolve().parents[2]
BOX_EXAMPLES = ("arm_panda", "arm_ur5")  # continuous: the rank condition alone, over the box
TUBE_EXAMPLES = ("arm_panda_1khz", "arm_ur5_1khz", "arm_panda_1khz_payload", "arm_ur5_1khz_payload")
EXAMPLES = BOX_EXAMPLES + TUBE_EXAMPLES
TUBE_RADIUS = {"arm_panda_1khz": 0.001, "arm_ur5_1khz": 0.002, "arm_panda_1khz_payload": 0.001,
               "arm_ur5_1khz_payload": 0.002}  # plant_mass's relative half-width 1.1 to 1.5 % (Panda), 0.9 % (UR5)
QUANTITIES = ("plant_mass", "model_mass", "gain", "gamma")


def _doc(name: str) -> dict:
    """The example's TOML from this tree's ``examples/`` (not the installed copy)."""
    return tomllib.loads((ROOT / "examples" / f"{name}.toml").read_text(encoding="utf-8"))


def _task(name: str, **changes):
    task = arm_task_from_dict(_doc(name), base=ROOT / "examples")
    return dataclasses.replace(task, **changes) if changes else task


def _values(task, q: np.ndarray) -> dict[str, float]:
    """The quantities at ``q`` from the robot's own methods (task_space_mass, axis_ratios, the SVD)."""
    nominal = load_robot(task.robot)
    plant = nominal.plant(task.model_error)
    E = task.frame().E
    n = np.array(task.plane.normal)
    gamma, gain, coupling = axis_ratios(nominal, plant, q, E)
    singular = np.linalg.svd(E @ nominal.kinematics(q, np.zeros(nominal.nv)).J, compute_uv=False)[-1]
    return {"plant_mass": plant.task_space_mass(q, n), "model_mass": nominal.task_space_mass(q, n),
            "gamma": gamma, "gain": gain, "coupling": coupling, "singular": float(singular)}


def _inside(iv: AxisIntervals, v: dict[str, float], shrink: bool = False) -> list[str]:
    """The quantities of ``v`` outside ``iv`` (``shrink``: outside the intervals less their margins)."""
    out = []
    for k in QUANTITIES:
        lo, hi = getattr(iv, k)
        m = iv.margins.get(k, 0.0) if shrink else 0.0
        if not lo + m - 1e-12 * abs(lo) <= v[k] <= hi - m + 1e-12 * abs(hi):
            out.append(f"{k} {v[k]!r} not in [{lo + m!r}, {hi - m!r}]")
    mc, ms = (iv.margins.get("coupling", 0.0), iv.margins.get("singular", 0.0)) if shrink else (0.0, 0.0)
    if v["coupling"] > iv.coupling - mc + 1e-12:
        out.append(f"coupling {v['coupling']!r} > {iv.coupling - mc!r}")
    if v["singular"] < iv.singular + ms - 1e-12:
        out.append(f"singular {v['singular']!r} < {iv.singular + ms!r}")
    return out


# -- oracles --------------------------------------------------------------------------------------------
def test_a_uniform_inertia_scale_gives_gain_and_gamma_one_over_s_over_the_box() -> None:
    s = 2.0
    iv = axis_intervals(_task("arm_ur5_1khz", model_error=ModelError(inertia_scale=s)), PostureRegion(0.05))
    for k in ("gain", "gamma"):
        assert getattr(iv, k) == pytest.approx((1.0 / s, 1.0 / s), abs=1e-9), k
    assert 0.0 <= iv.coupling < 1e-9
    assert iv.plant_mass == pytest.approx((s * iv.model_mass[0], s * iv.model_mass[1]), rel=1e-9)
    assert iv.margins["plant_mass"] == pytest.approx(s * iv.margins["model_mass"], rel=1e-6)
    assert iv.model_mass[1] - iv.model_mass[0] > 0.1  # the box is not degenerate: the masses vary over it


def test_a_payload_on_the_planar_arm_gives_lambda_hat_plus_m_identity() -> None:
    """Lambda = Lambda_hat + m I (square task Jacobian): at q0 (a box of radius 0) the intervals are
    the closed form's values; over a box, the grid's extremes of the closed form, with the stated margins.
    (plant_mass - model_mass is not m: lambda = 1 / [(Lambda_hat + m I)^-1]_nn, a Schur complement.)"""
    m = 0.3
    task = _task("arm_planar2_1khz", model_error=ModelError(payload=m))
    nominal, E = load_robot(task.robot), task.frame().E

    def closed_form(q: np.ndarray) -> dict[str, float]:
        J = E @ nominal.kinematics(q, np.zeros(2)).J
        Lh = np.linalg.inv(J @ np.linalg.solve(nominal.dynamics(q, np.zeros(2))[0], J.T))
        inv, inv_hat = np.linalg.inv(Lh + m * np.eye(2)), np.linalg.inv(Lh)
        C = inv @ Lh
        return {"plant_mass": 1 / inv[0, 0], "model_mass": 1 / inv_hat[0, 0], "gamma": inv[0, 0] / inv_hat[0, 0],
                "gain": C[0, 0], "coupling": abs(C[0, 1]) / np.sqrt(abs(C[0, 0] * C[1, 1]))}

    q0 = np.array(task.q0)
    at = axis_intervals(task, PostureRegion(0.0, 5))
    exact = closed_form(q0)
    for k in QUANTITIES:
        assert getattr(at, k) == pytest.approx((exact[k], exact[k]), rel=1e-9, abs=1e-12), k
    assert at.coupling == pytest.approx(exact["coupling"], rel=1e-8)
    r = 0.05
    iv = axis_intervals(task, PostureRegion(r, 5))
    grid = [q0 + np.array([a, b]) for a in np.linspace(-r, r, 5) for b in np.linspace(-r, r, 5)]
    values = [closed_form(q) for q in grid]
    for k in QUANTITIES:
        lo, hi = min(v[k] for v in values), max(v[k] for v in values)
        assert getattr(iv, k) == pytest.approx((lo - iv.margins[k], hi + iv.margins[k]), rel=1e-9), k
    assert iv.coupling == pytest.approx(max(v["coupling"] for v in values) + iv.margins["coupling"], rel=1e-8)


def test_without_a_model_error_the_known_is_exact_and_stated() -> None:
    iv = axis_intervals(_task("arm_ur5"))  # the file's [robot.region]
    assert iv.region == PostureRegion(0.02, 3) and iv.samples == 3 ** 6
    assert iv.plant_mass == iv.model_mass and iv.gain == (1.0, 1.0) and iv.gamma == (1.0, 1.0)
    assert iv.coupling == 0.0 and set(iv.margins) == {"model_mass", "singular"}
    assert "plant_mass = model_mass, gain = gamma = 1 and coupling = 0 exactly" in iv.method
    assert "not a proof" in iv.method and "3^6 = 729 postures" in iv.method and "margin = 2 d" in iv.method
    with pytest.raises(ScenarioError, match=r"^robot.region: expected a table with radius \[rad\].*got nothing"):
        axis_intervals(_task("arm_ur5_1khz", region=None))


# -- the margin covers the box, not only the grid ----------------------------------------------------------
def test_the_intervals_contain_random_postures_of_the_box_panda_payload() -> None:
    task = _task("arm_panda_1khz_payload")
    assert task.model_error == ModelError(payload=0.5)
    r = 0.02
    iv = axis_intervals(task, PostureRegion(r, 3))
    q0 = np.array(task.q0)
    rng = np.random.default_rng(12345)
    postures = [*rng.uniform(q0 - r, q0 + r, size=(150, q0.size)),
                *(q0 + r * rng.choice([-1.0, 1.0], size=(30, q0.size)) * rng.uniform(0.5, 1.0, size=(30, 1)))]
    bad = [(i, _inside(iv, _values(task, q))) for i, q in enumerate(postures)]
    bad = [b for b in bad if b[1]]
    assert not bad, bad[:3]


def test_the_margin_covers_what_the_grid_misses_planar_payload() -> None:
    """On the planar arm the quantities have extremes between the grid points: random postures leave
    the grid's range (so this test needs the margin) and stay in the intervals."""
    task = _task("arm_planar2_1khz", model_error=ModelError(payload=0.3))
    r = 0.1
    iv = axis_intervals(task, PostureRegion(r, 3))
    q0 = np.array(task.q0)
    values = [_values(task, q) for q in np.random.default_rng(3).uniform(q0 - r, q0 + r, size=(400, 2))]
    bad = [b for v in values if (b := _inside(iv, v))]
    assert not bad, bad[:3]
    beyond = {k for v in values for k in QUANTITIES if _inside(iv, {**v, "coupling": 0.0, "singular": np.inf},
                                                               shrink=True)}
    assert beyond, "no random posture leaves the grid's range: the margin is not tested"


@pytest.mark.parametrize("points", [3, 5, 9])
def test_the_margin_of_a_linear_function_is_its_stated_share_of_the_range(points: int) -> None:
    """On a small box f is linear: the grid's range is 2 r ||grad f||_1 (its extremes at corners) and the
    margin 2 d ||grad f||_1 with d = r / (points - 1), so margin / range = 1 / (points - 1)."""
    task = _task("arm_planar2_1khz", model_error=ModelError(payload=0.3))
    iv = axis_intervals(task, PostureRegion(1e-4, points))
    for k in QUANTITIES:
        lo, hi = getattr(iv, k)
        m = iv.margins[k]
        assert m / (hi - lo - 2 * m) == pytest.approx(1 / (points - 1), rel=5e-3), k


def test_a_single_grid_point_is_refused_with_a_radius() -> None:
    """points = 1 with a radius: the margin would rest on the slope at q0 alone, and it does not cover
    the box (the UR5 with a payload, radius 0.01 rad: 2 r ||grad f(q0)||_1 misses the corners)."""
    with pytest.raises(ScenarioError, match=r"^robot.region.points: expected 3 or more with a radius > 0.*got 1$"):
        PostureRegion(0.01, 1)
    assert PostureRegion(0.0, 1).points == 1


def test_q0_and_the_corners_are_grid_points() -> None:
    """Their values lie in the intervals less the margins: they are among the sampled postures."""
    task = _task("arm_ur5_1khz_payload")
    r = 0.03
    iv = axis_intervals(task, PostureRegion(r, 3))
    q0 = np.array(task.q0)
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * q0.size, indexing="ij")).reshape(q0.size, -1).T
    bad = [b for q in [q0, *(q0 + r * signs)] if (b := _inside(iv, _values(task, q), shrink=True))]
    assert not bad, bad[:3]


def test_a_wider_box_gives_wider_intervals() -> None:
    task = _task("arm_ur5_1khz_payload")
    narrow, wide = (axis_intervals(task, PostureRegion(r, 3)) for r in (0.01, 0.02))
    point = axis_intervals(task, PostureRegion(0.0, 3))
    for a, b in ((point, narrow), (narrow, wide)):
        for k in QUANTITIES:
            (alo, ahi), (blo, bhi) = getattr(a, k), getattr(b, k)
            assert blo <= alo and ahi <= bhi and (blo < alo or ahi < bhi), k
        assert a.coupling <= b.coupling and b.singular <= a.singular


# -- the re-check of verify --robot --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def stated():
    task = _task("arm_ur5_1khz_payload", region=PostureRegion(0.02, 3))
    return task, axis_intervals(task)


def test_recheck_passes_on_the_computed_intervals(stated) -> None:
    task, iv = stated
    assert recheck_intervals(iv, task) == []
    assert recheck_intervals(AxisIntervals.from_dict(json.loads(json.dumps(iv.to_dict()))), task, seed=7) == []


@pytest.mark.parametrize("which", QUANTITIES)
def test_recheck_fails_on_a_narrowed_interval(stated, which: str) -> None:
    task, iv = stated
    lo, hi = getattr(iv, which)
    for narrowed in ((lo, hi - 0.01 * (hi - lo)), (lo + 0.01 * (hi - lo), hi)):
        failures = recheck_intervals(dataclasses.replace(iv, **{which: narrowed}), task)
        assert failures and all(f.startswith(f"{which}: ") for f in failures), failures
        assert "is not inside the stated" in failures[0]


def test_recheck_fails_on_the_plant_mass_lowered_by_one_percent_and_on_coupling_and_singular(stated) -> None:
    task, iv = stated
    lo, hi = iv.plant_mass
    failures = recheck_intervals(dataclasses.replace(iv, plant_mass=(lo, 0.99 * hi)), task)
    assert failures and failures[0].startswith("plant_mass: recomputed over the region (radius 0.02 rad, 3 points)")
    assert recheck_intervals(dataclasses.replace(iv, coupling=0.99 * iv.coupling), task)[0].startswith("coupling: ")
    assert recheck_intervals(dataclasses.replace(iv, singular=1.01 * iv.singular), task)[0].startswith("singular: ")


def test_recheck_fails_on_a_widened_region(stated) -> None:
    task, iv = stated
    wider = dataclasses.replace(iv, region=PostureRegion(2 * iv.region.radius, iv.region.points))
    failures = recheck_intervals(wider, dataclasses.replace(task, region=wider.region))
    assert failures and {f.split(":")[0] for f in failures} >= {"plant_mass", "model_mass"}, failures
    assert recheck_intervals(wider, task)[0].startswith("region: the intervals cover {'radius': 0.04")


def test_recheck_fails_on_another_q0_or_normal(stated) -> None:
    task, iv = stated
    q0 = list(iv.q0)
    q0[1] += 1e-3
    assert recheck_intervals(dataclasses.replace(iv, q0=tuple(q0)), task)[0].startswith("q0: the intervals are of")
    assert recheck_intervals(dataclasses.replace(iv, normal=(0.0, 0.0, 1.0)), task)[0].startswith("normal: ")


def test_recheck_tries_random_postures_beyond_the_recomputation(stated, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the recomputation made to agree with any statement, the random postures alone catch
    intervals that hold at q0 only."""
    from hybrid.arm import region as module

    task, _ = stated
    at_q0 = axis_intervals(task, PostureRegion(0.0, 1))
    claimed = dataclasses.replace(at_q0, region=task.region, run_inside=None, run_excursion=None)
    monkeypatch.setattr(module, "_raw", lambda t, r, run: ({k: getattr(claimed, k) for k in QUANTITIES}
                                                      | {"coupling": (0.0, claimed.coupling),
                                                         "singular": (claimed.singular, np.inf)}, {}, 1))
    failures = recheck_intervals(claimed, task)
    assert failures and all("random posture" in f for f in failures), failures[:3]
    assert any(f.startswith("plant_mass: ") and "leaves the stated" in f for f in failures)


# -- the tube around the run ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tube():
    """The Panda with a payload (the sampled run, the plant with the model error), its tube of radius
    1e-3 rad, and the run itself (simulated here, independently of the intervals)."""
    task = _task("arm_panda_1khz_payload", region=PostureRegion(1e-3, around="run"))
    return task, axis_intervals(task), simulate_arm(task)


def test_the_tube_contains_random_postures_of_the_tube(tube) -> None:
    """Oracle: each quantity evaluated directly (the robot's own methods) at a random time of the run
    plus a random offset in [-r, r]^nv, and at offsets to the tube's corners (every joint at +-r)."""
    task, iv, run = tube
    r = iv.region.radius
    rng = np.random.default_rng(2024)
    centres = run.sample(rng.uniform(0.0, task.scenario.duration, size=60))["q"]
    offsets = np.vstack([rng.uniform(-r, r, size=(40, centres.shape[1])),
                         r * rng.choice([-1.0, 1.0], size=(20, centres.shape[1]))])
    bad = [b for q in centres + offsets if (b := _inside(iv, _values(task, q)))]
    assert not bad, bad[:3]


def test_the_tube_contains_the_runs_own_inertia_along_the_normal(tube) -> None:
    """``run.task_masses`` is lambda(q_k) of the plant computed by the run itself, at its samples: inside
    plant_mass, and inside the tube of radius 0 (the run's postures alone) too; not inside the box of
    radius 0 (q0 alone): the test tells the run from q0."""
    task, iv, run = tube
    lam = run.task_masses
    assert iv.plant_mass[0] <= lam.min() and lam.max() <= iv.plant_mass[1]
    alone = axis_intervals(task, PostureRegion(0.0, around="run"))
    assert alone.plant_mass[0] <= lam.min() and lam.max() <= alone.plant_mass[1]
    assert alone.plant_mass[1] - alone.plant_mass[0] < 1.2 * (lam.max() - lam.min())  # delta / 2 only: tight
    at_q0 = axis_intervals(task, PostureRegion(0.0, 1))
    assert not (at_q0.plant_mass[0] <= lam.min() and lam.max() <= at_q0.plant_mass[1])


def test_the_tube_states_its_run_and_margin(tube) -> None:
    task, iv, run = tube
    assert iv.samples == module_run_times() and iv.run_inside is True and iv.run_excursion == 0.0
    q = run.sample(np.linspace(0.0, task.scenario.duration, iv.samples))["q"]
    delta = float(np.abs(np.diff(q, axis=0)).max())
    for k in ("plant_mass", "gain", "singular"):
        assert iv.margins[k] > 0.0
    assert f"delta = {delta:.3g} rad" in iv.method and "margin = 2 (radius + delta/2) max ||grad f||_1" in iv.method
    assert "not a proof" in iv.method and "another run is covered only while its postures stay within 0.001 rad" \
        in iv.method and f"{iv.samples} postures" in iv.method


def test_the_tube_of_radius_zero_is_the_runs_range_and_its_margin_scales_with_radius_plus_delta(tube) -> None:
    """Oracle: the plant's inertia along n evaluated directly (``task_space_mass``) at the run's postures
    at the stated number of equally spaced times: the tube of radius 0 is their [min, max] less and plus
    its margin; the margins of radius r and 0 are in the ratio (r + delta/2) / (delta/2) (same postures,
    same gradients), delta measured here from the run."""
    task, iv, run = tube
    alone = axis_intervals(task, PostureRegion(0.0, around="run"))
    q = run.sample(np.linspace(0.0, task.scenario.duration, iv.samples))["q"]
    delta = float(np.abs(np.diff(q, axis=0)).max())
    plant, n = load_robot(task.robot).plant(task.model_error), np.array(task.plane.normal)
    lam = np.array([plant.task_space_mass(p, n) for p in q])
    m = alone.margins["plant_mass"]
    assert m > 0.0
    assert alone.plant_mass == pytest.approx((lam.min() - m, lam.max() + m), rel=1e-10)
    r = iv.region.radius
    for k in ("plant_mass", "model_mass", "gain", "gamma", "coupling", "singular"):
        assert iv.margins[k] / alone.margins[k] == pytest.approx((r + delta / 2) / (delta / 2), rel=1e-9), k


def module_run_times() -> int:
    from hybrid.arm import region as module

    return module.RUN_TIMES


def test_a_wider_tube_contains_a_narrower_one() -> None:
    task = _task("arm_ur5_1khz_payload")
    narrow, wide = (axis_intervals(task, PostureRegion(r, around="run")) for r in (0.001, 0.002))
    for k in QUANTITIES:
        (alo, ahi), (blo, bhi) = getattr(narrow, k), getattr(wide, k)
        assert blo <= alo and ahi <= bhi and (blo < alo or ahi < bhi), k
    assert narrow.coupling <= wide.coupling and wide.singular <= narrow.singular


def test_recheck_passes_on_the_tube(tube) -> None:
    task, iv, _ = tube
    assert recheck_intervals(iv, task) == []
    assert recheck_intervals(AxisIntervals.from_dict(json.loads(json.dumps(iv.to_dict()))), task, seed=3) == []


def test_recheck_fails_on_a_narrowed_tube_interval_or_a_changed_around(tube) -> None:
    task, iv, _ = tube
    lo, hi = iv.plant_mass
    failures = recheck_intervals(dataclasses.replace(iv, plant_mass=(lo, hi - 0.01 * (hi - lo))), task)
    assert failures and failures[0].startswith("plant_mass: recomputed over the region (radius 0.001 rad, around "
                                               "the run): "), failures
    box = PostureRegion(1e-3, 3)
    assert recheck_intervals(dataclasses.replace(iv, region=box), task)[0].startswith(
        "region: the intervals cover {'radius': 0.001, 'points': 3, 'around': 'q0'}, the task's [robot.region] is "
        "{'radius': 0.001, 'around': 'run'}")


def test_recheck_fails_on_a_widened_tube(tube) -> None:
    task, iv, _ = tube
    wider = PostureRegion(2e-3, around="run")
    failures = recheck_intervals(dataclasses.replace(iv, region=wider), dataclasses.replace(task, region=wider))
    assert failures and {f.split(":")[0] for f in failures} >= {"plant_mass", "model_mass"}, failures


def test_recheck_tries_random_postures_of_the_tube(tube, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the recomputation made to agree with the intervals of the box q0 +- r (the run's start
    alone), the random postures of the tube (along the whole run, which moves a joint by 0.018 rad)
    leave them."""
    from hybrid.arm import region as module

    task, iv, _ = tube
    start = axis_intervals(task, PostureRegion(iv.region.radius, 3))
    claimed = dataclasses.replace(start, region=iv.region, run_inside=None, run_excursion=None)
    monkeypatch.setattr(module, "_raw", lambda t, r, run: ({k: getattr(claimed, k) for k in QUANTITIES}
                                                           | {"coupling": (0.0, claimed.coupling),
                                                              "singular": (claimed.singular, np.inf)}, {}, 1))
    failures = recheck_intervals(claimed, task)
    assert failures and all("random posture" in f and "of the tube" in f for f in failures), failures[:3]
    assert any(f.startswith("plant_mass: ") for f in failures), failures[:3]


def test_the_box_states_whether_the_run_stays_inside() -> None:
    """The UR5's run (with a payload) moves its joints by up to about 0.008 rad: inside the box of
    0.01 rad, not inside that of 0.003 rad, by the run's largest distance from q0 less 0.003 (oracle:
    the run's postures at its samples, other times than the intervals' evaluation)."""
    task = _task("arm_ur5_1khz_payload")
    run = simulate_arm(task)
    far = float(np.abs(run.sample(run.sample_times)["q"] - np.array(task.q0)).max())
    assert 0.005 < far < 0.01
    inside = axis_intervals(task, PostureRegion(0.01, 3))
    assert inside.run_inside is True and inside.run_excursion == 0.0
    assert "stays inside the box: yes" in inside.method
    small = axis_intervals(task, PostureRegion(0.003, 3))
    assert small.run_inside is False and small.run_excursion == pytest.approx(far - 0.003, abs=1e-5)
    assert f"stays inside the box: no (largest excursion beyond the box {small.run_excursion:.3g} rad)" in small.method
    smaller = dataclasses.replace(task, region=small.region)
    assert recheck_intervals(small, smaller) == []
    lying = dataclasses.replace(small, run_inside=True, run_excursion=0.0)
    assert recheck_intervals(lying, smaller)[0].startswith("run_inside: the run re-simulated goes")


def test_the_tube_round_trips_and_states_around() -> None:
    region = PostureRegion(0.002, around="run")
    assert region.to_dict() == {"radius": 0.002, "around": "run"} and PostureRegion(**region.to_dict()) == region
    assert PostureRegion(0.02).to_dict() == {"radius": 0.02, "points": 3, "around": "q0"}
    with pytest.raises(ScenarioError, match=r'^robot.region.points: expected no value with around = "run"'):
        PostureRegion(0.002, 3, "run")


# -- [robot.region] --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("table", "match"), [
    ({"radius": -0.1}, r"^robot.region.radius: expected a finite number >= 0, got -0.1$"),
    ({"radius": "0.1"}, r"^robot.region.radius: expected a finite number"),
    ({"radius": 0.1, "points": 4}, r"^robot.region.points: expected an odd integer from 1 to 9 .*got 4$"),
    ({"radius": 0.1, "points": 11}, r"^robot.region.points: .*got 11$"),
    ({"radius": 0.1, "points": 3.0}, r"^robot.region.points: .*got 3.0$"),
    ({"radius": 0.1, "points": True}, r"^robot.region.points: .*got True$"),
    ({"radius": 0.1, "points": 1}, r"^robot.region.points: expected 3 or more with a radius > 0"),
    ({"radius": 0.1, "grid": 3}, r"^robot.region.grid: expected one of radius, points, around, got an unknown key"),
    ({"radius": 0.1, "around": "path"}, r'^robot.region.around: expected "q0" \(the box .*or "run" .*got \'path\'$'),
    ({"radius": 0.1, "around": 1}, r'^robot.region.around: expected "q0" .*got 1$'),
    ({"radius": 0.1, "around": "run", "points": 3},
     r'^robot.region.points: expected no value with around = "run" .*not on a grid\), got 3$'),
    ({"points": 3}, r"^robot.region.radius: expected .*got nothing \(the key is missing\)$"),
    (0.1, r"^robot.region: expected a table, got float$"),
])
def test_the_region_table_is_checked(table, match: str) -> None:
    doc = _doc("arm_panda")
    doc["robot"]["region"] = table
    with pytest.raises(ScenarioError, match=match) as err:
        arm_task_from_dict(doc)
    assert "\n" not in str(err.value)


def test_a_degenerate_box_is_one_posture() -> None:
    doc = _doc("arm_planar2")
    doc["robot"]["region"] = {"radius": 0.0, "points": 5}
    task = arm_task_from_dict(doc)
    assert task.region == PostureRegion(0.0, 5)
    iv = axis_intervals(task)
    assert iv.model_mass[1] - iv.model_mass[0] < 1e-11 * iv.model_mass[0] and iv.margins["model_mass"] == 0.0


def test_impswitch_arm_exits_2_on_a_bad_region(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / "examples" / "arm_planar2.toml").read_text(encoding="utf-8")
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n[robot.region]\nradius = 0.02\npoints = 2\n", encoding="utf-8")
    assert main(["arm", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot.region.points: expected an odd integer from 1 to 9" in err[0], err


def test_the_examples_state_the_region_and_it_changes_nothing_else() -> None:
    for name in EXAMPLES:
        doc = _doc(name)
        expected = ({"radius": 0.02, "points": 3} if name in BOX_EXAMPLES
                    else {"radius": TUBE_RADIUS[name], "around": "run"})
        assert doc["robot"]["region"] == expected, name
        task = arm_task_from_dict(doc)
        del doc["robot"]["region"]
        assert task.region == PostureRegion(**expected)
        assert dataclasses.replace(task, region=None) == arm_task_from_dict(doc), name


# -- to_dict / from_dict ---------------------------------------------------------------------------------
def test_the_intervals_round_trip_and_from_dict_checks(stated) -> None:
    _, iv = stated
    d = json.loads(json.dumps(iv.to_dict()))
    assert AxisIntervals.from_dict(d) == iv
    assert PostureRegion(**iv.region.to_dict()) == iv.region
    cases = [
        ({k: v for k, v in d.items() if k != "gamma"}, r"^intervals.gamma: expected a value, got nothing"),
        ({**d, "gamma": [1.0, 0.5]}, r"^intervals.gamma: expected an interval \[lo, hi\] with lo <= hi"),
        ({**d, "gain": [1.0]}, r"^intervals.gain: expected a list of 2 numbers"),
        ({**d, "extra": 1}, r"^intervals.extra: expected one of region"),
        ({**d, "region": {"radius": 0.02, "points": 2, "around": "q0"}}, r"^intervals.region: expected radius"),
        ({**d, "region": {"radius": 0.02, "points": 3}}, r"^intervals.region.around: expected .*got nothing"),
        ({**d, "run_inside": False}, r"^intervals.run_inside: expected true exactly when run_excursion is 0"),
        ({**d, "run_inside": 1}, r"^intervals.run_inside: expected true, false or null"),
        ({**d, "samples": 0}, r"^intervals.samples: expected a positive integer"),
        ({**d, "coupling": -1.0}, r"^intervals.coupling: expected a finite number >= 0"),
        ({**d, "margins": {"mass": 1.0}}, r"^intervals.margins: expected keys among"),
        ({**d, "method": ""}, r"^intervals.method: expected a sentence"),
    ]
    for bad, match in cases:
        with pytest.raises(ScenarioError, match=match):
            AxisIntervals.from_dict(bad)
