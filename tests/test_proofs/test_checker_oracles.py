"""Analytic oracles for the exact checkers' building blocks (P12 section 3): each test kills a mutant
that the rest of the non-slow suite let survive (``tests/test_mutants.py`` applies them).

- the interval enclosure of ``exp(X)`` (:func:`proofs.certificates.checkers.exact_sampled.expm_enclosure`) must contain
  the exact exponential of matrices whose exponential is known in closed form (rotation, diagonal,
  Jordan block), evaluated by mpmath at 300 bits, at every Taylor degree (at a low degree the
  truncation term, not the grid's rounding, is what the radius has to cover);
- the one-sample maps (:func:`proofs.certificates.checkers.exact_sampled.enclosed_maps`) must contain the exact maps,
  built independently from mpmath's matrix exponential of the augmented ZOH matrix of eq. (15);
- the sectors' modes (:func:`proofs.certificates.checkers.exact_sampled.sector_mode`) are law (39): ``m_max`` where
  ``v a > 0``, decided at each sector's middle ray, at every sector count;
- a sampled certificate with one required transition deleted is rejected by the transition check
  itself, also when ``exact_check`` is null (which claims nothing, so no count gives it away).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import json
import math
from fractions import Fraction

import mpmath
import pytest

from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario
from proofs.certificates.checkers import exact_sampled
from proofs.certificates.checkers.exact_sampled import enclosed_maps, expm_enclosure, scale_of, sector_mode
from proofs.certificates.checkers.verify import verify_certificate

PREC = 300  # bits of the oracle: far below the enclosures' grid 2^-110


def _mp(q: Fraction) -> mpmath.mpf:
    return mpmath.mpf(q.numerator) / q.denominator


def _assert_encloses(enc, exact) -> None:
    """``|center - exact| <= radius`` entrywise, evaluated at :data:`PREC` bits."""
    C, R = enc
    for i, row in enumerate(exact):
        for j, e in enumerate(row):
            err = abs(_mp(C[i][j]) - e)
            assert err <= _mp(R[i][j]), (i, j, float(err), float(R[i][j]))


def _rotation(theta: Fraction):
    """``X = [[0, t], [-t, 0]]``, ``exp(X) = [[cos t, sin t], [-sin t, cos t]]``."""
    t = _mp(theta)
    return [[Fraction(0), theta], [-theta, Fraction(0)]], [[mpmath.cos(t), mpmath.sin(t)],
                                                           [-mpmath.sin(t), mpmath.cos(t)]]


def _diagonal(a: Fraction, b: Fraction):
    return [[a, Fraction(0)], [Fraction(0), b]], [[mpmath.exp(_mp(a)), 0], [0, mpmath.exp(_mp(b))]]


def _jordan(a: Fraction):
    """``X = [[a, 1], [0, a]]``, ``exp(X) = e^a [[1, 1], [0, 1]]``."""
    e = mpmath.exp(_mp(a))
    return [[a, Fraction(1)], [Fraction(0), a]], [[e, e], [0, e]]


CLOSED_FORMS = {
    "rotation 1": lambda: _rotation(Fraction(1)),
    "rotation 3/2": lambda: _rotation(Fraction(3, 2)),
    "rotation 20 (6 squarings)": lambda: _rotation(Fraction(20)),
    "diagonal (1/2, -1/3)": lambda: _diagonal(Fraction(1, 2), Fraction(-1, 3)),
    "diagonal (1/1000, -1/3000), an early stop": lambda: _diagonal(Fraction(1, 1000), Fraction(-1, 3000)),
    "rotation 1/50 (a sample of the loop), an early stop": lambda: _rotation(Fraction(1, 50)),
    "diagonal (1/2, 1/2), no squaring": lambda: _diagonal(Fraction(1, 2), Fraction(1, 2)),
    "jordan -2": lambda: _jordan(Fraction(-2)),
    "jordan 3/7": lambda: _jordan(Fraction(3, 7)),
}


@pytest.mark.parametrize("degree", [2, 3, 5, 8, None])
@pytest.mark.parametrize("name", sorted(CLOSED_FORMS))
def test_the_interval_exponential_contains_the_closed_form_at_every_taylor_degree(monkeypatch, name, degree) -> None:
    """At degree 2 the Taylor tail of ``exp(1/2)`` is 0.0237, above the leading term 0.0208 of the
    remainder bound and far above the grid (2^-110): only the full remainder bound
    ``||Y||^(N+1)/(N+1)! / (1 - ||Y||/(N+2))`` covers it."""
    if degree is not None:
        monkeypatch.setattr(exact_sampled, "TAYLOR_DEGREE", degree)
    with mpmath.workprec(PREC):
        X, exact = CLOSED_FORMS[name]()
        _assert_encloses(expm_enclosure(X), exact)


def test_a_small_exponential_stops_early_below_the_grid(monkeypatch) -> None:
    """A small ``||Y||`` (1/50, a sample of the loop) stops at the first degree whose tail bound is below
    :data:`TAIL_FLOOR` (fewer products than the 26 of the full degree), and the result is the full
    degree's to within that floor."""
    X = CLOSED_FORMS["rotation 1/50 (a sample of the loop), an early stop"]()[0]
    calls = []
    real = exact_sampled.interval_matmul
    monkeypatch.setattr(exact_sampled, "interval_matmul", lambda a, b: calls.append(1) or real(a, b))
    early = expm_enclosure(X)
    assert len(calls) < exact_sampled.TAYLOR_DEGREE
    monkeypatch.setattr(exact_sampled, "TAIL_FLOOR", Fraction(0))
    full = expm_enclosure(X)
    rows = zip(*early, *full, strict=True)
    for Ce, Re, Cf, Rf in ((a, b, c, d) for ra, rb, rc, rd in rows for a, b, c, d in zip(ra, rb, rc, rd, strict=True)):
        assert abs(Ce - Cf) <= 2 * exact_sampled.TAIL_FLOOR and Re <= Rf + 2 * exact_sampled.TAIL_FLOOR


