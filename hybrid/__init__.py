"""hybrid: the impedance model of the paper as an exact, event-driven hybrid automaton.

The public API (everything else is private)::

    from hybrid import load_scenario, build_automaton, simulate

Imports only numpy and scipy; nothing here knows about argv, files other than scenario
TOML, or exit codes.
"""

from .automaton import Guard, HybridAutomaton, Mode, Selection, Surface, Transition, build_automaton
from .batch import BatchResult, simulate_batch
from .errors import EventLimitError, HybridModelError, ScenarioError
from .flows import AffineFlow, homogeneous_zeros
from .model import (
    CONTACT_MODELS,
    SLIDING_POLICIES,
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    StiffnessSwitching,
)
from .noise import ADXL330_DENSITY, STANDARD_GRAVITY, AccelerometerNoise, noise_rms
from .return_map import HalfCycle, half_cycle_map
from .sampled import (
    ModeStability,
    MonteCarlo,
    SampledDataWarning,
    SampledTrajectory,
    Sampling,
    Stability,
    noise_monte_carlo,
    sampled_stability,
    simulate_sampled,
)
from .scenario import (
    EnvironmentBox,
    Scenario,
    load_scenario,
    load_scenario_box,
    scenario_box_from_dict,
    scenario_from_dict,
)
from .simulate import Event, EventKind, Peak, Segment, SlidingMode, State, Trajectory, simulate
from .sliding import (
    Verdict,
    feedforward_sliding_margin,
    predicts_acceleration_surface_sliding,
    predicts_velocity_surface_sliding,
    switch_verdict,
)

__all__ = [
    "BatchResult",
    "simulate_batch",
    "ADXL330_DENSITY",
    "AccelerometerNoise",
    "AffineFlow",
    "CONTACT_MODELS",
    "Environment",
    "EnvironmentBox",
    "Event",
    "EventKind",
    "EventLimitError",
    "FeedforwardSwitching",
    "Guard",
    "HalfCycle",
    "HybridAutomaton",
    "HybridModelError",
    "Impedance",
    "MassSwitching",
    "Mode",
    "ModeStability",
    "MonteCarlo",
    "Peak",
    "SLIDING_POLICIES",
    "STANDARD_GRAVITY",
    "SampledDataWarning",
    "SampledTrajectory",
    "Sampling",
    "Scenario",
    "ScenarioError",
    "Segment",
    "Selection",
    "SlidingMode",
    "Stability",
    "State",
    "StiffnessSwitching",
    "Surface",
    "Trajectory",
    "Transition",
    "Verdict",
    "build_automaton",
    "feedforward_sliding_margin",
    "half_cycle_map",
    "homogeneous_zeros",
    "load_scenario",
    "load_scenario_box",
    "noise_monte_carlo",
    "noise_rms",
    "predicts_acceleration_surface_sliding",
    "predicts_velocity_surface_sliding",
    "sampled_stability",
    "scenario_box_from_dict",
    "scenario_from_dict",
    "simulate",
    "simulate_sampled",
    "switch_verdict",
]
