"""hybrid: the impedance model of the paper as an exact, event-driven hybrid automaton.

The public API (everything else is private)::

    from hybrid import load_scenario, build_automaton, simulate

Imports only numpy and scipy; nothing here knows about argv, files other than scenario
TOML, or exit codes.

The names are imported lazily, on first use (:mod:`hybrid.lazy`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .lazy import lazy_exports

_EXPORTS = {
    "BatchResult": "grid",
    "simulate_batch": "grid",
    "simulate_grid": "grid",
    "TrajectoryLike": "records",
    "ADXL330_DENSITY": "noise",
    "AccelerometerNoise": "noise",
    "AffineFlow": "flows",
    "CONTACT_MODELS": "model",
    "Environment": "model",
    "EnvironmentBox": "scenario",
    "Event": "records",
    "EventKind": "records",
    "EventLimitError": "errors",
    "FeedforwardSwitching": "model",
    "Guard": "automaton",
    "HalfCycle": "return_map",
    "HybridAutomaton": "automaton",
    "HybridModelError": "errors",
    "Impedance": "model",
    "MassSwitching": "model",
    "Mode": "automaton",
    "ModeStability": "sampled",
    "MonteCarlo": "sampled",
    "Peak": "records",
    "SLIDING_POLICIES": "model",
    "STANDARD_GRAVITY": "noise",
    "SampledDataWarning": "sampled",
    "SampledTrajectory": "sampled",
    "Sampling": "model",
    "Scenario": "scenario",
    "ScenarioError": "errors",
    "Segment": "records",
    "Selection": "automaton",
    "SlidingMode": "records",
    "Stability": "sampled",
    "State": "records",
    "StiffnessSwitching": "model",
    "Surface": "automaton",
    "Trajectory": "simulate",
    "Transition": "automaton",
    "Verdict": "sliding",
    "build_automaton": "automaton",
    "feedforward_sliding_margin": "sliding",
    "half_cycle_map": "return_map",
    "homogeneous_zeros": "flows",
    "load_scenario": "scenario",
    "load_example": "scenario",
    "example_names": "example_files",
    "example_path": "example_files",
    "load_scenario_box": "scenario",
    "noise_monte_carlo": "sampled",
    "noise_rms": "noise",
    "predicts_acceleration_surface_sliding": "sliding",
    "predicts_velocity_surface_sliding": "sliding",
    "sampled_stability": "sampled",
    "scenario_box_from_dict": "scenario",
    "scenario_from_dict": "scenario",
    "simulate": "simulate",
    "simulate_sampled": "sampled",
    "switch_verdict": "sliding",
    "Columns": "columns",
    "validate_columns": "columns",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # static analysers see the eager imports
    from .automaton import Guard, HybridAutomaton, Mode, Selection, Surface, Transition, build_automaton  # noqa: F401
    from .columns import Columns, validate_columns  # noqa: F401
    from .errors import EventLimitError, HybridModelError, ScenarioError  # noqa: F401
    from .example_files import example_names, example_path  # noqa: F401
    from .flows import AffineFlow, homogeneous_zeros  # noqa: F401
    from .grid import BatchResult, simulate_batch, simulate_grid  # noqa: F401
    from .model import (  # noqa: F401
        CONTACT_MODELS,
        SLIDING_POLICIES,
        Environment,
        FeedforwardSwitching,
        Impedance,
        MassSwitching,
        Sampling,
        StiffnessSwitching,
    )
    from .noise import ADXL330_DENSITY, STANDARD_GRAVITY, AccelerometerNoise, noise_rms  # noqa: F401
    from .records import Event, EventKind, Peak, Segment, SlidingMode, State, TrajectoryLike  # noqa: F401
    from .return_map import HalfCycle, half_cycle_map  # noqa: F401
    from .sampled import (  # noqa: F401
        ModeStability,
        MonteCarlo,
        SampledDataWarning,
        SampledTrajectory,
        Stability,
        noise_monte_carlo,
        sampled_stability,
        simulate_sampled,
    )
    from .scenario import (  # noqa: F401
        EnvironmentBox,
        Scenario,
        load_example,
        load_scenario,
        load_scenario_box,
        scenario_box_from_dict,
        scenario_from_dict,
    )
    from .simulate import Trajectory, simulate  # noqa: F401
    from .sliding import (  # noqa: F401
        Verdict,
        feedforward_sliding_margin,
        predicts_acceleration_surface_sliding,
        predicts_velocity_surface_sliding,
        switch_verdict,
    )
