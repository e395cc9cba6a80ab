"""The rule table called two ways: ``validate_columns`` row by row against ``scenario_from_dict``."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_batch import paper_family

from analysis.sweep import _numeric_leaves, parse_vary
from hybrid import (
    AccelerometerNoise,
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    ScenarioError,
    StiffnessSwitching,
    load_scenario,
    rules,
    scenario_from_dict,
    validate_columns,
)
from hybrid.validate import reject_unknown

_EXAMPLE_FILES = [p for p in sorted(EXAMPLES.glob("*.toml"))
                  if "robust" not in p.stem and "robot" not in tomllib.loads(p.read_text())]


def _set(doc: Mapping[str, Any], key: str, value: object) -> dict[str, Any]:
    """A copy of ``doc`` with the dotted ``key`` set to ``value`` (the tables on the path copied)."""
    out = dict(doc)
    *path, leaf = key.split(".")
    table = out
    for name in path:
        table[name] = dict(table[name])
        table = table[name]
    table[leaf] = value
    return out


def row_document(base: Scenario, values: Mapping[str, np.ndarray], row: int) -> dict[str, Any]:
    """The document of row ``row``: ``base.to_dict()`` with each key set to ``values[key][row].item()``."""
    doc = base.to_dict()
    for key, column in values.items():
        doc = _set(doc, key, np.asarray(column)[row].item())
    return doc


def disagreements(base: Scenario, values: Mapping[str, np.ndarray]) -> list[tuple[int, str | None, str | None]]:
    """The rows where ``validate_columns`` and ``scenario_from_dict`` disagree: ``(row, scalar, columns)``
    messages (``None`` for valid); a valid row whose columns are not the built scenario's numbers counts too."""
    cols = validate_columns(base, values)
    n = len(cols)
    assert cols.valid.shape == (n,) and cols.valid.dtype == bool
    assert cols.invalid.tolist() == np.flatnonzero(~cols.valid).tolist()
    assert len(cols.messages) == len(cols.faults) == cols.invalid.size
    out = []
    for row in range(n):
        try:
            sc = scenario_from_dict(row_document(base, values, row))
        except ScenarioError as err:
            expected, field = str(err), err.field
        else:
            expected, field = None, None
        got = cols.message(row)
        if got != expected:
            out.append((row, expected, got))
        elif expected is None:
            built = _numeric_leaves(sc.to_dict())
            row_values = {k: float(c[row]) for k, c in cols.columns.items()}
            if {k: float(v) for k, v in built.items()} != row_values:
                out.append((row, "columns", f"{row_values} != {built}"))
        else:
            assert cols.faults[int(np.searchsorted(cols.invalid, row))] == field
    return out


# -- random bases and columns ---------------------------------------------------------------------------------
@st.composite
def rich_scenarios(draw: st.DrawFn) -> Scenario:
    """Any structure the schema allows: every law (stiffness too), any sliding policy, a surface, a
    stiffness K_d, the sampled loop with or without noise (and its density)."""
    pos = st.floats(1e-3, 1e3)
    nonneg = st.one_of(st.just(0.0), st.floats(1e-3, 1e6))
    kinds = draw(st.sets(st.sampled_from(["mass", "feedforward", "stiffness"])))
    sampled = "stiffness" not in kinds and draw(st.booleans())
    laws: list = []
    ff = draw(st.floats(-2e3, 2e3))
    if "mass" in kinds:
        m = draw(pos)
        laws.append(MassSwitching(m, m * draw(st.floats(1.0, 5.0))))
    if "feedforward" in kinds:
        lo = draw(st.floats(-2e3, 2e3))
        hi = lo + draw(st.one_of(st.just(0.0), st.floats(0.0, 1e3)))
        ff = draw(st.sampled_from([lo, hi, 0.5 * (lo + hi)]))
        policy = "allow" if sampled else draw(st.sampled_from(["allow", "skip", "readjust-paper",
                                                               "readjust-midpoint"]))
        laws.append(FeedforwardSwitching(lo, hi, policy))
    if "stiffness" in kinds:
        k = draw(nonneg)
        laws.append(StiffnessSwitching(k, k + draw(nonneg)))
    sampling = Sampling(draw(st.floats(1.0, 1e5)), draw(pos)) if sampled else None
    noise = None
    if sampled and draw(st.booleans()):
        noise = AccelerometerNoise(draw(st.sampled_from("xyz")), draw(pos), draw(st.integers(0, 2**40)),
                                   draw(st.one_of(st.none(), pos)))
    return Scenario(Impedance(draw(pos), draw(nonneg), draw(nonneg), ff),
                    Environment(draw(nonneg), draw(nonneg), draw(st.floats(-1.0, 1.0)),
                                draw(st.sampled_from(["linear", "unilateral"]))),
                    tuple(draw(st.permutations(laws))), draw(pos), draw(st.floats(-1.0, 1.0)),
                    draw(st.floats(-2.0, 2.0)), sampling, noise)


