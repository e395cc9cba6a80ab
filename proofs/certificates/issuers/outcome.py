"""The outcome of ``certify``: a status, a summary and the certificate document (every kind)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hybrid.scenario import EnvironmentBox

__all__ = ["Certificate", "EXIT_CODES", "box_text", "force_clause"]

EXIT_CODES = {"certified": 0, "infeasible": 1, "not-stable": 1, "partial": 1, "inconclusive": 3, "not-covered": 3}
"""Exit code of ``impswitch certify`` for each status (0 passed, 1 failed, 3 cannot decide)."""


@dataclass(frozen=True)
class Certificate:
    """The result of :func:`certify`.

    Attributes
    ----------
    status
        ``"certified"`` (exactly verified), ``"infeasible"``, ``"not-stable"``, ``"partial"`` (a box
        certificate of the sampled loop with cells not certified: the certified part is exactly
        verified, the box is not), ``"inconclusive"`` (solver failure) or ``"not-covered"`` (out of scope).
    kind
        ``"piecewise-quadratic"``, ``"feedforward-band"`` or ``"not-covered"``.
    summary
        What was proved, for which system and parameter box, with which rate (or why not), and
        what is not covered.
    document
        The JSON document (self-contained; :func:`proofs.verify_certificate` re-checks it).

    See Also
    --------
    proofs.certify : What returns it.
    proofs.verify_certificate : Re-check its document.

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify
    >>> scenario = load_scenario("example:paper_mass")
    >>> cert = certify(scenario, sectors=8)  # 8 sectors: quick; the default is 40
    >>> cert.summary.startswith("certified and exactly verified")
    True
    >>> "not covered:" in cert.summary  # it says what it does not prove
    True
    >>> cert.document["kind"], cert.document["sectors"]
    ('piecewise-quadratic', 8)
    """

    status: str
    kind: str
    summary: str
    document: dict[str, Any]

    @property
    def certified(self) -> bool:
        """The status is ``"certified"``: the certificate was exactly verified."""
        return self.status == "certified"

    @property
    def exit_code(self) -> int:
        """0 certified, 1 not (infeasible, not stable), 3 cannot decide (solver failure, out of scope)."""
        return EXIT_CODES[self.status]


def box_text(box: EnvironmentBox) -> str:
    """The environment box in words: ``K_e in [lo, hi] N/m, B_e in [lo, hi] N s/m``."""
    return (f"K_e in [{box.stiffness[0]:g}, {box.stiffness[1]:g}] N/m, "
            f"B_e in [{box.damping[0]:g}, {box.damping[1]:g}] N s/m")


def force_clause(doc: dict[str, Any]) -> str:
    """The summary's clause on a document's certified force bound, every kind (or why it has none): the
    bound, its initial set, and where it holds (the statement's tail; for the sampled kinds, at the samples
    and between them or at the samples only, while in contact)."""
    from ..checkers.force_bound import SAMPLED_FORCE_KINDS, InitialSet

    proof = doc.get("force_bound_proof")
    if not proof:
        return ""
    if doc.get("force_bound") is None:
        return "; " + proof["statement"]
    surface = doc["scenario"]["environment"]["surface"]
    initial = InitialSet.from_dict(proof["initial_set"], surface).describe(surface)
    if doc["kind"] in SAMPLED_FORCE_KINDS:
        from ..checkers.sampled_force import coverage

        return (f"; certified force bound f <= {doc['force_bound']:.6g} N from {initial} ({coverage(doc['kind'])}), "
                "while in contact")
    tail = "; ".join(proof["statement"].split("; ")[1:])
    return (f"; certified force bound f <= {doc['force_bound']:.6g} N from {initial}, every environment of the box "
            f"({tail})")
