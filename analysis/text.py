"""Plain-text helpers of the human outputs (the report's folded cells, the examples list)."""

from __future__ import annotations

__all__ = ["ABBREVIATIONS", "first_sentence"]

#: Words whose final dot ends no sentence (compared in lower case).
ABBREVIATIONS = ("e.g", "i.e", "fig", "figs", "eq", "eqs", "vs", "cf", "approx")


def first_sentence(text: str, *, preview: bool = True) -> str:
    """The first sentence of ``text`` (the summary of a folded cell): up to the first ``. `` or ``; ``
    outside parentheses, after 40 characters, that is not an abbreviation (``e.g.``, ``Fig.``) or an
    ellipsis; the first words and "..." when no sentence ends early enough. The cell's full text follows
    it in the ``<details>``: the summary is a preview, not a shortened text. ``preview=False``: the
    whole text when no sentence ends early enough (a list that must not shorten)."""
    depth = 0
    for i, ch in enumerate(text):
        depth += (ch in "([") - (ch in ")]")
        if depth or i < 40 or ch not in ".;" or text[i + 1:i + 2] != " " or text[i - 1] == ".":
            continue
        if ch == "." and text[:i].split()[-1].lstrip("(").lower() in ABBREVIATIONS:
            continue
        if i + 1 <= 0.8 * len(text):
            return text[:i + 1]
        break
    if not preview:
        return text
    out = ""
    for w in text.split():
        if len(out) + len(w) + 1 > 120:
            break
        out = f"{out} {w}" if out else w
    return out + " ..."