@pytest.mark.parametrize("name", sorted(CLOSED_FORMS))
def test_the_interval_exponential_is_tight_at_the_default_degree(name) -> None:
    """Not a trivial enclosure: at degree 26 the radius is within rounding of the grid."""
    C, R = expm_enclosure(CLOSED_FORMS[name]()[0])
    scale = max(abs(float(c)) for row in C for c in row)
    assert max(float(r) for row in R for r in row) < 1e-25 * max(scale, 1.0)


@pytest.mark.parametrize("seed", range(5))
def test_the_interval_product_contains_every_product_of_members(seed: int) -> None:
    """Interval matrices with wide radii (so that no rounding grid hides a missing term): every
    product of corner members lies in the interval product."""
    import itertools
    import random

    rng = random.Random(seed)

    def draw():
        return ([[Fraction(rng.randint(-9, 9), rng.randint(1, 4)) for _ in range(2)] for _ in range(2)],
                [[Fraction(rng.randint(0, 9), rng.randint(1, 4)) for _ in range(2)] for _ in range(2)])

    a, b = draw(), draw()
    C, R = exact_sampled.interval_matmul(a, b)
    signs = list(itertools.product((-1, 1), repeat=4))
    for sa in signs:
        A = [[a[0][i][j] + sa[2 * i + j] * a[1][i][j] for j in range(2)] for i in range(2)]
        for sb in signs:
            B = [[b[0][i][j] + sb[2 * i + j] * b[1][i][j] for j in range(2)] for i in range(2)]
            for i in range(2):
                for j in range(2):
                    assert abs(A[i][0] * B[0][j] + A[i][1] * B[1][j] - C[i][j]) <= R[i][j]