bases = st.one_of(rich_scenarios(), rich_scenarios(), paper_family().map(lambda batch: batch[0]),
                  st.sampled_from(_EXAMPLE_FILES).map(load_scenario))
SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1.0, -1.0, 1e308, -1e308, 5e-324, -5e-324]


@st.composite
def column_values(draw: st.DrawFn, base: Scenario) -> dict[str, np.ndarray]:
    """1 to 3 numeric keys of ``base`` and ``n`` rows each: near the base's own numbers (so that
    the ordered pairs and the band are crossed and met exactly), special values, anything; as float64,
    float32, int64 or int32 arrays."""
    leaves = _numeric_leaves(base.to_dict())
    pool = sorted({float(v) for v in leaves.values()} | {0.0, 1.0, -1.0}, key=repr)
    keys = draw(st.lists(st.sampled_from(sorted(leaves)), min_size=1, max_size=3, unique=True))
    n = draw(st.integers(0, 12))
    out = {}
    for key in keys:
        dtype = draw(st.sampled_from([np.float64, np.float64, np.float64, np.float32, np.int64, np.int32]))
        if np.issubdtype(dtype, np.integer):
            element = st.one_of(st.integers(-1000, 1000), st.sampled_from([int(v) for v in pool if abs(v) < 2**31]))
        else:
            width = 32 if dtype == np.float32 else 64
            element = st.one_of(
                st.sampled_from(pool), st.sampled_from(SPECIAL), st.floats(width=width),
                st.builds(lambda v, f: v * f, st.sampled_from(pool), st.floats(-3.0, 3.0)),
                st.builds(lambda v, d: v + d, st.sampled_from(pool), st.sampled_from([-1e-9, 1e-9, -1.0, 1.0])))
        with np.errstate(over="ignore"):  # float32: a huge double becomes inf, an invalid row
            out[key] = np.array(draw(st.lists(element, min_size=n, max_size=n)), dtype=dtype)
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_columns_agree_with_scenario_from_dict_row_by_row(data: st.DataObject) -> None:
    base = data.draw(bases, label="base")
    values = data.draw(column_values(base), label="values")
    assert disagreements(base, values) == []


def test_the_agreement_check_can_fail(monkeypatch: pytest.MonkeyPatch) -> None:
    """Rules evaluated out of the order of ``scenario_from_dict`` (the band before the masses) give
    another message for a row that breaks both, and the comparison sees it."""
    base = load_scenario(EXAMPLES / "fig09b_ffmax1200.toml")
    values = {"impedance.mass": np.array([1.0, -1.0]), "switching.feedforward.max": np.array([2000.0, 0.0])}
    assert disagreements(base, values) == []
    band = next(r for r in rules.RULES if isinstance(r, rules.Band))
    monkeypatch.setattr(rules, "RULES", (band, *(r for r in rules.RULES if r is not band)))
    assert [row for row, _, _ in disagreements(base, values)] == [1]


SAMPLED = Scenario(Impedance(10.0, 10.0, 5.0, 1100.0), Environment(1.0e5, 10.0, 0.001, "unilateral"),
                   (MassSwitching(5.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)), 0.05, -0.001, 0.1,
                   Sampling(1.0e4, 8.0), AccelerometerNoise("z", 1.0e4, 3, 300.0))
STIFFNESS = Scenario(Impedance(10.0, 10.0, 5.0, 1100.0), Environment(1.0e5, 10.0),
                     (StiffnessSwitching(0.0, 100.0), FeedforwardSwitching(1000.0, 1200.0, "skip")), 0.05)


