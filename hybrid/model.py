"""The 1-DOF impedance model of the paper and its switching laws.

Every class is a frozen dataclass that validates itself on construction, so an object
that exists is valid. The rules on the numbers are those of :data:`hybrid.rules.RULES`
(:func:`hybrid.rules.apply`), the ones :func:`hybrid.columns.validate_columns` evaluates on columns.

Conventions (paper, section 2.2 and 3): positive position points into the environment,
whose surface is at ``x_e``. The impedance (11) with the environment force (15) gives, in
contact, eq. (16)::

    M_d xddot + (B_d + B_e) xdot + (K_d + K_e) x = ff + K_e x_e

and in free motion eq. (22)::

    M_d xddot + B_d xdot + K_d x = ff.

The contact force on the environment is ``f = K_e (x - x_e) + B_e xdot`` (the negative of
the reaction (15)) in contact and 0 in free motion.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from . import rules
from . import validate as check
from .errors import ScenarioError

__all__ = [
    "Sampling",
    "Impedance",
    "Environment",
    "MassSwitching",
    "FeedforwardSwitching",
    "StiffnessSwitching",
    "SwitchingLaw",
    "CONTACT_MODELS",
    "SLIDING_POLICIES",
]

CONTACT_MODELS = ("linear", "unilateral")
SLIDING_POLICIES = ("allow", "skip", "readjust-paper", "readjust-midpoint")


@dataclass(frozen=True)
class Impedance:
    """The desired impedance of equation (11): ``F = M_d xddot + B_d xdot + K_d x - FF``.

    Parameters
    ----------
    mass
        M_d > 0 [kg]. Replaced by the law's values when the mass is switched (law 39).
    damping
        B_d >= 0 [N s/m].
    stiffness
        K_d >= 0 [N/m]. Replaced by the law's values under :class:`StiffnessSwitching`.
    feedforward
        ff [N], the feedforward term FF of eq. (11). Replaced by the law's values when the
        feedforward is switched (law 56).

    See Also
    --------
    hybrid.Scenario : The scenario it is part of.
    hybrid.Environment : The other side of the contact.

    Examples
    --------
    >>> from hybrid import Impedance
    >>> impedance = Impedance(mass=10.0, damping=10.0, stiffness=0.0, feedforward=1000.0)
    >>> impedance.feedforward / impedance.damping  # the free approach speed ff / B_d [m/s]
    100.0
    """

    mass: float
    damping: float
    stiffness: float
    feedforward: float

    def __post_init__(self) -> None:
        rules.apply(self, "Impedance")


@dataclass(frozen=True)
class Environment:
    """The environment of equation (15): a spring-damper whose surface is at ``x_e``.

    Parameters
    ----------
    stiffness
        K_e >= 0 [N/m].
    damping
        B_e >= 0 [N s/m].
    surface
        x_e [m]; contact while ``x > x_e``.
    contact
        ``"linear"``: eq. (15) as in the paper, active while ``x > x_e`` (the environment may
        pull while the robot withdraws with ``B_e xdot < -K_e (x - x_e)``).
        ``"unilateral"``: the environment can only push; contact ends when
        ``K_e (x - x_e) + B_e xdot`` reaches 0 and resumes when it becomes positive again
        with ``x > x_e``.

    See Also
    --------
    hybrid.EnvironmentBox : Intervals of stiffness and damping.
    hybrid.Scenario : The scenario it is part of.

    Examples
    --------
    >>> from hybrid import Environment
    >>> Environment(stiffness=1.0e5, damping=10.0)
    Environment(stiffness=100000.0, damping=10.0, surface=0.0, contact='linear')
    """

    stiffness: float
    damping: float
    surface: float = 0.0
    contact: str = "linear"

    def __post_init__(self) -> None:
        rules.apply(self, "Environment")
        check.choice("environment.contact", self.contact, CONTACT_MODELS)

    def force(self, x: float, v: float) -> float:
        """Contact force on the environment, ``K_e (x - x_e) + B_e v`` (contact assumed)."""
        return self.stiffness * (x - self.surface) + self.damping * v


@dataclass(frozen=True)
class MassSwitching:
    """Mass switching law (39), with the product the derivation (38) actually gives.

    ``M_d = m_min`` while ``xdot * xddot < 0`` (kinetic energy decreasing) and ``m_max``
    while ``xdot * xddot > 0``. The switching surfaces are ``xdot = 0`` and ``xddot = 0``
    (eq. 45). While the product is identically zero the mass keeps its previous value
    (``m_min`` at the start of a run).

    Parameters
    ----------
    m_min, m_max
        0 < m_min <= m_max [kg].

    See Also
    --------
    hybrid.FeedforwardSwitching : Law (56).
    hybrid.StiffnessSwitching : Law (52).
    proofs.certify : Certifies the contact dynamics of this law.

    Examples
    --------
    >>> from hybrid import MassSwitching, load_scenario
    >>> load_scenario("example:paper_mass").switching == (MassSwitching(m_min=10.0, m_max=20.0),)
    True
    """

    m_min: float
    m_max: float

    def __post_init__(self) -> None:
        rules.apply(self, "MassSwitching")


@dataclass(frozen=True)
class FeedforwardSwitching:
    """Feedforward switching law (56): ``ff_max`` while ``xdot < 0``, ``ff_min`` while ``xdot > 0``.

    Parameters
    ----------
    ff_min, ff_max
        ff_min <= ff_max [N].
    sliding
        What to do when the analytic conditions (63) / (68) predict a sliding regime at a
        switching instant:

        ``"allow"``
            switch anyway (Fig. 10): the state is caught on ``xdot = 0``;
        ``"skip"``
            do not switch at that instant (Fig. 11);
        ``"readjust-paper"``
            at a ``+ -> -`` crossing, use ``ff_max = (f - ff_min) / 2``, eq. (69) exactly as
            printed, for this half-cycle;
        ``"readjust-midpoint"``
            at a ``+ -> -`` crossing, use ``ff_max = (f + ff_min) / 2``, which lies between
            ``ff_min`` and the force and so always avoids the sliding regime (63).

        The readjust policies change ``ff_max`` only, as the paper does: a sliding regime
        predicted by (68) at a ``- -> +`` crossing is not prevented by them (it is reported).

    See Also
    --------
    hybrid.MassSwitching : Law (39).
    hybrid.switch_verdict : Whether a switch of this law slides.

    Examples
    --------
    >>> from hybrid import FeedforwardSwitching, load_scenario
    >>> law = load_scenario("example:fig10_allow").feedforward_law
    >>> law == FeedforwardSwitching(ff_min=1000.0, ff_max=1200.0, sliding="allow")
    True
    """

    ff_min: float
    ff_max: float
    sliding: str = "allow"

    def __post_init__(self) -> None:
        rules.apply(self, "FeedforwardSwitching")
        check.choice("switching.feedforward.sliding", self.sliding, SLIDING_POLICIES)


@dataclass(frozen=True)
class StiffnessSwitching:
    """Stiffness switching law (52). **Analysis only**: it needs K_e, which a real controller
    does not know (the paper's own conclusion, section 3.2.2).

    ``K_d = k_max`` while ``sigma_K < 0`` and ``k_min`` while ``sigma_K > 0``, with the
    switching function (51)::

        sigma_K = xdot * ( (ff + K_e x_e) / (K_d + K_e)^2 - x / M_d ).

    The function depends on the active K_d itself, so the law is implemented with
    hysteresis: it is evaluated with the stiffness of the mode that is active, and the
    surfaces are ``xdot = 0`` and ``x = M_d (ff + K_e x_e) / (K_d + K_e)^2``.

    Parameters
    ----------
    k_min, k_max
        0 <= k_min <= k_max [N/m].

    See Also
    --------
    hybrid.MassSwitching : Law (39).
    hybrid.scenario_from_dict : The ``[switching.stiffness]`` table.

    Examples
    --------
    >>> from hybrid import StiffnessSwitching, load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["switching"] = {"stiffness": {"min": 100.0, "max": 400.0}}
    >>> scenario_from_dict(doc).switching == (StiffnessSwitching(k_min=100.0, k_max=400.0),)
    True
    """

    k_min: float
    k_max: float

    analysis_only = True

    def __post_init__(self) -> None:
        rules.apply(self, "StiffnessSwitching")


SwitchingLaw = MassSwitching | FeedforwardSwitching | StiffnessSwitching


@dataclass(frozen=True)
class Sampling:
    """The sampled-data loop: sample rate and the robot's real inertia along the normal.

    Parameters
    ----------
    rate
        1/T_s > 0 [Hz], ``simulation.sample_rate``.
    robot_mass
        m_r > 0 [kg], ``simulation.robot_mass``: the inertia the actuator force drives (the
        impedance mass M_d is only the controller's target, eq. 12).

    See Also
    --------
    hybrid.simulate_sampled : Runs the sampled loop.
    hybrid.sampled_stability : Its stability in contact.

    Examples
    --------
    >>> from hybrid import Sampling, load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["simulation"].update(sample_rate=1000.0, robot_mass=20.0)
    >>> scenario_from_dict(doc).sampling == Sampling(rate=1000.0, robot_mass=20.0)
    True
    """

    rate: float
    robot_mass: float

    def __post_init__(self) -> None:
        rules.apply(self, "Sampling")

    @property
    def period(self) -> float:
        """T_s = 1 / rate [s]."""
        return 1.0 / self.rate

    def check_laws(self, laws: Sequence[Any]) -> None:
        """Raise :class:`ScenarioError` for a law the sampled loop does not implement."""
        for law in laws:
            if isinstance(law, StiffnessSwitching):
                raise ScenarioError("switching.stiffness", "no stiffness law with simulation.sample_rate (law (52) "
                                    "needs K_e, which the sampled controller does not know)",
                                    "a [switching.stiffness] table")
            if isinstance(law, FeedforwardSwitching) and law.sliding != "allow":
                raise ScenarioError("switching.feedforward.sliding", '"allow" with simulation.sample_rate (a '
                                    "sampled loop chatters about xdot = 0 instead of sliding; the policies act on "
                                    "the continuous predictions (63), (68))", f'"{law.sliding}"')

    def to_dict(self) -> dict[str, float]:
        """The keys of the ``[simulation]`` table."""
        return {"sample_rate": self.rate, "robot_mass": self.robot_mass}