def test_the_interval_product_keeps_the_radius_of_a_zero_center() -> None:
    """The product skips zero entries (the step matrices are sparse), but not an entry whose center is
    zero and whose radius is not: ``[0 +- 1] [3 +- 0]`` is ``[0 +- 3]``, and ``[2 +- 0] [0 +- 1/2]``
    is ``[0 +- 1]``."""
    zero, one = Fraction(0), Fraction(1)
    C, R = exact_sampled.interval_matmul(([[zero]], [[one]]), ([[Fraction(3)]], [[zero]]))
    assert C == [[0]] and R == [[3]]
    C, R = exact_sampled.interval_matmul(([[Fraction(2)]], [[zero]]), ([[zero]], [[Fraction(1, 2)]]))
    assert C == [[0]] and R == [[1]]


def _sampled(robot_mass: float, rate: float) -> Scenario:
    """The paper's set (M_d in [10, 20] kg by law (39), K_e = 1e5, B_e = 10, B_d = 10, ff = 1000)."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    1.0, sampling=Sampling(rate, robot_mass))


def _exact_maps(scenario: Scenario):
    """The scaled one-sample maps ``S A_M S^-1`` (``M`` = m_max, m_min), ``S = diag(w_K, 1)``, from
    mpmath's exponential of the ZOH matrix of eq. (15) and the force law (12), (14): ``F = K_e y + B_e v
    - m_r a_cmd``, ``a_cmd = (ff - K_d (y - y*) - B_d v - F)/M`` with ``y, v`` deviations,
    i.e. the input ``u = F - F* = L x`` of ``m_r y'' = -K_e y - B_e y' + u``."""
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    ke, be, mr, kd, bd = (mpmath.mpf(x) for x in (env.stiffness, env.damping, smp.robot_mass,
                                                   imp.stiffness, imp.damping))
    h = 1 / mpmath.mpf(smp.rate)
    E = mpmath.expm(mpmath.matrix([[0, h, 0], [-ke / mr * h, -be / mr * h, h / mr], [0, 0, 0]]))
    w = _mp(Fraction(scale_of(scenario)))
    out = []
    for M in (mpmath.mpf(20.0), mpmath.mpf(10.0)):
        L = (ke - mr * (ke + kd) / M, be - mr * (be + bd) / M)
        A = [[E[i, j] + E[i, 2] * L[j] for j in range(2)] for i in range(2)]
        out.append([[A[0][0], A[0][1] * w], [A[1][0] / w, A[1][1]]])
    return out


@pytest.mark.parametrize("robot_mass, rate", [(20.0, 1.0e3), (20.0, 1.0e4), (50.0, 300.0)])
def test_the_enclosed_one_sample_maps_contain_the_exact_maps(robot_mass, rate) -> None:
    scenario = _sampled(robot_mass, rate)
    with mpmath.workprec(PREC):
        exact = _exact_maps(scenario)
        As, _, h, _ = enclosed_maps(scenario)
        assert h == Fraction(1) / Fraction(rate)
        for enc, ex in zip(As, exact, strict=True):
            _assert_encloses(enc, ex)


@pytest.mark.parametrize("n", [4, 8, 12, 16, 32, 128])
def test_the_sector_modes_are_law_39_at_the_middle_ray(n: int) -> None:
    """Sector ``k`` of ``n`` equal sectors spans the angles ``[k, k+1] 2 pi / n`` of the measured plane
    ``(v, a)``; its middle ray has ``v a > 0`` (m_max, index 0) or ``< 0`` (m_min, index 1)."""
    for k in range(n):
        mid = (k + 0.5) * 2 * math.pi / n
        va = math.cos(mid) * math.sin(mid)
        assert va != 0
        assert sector_mode(n, k) == (0 if va > 0 else 1), (n, k)


@functools.cache
def _sampled_document() -> str:
    from proofs.certificates.issuers.certify import certify

    cert = certify(_sampled(20.0, 1.0e4))
    assert cert.status == "certified", cert.summary
    return json.dumps(cert.document)


