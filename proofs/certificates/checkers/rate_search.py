"""The record of ``impswitch certify --find-sample-rate``
(:func:`proofs.certificates.issuers.sampled.find_min_sample_rate`):
the rates tried and the rate certified, and what they state (:meth:`SampleRateSearch.statement`).

Solver-free, so that :func:`proofs.certificates.checkers.verify.verify_certificate` rebuilds the record's statement
from its
``tried`` and the certified rate (:func:`check_search_record`) with the very code that wrote it. The
outcomes of the rates tried other than the document's own are a record that proves nothing (only the
document's own rate is certified, by the document).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["SampleRateSearch", "ASSUMPTION", "RATE_RANGE", "RATE_TOLERANCE", "check_search_record"]

RATE_RANGE = (1.0, 1.0e7)  # Hz
RATE_TOLERANCE = 1.05


@dataclass(frozen=True)
class SampleRateSearch:
    """The result of :func:`proofs.certificates.issuers.sampled.find_min_sample_rate`: a rate at which the loop is
    certified, and the rates tried. It is not the lowest certified rate: certification is not monotone in the sample
    rate (a 20 kg robot is certified at 99.98 Hz and not at 118.4 Hz), and the search tries a few
    rates only, so lower rates are not claimed (:meth:`statement`).

    Attributes
    ----------
    certified_rate
        The lowest rate [Hz] *among those tried* at which the sampled loop is certified (``hi`` of
        the bracket), or ``None`` when none is (not even 1e7 Hz).
    bracket
        ``(lo, hi)``: ``lo`` tried and not certified (``None`` when ``hi`` is the range's lower end
        1 Hz), ``hi`` certified, ``hi / lo <= 1.05``.
    tried
        Every ``(rate, certified)`` tried, in order.
    assumption
        How the search chooses its rates (:data:`ASSUMPTION`).
    """

    certified_rate: float | None
    bracket: tuple[float | None, float | None]
    tried: tuple[tuple[float, bool], ...]
    assumption: str

    def statement(self) -> str:
        """Exactly what the search proves: "certified at F Hz; the search tried ...; lower rates are
        not claimed" (never "the lowest")."""
        tried = ", ".join(f"{r:.6g} Hz ({'certified' if ok else 'not certified'})" for r, ok in self.tried)
        if self.certified_rate is None:
            return (f"not certified at any rate the search tried ({tried}); a failed search proves no instability, "
                    "and rates between those tried are not claimed either way")
        return (f"certified at {self.certified_rate:.6g} Hz; the search tried {tried}; lower rates are not claimed "
                "(certification is not monotone in the sample rate: rates between those tried may be certified "
                "below it, and higher rates may fail)")

    def to_dict(self) -> dict[str, Any]:
        """The search as JSON: its statement, every rate tried with its outcome, the bracket, the
        scanned range and the bracket's ratio tolerance."""
        return {"statement": self.statement(), "certified_rate": self.certified_rate,
                "tried": [{"rate": r, "outcome": "certified" if ok else "not certified"} for r, ok in self.tried],
                "bracket": list(self.bracket), "assumption": self.assumption, "range": list(RATE_RANGE),
                "tolerance": RATE_TOLERANCE}


ASSUMPTION = ("scan upward from 1 Hz on the geometric grid 1, 2, 4, ... Hz (ratio 2, up to 1e7 Hz), stopping at the "
              "first certified point, then geometric bisection between it and the previous (not certified) grid "
              "point until their ratio is at most 1.05. Certification is not monotone in the sample rate: what is "
              "proved is that the loop is certified at the rate reported (certified_rate); at every other rate "
              "tried only that this search found no certificate of this form (which proves no instability); "
              "rates not tried, below or above, are not claimed")


OUTCOMES = {"certified": True, "not certified": False}


def _rate(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value) and value > 0


def check_search_record(record: Any, certified_rate: Any) -> str | None:
    """What is wrong with a document's ``sample_rate_search`` (``None`` when nothing is).

    ``tried`` must be a list of ``{"rate": r > 0, "outcome": "certified" | "not certified"}`` that
    contains the document's own rate ``certified_rate``, certified; the bracket two rates of ``tried``
    (or ``null``) and the whole record, its ``statement`` included, the one :class:`SampleRateSearch`
    writes from them (compared whole: the statement can never say more than "certified at F; the search
    tried ...; lower rates are not claimed").
    """
    if not isinstance(record, Mapping) or not isinstance(record.get("tried"), list) or not record["tried"]:
        return "expected an object with a non-empty list 'tried' (as --find-sample-rate writes)"
    tried = []
    for i, item in enumerate(record["tried"]):
        if not (isinstance(item, Mapping) and set(item) == {"rate", "outcome"} and _rate(item["rate"])
                and item["outcome"] in OUTCOMES):
            return (f"tried[{i}]: expected {{'rate': a rate > 0 [Hz], 'outcome': 'certified' or 'not certified'}}, "
                    f"got {str(item)[:80]}")
        tried.append((float(item["rate"]), OUTCOMES[item["outcome"]]))
    if (certified_rate, True) not in tried:
        return f"tried: expected the document's own rate {certified_rate!r} Hz, certified, among the rates tried"
    bracket = record.get("bracket")
    if not (isinstance(bracket, list) and len(bracket) == 2
            and all(b is None or (_rate(b) and any(b == r for r, _ in tried)) for b in bracket)):
        return "bracket: expected two rates tried (or null)"
    rebuilt = SampleRateSearch(certified_rate, (bracket[0], bracket[1]), tuple(tried), ASSUMPTION).to_dict()
    if dict(record) != rebuilt:
        wrong = sorted(k for k in set(rebuilt) | set(record) if record.get(k) != rebuilt.get(k))
        return f"expected the record --find-sample-rate writes from its 'tried' and the certified rate (differs in " \
               f"{', '.join(map(str, wrong))})"
    return None
