"""proofs: symbolic derivations (sympy) and stability certificates (cvxpy + Clarabel).

Reads its model from :mod:`hybrid`; nothing in :mod:`hybrid` imports this package.

Stability certificates of the contact dynamics (LMI search with cvxpy + Clarabel, exact
rational re-check)::

    from proofs import certify
    cert = certify(scenario, box)   # .status, .summary, .document (JSON)

The symbolic part re-derives every numbered equation of the paper from the model, compares
it with the printed transcription and renders the result::

    from proofs import derive_all, check_all, write_outputs

    report = check_all()                 # verdicts on equations (1)-(70) and on the claims
    write_outputs("out", pdf=True)       # derivations.tex, errata.json (, derivations.pdf)

The names are imported lazily, on first use: ``import proofs`` imports neither sympy nor cvxpy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hybrid.lazy import lazy_exports

_EXPORTS = {
    "BandCertificate": "certificates.issuers.band",
    "Certificate": "certificates.issuers.certify",
    "CqlfResult": "certificates.issuers.search",
    "ExactCheck": "certificates.checkers.exact",
    "MassSwitchingProblem": "certificates.issuers.search",
    "PwqResult": "certificates.issuers.search",
    "build_problem": "certificates.issuers.search",
    "certify": "certificates.issuers.certify",
    "certify_arm": "certificates.issuers.arm",
    "certify_feedforward_band": "certificates.issuers.band",
    "certify_mass_feedforward_band": "certificates.issuers.band",
    "check_along_trajectory": "certificates.issuers.certify",
    "exact_rate": "certificates.issuers.search",
    "RateEnclosure": "certificates.checkers.rates",
    "rate_enclosure": "certificates.checkers.rates",
    "find_min_sample_rate": "certificates.issuers.sampled",
    "SampleRateSearch": "certificates.issuers.sampled",
    "lyapunov_value": "certificates.issuers.certify",
    "search_cqlf": "certificates.issuers.search",
    "search_pwq": "certificates.issuers.search",
    "shorten_narendra": "certificates.checkers.exact",
    "verify_certificate": "certificates.checkers.verify",
    "Claim": "symbolic.claims",
    "ClaimVerdict": "symbolic.claims",
    "Counterexample": "symbolic.compare",
    "Derivation": "symbolic.derivation",
    "EQUATIONS": "symbolic.paper",
    "EquationVerdict": "symbolic.verdicts",
    "LatexError": "symbolic.errors",
    "Outcome": "symbolic.compare",
    "Outputs": "symbolic.latex",
    "Printed": "symbolic.paper",
    "PrintedTable": "symbolic.paper",
    "QUOTES": "symbolic.paper",
    "Rebound": "symbolic.rebound",
    "Report": "symbolic.verdicts",
    "TABLES": "symbolic.paper",
    "Verdict": "symbolic.compare",
    "check_all": "symbolic.verdicts",
    "check_claims": "symbolic.claims",
    "check_equation": "symbolic.verdicts",
    "check_equations": "symbolic.verdicts",
    "compare": "symbolic.compare",
    "compile_pdf": "symbolic.latex",
    "derive": "symbolic.derivations",
    "derive_all": "symbolic.derivations",
    "feedforward_rebound": "symbolic.rebound",
    "feedforward_sliding_margin_symbolic": "symbolic.derivations",
    "impact_velocity": "symbolic.rebound",
    "mass_rebound": "symbolic.rebound",
    "phase1": "symbolic.rebound",
    "printed": "symbolic.paper",
    "rebound": "symbolic.rebound",
    "render_errata": "symbolic.latex",
    "render_tex": "symbolic.latex",
    "sign_table": "symbolic.claims",
    "to_latex": "symbolic.latex",
    "write_outputs": "symbolic.latex",
    "output_steps": "symbolic.latex",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # static analysers see the eager imports
    from .certificates import (  # noqa: F401
        CqlfResult,
        MassSwitchingProblem,
        PwqResult,
        build_problem,
        exact_rate,
        search_cqlf,
        search_pwq,
        shorten_narendra,
    )
    from .certificates.checkers.exact import ExactCheck  # noqa: F401
    from .certificates.checkers.rates import RateEnclosure, rate_enclosure  # noqa: F401
    from .certificates.checkers.verify import verify_certificate  # noqa: F401
    from .certificates.issuers.arm import certify_arm  # noqa: F401
    from .certificates.issuers.band import BandCertificate, certify_feedforward_band, certify_mass_feedforward_band  # noqa: F401
    from .certificates.issuers.certify import Certificate, certify, check_along_trajectory, lyapunov_value  # noqa: F401
    from .certificates.issuers.sampled import SampleRateSearch, find_min_sample_rate  # noqa: F401
    from .latex import (  # noqa: F401
        Outputs,
        compile_pdf,
        output_steps,
        render_errata,
        render_tex,
        to_latex,
        write_outputs,
    )
    from .symbolic.claims import Claim, ClaimVerdict, check_claims, sign_table  # noqa: F401
    from .symbolic.compare import Counterexample, Outcome, Verdict, compare  # noqa: F401
    from .symbolic.derivation import Derivation  # noqa: F401
    from .symbolic.derivations import derive, derive_all, feedforward_sliding_margin_symbolic  # noqa: F401
    from .symbolic.errors import LatexError  # noqa: F401
    from .symbolic.paper import EQUATIONS, QUOTES, TABLES, Printed, PrintedTable, printed  # noqa: F401
    from .symbolic.rebound import Rebound, feedforward_rebound, impact_velocity, mass_rebound, phase1, rebound  # noqa: F401
    from .symbolic.verdicts import EquationVerdict, Report, check_all, check_equation, check_equations  # noqa: F401
