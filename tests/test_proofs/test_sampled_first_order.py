"""The first-order (mean-value) enclosure of a cell's one-sample maps and its vertex test.

Oracles: the exact maps of :func:`hybrid.sampled.contact_step` (scipy's matrix exponential) at random
environments of random cells must lie in ``C + e_K G_K + e_B G_B + Z`` at their own normalised offset
``e``; the Jacobian enclosure must hold an mpmath central difference (50 digits) at random interior
points; the remainder ``Z`` must shrink as ``r^2``; and a certified cell's function, widened until a
float point check fails at an interior environment, must fail the vertex test.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from fractions import Fraction

import mpmath
import numpy as np
import pytest

from hybrid import Sampling, load_scenario
from hybrid.sampled import contact_step
from proofs.certificates.checkers.checking import Collector
from proofs.certificates.checkers.exact_sampled import (
    cell_scale,
    expm_derivative_enclosure,
    first_order_maps,
    parse_rays,
    parse_sector_pieces,
    sector_matrix,
)
from proofs.certificates.checkers.exact_sampled_box import check_cell
from proofs.certificates.issuers.sampled_box import BoxOptions, certify_cell

F = Fraction


def _paper(rate: float = 1e3, **changes: object) -> object:
    base = load_scenario("example:paper_mass")
    return dataclasses.replace(base, sampling=Sampling(rate, 20.0), **changes)


def _at(sc: object, ke: float, be: float) -> object:
    return dataclasses.replace(sc, environment=dataclasses.replace(sc.environment, stiffness=ke, damping=be))


def _f(M: list[list[Fraction]]) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in M])


def _scaled(sc: object, cell: tuple, ke: float, be: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    A, c = contact_step(_at(sc, ke, be), m, sc.sampling.rate)
    w = cell_scale(sc, cell[0][0])
    S, Si = np.diag([w, 1.0]), np.diag([1.0 / w, 1.0])
    return S @ A @ Si, (c @ Si) / w


def _value(form: tuple, e: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    C, G, (Zc, Zr) = form
    return _f(C) + e[0] * _f(G[0]) + e[1] * _f(G[1]) + _f(Zc), _f(Zr)


def test_the_first_order_form_holds_the_exact_maps_at_their_own_offset() -> None:
    """Random cells of the paper's box (1 kHz and 300 Hz), random environments in them: the exact scaled
    ``A`` and ``c`` lie in the form at the environment's own ``e``; the affine part alone (``Z`` dropped)
    does not hold them all (``Z`` is needed), and neither does the centre's map with ``Z`` (``G`` is)."""
    rng = np.random.default_rng(7)
    need_z = need_g = 0
    for rate in (1e3, 3e2):
        sc = _paper(rate)
        for _ in range(3):
            k0 = float(10 ** rng.uniform(4, 5.9))
            k1 = k0 * float(1 + rng.uniform(0.01, 0.3))
            b0 = float(rng.uniform(0, 80))
            b1 = b0 + float(rng.uniform(0, 20))
            cell = ((F(k0), F(k1)), (F(b0), F(b1)))
            As, Cs = first_order_maps(sc, cell)
            (kc, bc), (rk, rb) = ((k0 + k1) / 2, (b0 + b1) / 2), ((k1 - k0) / 2, (b1 - b0) / 2)
            for ke, be in [(k0, b0), (k1, b1), (k0, b1), *zip(rng.uniform(k0, k1, 4), rng.uniform(b0, b1, 4),
                                                              strict=True)]:
                e = ((ke - kc) / rk, (be - bc) / rb)
                for p, m in enumerate((20.0, 10.0)):
                    a, c = _scaled(sc, cell, ke, be, m)
                    for form, exact in ((As[p], a), (Cs[p], c)):
                        mid, rad = _value(form, e)
                        tol = 1e-12 * np.max(np.abs(exact)) + 1e-14
                        assert np.all(np.abs(exact - mid) <= rad + tol), (rate, cell, ke, be, m)
                        need_z += not np.all(np.abs(exact - (mid - _f(form[2][0]))) <= 1e-3 * rad)
                        need_g += not np.all(np.abs(exact - _value(form, (0.0, 0.0))[0]) <= rad + tol)
    assert need_z > 0 and need_g > 0


