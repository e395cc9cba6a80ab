"""The specification file of ``impswitch tune`` (:func:`load_spec`): robot, environment box,
requirements, decision ranges and search settings, each field validated with a one-line message.

The format is documented in ``docs/guide/tune.md``. A number in ``[decision]`` is fixed; an interval
``[lo, hi]`` is searched.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path
from typing import Any

from hybrid.errors import ScenarioError

__all__ = ["TuneSpec", "Requirements", "Decision", "Search", "load_spec", "spec_from_dict", "CONTACT_LOSS",
           "SPEC_PREFIX", "COMPARED_SPECS"]

CONTACT_LOSS = ("any", "none", "covered")
"""``requirements.contact_loss``: no requirement; no contact loss in any screening run; a
certificate that covers contact loss (``covers_contact_loss: true``)."""
COMPARED_SPECS = ("paper", "stiff", "soft")
"""The shipped specs of section 3 (``spec:NAME``): the paper's set, a stiff and a soft surface."""
SPEC_PREFIX = "spec:"
"""``impswitch tune spec:NAME`` reads the shipped spec ``examples/specs/NAME.toml``."""

_TABLES = {
    "robot": ("mass", "sample_rate", "noise", "arm"),
    "environment": ("stiffness", "damping", "surface", "contact"),
    "requirements": ("impact_velocity", "force_max", "rate_min", "contact_loss", "final_force", "settling_time",
                     "settling_band"),
    "decision": ("m_min", "m_max", "damping", "feedforward", "ff_min", "ff_max"),
    "search": ("seed", "maxiter", "popsize", "grid_stiffness", "grid_damping", "grid_velocity", "candidates",
               "rounds", "sectors", "duration"),
}


def _number(name: str, value: Any, *, minimum: float = 0.0, strict: bool = True, expected: str | None = None) -> float:
    expected = expected or f"a finite number {'>' if strict else '>='} {minimum:g}"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ScenarioError(name, expected, f"{type(value).__name__} {value!r}"[:120])
    x = float(value)
    if not math.isfinite(x) or not (x > minimum if strict else x >= minimum):
        raise ScenarioError(name, expected, value)
    return x


