"""Scenarios: the model, its switching laws and the run, read from TOML and validated.

The TOML schema (every table and key is checked; unknown names are rejected with the
closest valid name)::

    [impedance]              # M_d, B_d, K_d, ff (eq. 11)
    mass, damping, stiffness, feedforward
    [environment]            # K_e, B_e, x_e (eq. 15)
    stiffness, damping, surface, contact = "linear" | "unilateral"
    [switching.mass]         # law (39), optional
    min, max
    [switching.feedforward]  # law (56), optional
    min, max, sliding = "allow" | "skip" | "readjust-paper" | "readjust-midpoint"
    [switching.stiffness]    # law (52), optional, analysis only
    min, max
    [simulation]
    duration, initial_position, initial_velocity
    sample_rate, robot_mass  # optional: the sampled-data loop (hybrid.sampled), together
    [noise]                  # optional, needs sample_rate: accelerometer noise, eq. (49)
    axis = "x" | "y" | "z", bandwidth, seed, density (optional)
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import rules
from . import validate as check
from .errors import ScenarioError
from .example_files import EXAMPLE_PREFIX, example_path
from .model import (
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    StiffnessSwitching,
    SwitchingLaw,
)
from .noise import AccelerometerNoise

__all__ = ["Scenario", "EnvironmentBox", "as_scenario", "load_scenario", "load_scenario_box", "scenario_from_dict",
           "scenario_box_from_dict", "edit_document"]

_LAW_TABLES = {"mass": MassSwitching, "feedforward": FeedforwardSwitching, "stiffness": StiffnessSwitching}
_SCHEMA: dict[str, tuple[str, ...]] = {
    "impedance": ("mass", "damping", "stiffness", "feedforward"),
    "environment": ("stiffness", "damping", "surface", "contact"),
    "switching.mass": ("min", "max"),
    "switching.feedforward": ("min", "max", "sliding"),
    "switching.stiffness": ("min", "max"),
    "simulation": ("duration", "initial_position", "initial_velocity", "sample_rate", "robot_mass"),
    "noise": ("axis", "bandwidth", "seed", "density"),
}
_REQUIRED: dict[str, tuple[str, ...]] = {
    "impedance": ("mass", "damping", "stiffness", "feedforward"),
    "environment": ("stiffness", "damping"),
    "switching.mass": ("min", "max"),
    "switching.feedforward": ("min", "max"),
    "switching.stiffness": ("min", "max"),
    "simulation": ("duration",),
    "noise": ("axis", "bandwidth", "seed"),
}
_TOP_LEVEL = ("impedance", "environment", "switching", "simulation", "noise")


@dataclass(frozen=True)
class Scenario:
    """One run of the 1-DOF model: impedance, environment, switching laws, initial state.

    Parameters
    ----------
    impedance, environment
        The model of eqs. (11) and (15).
    switching
        The switching laws, at most one per parameter (mass, feedforward, stiffness); they
        compose (e.g. mass and feedforward switched together). Empty for no switching.
    duration
        Length of the run [s], > 0.
    initial_position, initial_velocity
        x(0) [m] and xdot(0) [m/s]. The paper's runs start at rest on the surface.
    sampling
        A :class:`~hybrid.sampled.Sampling` (sample rate and the robot's real inertia) to run
        the sampled-data loop of :mod:`hybrid.sampled` instead of the ideal impedance;
        ``None`` (the default) for the ideal, continuous model.
    noise
        An :class:`~hybrid.noise.AccelerometerNoise` on the sampled acceleration; needs
        ``sampling``.

    See Also
    --------
    hybrid.load_scenario : A scenario from a TOML file.
    hybrid.scenario_from_dict : A scenario from the dict of the TOML tables.
    hybrid.simulate : Run it.

    Examples
    --------
    >>> from hybrid import Environment, Impedance, MassSwitching, Scenario, load_scenario
    >>> scenario = Scenario(Impedance(mass=10.0, damping=10.0, stiffness=0.0, feedforward=1000.0),
    ...                     Environment(stiffness=1.0e5, damping=10.0), (MassSwitching(10.0, 20.0),))
    >>> scenario == load_scenario("example:paper_mass")
    True
    >>> scenario.to_dict()["switching"]
    {'mass': {'min': 10.0, 'max': 20.0}}
    """

    impedance: Impedance
    environment: Environment
    switching: tuple[SwitchingLaw, ...] = field(default=())
    duration: float = 0.5
    initial_position: float = 0.0
    initial_velocity: float = 0.0
    sampling: Sampling | None = None
    noise: AccelerometerNoise | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.impedance, Impedance):
            raise ScenarioError("impedance", "an Impedance", type(self.impedance).__name__)
        if not isinstance(self.environment, Environment):
            raise ScenarioError("environment", "an Environment", type(self.environment).__name__)
        laws = tuple(self.switching) if isinstance(self.switching, Sequence) else (self.switching,)
        seen: set[type] = set()
        for law in laws:
            if not isinstance(law, (MassSwitching, FeedforwardSwitching, StiffnessSwitching)):
                raise ScenarioError("switching", "MassSwitching, FeedforwardSwitching or StiffnessSwitching",
                                    type(law).__name__)
            if type(law) in seen:
                raise ScenarioError("switching", "at most one law per parameter", f"two {type(law).__name__}")
            seen.add(type(law))
        object.__setattr__(self, "switching", laws)
        # the force reference in the band of law (56), the duration, the initial state (hybrid.rules)
        known = {"impedance.feedforward": self.impedance.feedforward}
        for law in laws:
            if isinstance(law, FeedforwardSwitching):
                known["switching.feedforward.min"], known["switching.feedforward.max"] = law.ff_min, law.ff_max
        rules.apply(self, "Scenario", known)
        if self.sampling is not None:

            if not isinstance(self.sampling, Sampling):
                raise ScenarioError("sampling", "a Sampling", type(self.sampling).__name__)
            self.sampling.check_laws(laws)
        if self.noise is not None:
            if not isinstance(self.noise, AccelerometerNoise):
                raise ScenarioError("noise", "an AccelerometerNoise", type(self.noise).__name__)
            if self.sampling is None:
                raise ScenarioError("noise", "no noise without simulation.sample_rate (the noise is that of the "
                                    "sampled acceleration measurement)", "a noise table")

    def law(self, kind: type) -> Any:
        """The switching law of class ``kind``, or ``None``."""
        for law in self.switching:
            if isinstance(law, kind):
                return law
        return None

    @property
    def mass_law(self) -> MassSwitching | None:
        """The mass law (39), or ``None`` when the mass is not switched."""
        return self.law(MassSwitching)

    @property
    def feedforward_law(self) -> FeedforwardSwitching | None:
        """The feedforward law (56), or ``None`` when the feedforward is not switched."""
        return self.law(FeedforwardSwitching)

    @property
    def stiffness_law(self) -> StiffnessSwitching | None:
        """The stiffness law (52), or ``None`` when the stiffness is not switched."""
        return self.law(StiffnessSwitching)

    def to_dict(self) -> dict[str, Any]:
        """The scenario as the nested dict of its TOML schema."""
        imp, env = self.impedance, self.environment
        switching: dict[str, Any] = {}
        if self.mass_law:
            switching["mass"] = {"min": self.mass_law.m_min, "max": self.mass_law.m_max}
        if self.feedforward_law:
            law = self.feedforward_law
            switching["feedforward"] = {"min": law.ff_min, "max": law.ff_max, "sliding": law.sliding}
        if self.stiffness_law:
            switching["stiffness"] = {"min": self.stiffness_law.k_min, "max": self.stiffness_law.k_max}
        out: dict[str, Any] = {
            "impedance": {"mass": imp.mass, "damping": imp.damping, "stiffness": imp.stiffness,
                          "feedforward": imp.feedforward},
            "environment": {"stiffness": env.stiffness, "damping": env.damping, "surface": env.surface,
                            "contact": env.contact},
        }
        if switching:
            out["switching"] = switching
        out["simulation"] = {"duration": self.duration, "initial_position": self.initial_position,
                             "initial_velocity": self.initial_velocity}
        if self.sampling is not None:
            out["simulation"].update(self.sampling.to_dict())
        if self.noise is not None:
            out["noise"] = self.noise.to_dict()
        return out


@dataclass(frozen=True)
class EnvironmentBox:
    """Intervals of environment stiffness and damping, for robust certificates.

    Written in the scenario as ``stiffness = [1.0e4, 1.0e6]`` (a number is a degenerate
    interval). ``vertices`` are the four corners ``(K_e, B_e)``.

    See Also
    --------
    hybrid.load_scenario_box : A scenario with its box.
    proofs.certify : Certifies every environment of the box.

    Examples
    --------
    >>> from hybrid import EnvironmentBox
    >>> box = EnvironmentBox(stiffness=(1.0e4, 1.0e6), damping=(5.0, 50.0))
    >>> len(box.vertices)
    4
    """

    stiffness: tuple[float, float]
    damping: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping"):
            lo, hi = getattr(self, name)
            lo = check.number(f"environment.{name}[0]", lo, nonnegative=True)
            hi = check.number(f"environment.{name}[1]", hi, nonnegative=True)
            check.ordered(f"environment.{name}[0]", lo, f"environment.{name}[1]", hi)
            object.__setattr__(self, name, (lo, hi))

    @property
    def vertices(self) -> tuple[tuple[float, float], ...]:
        """The corners ``(K_e, B_e)`` of the box, duplicates removed (one for a point)."""
        (k0, k1), (b0, b1) = self.stiffness, self.damping
        return tuple(dict.fromkeys(((k0, b0), (k0, b1), (k1, b0), (k1, b1))))

    @property
    def is_point(self) -> bool:
        """Both intervals are degenerate: the box is a single environment."""
        return self.stiffness[0] == self.stiffness[1] and self.damping[0] == self.damping[1]

    def to_dict(self) -> dict[str, list[float]]:
        """The box as JSON: ``{"stiffness": [lo, hi], "damping": [lo, hi]}``."""
        return {"stiffness": list(self.stiffness), "damping": list(self.damping)}

    def nominal(self) -> tuple[float, float]:
        """The nominal point ``(K_e, B_e)``: the geometric mean of a positive stiffness interval (the
        arithmetic one from 0), the midpoint of the damping interval; a point is itself. No overflow
        near 1e308."""
        (k0, k1), (b0, b1) = self.stiffness, self.damping
        K = k0 if k0 == k1 else (k0**0.5 * k1**0.5 if k0 > 0.0 else 0.5 * k0 + 0.5 * k1)
        return K, (b0 if b0 == b1 else 0.5 * b0 + 0.5 * b1)


def _table(data: Mapping[str, Any], name: str, required: bool) -> Mapping[str, Any] | None:
    value = data.get(name.split(".")[-1])
    if value is None:
        if required:
            raise ScenarioError(f"[{name}]", "a table", "nothing (the table is missing)")
        return None
    if not isinstance(value, Mapping):
        raise ScenarioError(name, "a table", type(value).__name__)
    check.reject_unknown(name, value, _SCHEMA[name])
    for key in _REQUIRED[name]:
        if key not in value:
            raise ScenarioError(f"{name}.{key}", "a value", "nothing (the key is missing)")
    return value


def edit_document(doc: Mapping[str, Any], edits: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the scenario document ``doc`` (:meth:`Scenario.to_dict`) with the values of
    ``edits`` at their dotted keys (``"impedance.mass"``); the tables on the paths are copied."""
    out = dict(doc)
    for key, value in edits.items():
        *path, leaf = key.split(".")
        table = out
        for name in path:
            table[name] = dict(table[name])
            table = table[name]
        table[leaf] = value
    return out


def scenario_from_dict(data: Mapping[str, Any]) -> Scenario:
    """Build a :class:`Scenario` from the nested dict of the TOML schema, validating it all.

    Raises
    ------
    ScenarioError
        On the first invalid field, naming it, what was expected and what was given.

    See Also
    --------
    hybrid.load_scenario : The same, from a TOML file or an embedded example.
    hybrid.Scenario.to_dict : The inverse: the dict of a scenario.
    hybrid.scenario_box_from_dict : A dict whose environment may be intervals.

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["switching"]["mass"]["max"] = 50.0
    >>> scenario_from_dict(doc).switching
    (MassSwitching(m_min=10.0, m_max=50.0),)
    >>> doc["environment"]["stiffness"] = -1.0
    >>> scenario_from_dict(doc)
    Traceback (most recent call last):
        ...
    hybrid.errors.ScenarioError: environment.stiffness: expected a finite number >= 0, got -1.0
    """
    if not isinstance(data, Mapping):
        raise ScenarioError("scenario", "a table", type(data).__name__)
    check.reject_unknown("", data, _TOP_LEVEL)
    imp = _table(data, "impedance", True)
    env = _table(data, "environment", True)
    sim = _table(data, "simulation", True)
    assert imp is not None and env is not None and sim is not None
    impedance = Impedance(imp["mass"], imp["damping"], imp["stiffness"], imp["feedforward"])
    environment = Environment(env["stiffness"], env["damping"], env.get("surface", 0.0),
                              env.get("contact", "linear"))
    laws: list[SwitchingLaw] = []
    switching = data.get("switching")
    if switching is not None:
        if not isinstance(switching, Mapping):
            raise ScenarioError("switching", "a table of laws", type(switching).__name__)
        check.reject_unknown("switching", switching, tuple(_LAW_TABLES))
        for kind in _LAW_TABLES:
            table = _table(switching, f"switching.{kind}", False)
            if table is None:
                continue
            if kind == "feedforward":
                laws.append(FeedforwardSwitching(table["min"], table["max"], table.get("sliding", "allow")))
            else:
                laws.append(_LAW_TABLES[kind](table["min"], table["max"]))
    sampling, noise = _sampling(data, sim)
    return Scenario(impedance, environment, tuple(laws), sim["duration"],
                    sim.get("initial_position", 0.0), sim.get("initial_velocity", 0.0), sampling, noise)


def _sampling(data: Mapping[str, Any], sim: Mapping[str, Any]) -> tuple[Any, AccelerometerNoise | None]:
    """The optional ``simulation.sample_rate`` / ``robot_mass`` pair and the ``[noise]`` table."""
    rate, robot_mass = sim.get("sample_rate"), sim.get("robot_mass")
    sampling = None
    if rate is None:
        if robot_mass is not None:
            raise ScenarioError("simulation.robot_mass", "no robot_mass without simulation.sample_rate (the robot's "
                                "real inertia enters the sampled-data loop only)", robot_mass)
    else:

        if robot_mass is None:
            raise ScenarioError("simulation.robot_mass", "a finite number > 0 (the robot's real inertia along the "
                                "normal, needed with sample_rate)", "nothing (the key is missing)")
        sampling = Sampling(rate, robot_mass)
    table = _table(data, "noise", False)
    if table is None:
        return sampling, None
    if sampling is None:
        raise ScenarioError("noise", "no [noise] table without simulation.sample_rate (the noise is that of the "
                            "sampled acceleration measurement)", "a [noise] table")
    return sampling, AccelerometerNoise(table["axis"], table["bandwidth"], table["seed"], table.get("density"))


def scenario_box_from_dict(data: Mapping[str, Any]) -> tuple[Scenario, EnvironmentBox]:
    """Like :func:`scenario_from_dict`, but ``environment.stiffness`` and ``damping`` may be
    intervals ``[lo, hi]``. The scenario gets the nominal values (geometric mean of a positive
    stiffness interval, midpoint of the damping interval).

    See Also
    --------
    hybrid.load_scenario_box : The same, from a TOML file or an embedded example.
    hybrid.scenario_from_dict : A dict with one environment.

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_box_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["environment"]["stiffness"] = [1.0e4, 1.0e6]
    >>> scenario, box = scenario_box_from_dict(doc)
    >>> box.stiffness, box.damping
    ((10000.0, 1000000.0), (10.0, 10.0))
    >>> round(scenario.environment.stiffness)  # the geometric mean of the stiffness interval
    100000
    """
    env = data.get("environment") if isinstance(data, Mapping) else None
    if not isinstance(env, Mapping):
        scenario_from_dict(data)  # raises the error of the missing or invalid table
        raise ScenarioError("[environment]", "a table", "nothing")
    env = dict(env)
    bounds = {}
    for name in ("stiffness", "damping"):
        value = env.get(name)
        if isinstance(value, list):
            if len(value) != 2:
                raise ScenarioError(f"environment.{name}", "a number or an interval [lo, hi]",
                                    f"a list of {len(value)} items")
            bounds[name] = (value[0], value[1])
        elif value is not None:
            bounds[name] = (value, value)
    box = EnvironmentBox(bounds.get("stiffness", (0.0, 0.0)), bounds.get("damping", (0.0, 0.0)))
    nominal = box.nominal()
    if "stiffness" in bounds:
        env["stiffness"] = nominal[0]
    if "damping" in bounds:
        env["damping"] = nominal[1]
    return scenario_from_dict({**data, "environment": env}), box


MAX_SCENARIO_BYTES = 16 << 20
"""A scenario file is read up to this size (``/dev/zero`` is not a scenario)."""


def read_toml(path: Path) -> dict:
    """The TOML document of the file ``path`` (UTF-8, at most :data:`MAX_SCENARIO_BYTES`).

    Raises
    ------
    ScenarioError
        Naming ``scenario file``: unreadable, too large, not UTF-8, not TOML, or nested too deeply.
    """
    raw = check.read_bounded(path, "scenario file", "file", MAX_SCENARIO_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError("scenario file", "UTF-8 text", f"'{path}' (invalid byte at {err.start})") from err
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError("scenario file", "valid TOML", f"'{path}' ({err})") from err
    except RecursionError as err:
        raise ScenarioError("scenario file", "TOML of reasonable nesting depth", f"'{path}'") from err


def scenario_source(path: str | Path) -> Path:
    """The file of ``path``, or of the embedded example ``"example:NAME"``."""
    if isinstance(path, str) and path.startswith(EXAMPLE_PREFIX):
        return example_path(path)
    return Path(path)


def load_scenario_box(path: str | Path) -> tuple[Scenario, EnvironmentBox]:
    """Read a scenario whose environment stiffness and damping may be intervals (a file, or
    ``"example:NAME"``).

    See Also
    --------
    hybrid.scenario_box_from_dict : The same, from a dict.
    hybrid.load_scenario : A scenario with one environment.
    proofs.certify : Certify a scenario over its box.

    Examples
    --------
    >>> from hybrid import load_scenario_box
    >>> scenario, box = load_scenario_box("example:paper_mass_robust")
    >>> box
    EnvironmentBox(stiffness=(10000.0, 1000000.0), damping=(5.0, 50.0))
    >>> scenario.environment.stiffness, scenario.environment.damping  # the box's nominal point
    (100000.0, 27.5)
    """
    return scenario_box_from_dict(read_toml(scenario_source(path)))


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file, or the embedded example ``"example:NAME"``
    (``impswitch examples`` lists them).

    Raises
    ------
    ScenarioError
        When the file cannot be read, is not valid UTF-8 TOML, any field is invalid, or there is
        no example of that name.

    See Also
    --------
    hybrid.scenario_from_dict : The same validation, of a dict of the TOML tables.
    hybrid.load_scenario_box : A scenario whose environment is a box of intervals.
    hybrid.example_names : The names of the embedded examples.
    hybrid.simulate : Run the scenario.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> scenario = load_scenario("example:paper_mass")
    >>> scenario.impedance
    Impedance(mass=10.0, damping=10.0, stiffness=0.0, feedforward=1000.0)
    >>> scenario.switching
    (MassSwitching(m_min=10.0, m_max=20.0),)

    A misspelt name is refused with one line that names the field:

    >>> from hybrid import ScenarioError
    >>> try:
    ...     load_scenario("example:paper_mas")
    ... except ScenarioError as error:
    ...     print(error)
    example: expected the name of an embedded example, got 'paper_mas' (did you mean 'paper_mass'?)
    """
    return scenario_from_dict(read_toml(scenario_source(path)))


def as_scenario(value: Any, name: str = "scenario", also: tuple[type, ...] = ()) -> Any:
    """The scenario an entry point is given: a :class:`Scenario` (or an instance of one of ``also``)
    as it is, a scenario file path or ``"example:NAME"`` read by :func:`load_scenario`.

    Raises
    ------
    TypeError
        For anything else, naming the argument ``name`` and what is expected.
    ScenarioError
        When the file or example cannot be read or is invalid (:func:`load_scenario`).
    """
    if isinstance(value, str | os.PathLike):
        return load_scenario(value)
    if isinstance(value, (Scenario, *also)):
        return value
    kinds = ", ".join(["a Scenario", *(f"a {t.__name__}" for t in also)])
    raise TypeError(f"{name}: expected {kinds}, a scenario file path or 'example:NAME', got {type(value).__name__}")


def load_example(name: str) -> Scenario:
    """Load the embedded example ``name`` (``load_scenario("example:" + name)``).

    See Also
    --------
    hybrid.load_scenario : Files and ``"example:NAME"`` alike.
    hybrid.example_names : The names it accepts.

    Examples
    --------
    >>> from hybrid import load_example, load_scenario
    >>> load_example("paper_mass") == load_scenario("example:paper_mass")
    True
    """
    return load_scenario(EXAMPLE_PREFIX + name.removeprefix(EXAMPLE_PREFIX))
