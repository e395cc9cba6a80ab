"""analysis: the paper's studies built on :mod:`hybrid` and :mod:`proofs`, and the CLI.

Only :mod:`analysis.cli` knows about argv, output files and exit codes.
"""

from .examples_index import example_names, example_path, load_example
from .plotting import plot_trajectory
from .tables import sliding_table

__all__ = ["example_names", "example_path", "load_example", "plot_trajectory", "sliding_table"]