@pytest.fixture
def sampled_doc() -> dict:
    return json.loads(_sampled_document())


def test_the_honest_sampled_document_verifies_with_exact_check_null(sampled_doc: dict) -> None:
    """The premise of the next test: ``exact_check: null`` alone is no failure."""
    assert verify_certificate({**sampled_doc, "exact_check": None}).ok


@pytest.mark.parametrize("which", [0, "middle", -1])
def test_a_deleted_required_transition_is_named_even_with_exact_check_null(sampled_doc: dict, which) -> None:
    forged = copy.deepcopy(sampled_doc)
    k = len(forged["transitions"]) // 2 if which == "middle" else which
    gone = forged["transitions"].pop(k)
    forged["exact_check"] = None
    check = verify_certificate(forged)
    assert not check.ok
    assert any("transitions:" in f and "are not listed" in f for f in check.failures), check.failures
    assert check.checked == len(sampled_doc["pieces"]) + len(forged["transitions"]), (gone, check.checked)


def _mid_va(r1, r2) -> float:
    """``v a`` on the middle ray of the sector ``(r1, r2)``: > 0 is m_max's quadrant (law 39)."""
    return float((r1[0] + r2[0]) * (r1[1] + r2[1]))


def _observed_transitions(doc: dict, scenario: Scenario, x0, samples: int) -> list[tuple[set[int], set[int]]]:
    """Consecutive pieces along the float one-sample maps of :func:`hybrid.sampled.contact_step`
    (independent of the checker's enclosures): the piece of sample ``k`` is (``M_(k-1)``, the sector
    of ``u_k = (v_k, a_k / w_K)`` whose mode is ``M_k``, law (39)); each as the set of candidate
    pieces (two where ``u_k`` lies within rounding of a ray)."""
    import numpy as np

    from hybrid.sampled import contact_step

    n, half, w = doc["sectors"], doc["sectors"] // 2, doc["w_K"]
    rays = [np.array([float(Fraction(a)), float(Fraction(b))]) for a, b in doc["rays"]]
    rays = rays + [-r for r in rays]
    maps = {m: contact_step(scenario, m, scenario.sampling.rate) for m in (20.0, 10.0)}
    index = {20.0: 0, 10.0: 1}
    x, prev, pieces = np.asarray(x0, dtype=float), 10.0, []
    for _ in range(samples):
        A, c = maps[prev]
        xn = A @ x
        u = np.array([xn[1], (c @ x) / w])
        M = 20.0 if u[0] * u[1] > 0 else 10.0 if u[0] * u[1] < 0 else prev
        tol = 1e-12 * float(np.linalg.norm(u))
        sectors = {j % half for j in range(n) if rays[j][0] * u[1] - rays[j][1] * u[0] >= -tol
                   and u[0] * rays[(j + 1) % n][1] - u[1] * rays[(j + 1) % n][0] >= -tol
                   and (0 if _mid_va(rays[j], rays[(j + 1) % n]) > 0 else 1) == index[M]}
        assert sectors, u
        pieces.append({index[prev] * half + s for s in sectors})
        x, prev = xn, M
    return list(zip(pieces[:-1], pieces[1:], strict=True))


def test_every_transition_of_the_simulated_loop_is_required(sampled_doc: dict) -> None:
    """:func:`proofs.certificates.checkers.exact_sampled.required_transitions` over-approximates what the loop does:
    every
    pair of consecutive pieces along 8 runs of the exact float maps is in the set it requires (a
    transition it forgot would be a decrease condition nobody checks)."""
    import numpy as np

    from proofs.certificates.checkers.exact_sampled import h_rows, parse_rays, required_transitions

    scenario = _sampled(20.0, 1.0e4)
    n, rays = parse_rays(sampled_doc)
    As, _, _, Cs = enclosed_maps(scenario)
    need = required_transitions(n, rays, As, h_rows(As, Cs))
    rng = np.random.default_rng(7)
    seen = set()
    for _ in range(8):
        for before, after in _observed_transitions(sampled_doc, scenario, rng.normal(size=2) * [1e-3, 0.1], 400):
            assert any((a, b) in need for a in before for b in after), (before, after)
            seen |= {(a, b) for a in before for b in after if (a, b) in need}
    assert len(seen) > n // 2, (len(seen), n)  # the runs visit many transitions, not a few


