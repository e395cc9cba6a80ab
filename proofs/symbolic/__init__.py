"""The symbolic subsystem of :mod:`proofs` (sympy): the paper's equations as printed, their
re-derivation from the model, the verdicts on equations and claims, and the LaTeX document.

* :mod:`.paper` -- the equations and tables as printed (data); :mod:`.symbols` -- the symbols;
* :mod:`.model` -- the 1-DOF model in sympy; :mod:`.robot` -- the multi-DOF algebra of section 2;
* :mod:`.derivation`, :mod:`.derivations` -- every numbered equation re-derived;
* :mod:`.compare`, :mod:`.verdicts`, :mod:`.claims` -- printed vs derived, and the claims' verdicts;
* :mod:`.rebound` -- the closed forms of the impact phase (section 4);
* :mod:`.latex`, :mod:`.texlayout`, :mod:`.errors` -- the document and its compilation.

The public names are exported by :mod:`proofs` itself (``from proofs import check_all``).
"""
