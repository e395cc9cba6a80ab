"""Claim verdicts: each follows from its computation (perturb the input, the verdict moves), an undecided
sign never decides. Each verdict against an independent numerical oracle: ``test_claim_oracles.py``."""

from __future__ import annotations

import math

import pytest
import sympy as sp

import proofs.symbolic.claims as cl
from hybrid import AffineFlow
from proofs.symbolic import derivations as dv
from proofs.symbolic import symbols as S
from proofs.symbolic.claims import ClaimVerdict, check_claims, sign_table
from proofs.symbolic.paper import TABLES


@pytest.fixture(scope="module")
def claims() -> dict:
    return {c.id: c for c in check_claims()}


def test_every_claim_is_quoted_sorted_and_explained(claims: dict) -> None:
    ordered = check_claims()
    assert list(ordered) == sorted(ordered, key=lambda c: (c.equations[0], c.id))
    assert all(isinstance(c.verdict, ClaimVerdict) and c.statement and c.note for c in ordered)
    assert {"table-1", "table-2", "table-3", "table-4", "table-5", "noise-100k", "noise-1M"} <= set(claims)
    for claim in ordered:  # a reason exactly where the algebra gives no verdict of its own
        needs_reason = claim.verdict in (ClaimVerdict.NOT_CHECKABLE, ClaimVerdict.EDITORIAL)
        assert bool(claim.reason) == needs_reason, claim.id
        assert claim.scope in (cl.GENERAL, cl.PAPER), claim.id


def _run_with_sign(monkeypatch: pytest.MonkeyPatch, answer: object) -> tuple[dict, set]:
    """Every claim with the sign helper forced to ``answer``; also which claims asked it."""
    callers: set = set()
    current: list = []

    def forced(expr: sp.Expr, sign: str) -> object:
        callers.add(current[-1])
        return answer

    monkeypatch.setattr(cl, "_decide", forced)
    out = {}
    for index, check in enumerate(cl._CHECKS):
        current.append(index)
        claim = check()
        out[claim.id] = (index, claim)
    return out, callers