# -- the exact tests the conditions rest on --------------------------------------------------------
def _is_pd(M) -> bool:
    """Leading minors of an exact symmetric 2x2 matrix."""
    return M[0][0] > 0 and M[0][0] * M[1][1] - M[0][1] * M[1][0] > 0


@pytest.mark.parametrize("C, R, expected", [
    ([[1, 0], [0, 1]], [[0, 0], [0, 0]], True),
    ([[1, 0], [0, 1]], [[2, 0], [0, 0]], False),  # the member diag(-1, 1)
    ([[1, 0], [0, 10]], [[2, 0], [0, 0]], False),  # the member diag(-1, 10)
    ([[10, 0], [0, 1]], [[0, 0], [0, 2]], False),  # the member diag(10, -1)
    ([[1, 0], [0, 1]], [[0, 1], [1, 0]], False),  # the member [[1, 1], [1, 1]] is singular
    ([[1, Fraction(11, 10)], [Fraction(11, 10), 1]], [[0, 0], [0, 0]], False),  # det = -21/100
    ([[1, Fraction(9, 10)], [Fraction(9, 10), 1]], [[0, 0], [0, 0]], True),
])
def test_the_interval_positivity_test_at_known_matrices(C, R, expected) -> None:
    M = ([[Fraction(x) for x in row] for row in C], [[Fraction(x) for x in row] for row in R])
    assert exact_sampled._pd_margin(M)[0] is expected


@pytest.mark.parametrize("seed", range(20))
def test_the_interval_positivity_test_accepts_only_if_every_member_is_positive_definite(seed: int) -> None:
    """Soundness against the corners: a symmetric interval matrix accepted by the test has every
    corner member positive definite (the corners of (a, b, d) include the worst of each minor)."""
    import itertools
    import random

    rng = random.Random(seed)
    accepted = 0
    for _ in range(50):
        a, d = (Fraction(rng.randint(1, 40), 4) for _ in range(2))
        b = Fraction(rng.randint(-40, 40), 8)
        ra, rb, rd = (Fraction(rng.randint(0, 8), 8) for _ in range(3))
        ok, _ = exact_sampled._pd_margin(([[a, b], [b, d]], [[ra, rb], [rb, rd]]))
        corners = [[[a + s0 * ra, b + s1 * rb], [b + s1 * rb, d + s2 * rd]]
                   for s0, s1, s2 in itertools.product((-1, 1), repeat=3)]
        if ok:
            accepted += 1
            assert all(_is_pd(m) for m in corners), (a, b, d, ra, rb, rd)
    assert accepted > 0


def test_the_common_quadratic_test_at_known_matrices() -> None:
    """``P > 0`` and ``A^T P + P A < 0``: decided exactly; each failing part alone gives False."""
    from proofs.certificates.checkers.exact import is_common_quadratic

    eye = [[Fraction(1), Fraction(0)], [Fraction(0), Fraction(1)]]
    hurwitz = [[Fraction(-1), Fraction(1)], [Fraction(-1), Fraction(-1)]]  # A^T + A = -2 I
    lossless = [[Fraction(0), Fraction(1)], [Fraction(-1), Fraction(0)]]  # A^T + A = 0
    assert is_common_quadratic(eye, [hurwitz])
    assert not is_common_quadratic([[Fraction(-1), Fraction(0)], [Fraction(0), Fraction(1)]], [hurwitz])
    assert not is_common_quadratic(eye, [hurwitz, lossless])
    assert not is_common_quadratic(eye, [lossless, hurwitz])