@pytest.mark.parametrize("index", range(len(rules.RULES)))
def test_every_rule_is_met_and_broken_as_the_scalar_path_says(index: int) -> None:
    """Each rule of the table, on a base that has its fields, passed and failed (a row each)."""
    rule = rules.RULES[index]
    base = next(b for b in (SAMPLED, STIFFNESS) if set(rule.fields) <= set(_numeric_leaves(b.to_dict())))
    leaves = _numeric_leaves(base.to_dict())
    if isinstance(rule, rules.Check):
        bad = np.array([-1, 2]) if rule.field == "noise.seed" else np.array([math.nan, leaves[rule.field]])
        values = {rule.field: bad}
    elif isinstance(rule, rules.Ordered):
        values = {rule.lo: np.array([leaves[rule.hi] + 1.0, leaves[rule.lo]])}
    else:
        values = {rule.value: np.array([leaves[rule.hi] + 1.0, leaves[rule.lo]])}
    cols = validate_columns(base, values)
    assert cols.valid.tolist() == [False, True] and cols.faults == (rule.fields[0],)
    assert disagreements(base, values) == []


def test_invalid_rows_read_as_a_sweep_reports_them() -> None:
    """``impswitch sweep``'s chunks (:func:`analysis.sweep.run_chunk`) say ``invalid: <message>`` for
    exactly the rows ``validate_columns`` marks invalid, with its messages."""
    from analysis.sweep import Chunk, run_chunk

    base = load_scenario(EXAMPLES / "fig09b_ffmax1200.toml")
    ff_max, ke = np.meshgrid(np.linspace(800.0, 1400.0, 4), np.array([-1.0, 0.0, 1.0e5]), indexing="ij")
    values = {"switching.feedforward.max": ff_max.ravel(), "environment.stiffness": ke.ravel()}
    points = tuple(zip(*(v.tolist() for v in values.values()), strict=True))
    rows = run_chunk(Chunk(base.to_dict(), tuple(values), points, ("final_force_error",)))
    cols = validate_columns(base, values)
    assert [status for _, status, _ in rows] == ["ok" if cols.valid[i] else f"invalid: {cols.message(i)}"
                                                 for i in range(len(cols))]
    assert 0 < cols.invalid.size < len(cols)


def test_examples_every_numeric_leaf_is_a_column() -> None:
    """The table covers every number a sweep can vary (``parse_vary``'s keys), for each example."""
    for path in _EXAMPLE_FILES:
        base = load_scenario(path)
        doc = base.to_dict()
        leaves = _numeric_leaves(doc)
        cols = validate_columns(base, {next(iter(leaves)): np.zeros(3)})
        assert set(cols.columns) == set(leaves) and set(leaves) <= set(rules.FIELDS)
        for key in cols.columns:
            parse_vary(f"{key}=1:2:2", doc)
            assert cols[key].dtype == np.float64 and cols[key].shape == (3,)


def test_columns_broadcast_the_base_and_copy_the_varied() -> None:
    base = load_scenario(EXAMPLES / "paper_mass.toml")
    given_mass = np.array([1, 2, 0, -3], dtype=np.int64)
    cols = validate_columns(base, {"impedance.mass": given_mass})
    assert cols["impedance.mass"].tolist() == [1.0, 2.0, 0.0, -3.0] and cols["impedance.mass"].dtype == np.float64
    assert cols["environment.stiffness"].tolist() == [1.0e5] * 4
    assert cols.valid.tolist() == [True, True, False, False]
    assert cols.messages == ("impedance.mass: expected a finite number > 0, got 0",
                             "impedance.mass: expected a finite number > 0, got -3")  # ints as given
    assert cols.message(0) is None and cols.message(3) == cols.messages[1] and cols.faults == ("impedance.mass",) * 2


def test_not_finite_values_are_invalid_rows_with_the_scalar_message() -> None:
    base = load_scenario(EXAMPLES / "fig09b_ffmax1200.toml")
    values = {"switching.feedforward.min": np.array([math.nan, math.inf, -math.inf, 1000.0, 1100.0])}
    cols = validate_columns(base, values)
    assert cols.valid.tolist() == [False, False, False, True, False]
    for row, message in zip(cols.invalid, cols.messages, strict=True):
        with pytest.raises(ScenarioError) as info:
            scenario_from_dict(row_document(base, values, int(row)))
        assert str(info.value) == message
    assert cols.messages[0] == "switching.feedforward.min: expected a finite number, got nan"
    assert cols.messages[3].startswith("impedance.feedforward: expected the force reference inside the band")


