"""analysis: the paper's studies built on :mod:`hybrid` and :mod:`proofs`, and the CLI.

Only :mod:`analysis.cli` knows about argv, output files and exit codes. The names are imported
lazily, on first use (``impswitch verify`` must not import matplotlib, sympy or cvxpy).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hybrid.lazy import lazy_exports

_EXPORTS = {
    "example_names": "examples_index",
    "example_path": "examples_index",
    "load_example": "examples_index",
    "load_spec": "tune_spec",
    "plot_pareto": "tune_figure",
    "plot_trajectory": "plotting",
    "sliding_table": "tables",
    "tune": "tune",
    "TuneResult": "tune",
    "TuneSpec": "tune_spec",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # static analysers see the eager imports
    from .examples_index import example_names, example_path, load_example  # noqa: F401
    from .plotting import plot_trajectory  # noqa: F401
    from .tables import sliding_table  # noqa: F401
    from .tune import TuneResult, tune  # noqa: F401
    from .tune_figure import plot_pareto  # noqa: F401
    from .tune_spec import TuneSpec, load_spec  # noqa: F401