def test_a_sampled_certificate_covers_only_the_same_noise_sigma(sampled_doc: dict) -> None:
    """The noise bound is for |n_k| <= 3 sigma: a scenario with another sigma is not covered, one
    that differs only in the seed is."""
    from hybrid import AccelerometerNoise
    from proofs.certificates.checkers.checking import Collector
    from proofs.certificates.checkers.exact_sampled import covers_sampled
    from proofs.certificates.checkers.scope import point_box

    base = _sampled(20.0, 1.0e4)
    box = point_box(base)
    noisy = dataclasses.replace(base, noise=AccelerometerNoise("z", 1.0e4, 1))
    # a noise bound well inside the contact region (1 um against the 10 mm static penetration)
    noisy_doc = {**sampled_doc, "noise_bound": {"position_bound": 1.0e-6, "leaves_contact": False}}
    for other, covered in [(AccelerometerNoise("z", 1.0e4, 7), True), (AccelerometerNoise("z", 2.0e4, 1), False),
                           (AccelerometerNoise("z", 1.0e4, 1, density=1.0e3), False), (None, False)]:
        out = Collector()
        covers_sampled(noisy_doc, noisy, box, dataclasses.replace(base, noise=other), box, out)
        assert (not out.failures) is covered, (other, out.failures)


def test_parse_document_reads_an_honest_document_and_names_invalid_json(sampled_doc: dict) -> None:
    from proofs.certificates.checkers.checking import CertificateFormatError, parse_document

    text = json.dumps(sampled_doc)
    assert parse_document(text) == json.loads(text)
    with pytest.raises(CertificateFormatError, match=r"invalid JSON \(line 1: "):
        parse_document('{"kind": ')


@pytest.mark.parametrize("seed", range(5))
def test_the_interval_determinant_and_symmetric_part_contain_every_member(seed: int) -> None:
    """Wide intervals (no grid): ``det`` and ``(M + M^T)/2`` of every corner member lie in the
    enclosures :func:`proofs.certificates.checkers.exact_sampled._det` and ``_sym_interval`` give (the orientation of
    the
    image cones and every positivity test rest on them)."""
    import itertools
    import random

    rng = random.Random(seed)
    for _ in range(20):
        C = [[Fraction(rng.randint(-9, 9), rng.randint(1, 3)) for _ in range(2)] for _ in range(2)]
        R = [[Fraction(rng.randint(0, 9), rng.randint(1, 3)) for _ in range(2)] for _ in range(2)]
        (dc, dr) = exact_sampled._det((C, R))
        Sc, Sr = exact_sampled._sym_interval((C, R))
        for s in itertools.product((-1, 1), repeat=4):
            M = [[C[i][j] + s[2 * i + j] * R[i][j] for j in range(2)] for i in range(2)]
            assert abs(M[0][0] * M[1][1] - M[0][1] * M[1][0] - dc) <= dr
            for i in range(2):
                for j in range(2):
                    assert abs((M[i][j] + M[j][i]) / 2 - Sc[i][j]) <= Sr[i][j]


def test_the_small_helpers_of_the_sampled_checker_at_their_boundaries() -> None:
    """``_excludes_zero`` (the sign of every member, 0 if it may vanish), ``_nonneg`` (a multiplier
    >= 0, zero and fractions below 1 included) and ``parse_rays`` at the smallest layout (N = 4:
    the two axes and their negatives)."""
    from proofs.certificates.checkers.checking import Rejected
    from proofs.certificates.checkers.exact_sampled import _excludes_zero, _nonneg, parse_rays

    F = Fraction
    assert [_excludes_zero((F(c), F(r))) for c, r in [(3, 1), (-3, 1), (1, 3), (-1, 3), (1, 1), (0, 0)]] == \
        [1, -1, 0, 0, 0, 0]
    assert _nonneg("0", "t") == 0 and _nonneg("1/2", "t") == F(1, 2) and _nonneg(3, "t") == 3
    with pytest.raises(Rejected, match="t: expected a multiplier >= 0"):
        _nonneg("-1/1000", "t")
    n, rays = parse_rays({"sectors": 4, "rays": [["1", "0"], ["0", "1"]]})
    assert n == 4 and rays == [(1, 0), (0, 1), (-1, 0), (0, -1)]
    for bad in (0, 2, 6, True, "4"):
        with pytest.raises(Rejected, match="sectors: expected a multiple of 4"):
            parse_rays({"sectors": bad, "rays": []})


