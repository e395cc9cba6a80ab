"""The issuers of certificates: searches with cvxpy + Clarabel and energy arguments proved in sympy.

Each writes a self-contained document and has it re-checked by its checker in
:mod:`proofs.certificates.checkers` before it reports it certified.
"""
