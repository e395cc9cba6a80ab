"""The stability certificates of :mod:`proofs`, in two halves that never mix:

* :mod:`.issuers` -- the searches that *write* a certificate: LMI searches with cvxpy + Clarabel
  (:mod:`.issuers.search`, :mod:`.issuers.sampled`), the energy arguments proved in sympy
  (:mod:`.issuers.band`), and :func:`~.issuers.certify.certify`, which picks the kind;
* :mod:`.checkers` -- the solver-free exact checkers that *re-check* one: rational arithmetic and
  rigorous enclosures only (:mod:`.checkers.checking`, :mod:`.checkers.exact`,
  :mod:`.checkers.exact_energy`, :mod:`.checkers.exact_sampled`), the one place that decides what
  a certificate covers (:mod:`.checkers.scope`), and :func:`~.checkers.verify.verify_certificate`.

Issuers import checkers (a document is valid only after its exact re-check); checkers import no
issuer and no solver (``impswitch verify`` runs without cvxpy, clarabel or sympy: the
architecture test checks it). The public names are exported by :mod:`proofs` itself
(``from proofs import certify, verify_certificate``).
"""