def test_the_remainder_is_second_order_in_the_cell_radius() -> None:
    """``Z`` (the part not affine in ``e``) shrinks about fourfold when the cell's radius halves, while the
    first-order part ``G`` halves: the Jacobian is kept exactly, only O(r^2) goes into the interval."""
    sc = _paper()
    sizes = []
    for width in (F(2000), F(1000), F(500)):
        As, _ = first_order_maps(sc, ((F(10**4), F(10**4) + width), (F(0), F(0))))
        sizes.append((np.max(_f(As[0][2][1])), np.max(np.abs(_f(As[0][1][0])))))
    for (z1, g1), (z2, g2) in zip(sizes, sizes[1:], strict=False):
        assert 3.0 < z1 / z2 < 5.0 and 1.9 < g1 / g2 < 2.1, sizes


def test_the_jacobian_enclosure_holds_a_high_precision_derivative() -> None:
    """``expm_derivative_enclosure`` (Van Loan's block) over a cell holds the mpmath central difference
    (50 digits, step 1e-20) of ``exp(X(K_e, B_e))`` in ``K_e`` and in ``B_e`` at random interior points."""
    rng = np.random.default_rng(3)
    h, mr = F(1, 1000), F(20)
    for _ in range(3):
        k0, k1 = F(float(10 ** rng.uniform(4, 6))), None
        k1 = k0 * F(11, 10)
        b0, b1 = F(int(rng.uniform(0, 90))), None
        b1 = b0 + 10
        kc, bc, rk, rb = (k0 + k1) / 2, (b0 + b1) / 2, (k1 - k0) / 2, (b1 - b0) / 2
        X = [[F(0), h, F(0)], [-kc / mr * h, -bc / mr * h, h / mr], [F(0)] * 3]
        R = [[F(0)] * 3, [rk / mr * h, rb / mr * h, F(0)], [F(0)] * 3]
        for col in (0, 1):
            V = [[F(0)] * 3 for _ in range(3)]
            V[1][col] = -h / mr
            Jc, Jr = (_f(M) for M in expm_derivative_enclosure(X, R, V))
            with mpmath.workdps(50):
                for _ in range(2):
                    ke = mpmath.mpf(float(k0)) + mpmath.mpf(float(rng.uniform(0, 1))) * float(k1 - k0)
                    be = mpmath.mpf(float(b0)) + mpmath.mpf(float(rng.uniform(0, 1))) * float(b1 - b0)

                    def expx(k: object, b: object) -> object:
                        hm, mm = mpmath.mpf(1) / 1000, mpmath.mpf(20)
                        return mpmath.expm(mpmath.matrix([[0, hm, 0], [-k / mm * hm, -b / mm * hm, hm / mm],
                                                          [0, 0, 0]]))

                    step = mpmath.mpf(10) ** -20
                    if col == 0:
                        d = (expx(ke + step, be) - expx(ke - step, be)) / (2 * step)
                    else:
                        d = (expx(ke, be + step) - expx(ke, be - step)) / (2 * step)
                    D = np.array([[float(d[i, j]) for j in range(3)] for i in range(3)])
                    assert np.all(np.abs(D - Jc) <= Jr + 1e-13 * np.max(np.abs(D))), (col, D, Jc, Jr)
                    assert np.max(np.abs(D)) > 0