def test_a_float_seed_is_invalid_as_in_a_sweep() -> None:
    """A sweep writes floats: ``noise.seed = 3.0`` is not an integer (an int array is)."""
    base = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0), (), 0.05,
                    sampling=Sampling(1.0e4, 10.0), noise=AccelerometerNoise("z", 1.0e4, 7))
    cols = validate_columns(base, {"noise.seed": np.array([3.0, 4.0])})
    assert cols.messages == ("noise.seed: expected an integer >= 0, got float 3.0",
                             "noise.seed: expected an integer >= 0, got float 4.0")
    cols = validate_columns(base, {"noise.seed": np.array([3, -4])})
    assert cols.valid.tolist() == [True, False]
    assert cols.messages == ("noise.seed: expected an integer >= 0, got int -4",)


def test_no_rows() -> None:
    cols = validate_columns(load_scenario(EXAMPLES / "paper_mass.toml"), {"impedance.mass": np.array([])})
    assert len(cols) == 0 and cols.invalid.size == 0 and cols["impedance.damping"].shape == (0,)


# -- bad input -----------------------------------------------------------------------------------------------------
MASS = EXAMPLES / "paper_mass.toml"


def _error(values: object, base: object = None) -> str:
    with pytest.raises(ValueError) as info:
        validate_columns(load_scenario(MASS) if base is None else base, values)  # type: ignore[arg-type]
    assert isinstance(info.value, ScenarioError)
    message = str(info.value)
    assert "\n" not in message and ": expected " in message and ", got " in message
    return message


def test_an_unknown_key_suggests_the_closest_numeric_field() -> None:
    base = load_scenario(MASS)
    message = _error({"impedance.mas": np.ones(2)})
    leaves = list(validate_columns(base, {"impedance.mass": np.ones(1)}).columns)
    with pytest.raises(ScenarioError) as info:
        reject_unknown("", {"impedance.mas": None}, leaves)
    assert message == str(info.value)  # the style of the document's unknown keys, word for word
    assert message.startswith("impedance.mas: expected one of impedance.mass, ") and \
        message.endswith("got an unknown key (did you mean 'impedance.mass'?)")
    assert _error({"bogus": np.ones(2)}).startswith("bogus: expected one of impedance.mass")


@pytest.mark.parametrize("key,words", [
    ("environment.contact", "environment.contact: expected a numeric field to vary (one of impedance.mass"),
    ("impedance", "impedance: expected a numeric field to vary"),
    ("switching.feedforward.min", "switching.feedforward.min: expected a numeric field of the base scenario"),
    ("noise.density", "noise.density: expected a numeric field of the base scenario"),
])
def test_a_key_that_is_not_a_numeric_field_of_the_base(key: str, words: str) -> None:
    message = _error({key: np.ones(2)})
    assert message.startswith(words)


@pytest.mark.parametrize("given,words", [
    (np.ones((2, 2)), "switching.mass.max: expected a 1-D array of numbers, got an array of shape (2, 2)"),
    (np.float64(3.0), "switching.mass.max: expected a 1-D array of numbers, got an array of shape ()"),
    (np.array([True, False]), "switching.mass.max: expected a 1-D array of numbers (integer or float dtype), "
                              "got dtype bool"),
    (np.array([1 + 2j]), "got dtype complex128"),
    (np.array(["10"]), "got dtype <U2"),
    (np.array([10.0, None]), "got dtype object"),
    (np.ones(3), "switching.mass.max: expected an array of the length of impedance.mass, 2, got length 3"),
])
def test_bad_arrays_are_named(given: object, words: str) -> None:
    assert words in _error({"impedance.mass": np.ones(2), "switching.mass.max": given})


def test_no_columns_or_no_scenario() -> None:
    assert _error({}) == "values: expected at least one column, got none"
    assert _error([("impedance.mass", np.ones(2))]).startswith("values: expected a mapping")
    assert _error({"impedance.mass": np.ones(2)}, base=load_scenario(MASS).to_dict()) == \
        "base: expected a Scenario, got dict"
