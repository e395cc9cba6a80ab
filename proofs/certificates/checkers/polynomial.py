"""Laurent polynomials with rational coefficients: the exact algebra of the energy identities.

The checker of the energy certificates (:mod:`proofs.certificates.checkers.exact_energy`) re-proves their identities
without a symbolic-algebra package: each side is built from the model as a polynomial in the state
``(x, v)`` and the total contact stiffness and damping ``(K, B)``, with ``K^-1`` allowed (the rest
position ``x_mid = (ff_mid + K_e x_e) / K``), the scenario's numbers as :class:`fractions.Fraction`
coefficients; the two sides are expanded and compared coefficient by coefficient. A zero
difference is an identity for every state and every ``K != 0`` and ``B``, so for the whole
environment box at once. Standard library only.
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction

__all__ = ["Poly", "VARIABLES"]

VARIABLES = ("x", "v", "K", "B")
"""The variables, in the order of a monomial's exponents: position, velocity, ``K = K_d + K_e`` and
``B = B_d + B_e`` (``K`` may have negative exponents)."""

Monomial = tuple[int, ...]


class Poly:
    """A Laurent polynomial in :data:`VARIABLES`: a mapping of exponent tuples to non-zero rationals."""

    __slots__ = ("terms",)

    def __init__(self, terms: Mapping[Monomial, Fraction] | None = None) -> None:
        self.terms: dict[Monomial, Fraction] = {m: Fraction(c) for m, c in (terms or {}).items() if c != 0}

    @classmethod
    def const(cls, c: Fraction | int) -> Poly:
        """The constant ``c``."""
        return cls({(0,) * len(VARIABLES): Fraction(c)})

    @classmethod
    def var(cls, name: str, power: int = 1) -> Poly:
        """The monomial ``name**power`` (``power < 0`` for ``K**-1``)."""
        exps = [0] * len(VARIABLES)
        exps[VARIABLES.index(name)] = power
        return cls({tuple(exps): Fraction(1)})

    @staticmethod
    def of(value: Poly | Fraction | int) -> Poly:
        """``value`` as a polynomial (a number is a constant)."""
        return value if isinstance(value, Poly) else Poly.const(value)

    def __add__(self, other: Poly | Fraction | int) -> Poly:
        out = dict(self.terms)
        for m, c in Poly.of(other).terms.items():
            out[m] = out.get(m, Fraction(0)) + c
        return Poly(out)

    __radd__ = __add__

    def __neg__(self) -> Poly:
        return Poly({m: -c for m, c in self.terms.items()})

    def __sub__(self, other: Poly | Fraction | int) -> Poly:
        return self + (-Poly.of(other))

    def __rsub__(self, other: Poly | Fraction | int) -> Poly:
        return Poly.of(other) - self

    def __mul__(self, other: Poly | Fraction | int) -> Poly:
        out: dict[Monomial, Fraction] = {}
        for m1, c1 in self.terms.items():
            for m2, c2 in Poly.of(other).terms.items():
                m = tuple(a + b for a, b in zip(m1, m2, strict=True))
                out[m] = out.get(m, Fraction(0)) + c1 * c2
        return Poly(out)

    __rmul__ = __mul__

    def __truediv__(self, c: Fraction | int) -> Poly:
        """Division by a non-zero number."""
        return self * (1 / Fraction(c))

    def __pow__(self, n: int) -> Poly:
        out = Poly.const(1)
        for _ in range(n):
            out = out * self
        return out

    def diff(self, name: str) -> Poly:
        """The partial derivative in ``name`` (a state variable, ``x`` or ``v``)."""
        i = VARIABLES.index(name)
        out: dict[Monomial, Fraction] = {}
        for m, c in self.terms.items():
            if m[i] != 0:
                d = list(m)
                d[i] -= 1
                out[tuple(d)] = out.get(tuple(d), Fraction(0)) + c * m[i]
        return Poly(out)

    def is_zero(self) -> bool:
        """Every coefficient is exactly zero."""
        return not self.terms

    def largest(self) -> Fraction:
        """The largest absolute value of a coefficient (0 for the zero polynomial)."""
        return max((abs(c) for c in self.terms.values()), default=Fraction(0))

    def __repr__(self) -> str:
        if not self.terms:
            return "0"
        parts = []
        for m, c in sorted(self.terms.items()):
            mono = "*".join(n if e == 1 else f"{n}**{e}" for n, e in zip(VARIABLES, m, strict=True) if e)
            parts.append(f"{c}" + (f"*{mono}" if mono else ""))
        return " + ".join(parts)
