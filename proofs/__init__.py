"""proofs: symbolic derivations (sympy) and stability certificates (cvxpy + Clarabel).

Reads its model from :mod:`hybrid`; nothing in :mod:`hybrid` imports this package.

Stability certificates of the contact dynamics (LMI search with cvxpy + Clarabel, exact
rational re-check)::

    from proofs import certify
    cert = certify(scenario, box, sectors=32)   # .status, .summary, .document (JSON)

The symbolic part re-derives every numbered equation of the paper from the model, compares
it with the printed transcription and renders the result::

    from proofs import derive_all, check_all, write_outputs

    report = check_all()                 # verdicts on equations (1)-(70) and on the claims
    write_outputs("out", pdf=True)       # derivations.tex, errata.json (, derivations.pdf)
"""

from .band import BandCertificate, certify_feedforward_band
from .certificates import (
    CqlfResult,
    MassSwitchingProblem,
    PwqResult,
    build_problem,
    exact_rate,
    search_cqlf,
    search_pwq,
    shorten_narendra,
)
from .certify import Certificate, certify, check_along_trajectory, lyapunov_value
from .claims import Claim, ClaimVerdict, check_claims, sign_table
from .compare import Counterexample, Outcome, Verdict, compare
from .derivations import Derivation, derive, derive_all, feedforward_sliding_margin_symbolic
from .errors import LatexError
from .exact import ExactCheck, verify_certificate
from .latex import Outputs, compile_pdf, render_errata, render_tex, to_latex, write_outputs
from .paper import EQUATIONS, QUOTES, TABLES, Printed, PrintedTable, printed
from .rebound import Rebound, feedforward_rebound, impact_velocity, mass_rebound, phase1, rebound
from .verdicts import EquationVerdict, Report, check_all, check_equation, check_equations

__all__ = [
    "BandCertificate",
    "Certificate",
    "CqlfResult",
    "ExactCheck",
    "MassSwitchingProblem",
    "PwqResult",
    "build_problem",
    "certify",
    "certify_feedforward_band",
    "check_along_trajectory",
    "exact_rate",
    "lyapunov_value",
    "search_cqlf",
    "search_pwq",
    "shorten_narendra",
    "verify_certificate",
    "Claim",
    "ClaimVerdict",
    "Counterexample",
    "Derivation",
    "EQUATIONS",
    "EquationVerdict",
    "LatexError",
    "Outcome",
    "Outputs",
    "Printed",
    "PrintedTable",
    "QUOTES",
    "Rebound",
    "Report",
    "TABLES",
    "Verdict",
    "check_all",
    "check_claims",
    "check_equation",
    "check_equations",
    "compare",
    "compile_pdf",
    "derive",
    "derive_all",
    "feedforward_rebound",
    "feedforward_sliding_margin_symbolic",
    "impact_velocity",
    "mass_rebound",
    "phase1",
    "printed",
    "rebound",
    "render_errata",
    "render_tex",
    "sign_table",
    "to_latex",
    "write_outputs",
]
