"""Documents derived from an honest certificate, shared by the tests and ``benchmarks/bench_verify.py``."""

from __future__ import annotations

import copy
from fractions import Fraction


def rational_text(x: Fraction) -> str:
    """``x`` as a document writes a rational: ``"p/q"``."""
    return f"{x.numerator}/{x.denominator}"


def scaled_certificate(doc: dict, factor: int) -> dict:
    """The same piecewise-quadratic certificate with every P and its multipliers times ``factor``:
    still valid, since the conditions are homogeneous in them; the float records scaled alike."""
    doc = copy.deepcopy(doc)
    for s in doc["lyapunov"]["sectors"]:
        s["P"] = [[rational_text(Fraction(x) * factor) for x in row] for row in s["P"]]
        s["P_float"] = [[float(Fraction(x)) for x in row] for row in s["P"]]
        s["mu"] = rational_text(Fraction(s["mu"]) * factor)
        s["lambda"] = [rational_text(Fraction(x) * factor) for x in s["lambda"]]
    doc["margins"] = {k: v * float(factor) for k, v in doc["margins"].items()}
    return doc
