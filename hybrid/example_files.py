"""The embedded example scenarios: the repository's ``examples/``, installed as ``hybrid.examples``.

``load_scenario("example:NAME")`` (and ``impswitch ... example:NAME``) reads them by name.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import ScenarioError

__all__ = ["example_names", "example_path", "example_description", "examples_folder", "EXAMPLE_PREFIX"]

EXAMPLE_PREFIX = "example:"


def examples_folder() -> Path:
    """The folder of the embedded examples: the installed package ``hybrid.examples``, or ``examples/``
    of a source checkout (where ``hybrid`` is imported from the working tree and the mapped package is
    absent)."""
    try:
        return Path(str(resources.files("hybrid.examples")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / "examples"


def example_names() -> list[str]:
    """Names of the embedded examples (file stems), sorted.

    See Also
    --------
    hybrid.example_path : The file of one example.
    hybrid.load_example : Load one example.

    Examples
    --------
    >>> from hybrid import example_names
    >>> names = example_names()
    >>> "paper_mass" in names and "fig10_allow" in names
    True
    >>> names == sorted(names)
    True
    """
    return sorted(p.stem for p in examples_folder().glob("*.toml"))


def example_path(name: str) -> Path:
    """Path of the embedded example ``name`` (with or without the ``example:`` prefix);
    :class:`ScenarioError` if there is none.

    See Also
    --------
    hybrid.example_names : The names it accepts.
    hybrid.load_scenario : Read the file.

    Examples
    --------
    >>> from hybrid import example_path
    >>> example_path("example:paper_mass").name
    'paper_mass.toml'
    >>> example_path("paper_mass") == example_path("example:paper_mass")
    True
    """
    name = name.removeprefix(EXAMPLE_PREFIX)
    path = examples_folder() / f"{name}.toml"
    if not path.is_file():
        import difflib

        close = difflib.get_close_matches(name, example_names(), n=1)
        hint = f"did you mean '{close[0]}'?" if close else "see `impswitch examples`"
        raise ScenarioError("example", "the name of an embedded example", f"'{name}'", hint)
    return path


def example_description(name: str) -> str:
    """The example's one-line description: its leading comment lines, joined."""
    words = []
    for line in example_path(name).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        words.append(line.lstrip("#").strip())
    return " ".join(w for w in words if w)
