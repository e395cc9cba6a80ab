"""Lazy package namespaces (PEP 562): a public name is imported from its module on first use.

``import hybrid`` (or ``proofs``, ``analysis``) then costs almost nothing, and a command that
needs only a small part of a package (``impswitch verify`` reads a certificate with the
standard library and numpy) never imports the rest (scipy, sympy, cvxpy, matplotlib).
"""

from __future__ import annotations

import importlib
import sys
import types
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of a package whose names live in submodules.

    Parameters
    ----------
    package
        The package's ``__name__``.
    exports
        Public name -> the submodule (relative to ``package``) that defines it.

    Returns
    -------
    tuple
        ``(__getattr__, __dir__)`` to assign at the package's top level.
    """
    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        globals_ = importlib.import_module(package).__dict__
        globals_[name] = value  # cache: later look-ups do not come back here
        return value

    def __dir__() -> list[str]:
        return sorted(set(exports) | set(importlib.import_module(package).__dict__))

    module = sys.modules[package]
    module.__class__ = _LazyPackage
    return __getattr__, __dir__


class _LazyPackage(types.ModuleType):
    """A package whose exported names win over its submodules of the same name.

    Importing ``hybrid.simulate`` (the module) makes the import system set the package's
    attribute ``simulate`` to that module; with eager imports the package then rebinds it to the
    function ``simulate``. Here the function is looked up lazily, so that assignment is dropped:
    ``hybrid.simulate`` is the function, ``sys.modules["hybrid.simulate"]`` the module, as before.
    """

    def __setattr__(self, name: str, value: Any) -> None:
        exports = self.__dict__.get("_EXPORTS", {})
        if (isinstance(value, types.ModuleType) and name in exports and exports[name] == name
                and value.__name__ == f"{self.__name__}.{name}"):
            return
        super().__setattr__(name, value)
