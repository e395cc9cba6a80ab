"""proofs: symbolic derivations (sympy) and stability certificates (cvxpy + Clarabel).

Reads its model from :mod:`hybrid`; nothing in :mod:`hybrid` imports this package.
"""

__all__: list[str] = []
