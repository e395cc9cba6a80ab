"""The embedded example scenarios, as :mod:`hybrid` provides them (kept under this name for the
CLI and the report; the one implementation is :mod:`hybrid.example_files`)."""

from __future__ import annotations

from hybrid.example_files import example_names, example_path
from hybrid.scenario import load_example

__all__ = ["example_names", "example_path", "load_example"]