@pytest.mark.parametrize("change, failing", [
    ({}, set()),
    ({"box_stiffness": (0.0, 1.0e5)}, {"K_e > 0"}),  # no spring at the soft end of the box
    ({"ff": (1000.0, 1000.0), "B_d": 0.0}, {"ff_max - ff_min > 0 or B_d > 0"}),  # no dissipation in free flight
    ({"ff": (1000.0, 1000.0)}, set()),  # B_d = 10 dissipates
    ({"K_d": 5.0}, {"K_d = 0"}),
    ({"ff": (1000.0, 3000.0), "masses": (20.0, 20.0)}, set()),
    ({"ff": (1500.0, 1500.0), "masses": (20.0, 20.0)}, {"r^2"}),  # r^2 = 1: no geometric decrease
])
def test_the_contact_loss_preconditions_fail_exactly_where_their_statement_does(change, failing) -> None:
    """Each precondition of :func:`proofs.certificates.checkers.scope.contact_loss_conditions` against its own
    statement,
    one broken at a time (values at the ends of the box, not inside)."""
    from hybrid import EnvironmentBox, FeedforwardSwitching
    from proofs.certificates.checkers.scope import contact_loss_conditions

    K_d = change.get("K_d", 0.0)
    ff = change.get("ff", (1000.0, 1200.0))
    scenario = Scenario(Impedance(10.0, change.get("B_d", 10.0), K_d, ff[0]), Environment(1.0e5, 10.0, 0.0),
                        (MassSwitching(*change.get("masses", (10.0, 20.0))),
                         FeedforwardSwitching(*ff)), 1.0)
    box = EnvironmentBox(change.get("box_stiffness", (1.0e4, 1.0e5)), (0.0, 10.0))
    got = {name.split(" (")[0] for name, holds, _ in contact_loss_conditions(scenario, box) if not holds}
    assert {g for g in got if any(g.startswith(f) for f in failing)} == got and len(got) == len(failing), got


def test_index_in_accepts_exactly_the_indices_0_to_n_minus_1() -> None:
    from proofs.certificates.checkers.checking import index_in

    assert [index_in(k, 4) for k in range(4)] == [0, 1, 2, 3]
    assert index_in(1.0, 4) == 1  # a number by its value, one rule for every kind (checking.integer)
    for bad in (4, -1, 5, 4.0, True, False, 1.5, "1", None):
        with pytest.raises(TypeError, match=r"expected a sector index 0\.\.3"):
            index_in(bad, 4)


def test_the_exact_positive_definite_test_at_known_matrices() -> None:
    """Leading minors of :func:`proofs.certificates.checkers.exact.is_positive_definite` against matrices whose
    eigenvalues are known: ``[[1, b], [b, 1]]`` has ``1 +- b``."""
    from proofs.certificates.checkers.exact import is_positive_definite, is_positive_semidefinite

    F = Fraction
    for b, pd in [(F(9, 10), True), (F(-9, 10), True), (F(11, 10), False), (F(-11, 10), False), (F(1), False)]:
        assert is_positive_definite([[F(1), b], [b, F(1)]]) is pd, b
    assert is_positive_semidefinite([[F(1), F(1)], [F(1), F(1)]])
    assert not is_positive_definite([[F(-1), F(0)], [F(0), F(-1)]])
    assert not is_positive_definite([[F(1), F(1, 2)], [F(0), F(1)]])  # not symmetric
