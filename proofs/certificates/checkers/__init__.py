"""The checkers of certificates: solver-free, exact (rationals and rigorous enclosures).

They rebuild what they check from the model and the document's scenario and never trust the
document; nothing here imports cvxpy, clarabel, sympy or :mod:`proofs.certificates.issuers`.
"""