def _integer(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ScenarioError(name, f"an integer >= {minimum}", f"{value!r}"[:120])
    return value


def _interval(name: str, value: Any, *, minimum: float = 0.0, strict: bool = True,
              fixed: bool = True) -> tuple[float, float]:
    """A number (an interval of one point, if ``fixed``) or ``[lo, hi]`` with ``lo <= hi``."""
    if isinstance(value, list):
        if len(value) != 2:
            raise ScenarioError(name, "an interval [lo, hi] of two numbers", f"a list of {len(value)} items")
        lo = _number(f"{name}[0]", value[0], minimum=minimum, strict=strict)
        hi = _number(f"{name}[1]", value[1], minimum=minimum, strict=strict)
        if lo > hi:
            raise ScenarioError(name, "an interval [lo, hi] with lo <= hi", value)
        return lo, hi
    if not fixed:
        raise ScenarioError(name, "an interval [lo, hi] of two numbers", f"{value!r}"[:120])
    x = _number(name, value, minimum=minimum, strict=strict,
                expected=f"a number {'>' if strict else '>='} {minimum:g} or an interval [lo, hi]")
    return x, x


@dataclass(frozen=True)
class Requirements:
    """``[requirements]``: what the design must meet.

    Attributes
    ----------
    impact_velocity
        v0 >= 0 [m/s]: the force bound is certified for every impact at the surface with a velocity in
        ``[0, v0]``; the screening runs start at the surface with velocities in ``[0, v0]``.
    force_max
        Certified force bound ``force_bound <= force_max`` [N], or ``None``.
    rate_min
        Certified rate ``rate >= rate_min`` [1/s], or ``None``.
    contact_loss
        One of :data:`CONTACT_LOSS`.
    final_force
        ``(lo, hi)`` [N]: the final force of every screening run in the band, or ``None``.
    settling_time, settling_band
        The settling time (``|f - f(T)| <= band |f(T)|`` after it) of every screening run at most
        ``settling_time`` [s], or ``None``; ``settling_band`` default 0.05.
    """

    impact_velocity: float
    force_max: float | None = None
    rate_min: float | None = None
    contact_loss: str = "any"
    final_force: tuple[float, float] | None = None
    settling_time: float | None = None
    settling_band: float = 0.05


@dataclass(frozen=True)
class Decision:
    """``[decision]``: the ranges of the parameters (``(lo, hi)``, a point when fixed).

    ``m_max`` ``None``: one fixed-or-searched mass ``m_min`` without law (39). ``feedforward``
    (constant ff) or both ``ff_min`` and ``ff_max`` (law 56, policy ``allow``). ``K_d = 0``
    (section 2.4).
    """

    m_min: tuple[float, float]
    damping: tuple[float, float]
    m_max: tuple[float, float] | None = None
    feedforward: tuple[float, float] | None = None
    ff_min: tuple[float, float] | None = None
    ff_max: tuple[float, float] | None = None

    def free(self) -> list[tuple[str, tuple[float, float]]]:
        """The searched parameters (``lo < hi``), in the order of the decision vector."""
        names = ("m_min", "m_max", "damping", "feedforward", "ff_min", "ff_max")
        return [(n, r) for n in names if (r := getattr(self, n)) is not None and r[0] < r[1]]


@dataclass(frozen=True)
class Search:
    """``[search]``: the optimiser's and the screening's settings (defaults in ``docs/guide/tune.md``)."""

    seed: int = 0
    maxiter: int = 12
    popsize: int = 6
    grid_stiffness: int = 5
    grid_damping: int = 3
    grid_velocity: int = 3
    candidates: int = 6
    rounds: int = 2
    sectors: int = 16
    duration: float = 1.0


@dataclass(frozen=True)
class TuneSpec:
    """A validated spec (:func:`load_spec`).

    Attributes
    ----------
    stiffness, damping
        The environment box: ``K_e`` and ``B_e`` intervals [N/m, N s/m].
    surface, contact
        ``x_e`` [m] (default 0) and ``"linear"`` or ``"unilateral"`` (default).
    sample_rate, robot_mass, noise
        The robot: the sampled-data loop (``[robot] sample_rate`` [Hz] with ``mass`` [kg]) and its
        ``[robot.noise]`` table, or the ideal continuous loop (none of them).
    arm
        ``[robot] arm``: an arm task of P15 (refused by :func:`analysis.tune.tune` as not covered).
    """

    stiffness: tuple[float, float]
    damping: tuple[float, float]
    requirements: Requirements
    decision: Decision
    search: Search = field(default_factory=Search)
    surface: float = 0.0
    contact: str = "unilateral"
    sample_rate: float | None = None
    robot_mass: float | None = None
    noise: dict[str, Any] | None = None
    arm: str | None = None
    name: str = "spec"

    @property
    def force_ref(self) -> float:
        """The force the design holds: the middle of ``final_force`` if given, else of the feedforward range
        (for law 56 the middle of ``[ff_min lo, ff_max hi]``): section 2.4's F_ref."""
        r, d = self.requirements, self.decision
        if r.final_force is not None:
            return 0.5 * (r.final_force[0] + r.final_force[1])
        if d.feedforward is not None:
            return 0.5 * (d.feedforward[0] + d.feedforward[1])
        assert d.ff_min is not None and d.ff_max is not None
        return 0.5 * (d.ff_min[0] + d.ff_max[1])


def _unknown(data: dict[str, Any], where: str, known: tuple[str, ...]) -> None:
    for key in data:
        if key not in known:
            raise ScenarioError(f"{where}{key}", f"one of {', '.join(known)}", f"an unknown key '{key}'")


def _tables(data: Any) -> dict[str, dict[str, Any]]:
    if not isinstance(data, dict):
        raise ScenarioError("spec", "a table", type(data).__name__)
    _unknown(data, "", tuple(_TABLES))
    out = {}
    for name in _TABLES:
        table = data.get(name, {})
        if not isinstance(table, dict):
            raise ScenarioError(f"[{name}]", "a table", f"{type(table).__name__} {table!r}"[:120])
        _unknown(table, f"{name}.", _TABLES[name])
        out[name] = table
    for name in ("environment", "requirements", "decision"):
        if name not in data:
            raise ScenarioError(f"[{name}]", "a table", "nothing (the table is missing)")
    return out


def _requirements(t: dict[str, Any]) -> Requirements:
    if "impact_velocity" not in t:
        raise ScenarioError("requirements.impact_velocity", "a number >= 0 [m/s]", "nothing (the key is missing)")
    v0 = _number("requirements.impact_velocity", t["impact_velocity"], strict=False)
    fmax = None if "force_max" not in t else _number("requirements.force_max", t["force_max"])
    rmin = None if "rate_min" not in t else _number("requirements.rate_min", t["rate_min"])
    loss = t.get("contact_loss", "any")
    if loss not in CONTACT_LOSS:
        raise ScenarioError("requirements.contact_loss", f"one of {', '.join(repr(c) for c in CONTACT_LOSS)}",
                            f"{loss!r}"[:120])
    band = None
    if "final_force" in t:
        band = _interval("requirements.final_force", t["final_force"], strict=False, fixed=False)
        if band[0] == band[1]:
            raise ScenarioError("requirements.final_force", "an interval [lo, hi] with lo < hi", t["final_force"])
    ts = None if "settling_time" not in t else _number("requirements.settling_time", t["settling_time"])
    sb = _number("requirements.settling_band", t.get("settling_band", 0.05),
                 expected="a number in (0, 1) (a fraction of the final force)")
    if sb >= 1.0:
        raise ScenarioError("requirements.settling_band", "a number in (0, 1) (a fraction of the final force)", sb)
    return Requirements(v0, fmax, rmin, loss, band, ts, sb)


def _decision(t: dict[str, Any]) -> Decision:
    for key in ("m_min", "damping"):
        if key not in t:
            raise ScenarioError(f"decision.{key}", "a number > 0 or an interval [lo, hi]",
                                "nothing (the key is missing)")
    m_min = _interval("decision.m_min", t["m_min"])
    m_max = None if "m_max" not in t else _interval("decision.m_max", t["m_max"])
    if m_max is not None and m_max[1] < m_min[0]:
        raise ScenarioError("decision.m_max", f"a range reaching m_min's lower end {m_min[0]:g} kg (law 39: "
                            "m_max >= m_min)", t["m_max"])
    damping = _interval("decision.damping", t["damping"])
    band = ("ff_min" in t, "ff_max" in t)
    if "feedforward" in t:
        if any(band):
            raise ScenarioError("decision.feedforward", "either feedforward (constant ff) or ff_min and ff_max "
                                "(law 56)", "both")
        return Decision(m_min, damping, m_max, _interval("decision.feedforward", t["feedforward"]))
    if not all(band):
        missing = "ff_max" if band[0] else "ff_min"
        raise ScenarioError(f"decision.{missing}" if any(band) else "decision.feedforward",
                            "feedforward (constant ff), or both ff_min and ff_max (law 56)",
                            "nothing (the key is missing)")
    ff_min = _interval("decision.ff_min", t["ff_min"])
    ff_max = _interval("decision.ff_max", t["ff_max"])
    if ff_max[1] < ff_min[0]:
        raise ScenarioError("decision.ff_max", f"a range reaching ff_min's lower end {ff_min[0]:g} N", t["ff_max"])
    return Decision(m_min, damping, m_max, None, ff_min, ff_max)


def _search(t: dict[str, Any]) -> Search:
    d = Search()
    kw: dict[str, Any] = {}
    for key, minimum in (("seed", 0), ("maxiter", 1), ("popsize", 1), ("grid_stiffness", 1), ("grid_damping", 1),
                         ("grid_velocity", 1), ("candidates", 1), ("rounds", 1)):
        kw[key] = _integer(f"search.{key}", t.get(key, getattr(d, key)), minimum)
    sectors = _integer("search.sectors", t.get("sectors", d.sectors), 4)
    if sectors % 4:
        raise ScenarioError("search.sectors", "a multiple of 4 (>= 4)", sectors)
    kw["sectors"] = sectors
    kw["duration"] = _number("search.duration", t.get("duration", d.duration))
    return Search(**kw)


def spec_from_dict(data: Any, name: str = "spec") -> TuneSpec:
    """Validate a spec given as a dict (the parsed TOML).

    Raises
    ------
    hybrid.ScenarioError
        (a ``ValueError``) naming the field, what was expected and what was given.
    """
    t = _tables(data)
    env, robot = t["environment"], t["robot"]
    for key in ("stiffness", "damping"):
        if key not in env:
            raise ScenarioError(f"environment.{key}", "a number or an interval [lo, hi]",
                                "nothing (the key is missing)")
    stiffness = _interval("environment.stiffness", env["stiffness"])
    damping = _interval("environment.damping", env["damping"], strict=False)
    surface = _number("environment.surface", env.get("surface", 0.0), minimum=-math.inf,
                      expected="a finite number [m]")
    contact = env.get("contact", "unilateral")
    if contact not in ("linear", "unilateral"):
        raise ScenarioError("environment.contact", "'linear' or 'unilateral'", f"{contact!r}"[:120])
    rate = None if "sample_rate" not in robot else _number("robot.sample_rate", robot["sample_rate"])
    mass = None if "mass" not in robot else _number("robot.mass", robot["mass"])
    if rate is not None and mass is None:
        raise ScenarioError("robot.mass", "a number > 0 [kg] with robot.sample_rate (the robot's inertia along the "
                            "normal drives the sampled loop)", "nothing (the key is missing)")
    if rate is None and mass is not None:
        raise ScenarioError("robot.mass", "no mass without robot.sample_rate (the ideal continuous loop does not use "
                            "the robot's inertia)", mass)
    noise = robot.get("noise")
    if noise is not None and (not isinstance(noise, dict) or rate is None):
        raise ScenarioError("robot.noise", "a table, with robot.sample_rate (the noise of the sampled acceleration)",
                            f"{noise!r}"[:120])
    arm = robot.get("arm")
    if arm is not None and not isinstance(arm, str):
        raise ScenarioError("robot.arm", "the name or path of an arm task (a string)", f"{arm!r}"[:120])
    return TuneSpec(stiffness, damping, _requirements(t["requirements"]), _decision(t["decision"]),
                    _search(t["search"]), surface, contact, rate, mass, noise, arm, name)


def spec_path(path: str | os.PathLike[str]) -> Path:
    """The file of ``path``, or of the shipped spec ``spec:NAME`` (``examples/specs/NAME.toml``)."""
    text = os.fspath(path)
    if text.startswith(SPEC_PREFIX):
        name = text.removeprefix(SPEC_PREFIX)
        found = _spec_folder() / f"{name}.toml"
        if not found.is_file():
            names = ", ".join(spec_names())
            raise ScenarioError("SPEC", f"the name of a shipped spec ({names})", f"'{name}'")
        return found
    return Path(text)


def spec_names() -> list[str]:
    """The shipped specs (``examples/specs/*.toml``), sorted."""
    return sorted(p.stem for p in _spec_folder().glob("*.toml"))


def _spec_folder() -> Path:
    """``specs/`` of the installed examples (``hybrid.examples``), or ``examples/specs`` of a source
    checkout when the installed package has none."""
    from hybrid.example_files import examples_folder

    installed = examples_folder() / "specs"
    return installed if installed.is_dir() else Path(__file__).resolve().parents[1] / "examples" / "specs"


def load_spec(path: str | os.PathLike[str]) -> TuneSpec:
    """Read and validate a spec TOML file (or ``"spec:NAME"``, a shipped one).

    Raises
    ------
    hybrid.ScenarioError
        When the file cannot be read, is not TOML, or a field is invalid (one line naming it).

    See Also
    --------
    analysis.tune : Choose the parameters for the spec.

    Examples
    --------
    >>> from analysis import load_spec
    >>> spec = load_spec("spec:paper")
    >>> spec.requirements.impact_velocity, spec.stiffness
    (0.3, (100000.0, 100000.0))
    """
    p = spec_path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError("SPEC", "an existing spec file", f"'{p}' (no such file)") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError("SPEC", "a readable UTF-8 file", f"'{p}' ({err})") from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError("SPEC", "a valid TOML file", f"'{p}' ({err})") from None
    return spec_from_dict(data, p.stem)
