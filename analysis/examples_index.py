"""The embedded example scenarios (the repository's ``examples/``, installed as
``analysis.examples``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from hybrid import Scenario, ScenarioError, load_scenario

__all__ = ["example_names", "example_path", "load_example"]


def _folder() -> Path:
    """The installed package ``analysis.examples``, or ``examples/`` of a source checkout
    (where ``analysis`` is imported from the working tree and the mapped package is absent)."""
    try:
        return Path(str(resources.files("analysis.examples")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / "examples"


def example_names() -> list[str]:
    """Names of the embedded examples (file stems), sorted."""
    return sorted(p.stem for p in _folder().glob("*.toml"))


def example_path(name: str) -> Path:
    """Path of the embedded example ``name``; :class:`ScenarioError` if there is none."""
    path = _folder() / f"{name}.toml"
    if not path.is_file():
        import difflib

        close = difflib.get_close_matches(name, example_names(), n=1)
        hint = f"did you mean '{close[0]}'?" if close else "see `impswitch examples`"
        raise ScenarioError("example", "the name of an embedded example", f"'{name}'", hint)
    return path


def load_example(name: str) -> Scenario:
    """Load the embedded example ``name``."""
    return load_scenario(example_path(name))