def _float_conditions(sc: object, cell: tuple, doc: dict, ke: float) -> dict[str, float]:
    """The smallest eigenvalue of every condition of ``doc``'s function at the one environment ``ke``
    (B_e = 0), in floats from scipy's maps (the point check, an independent oracle)."""
    n, rays = parse_rays(doc)
    P, tpos, tdec = parse_sector_pieces(doc, n)
    sigma = Fraction(doc["rate_lower_bound"])
    rho2 = float(1 - 2 * sigma / Fraction(sc.sampling.rate))
    half = n // 2
    maps = [_scaled(sc, cell, ke, 0.0, m) for m in (20.0, 10.0)]
    Hs = [np.array([a[1], np.ravel(c)]) for a, c in maps]
    cones = [Hs[p].T @ _f(sector_matrix(rays[s], rays[s + 1])) @ Hs[p] for p in (0, 1) for s in range(half)]
    Pf = [_f(x) for x in P]
    out = {}
    for i in range(n):
        out[f"positive {i}"] = float(np.linalg.eigvalsh(Pf[i] - float(tpos[i]) * cones[i])[0])
    for (a, b), (t1, t2) in tdec.items():
        A = maps[a // half][0]
        M = rho2 * Pf[a] - A.T @ Pf[b] @ A - float(t1) * cones[a] - float(t2) * A.T @ cones[b] @ A
        out[f"decrease {a}->{b}"] = float(np.linalg.eigvalsh(0.5 * (M + M.T))[0]) / np.max(np.abs(Pf[a]))
    return out


def test_a_widened_cell_whose_function_fails_inside_fails_the_vertex_test() -> None:
    """A certified cell [1e4, 1.02e4] x {0}; its function (same scale: the same K_lo) on cells widened
    upward. At the first width where the float point check of a condition fails at an interior
    environment, the exact vertex test of that condition fails too; on the original cell it passes."""
    sc = _paper()
    cell = ((F(10**4), F(10200)), (F(0), F(0)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = json.loads(json.dumps(certify_cell(sc, cell, BoxOptions(sectors=8))))
    assert doc["status"] == "certified"
    doc.pop("seconds"), doc.pop("solves")
    out = Collector()
    check_cell(sc, doc, cell, out, "")
    assert not out.failures
    for hi in (10500, 11000, 12000, 14000, 17000, 20000, 30000):
        wide = ((F(10**4), F(hi)), (F(0), F(0)))
        bad = {}
        for ke in np.linspace(1e4, hi, 41)[1:-1]:  # interior environments only
            for name, lam in _float_conditions(sc, wide, doc, float(ke)).items():
                if lam < -1e-9:
                    bad[name] = ke
        if bad:
            break
    else:
        pytest.fail("no width made the function fail at an interior point")
    # the exact conditions of the listed transitions on the widened cell's first-order forms
    from proofs.certificates.checkers.exact_sampled import first_order_cones, sector_conditions

    n, rays = parse_rays(doc)
    P, tpos, tdec = parse_sector_pieces(doc, n)
    As, Cs = first_order_maps(sc, wide)
    rho2 = 1 - 2 * Fraction(doc["rate_lower_bound"]) / Fraction(sc.sampling.rate)
    out = Collector()
    sector_conditions(n, P, tpos, tdec, rho2, [], [], 1 / Fraction(sc.sampling.rate), out, "",
                      (As, first_order_cones(n, rays, As, Cs)))
    failed = {c["condition"] for c in out.conditions if not c["ok"]}
    assert set(bad) <= failed, (hi, bad, failed)


def test_a_diverging_environment_of_the_paper_set_is_never_certified_in_a_cell() -> None:
    """The paper's set at 1 kHz (law 39, robot 20 kg) diverges in simulation at K_e = 5e7 N/m (and its
    m_max mode's one-sample map has spectral radius > 1): a cell around it is not certified, and the
    function of a certified cell [1e6, 1.05e6] fails the check on that cell widened up to 5e7 (refused:
    there the box enclosure of the transitions may be singular; the vertex test's own soundness on a
    failing interior point is the widened-cell test above)."""
    from hybrid import sampled_stability
    from proofs.certificates.checkers.checking import Rejected
    from proofs.certificates.issuers.sampled_box import diverges

    sc = _paper()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert diverges(_at(sc, 5e7, 0.0))
        assert sampled_stability(_at(sc, 5e7, 0.0))[0].spectral_radius > 1
        around = certify_cell(sc, ((F(4 * 10**7), F(6 * 10**7)), (F(0), F(0))), BoxOptions(sectors=8))
        assert around["status"] == "failed"
        cell = ((F(10**6), F(105 * 10**4)), (F(0), F(0)))
        doc = json.loads(json.dumps(certify_cell(sc, cell, BoxOptions(sectors=8))))
    assert doc["status"] == "certified"
    doc.pop("seconds"), doc.pop("solves")
    out = Collector()
    check_cell(sc, doc, cell, out, "")
    assert not out.failures
    for hi in (2 * 10**6, 5 * 10**7):
        out = Collector()
        try:
            check_cell(sc, doc, ((F(10**6), F(hi)), (F(0), F(0))), out, "")
        except Rejected:
            continue
        assert out.failures, hi