def test_an_undecided_sign_gives_not_checkable_never_a_verdict(
    claims: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The probe of issue P8: with the sign helper undecided, every claim that asks it is not_checkable
    (with the reason), and every other claim keeps its verdict."""
    forced, callers = _run_with_sign(monkeypatch, None)
    asked = {cid for cid, (index, _) in forced.items() if index in callers}
    assert {"25-underdamped", "damped-parameters", "63-alternative", "fig9-sliding", "68-avoid"} <= asked
    for cid, (_, claim) in forced.items():
        if cid in asked:
            assert claim.verdict is ClaimVerdict.NOT_CHECKABLE, cid
            assert claim.reason == cl.UNDECIDED or "decide" in claim.reason, cid
        else:
            assert claim.verdict is claims[cid].verdict, cid


def test_the_old_false_on_undecided_would_have_flipped_25(claims: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    """A sign answered False is a proof of the negation; the claims must then still not confirm 25."""
    forced, _ = _run_with_sign(monkeypatch, False)
    assert claims["25-underdamped"].verdict is ClaimVerdict.CONTRADICTED
    assert forced["25-underdamped"][1].verdict is not ClaimVerdict.CONFIRMED


def test_every_verdict_word_is_used_and_editorial_has_its_reason(claims: dict) -> None:
    words = {c.verdict for c in claims.values()}
    assert words >= {ClaimVerdict.CONFIRMED, ClaimVerdict.CONTRADICTED, ClaimVerdict.REFINED, ClaimVerdict.EDITORIAL}
    editorial = [c for c in claims.values() if c.verdict is ClaimVerdict.EDITORIAL]
    assert [c.id for c in editorial] == ["55-mass-small"]
    assert "practical" in editorial[0].reason and "units" in editorial[0].reason
    assert "M_d/(K_d + K_e) < 1" in editorial[0].note  # what the model does decide


# --- each verdict follows from its computation: perturb the input, the verdict moves ---------------------


def test_21_tracking_follows_the_final_force() -> None:
    assert cl._claim_tracking().verdict is ClaimVerdict.CONFIRMED
    biased = S.ff * S.K_e / (S.K_e + 1)  # a final force that misses ff even with K_d = 0
    assert cl._claim_tracking(final_force=biased).verdict is ClaimVerdict.CONTRADICTED


def test_25_follows_the_sign_of_the_discriminant(monkeypatch: pytest.MonkeyPatch) -> None:
    assert cl._claim_underdamped().verdict is ClaimVerdict.CONTRADICTED
    real = dv.eq_18()
    monkeypatch.setattr(dv, "eq_18", lambda: dv.Derivation(18, -real.expression))
    assert cl._claim_underdamped().verdict is ClaimVerdict.CONFIRMED


def test_sliding_claims_follow_the_margin(monkeypatch: pytest.MonkeyPatch) -> None:
    ids = ("63-lower", "63-alternative", "fig9-sliding", "68-avoid")
    checks = (cl._claim_63_lower, cl._claim_63_alt, cl._claim_fig9, cl._claim_68_avoid)
    before = [check().verdict for check in checks]
    assert before == [ClaimVerdict.CONTRADICTED] + [ClaimVerdict.CONFIRMED] * 3, ids
    real = dv.margin_in_force
    monkeypatch.setattr(dv, "margin_in_force", lambda after: -real(after))
    after = [check().verdict for check in checks]
    assert after == [ClaimVerdict.CONFIRMED] + [ClaimVerdict.CONTRADICTED] * 3, ids


def test_61_sign_needs_the_affine_flow(monkeypatch: pytest.MonkeyPatch) -> None:
    assert cl._claim_61_sign().verdict is ClaimVerdict.CONFIRMED
    real = cl.model.acceleration
    monkeypatch.setattr(cl.model, "acceleration", lambda **kw: real(**kw) + S.xdot**2 * S.x)
    changed = cl._claim_61_sign()
    assert changed.verdict is ClaimVerdict.NOT_CHECKABLE and changed.reason


def test_62_sliding_follows_the_statement() -> None:
    assert cl._claim_62_sliding().verdict is ClaimVerdict.CONFIRMED
    assert cl._claim_62_sliding(sign_changes=False).verdict is ClaimVerdict.CONTRADICTED


def test_62_reference_follows_the_cited_equation() -> None:
    assert cl._claim_62_reference().verdict is ClaimVerdict.REFINED  # (62) holds ff_max, not ff_min
    assert cl._claim_62_reference(cited=68).verdict is ClaimVerdict.CONFIRMED


@pytest.mark.parametrize(
    ("printed", "smaller", "law"),
    [
        ((S.f - S.ff_min) / 2, ClaimVerdict.REFINED, ClaimVerdict.CONTRADICTED),  # as printed
        ((S.f + S.ff_min) / 2, ClaimVerdict.CONFIRMED, ClaimVerdict.CONFIRMED),  # the midpoint
        (2 * S.f, ClaimVerdict.CONTRADICTED, ClaimVerdict.NOT_CHECKABLE),  # never below a positive force
    ],
)
def test_69_verdicts_follow_below_and_keeps(printed: sp.Expr, smaller: ClaimVerdict, law: ClaimVerdict) -> None:
    one = cl._claim_69_smaller(printed=printed)
    assert one.verdict is smaller, one.note
    assert cl._claim_69_law(printed=printed).verdict is law
    if smaller is ClaimVerdict.REFINED:
        assert "fails at" in one.derived and "ff_min >= 0" in one.note


def test_paper_value_claims_follow_the_printed_numbers() -> None:
    assert cl._claim_phase1().verdict is ClaimVerdict.CONTRADICTED
    assert cl._claim_phase1(printed_ms=1).verdict is ClaimVerdict.CONFIRMED
    assert cl._claim_constant_acc().verdict is ClaimVerdict.CONFIRMED
    assert cl._claim_constant_acc(sp.Rational(1, 10**5)).verdict is ClaimVerdict.CONTRADICTED


def test_table_verdict_follows_the_printed_cells() -> None:
    rows = TABLES[1].rows
    assert cl._claim_table(1).verdict is ClaimVerdict.CONFIRMED
    flipped = (rows[0], ("Velocity", "<0", "<0"), *rows[2:])
    assert cl._claim_table(1, printed_rows=flipped).verdict is ClaimVerdict.CONTRADICTED


def test_scopes_say_what_a_confirmation_rests_on(claims: dict) -> None:
    for cid in ("phase1-duration", "constant-acceleration", "69-law"):
        assert claims[cid].scope == cl.PAPER, cid
    for cid in ("63-alternative", "fig9-sliding", "68-avoid"):  # proved for every gap p > 0, not one point
        assert claims[cid].scope == cl.GENERAL and "p > 0" in claims[cid].derived, cid


def _state_on(flow: AffineFlow, t: float, x: float, v: float) -> tuple[float, float]:
    return flow.state(x, v, t)


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_tables_1_to_4_by_simulation(number: int) -> None:
    """Start exactly on the surface, integrate a little back and forth, read the signs."""
    flow = AffineFlow(k=1e4, beta=2.0, u=100.0)  # K/M, B/M, (ff + K_e x_e)/M of an underdamped contact
    if number in (1, 2):  # on S_2: xddot = 0, with the velocity sign the table states
        v = 0.3 if number == 1 else -0.3
        x = (flow.u - flow.beta * v) / flow.k
    else:  # on S_1: xdot = 0 with the acceleration sign the table states
        v, x = 0.0, (0.02 if number == 3 else 0.0)  # beyond (3) or short of (4) the equilibrium u/k
    h = 1e-5
    signs = []
    for t in (-h, h):
        xt, vt = flow.state(x, v, t)
        a = flow.acceleration(xt, vt)
        signs.append((a, vt, a * vt))
    derived = sign_table(number)
    as_sign = {">0": 1, "<0": -1}
    rows = {r[0]: r for r in derived}
    acc = [math.copysign(1, s[0]) for s in signs]
    vel = [math.copysign(1, s[1]) for s in signs]
    prod = [math.copysign(1, s[2]) for s in signs]
    assert acc == [as_sign[rows["Acceleration"][1]], as_sign[rows["Acceleration"][2]]]
    assert vel == [as_sign[rows["Velocity"][1]], as_sign[rows["Velocity"][2]]]
    assert prod == [as_sign[rows[r"\dot{x}\ddot{x}"][1]], as_sign[rows[r"\dot{x}\ddot{x}"][2]]]
    # and the printed values (not the printed row label of tables 3-4) agree
    assert [r[1:] for r in TABLES[number].rows] == [r[1:] for r in derived]


# --- ffmin-time and 69-law: every verdict word is reachable from the computation ----------------------


def test_ffmin_time_is_confirmed_when_both_parts_fall(monkeypatch: pytest.MonkeyPatch) -> None:
    """A return time that falls with ff_min, in the algebra (c grows with ff_min) and in the Fig. 16 values
    (the closed-form time scaled by ff_min/1000), makes the claim confirmed: it is not contradicted by fiat."""
    real_w, real_rebound = cl._w_parameter, cl.feedforward_rebound

    def rebound() -> object:
        r = real_rebound()
        return type(r)(r.t_stop, r.distance, r.t_return * S.ff_min / 1000, r.impact_velocity,
                       r.small_damping_velocity)

    monkeypatch.setattr(cl, "_w_parameter", lambda mass, feed: real_w(mass, feed) * feed**2)
    monkeypatch.setattr(cl, "feedforward_rebound", rebound)
    claim = cl._claim_ffmin_time()
    assert claim.verdict is ClaimVerdict.CONFIRMED, claim.note
    assert "the return time falls" in claim.note and "the impact velocity falls" in claim.note


def test_ffmin_time_is_not_checkable_when_the_algebra_and_the_printed_values_disagree(
        monkeypatch: pytest.MonkeyPatch) -> None:
    real_w = cl._w_parameter
    monkeypatch.setattr(cl, "_w_parameter", lambda mass, feed: real_w(mass, feed) * feed**2)
    claim = cl._claim_ffmin_time()
    assert claim.verdict is ClaimVerdict.NOT_CHECKABLE and "disagree on the time" in claim.reason


def test_ffmin_time_velocity_part_is_decided(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cl, "_velocity_grows_with_feed", lambda: None)
    claim = cl._claim_ffmin_time()  # the time part alone (contradicted) decides the conjunction
    assert claim.verdict is ClaimVerdict.CONTRADICTED and "the impact velocity is undecided" in claim.note


def test_69_law_false_in_general_is_contradicted_not_undecided(monkeypatch: pytest.MonkeyPatch) -> None:
    """The midpoint passes the paper-values test; a sign proved False at every crossing is a contradiction."""
    midpoint = (S.f + S.ff_min) / 2
    assert cl._claim_69_law(printed=midpoint).verdict is ClaimVerdict.CONFIRMED
    real = cl._decide
    monkeypatch.setattr(cl, "_decide", lambda e, s: False if s == "nonnegative" else real(e, s))
    claim = cl._claim_69_law(printed=midpoint)
    assert claim.verdict is ClaimVerdict.CONTRADICTED and not claim.reason
    assert "reverses law (56)" in claim.note
