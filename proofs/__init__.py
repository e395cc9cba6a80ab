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
    "BandCertificate": "band",
    "Certificate": "certify",
    "CqlfResult": "certificates",
    "ExactCheck": "exact",
    "MassSwitchingProblem": "certificates",
    "PwqResult": "certificates",
    "build_problem": "certificates",
    "certify": "certify",
    "certify_feedforward_band": "band",
    "certify_mass_feedforward_band": "band",
    "check_along_trajectory": "certify",
    "exact_rate": "certificates",
    "RateEnclosure": "rates",
    "rate_enclosure": "rates",
    "find_min_sample_rate": "sampled_certificate",
    "SampleRateSearch": "sampled_certificate",
    "lyapunov_value": "certify",
    "search_cqlf": "certificates",
    "search_pwq": "certificates",
    "shorten_narendra": "exact",
    "verify_certificate": "verify",
    "Claim": "claims",
    "ClaimVerdict": "claims",
    "Counterexample": "compare",
    "Derivation": "derivation",
    "EQUATIONS": "paper",
    "EquationVerdict": "verdicts",
    "LatexError": "errors",
    "Outcome": "compare",
    "Outputs": "latex",
    "Printed": "paper",
    "PrintedTable": "paper",
    "QUOTES": "paper",
    "Rebound": "rebound",
    "Report": "verdicts",
    "TABLES": "paper",
    "Verdict": "compare",
    "check_all": "verdicts",
    "check_claims": "claims",
    "check_equation": "verdicts",
    "check_equations": "verdicts",
    "compare": "compare",
    "compile_pdf": "latex",
    "derive": "derivations",
    "derive_all": "derivations",
    "feedforward_rebound": "rebound",
    "feedforward_sliding_margin_symbolic": "derivations",
    "impact_velocity": "rebound",
    "mass_rebound": "rebound",
    "phase1": "rebound",
    "printed": "paper",
    "rebound": "rebound",
    "render_errata": "latex",
    "render_tex": "latex",
    "sign_table": "claims",
    "to_latex": "latex",
    "write_outputs": "latex",
    "output_steps": "latex",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # static analysers see the eager imports
    from .band import BandCertificate, certify_feedforward_band, certify_mass_feedforward_band  # noqa: F401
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
    from .certify import Certificate, certify, check_along_trajectory, lyapunov_value  # noqa: F401
    from .claims import Claim, ClaimVerdict, check_claims, sign_table  # noqa: F401
    from .compare import Counterexample, Outcome, Verdict, compare  # noqa: F401
    from .derivation import Derivation  # noqa: F401
    from .derivations import derive, derive_all, feedforward_sliding_margin_symbolic  # noqa: F401
    from .errors import LatexError  # noqa: F401
    from .exact import ExactCheck  # noqa: F401
    from .latex import (  # noqa: F401
        Outputs,
        compile_pdf,
        output_steps,
        render_errata,
        render_tex,
        to_latex,
        write_outputs,
    )
    from .paper import EQUATIONS, QUOTES, TABLES, Printed, PrintedTable, printed  # noqa: F401
    from .rates import RateEnclosure, rate_enclosure  # noqa: F401
    from .rebound import Rebound, feedforward_rebound, impact_velocity, mass_rebound, phase1, rebound  # noqa: F401
    from .sampled_certificate import SampleRateSearch, find_min_sample_rate  # noqa: F401
    from .verdicts import EquationVerdict, Report, check_all, check_equation, check_equations  # noqa: F401
    from .verify import verify_certificate  # noqa: F401
