"""Layout helpers of ``derivations.tex``: long displayed formulas broken into lines, and prose
whose symbol names (``K_e``, ``xdot``, ``J^T``) are set as math.

Both only re-arrange what they are given. :func:`break_math` cuts a LaTeX formula between
its tokens, so that the pieces, joined, are the formula itself (character for character): a
derived equation printed on several lines is still exactly the LaTeX of the sympy object that
was checked. :func:`prose` turns plain text, as written in the notes, into LaTeX text mode;
spans that are formulas (``f = K_e (x - x_e)``) become inline math, the rest is escaped.

Widths are estimates in points for the ``article`` class at 10 pt (Computer Modern): close
enough to choose line breaks, and checked by the test that compiles the PDF and reads the
``Overfull \\hbox`` warnings of the log.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

__all__ = ["TEXT_WIDTH", "math_width", "break_math", "display_body", "prose", "escape"]

TEXT_WIDTH = 345.0
"""``\\textwidth`` of ``article`` at 10 pt, in points."""

# -- LaTeX math: tokens and widths ------------------------------------------------------------------

_TOKEN = re.compile(r"\\[A-Za-z]+\*?|\\.|\s+|.", re.S)

_BIN = 4.4  # \medmuskip on both sides of a binary operator
_REL = 5.6  # \thickmuskip on both sides of a relation
_SPACES = {r"\quad": 10.0, r"\qquad": 20.0, "\\ ": 3.3, r"\,": 1.7, r"\:": 2.2, r"\;": 2.8, r"\!": -1.7,
           r"\enspace": 5.0}
_RELATIONS = {"=", "<", ">", r"\le", r"\ge", r"\leq", r"\geq", r"\ne", r"\neq", r"\approx", r"\ll", r"\gg",
              r"\equiv", r"\sim", r"\to", r"\mapsto", r"\in", r"\propto", r"\simeq"}
_ARROWS = {r"\Leftrightarrow", r"\Rightarrow", r"\Leftarrow", r"\iff", r"\implies", r"\Longrightarrow",
           r"\Longleftrightarrow", r"\rightarrow", r"\leftrightarrow"}
_BINARY = {"+", "-", r"\pm", r"\mp", r"\cdot", r"\times"}
_ONE_ARG = {r"\dot", r"\ddot", r"\dddot", r"\hat", r"\bar", r"\tilde", r"\vec", r"\widehat", r"\overline",
            r"\underline", r"\boldsymbol", r"\mathbf", r"\mathit", r"\mathcal"}
_TEXT_ARG = {r"\text", r"\mathrm", r"\operatorname", r"\textrm", r"\textit", r"\texttt", r"\textbf", r"\mbox"}
_FRACS = {r"\frac": None, r"\dfrac": 1.0, r"\tfrac": 0.7}
_BIG = {r"\big", r"\Big", r"\bigg", r"\Bigg", r"\bigl", r"\bigr", r"\Bigl", r"\Bigr", r"\biggl", r"\biggr"}
_NAMED = {r"\infty": 10.0, r"\ldots": 13.4, r"\dots": 13.4, r"\cdots": 13.4, r"\partial": 5.7, r"\{": 5.0,
          r"\}": 5.0, r"\|": 5.0, r"\varphi": 6.0, r"\Delta": 8.3, r"\ell": 4.2, r"\prime": 2.8}
_OPERATORS = {r"\log", r"\exp", r"\sin", r"\cos", r"\min", r"\max", r"\ln", r"\det", r"\sign", r"\lim"}
_UPRIGHT = 5.0  # mean width of an upright letter or digit
_TEXT_CHAR = 4.6  # mean width of a character of \text{...} (lower case mostly)
_OPENERS, _CLOSERS = {"(", "[", r"\{", r"\langle", r"\lbrace"}, {")", "]", r"\}", r"\rangle", r"\rbrace"}


def _tokens(tex: str) -> list[str]:
    return _TOKEN.findall(tex)


def _char_width(ch: str) -> float:
    if ch.isdigit():
        return 5.0
    if ch.isalpha():
        return 7.4 if ch.isupper() else 5.6
    return {"(": 3.9, ")": 3.9, "[": 2.8, "]": 2.8, "|": 2.8, "/": 5.0, "'": 2.8, ".": 2.8, "!": 2.8,
            "*": 5.0, "?": 4.7}.get(ch, 5.0)


class _Measure:
    """A recursive-descent estimate of the natural width of a token list."""

    def __init__(self, tokens: list[str]) -> None:
        self.t, self.i = tokens, 0

    def _next(self) -> str | None:
        while self.i < len(self.t) and self.t[self.i].isspace():
            self.i += 1
        if self.i >= len(self.t):
            return None
        tok = self.t[self.i]
        self.i += 1
        return tok

    def _group(self, scale: float) -> float:
        """One argument: a ``{...}`` group or a single token."""
        tok = self._next()
        if tok is None:
            return 0.0
        if tok == "{":
            return self.run(scale, stop="}")
        self.i -= 1
        return self._atom(scale, single=True)

    def _text_group(self, scale: float) -> float:
        tok = self._next()
        if tok != "{":
            return _UPRIGHT * scale
        depth, width = 1, 0.0
        while self.i < len(self.t) and depth:
            tok = self.t[self.i]
            self.i += 1
            depth += (tok == "{") - (tok == "}")
            if depth:
                width += 3.3 * scale if tok.isspace() else (_TEXT_CHAR * scale * (len(tok) if tok.isalnum() else 1))
        return width

    def _environment(self, scale: float) -> float:
        name = ""
        if self._next() == "{":
            while self.i < len(self.t) and self.t[self.i] != "}":
                name += self.t[self.i]
                self.i += 1
            self.i += 1
        rows, cells, cell = [], [], 0.0
        inner = 0.7 if name == "cases" and scale >= 1.0 else scale
        while self.i < len(self.t):
            tok = self._next()
            if tok is None or tok == r"\end":
                self._group(scale)  # {name}
                break
            if tok == r"\\":
                cells.append(cell)
                rows.append(cells)
                cells, cell = [], 0.0
            elif tok == "&":
                cells.append(cell)
                cell = 0.0
            else:
                self.i -= 1
                cell += self._atom(max(inner, 1.0) if name == "cases" else scale)
        cells.append(cell)
        rows.append(cells)
        width = max(sum(r) + 10.0 * (len(r) - 1) for r in rows)
        return width + (9.0 if name == "cases" else 10.0 if "matrix" in name else 0.0)

    def _atom(self, scale: float, single: bool = False) -> float:
        tok = self._next()
        if tok is None:
            return 0.0
        if tok == "{":
            if self.i + 1 < len(self.t) and self.t[self.i + 1] == "}" and self.t[self.i] in _RELATIONS | _BINARY:
                self.i += 2  # {>}: an ordinary symbol, no space around it
                return 7.8 * scale
            return self.run(scale, stop="}")
        if tok in ("^", "_"):
            return self._group(max(scale * 0.7, 0.5))
        if tok in _SPACES:
            return _SPACES[tok] * scale
        if tok in _FRACS:
            fixed = _FRACS[tok]
            inner = scale if fixed is None and scale >= 1.0 else (fixed or scale * 0.7)
            inner = max(inner, 0.5)
            return max(self._group(inner), self._group(inner)) + 2.4 * scale
        if tok == r"\sqrt":
            if self.i < len(self.t) and self.t[self.i] == "[":
                while self.i < len(self.t) and self.t[self.i] != "]":
                    self.i += 1
                self.i += 1
            return self._group(scale) + 8.3 * scale
        if tok in _ONE_ARG:
            return self._group(scale)
        if tok in _TEXT_ARG:
            return self._text_group(scale) + (1.7 * scale if tok == r"\operatorname" else 0.0)
        if tok in (r"\left", r"\right") or tok in _BIG:
            delim = self._next() or "."
            return 1.2 if delim == "." else (_NAMED.get(delim) or _char_width(delim[-1])) * scale + 1.0
        if tok == r"\begin":
            return self._environment(scale)
        if tok in _RELATIONS:
            return (7.8 + (_REL if scale >= 1.0 else 0.0)) * scale
        if tok in _ARROWS:
            return (10.0 + (_REL if scale >= 1.0 else 0.0)) * scale + (11.0 if tok == r"\iff" else 0.0)
        if tok in _BINARY:
            return (7.8 + (_BIN if scale >= 1.0 and not single else 0.0)) * scale
        if tok in (",", ";"):
            return (2.8 + 1.7) * scale
        if tok == ":":
            return (2.8 + _REL) * scale
        if tok in _OPERATORS:
            return (_UPRIGHT * (len(tok) - 1) + 1.7) * scale
        if tok in _NAMED:
            return _NAMED[tok] * scale
        if tok.startswith("\\"):
            if len(tok) == 2 and not tok[1].isalpha():
                return _char_width(tok[1]) * scale
            return 6.0 * scale  # a Greek letter or another symbol
        if tok in ("&", "}"):
            return 0.0
        return _char_width(tok) * scale

    def run(self, scale: float, stop: str | None = None) -> float:
        width = 0.0
        while True:
            tok = self._next()
            if tok is None or tok == stop:
                return width
            self.i -= 1
            start = self.i
            w = self._atom(scale)
            # a subscript and a superscript on the same base overlap: count the wider one
            if self.t[start] in ("^", "_") and self.i < len(self.t):
                j = self.i
                while j < len(self.t) and self.t[j].isspace():
                    j += 1
                if j < len(self.t) and self.t[j] in ("^", "_") and self.t[j] != self.t[start]:
                    self.i = j
                    w = max(w, self._atom(scale))
            width += w


def math_width(tex: str | list[str], scale: float = 1.0) -> float:
    """Estimated natural width (pt) of the math ``tex`` in display style at 10 pt."""
    tokens = _tokens(tex) if isinstance(tex, str) else tex
    return _Measure(tokens).run(scale)


# -- line breaking ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Break:
    index: int  # token index where the next line starts
    penalty: float


def _is_operand_end(tok: str) -> bool:
    """Whether ``tok`` can end an operand (so that a following + or - is binary)."""
    if tok.isspace():
        return False
    if tok in _BINARY or tok in _RELATIONS or tok in _ARROWS or tok in _SPACES or tok in _BIG:
        return False
    return tok not in {"{", "(", "[", ",", ";", ":", "&", "^", "_", r"\left", r"\\", r"\{"}


_SEPARATORS = {";": 0.0, ",": 0.15, ":": 0.6}  # a break after one: its penalty ("label: value" holds best)


def _breaks(tokens: list[str]) -> list[_Break]:
    """Places where a formula may be cut: before a top-level relation or binary + / -, after a
    top-level , ; or : (and the spaces that follow it). Never inside braces or an environment."""
    out: list[_Break] = []
    brace = env = left = paren = 0
    last = ""  # the previous non-space token
    k = 0
    while k < len(tokens):
        tok = tokens[k]
        if tok == "{":
            brace += 1
        elif tok == "}":
            brace -= 1
        elif tok == r"\begin":
            env += 1
        elif tok == r"\end":
            env -= 1
        elif tok == r"\left":
            left += 1
        elif tok == r"\right":
            left -= 1
        elif brace == 0 and env == 0 and last and last not in (r"\left", r"\right") and not tok.isspace():
            depth = 0.5 * (left + max(paren, 0))
            if tok in _RELATIONS or tok in _ARROWS:
                if _is_operand_end(last) or last in _SPACES:
                    out.append(_Break(k, (0.05 if tok in _ARROWS else 0.2) + depth))
            elif tok in ("+", "-", r"\pm", r"\mp") and _is_operand_end(last):
                out.append(_Break(k, 0.4 + depth))
            elif tok in _SEPARATORS:
                j = k + 1
                while j < len(tokens) and (tokens[j].isspace() or tokens[j] in _SPACES):
                    j += 1
                if j < len(tokens):
                    out.append(_Break(j, _SEPARATORS[tok] + depth))
            elif tok in ("(", "["):
                paren += 1
            elif tok in (")", "]"):
                paren -= 1
        if not tok.isspace():
            last = tok
        k += 1
    return out


def _line_cost(width: float, limit: float, last: bool) -> float:
    if width > limit:
        return 1000.0 + (width - limit)
    return 0.0 if last else ((limit - width) / limit) ** 2


def break_math(tex: str, width: float, indent: float = 20.0) -> list[str]:
    """``tex`` cut into lines of at most ``width`` pt (estimated; continuation lines lose
    ``indent``), at top-level relations, binary ``+``/``-`` and separators.

    The pieces joined are ``tex``. A formula that fits, or that has no place to cut, is one
    piece. Among the ways to cut, the fewest lines win, then the better places (a separator
    before a relation before a ``+``/``-``, outside ``\\left...\\right`` before inside), then the
    evener lines.
    """
    tokens = _tokens(tex)
    if math_width(tokens) <= width:
        return [tex]
    cuts = _breaks(tokens)
    points = [0, *(c.index for c in cuts), len(tokens)]
    penalty = {c.index: c.penalty for c in cuts}
    best: list[tuple[float, int]] = [(0.0, -1)] + [(float("inf"), -1)] * (len(points) - 1)
    for j in range(1, len(points)):
        for i in range(j):  # the line points[i]:points[j]
            w = math_width(tokens[points[i]:points[j]]) + (indent if i else 0.0)
            last = j == len(points) - 1
            cost = best[i][0] + 1.0 + _line_cost(w, width, last) + (0.0 if last else penalty[points[j]])
            if cost < best[j][0]:
                best[j] = (cost, i)
    chosen, j = [], len(points) - 1
    while j > 0:
        chosen.append(points[j])
        j = best[j][1]
    chosen.append(0)
    chosen.reverse()
    return ["".join(tokens[a:b]) for a, b in zip(chosen, chosen[1:], strict=False)]


def _open_left(piece: str) -> int:
    toks = _tokens(piece)
    return toks.count(r"\left") - toks.count(r"\right")


def display_body(tex: str, width: float) -> str:
    """The body of a display: ``tex`` itself if it fits, else a ``split`` of its
    :func:`break_math` lines (left-aligned, continuation lines indented by ``\\qquad``;
    a ``\\left`` open across a line end is closed by ``\\right.`` and reopened by ``\\left.``)."""
    pieces = break_math(tex, width)
    if len(pieces) == 1:
        return tex
    lines, open_before = [], 0
    for k, piece in enumerate(pieces):
        body = _strip_spaces(piece)
        first = _tokens(body)[0] if body else ""
        if k and (first in _BINARY or first in _RELATIONS or first in _ARROWS):
            body = "{} " + body
        open_after = open_before + _open_left(piece)
        line = r"\left. " * open_before + body + r" \right." * open_after
        lines.append(("& " if k == 0 else r"&\qquad ") + line)
        open_before = open_after
    return "\\begin{split}\n" + " \\\\\n".join(lines) + "\n\\end{split}"


def _strip_spaces(piece: str) -> str:
    toks = _tokens(piece)
    while toks and (toks[-1].isspace() or toks[-1] in _SPACES):
        toks.pop()
    while toks and (toks[0].isspace() or toks[0] in _SPACES):
        toks.pop(0)
    return "".join(toks)


# -- prose -------------------------------------------------------------------------------------------

_TEXT_ESCAPES = {
    "\\": r"\textbackslash{}",
    "_": r"\_",
    "^": r"\^{}",
    "&": r"\&",
    "%": r"\%",
    "#": r"\#",
    "$": r"\$",
    "{": r"\{",
    "}": r"\}",
    "~": r"\~{}",
    "<": r"$<$",
    ">": r"$>$",
    "|": r"$|$",
}


def escape(text: str) -> str:
    """Plain text to LaTeX text mode, character by character."""
    return "".join(_TEXT_ESCAPES.get(ch, ch) for ch in text)


_SPECIAL = {  # written forms that are one token, and their math
    "d/dt": r"\tfrac{d}{dt}",
    "dv/dff": r"\tfrac{dv}{d\,ff}",
    "ug/sqrt(Hz)": r"\,\mu\mathrm{g}/\sqrt{\mathrm{Hz}}",
}
_UNITS = {"N", "m", "s", "kg", "ms", "Hz", "kHz", "KHz", "MHz", "g", "ug", "%", "N/m"}
_GREEK = {"tau": r"\tau", "phi": r"\varphi", "rho": r"\rho", "zeta": r"\zeta", "epsilon": r"\epsilon",
          "alpha": r"\alpha", "omega": r"\omega", "Delta": r"\Delta"}
_FUNCTIONS = {"sqrt": r"\sqrt", "exp": r"\exp", "log": r"\log", "sign": r"\operatorname{sign}"}
_LETTERS = set("BDEFGHJKMNSVXZbcdfghkmpqstvwxy")
"""Single letters that are symbols in the notes (``a`` only next to an operator; ``A``, ``e``,
``i``, ``r`` never: they are English or abbreviations)."""
_MATH_OPS = {"<<": r"\ll", ">>": r"\gg", "<=": r"\le", ">=": r"\ge", "!=": r"\ne", "->": r"\to", "*": r"\cdot",
             "...": r"\ldots"}
_RELATION_WORDS = {"=", "<", ">", "<<", ">>", "<=", ">=", "!=", "->"}

_PROSE_TOKEN = re.compile(
    r"(?P<special>d/dt|dv/dff|ug/sqrt\(Hz\)|N/m)(?![A-Za-z0-9])"
    r"|(?P<script>[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+(?:[+-](?=\)))?)?(?:\^-?[A-Za-z0-9]+)?)"
    r"|(?P<num>\d+(?:\.\d+)?(?:e-?\d+)?)"
    r"|(?P<op><<|>>|<=|>=|!=|->|\.\.\.|[-+*/=<>^])"
    r"|(?P<space>\s+)"
    r"|(?P<other>.)",
    re.S,
)
_COMPOUND = re.compile(r"[A-Za-z0-9]+(?:-[A-Za-z0-9]+)+(?![A-Za-z0-9_^])")
_WORD_S = re.compile(r"[A-Za-z]+'s(?![A-Za-z])")


@dataclass
class _Tok:
    kind: str  # sym, word, num, unit, op, func, lp, rp, comma, space, other
    text: str


def _is_symbol(name: str, names: Mapping[str, str]) -> bool:
    if name in names or "_" in name or "^" in name:
        return True
    base = name
    if re.fullmatch(r"[A-Za-ce-z]d?dot", base) or base in _GREEK or base in ("ff", "FF"):
        return True
    if re.fullmatch(r"[A-Za-z]\d+", base):
        return True
    return len(base) == 1 and base in _LETTERS


def _lex(text: str, names: Mapping[str, str]) -> list[_Tok]:
    out: list[_Tok] = []
    i = 0
    while i < len(text):
        compound = _COMPOUND.match(text, i)
        if compound and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] in "_^")):
            parts = compound.group().split("-")
            wordy = any(len(p) > 1 and p.isalpha() and not _is_symbol(p, names) for p in parts)
            if wordy or all(p.isdigit() for p in parts) or re.fullmatch(r"\d+[A-Za-z]+", parts[-1]):
                out.append(_Tok("word", compound.group()))
                i = compound.end()
                continue
        word_s = _WORD_S.match(text, i)
        if word_s:
            out.append(_Tok("word", word_s.group()))
            i = word_s.end()
            continue
        m = _PROSE_TOKEN.match(text, i)
        assert m is not None
        i = m.end()
        kind = m.lastgroup
        value = m.group()
        if m.group("special"):
            out.append(_Tok("unit" if value == "N/m" else "sym", value))
        elif m.group("script"):
            name = m.group("script")
            if name in _FUNCTIONS and text[m.end("script"):m.end("script") + 1] == "(":
                out.append(_Tok("func", name))
            elif _is_symbol(name, names):
                if len(name) == 1 and text[i:i + 1] == "'" and not text[i + 1:i + 2].isalpha():
                    value, i = value + "'", i + 1  # a prime: h'
                out.append(_Tok("sym", value))
            elif name == "a":
                out.append(_Tok("maybe", value))
            else:
                out.append(_Tok("word", value))
        elif kind == "op":
            out.append(_Tok("op", value))
        elif kind == "num":
            out.append(_Tok("num", value))
        elif kind == "space":
            out.append(_Tok("space", value))
        elif value in "([":
            out.append(_Tok("lp", value))
        elif value in ")]":
            out.append(_Tok("rp", value))
        elif value == ",":
            out.append(_Tok("comma", value))
        else:
            out.append(_Tok("other", value))
    return _classify(out)


def _classify(toks: list[_Tok]) -> list[_Tok]:
    """Units after numbers; ``a`` as a symbol next to an operator or before ``=``."""

    def neighbour(k: int, step: int, skip_space: bool) -> _Tok | None:
        k += step
        while skip_space and 0 <= k < len(toks) and toks[k].kind == "space":
            k += step
        return toks[k] if 0 <= k < len(toks) else None

    for k, tok in enumerate(toks):
        if tok.kind == "maybe":
            before, after = neighbour(k, -1, False), neighbour(k, 1, False)
            after_sp = neighbour(k, 1, True)
            touching = any(t is not None and t.kind == "op" for t in (before, after))
            tok.kind = "sym" if touching or (after_sp is not None and after_sp.text == "=") else "word"
    k = 0
    while k < len(toks):
        if toks[k].kind == "num":
            j = k + 1
            if j < len(toks) and toks[j].kind == "space":
                j += 1
            if j < len(toks) and toks[j].kind in ("sym", "word", "unit", "other") and toks[j].text in _UNITS:
                # a unit run: N s/m, m/s, ms, %
                end, parts = j + 1, [toks[j].text]
                while end + 1 < len(toks) and toks[end].text in (" ", "/") and toks[end + 1].text in _UNITS:
                    parts += [toks[end].text, toks[end + 1].text]
                    end += 2
                toks[j:end] = [_Tok("unit", "".join(parts))]
        k += 1
    return toks


def _symbol_tex(name: str, names: Mapping[str, str]) -> str:
    if name in _SPECIAL:
        return _SPECIAL[name]
    prime = name.endswith("'")
    name = name.rstrip("'")
    if name in names:
        return names[name] + ("'" if prime else "")
    sup = sub = ""
    if "^" in name:
        name, sup = name.split("^", 1)
    if "_" in name and name not in names:
        name, sub = name.split("_", 1)
    if name in names:
        base = names[name]
    elif name in _GREEK:
        base = _GREEK[name]
    elif m := re.fullmatch(r"([A-Za-z])(d?dot)", name):
        base = "\\" + m.group(2) + "{" + m.group(1) + "}"
    elif m := re.fullmatch(r"([A-Za-z])(\d+)", name):
        base = f"{m.group(1)}_{{{m.group(2)}}}"
    else:
        base = name
    out = base + (f"_{{{sub}}}" if sub else "") + (f"^{{{sup}}}" if sup else "")
    return out + ("'" if prime else "")


def _math_tex(toks: list[_Tok], names: Mapping[str, str]) -> str:
    out: list[str] = []
    k = 0
    while k < len(toks):
        tok = toks[k]
        if tok.kind == "sym":
            out.append(_symbol_tex(tok.text, names))
        elif tok.kind == "num":
            mant, _, exp = tok.text.partition("e")
            out.append(mant + (rf" \times 10^{{{exp}}}" if exp else ""))
        elif tok.kind == "unit":
            unit = tok.text.replace(" ", r"\,").replace("%", r"\%").replace("ug", r"\mu g")
            out.append(r"\," + (r"\mathrm{" + unit + "}" if unit != r"\%" else unit))
        elif tok.kind == "func" and tok.text == "sqrt":
            # \sqrt{...} over the parenthesised argument
            depth, j = 0, k + 1
            while j < len(toks):
                depth += (toks[j].kind == "lp") - (toks[j].kind == "rp")
                if depth == 0:
                    break
                j += 1
            out.append(r"\sqrt{" + _math_tex(toks[k + 2:j], names) + "}")
            k = j
        elif tok.kind == "func":
            out.append(_FUNCTIONS[tok.text])
        elif tok.kind == "op" and tok.text == "^":
            nxt = toks[k + 1] if k + 1 < len(toks) else None
            if nxt is not None and nxt.kind == "num":
                out.append("^{" + nxt.text + "}")
                k += 1
            else:
                out.append("^")
        elif tok.kind == "op":
            out.append(_MATH_OPS.get(tok.text, tok.text))
        elif tok.kind == "space":
            out.append(" ")
        elif tok.kind == "comma":
            out.append(",\\ ")
        else:
            out.append(tok.text)
        k += 1
    text = "".join(piece + " " if re.search(r"\\[A-Za-z]+$", piece) else piece for piece in out)
    return re.sub(r" +", " ", text).strip()


_MATHY = {"sym", "num", "op", "func", "lp", "rp", "space", "unit", "comma"}


def _is_formula(run: list[_Tok]) -> bool:
    kinds = {t.kind for t in run}
    if "sym" in kinds or "func" in kinds:
        return True
    if any(t.kind == "op" and t.text in _RELATION_WORDS for t in run):
        return True
    significant = [t for t in run if t.kind != "space"]
    return len(significant) >= 2 and significant[0].text == "-" and significant[1].kind == "num"


def _unmatched(run: list[_Tok]) -> set[int]:
    """Indices of the brackets of ``run`` that are not matched inside it."""
    opened: list[int] = []
    bad: set[int] = set()
    for k, t in enumerate(run):
        if t.kind == "lp":
            opened.append(k)
        elif t.kind == "rp":
            if opened:
                opened.pop()
            else:
                bad.add(k)
    return bad | set(opened)


def _render_run(run: list[_Tok], names: Mapping[str, str]) -> str:
    """A run of formula-like tokens: cut at its unmatched brackets (the sentence's), each piece
    inline math if it is a formula (spaces and commas at its ends, and the brackets of a
    parenthesised relation, stay text)."""
    bad = _unmatched(run)
    if bad:
        out, start = [], 0
        for k in sorted(bad):
            out += [_render_run(run[start:k], names), _plain([run[k]])]
            start = k + 1
        return "".join(out) + _render_run(run[start:], names)
    start, end = 0, len(run)
    while start < end and run[start].kind in ("space", "comma"):
        start += 1
    while end > start and run[end - 1].kind in ("space", "comma"):
        end -= 1
    head, inner, tail = run[:start], run[start:end], run[end:]
    if _parenthetical(inner):
        head, inner, tail = head + inner[:1], inner[1:-1], inner[-1:] + tail
    if inner and _is_formula(inner):
        return _plain(head) + "$" + _math_tex(inner, names) + "$" + _plain(tail)
    return _plain(run)


def _parenthetical(run: list[_Tok]) -> bool:
    """``( ... )`` around a whole relation: a parenthesis of the sentence, not of a formula."""
    if len(run) < 3 or run[0].kind != "lp" or run[-1].kind != "rp":
        return False
    depth = 0
    for k, t in enumerate(run):
        depth += (t.kind == "lp") - (t.kind == "rp")
        if depth == 0 and k < len(run) - 1:
            return False  # the first bracket closes before the end: (a)(b)
    return any(t.kind == "op" and t.text in _RELATION_WORDS for t in run)


def _plain(toks: list[_Tok]) -> str:
    return escape("".join(t.text for t in toks))


def _aside(toks: list[_Tok], start: int, k: int) -> bool:
    """Whether the spaced bracket at ``toks[k]`` opens a parenthesis of the sentence: a whole
    relation (``(xddot = 0)``) or no symbol at all (an equation number ``(66)``, ``(1200N)``),
    unless an operator before it makes it an operand (``= (0, 0.1)``)."""
    before = next((t for t in reversed(toks[start:k]) if t.kind != "space"), None)
    if before is not None and before.kind == "op":
        return False
    group = _group(toks, k)
    return _parenthetical(group) or not any(t.kind in ("sym", "func") for t in group)


def _group(toks: list[_Tok], start: int) -> list[_Tok]:
    """The bracketed group that opens at ``toks[start]`` (to the end if it never closes)."""
    depth = 0
    for k in range(start, len(toks)):
        depth += (toks[k].kind == "lp") - (toks[k].kind == "rp")
        if depth == 0:
            return toks[start:k + 1]
    return toks[start:]


def prose(text: str, names: Mapping[str, str]) -> str:
    """Plain text (a note, a quoted sentence) to LaTeX text mode, its formulas as inline math.

    ``names`` maps a symbol's written name (``x_inf``, ``Sdot_2``) to its LaTeX; other names are
    recognised by form: a subscript or superscript (``K_e``, ``J^T``), a dotted letter (``xdot``,
    ``qddot``), a Greek name, a letter with digits (``W0``), or a single letter from ``_LETTERS``.
    A formula is a run of symbols, numbers, operators, brackets and units holding a symbol, a
    function, a relation, or a negative number; everything else is escaped text.
    """
    toks = _lex(text, names)
    out: list[str] = []
    k = 0
    while k < len(toks):
        if toks[k].kind not in _MATHY:
            out.append(_plain([toks[k]]))
            k += 1
            continue
        j, depth = k, 0
        while j < len(toks) and toks[j].kind in _MATHY:
            if j > k and toks[j].kind == "lp" and toks[j - 1].kind == "space" and _aside(toks, k, j):
                break
            if toks[j].kind == "lp":
                depth += 1
            elif toks[j].kind == "rp":
                depth -= 1
            elif toks[j].kind == "comma" and depth <= 0:
                break
            j += 1
        if j == k:  # a comma outside brackets
            out.append(_plain([toks[k]]))
            k += 1
            continue
        out.append(_render_run(toks[k:j], names))
        k = j
    return "".join(out)
