"""The derivation report, generated/REPORT.md and REPORT.html: for every
emitted function its definition, its branches in LaTeX (the closed forms and
the series), its switch points, its operation counts before and after CSE
and its C signatures; every identity with its source and how it was
verified; and the accuracy against the oracle, measured by `make report`
(generated/report/accuracy.json and the plots beside it).

Plain data for templates/report.md.j2 and report.html.j2, as the emitters.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import latex2mathml.converter
import sympy as sp
from sympy.printing.latex import LatexPrinter
from sympy.printing.precedence import PRECEDENCE

from ..catalogue.spec import Function
from ..geometry.piecewise import Block, Choose
from ..geometry.series import DOUBLE, FLOAT, PRECISIONS
from .c import signature
from .lower import count_ops


class Latex(LatexPrinter):
    """SymPy's LaTeX, with names kept as they are in the code (theta2, not θ₂)."""

    def _print_Symbol(self, s, style="plain"):
        m = re.fullmatch(r"([A-Za-z]+)_?(\d+)", s.name)
        if m and len(m.group(1)) <= 2:                   # R_0, w1, bw0: R_{0}
            return f"{m.group(1)}_{{{m.group(2)}}}"
        return r"\mathrm{" + s.name.replace("_", r"\_") + "}"

    def _print_Rational(self, e):             # a fitted coefficient as a decimal
        if abs(e.q) < 10**6:
            return super()._print_Rational(e)
        return self._print_Float(sp.Float(e, 17))

    def _print_Mul(self, e):                  # ... also where it multiplies
        c, rest = e.as_coeff_Mul()
        if c.is_Rational and abs(c.q) >= 10**6 and rest != 1:
            sign = "- " if c < 0 else ""
            return sign + self._print_Float(sp.Float(abs(c), 17)) + r" \cdot " + \
                self.parenthesize(rest, PRECEDENCE["Mul"])
        return super()._print_Mul(e)

    def _print_atan2(self, e):
        return r"\operatorname{atan2}\left(%s, %s\right)" % tuple(map(self._print, e.args))

    def _print_copysign(self, e):
        return r"\operatorname{copysign}\left(%s, %s\right)" % tuple(map(self._print, e.args))

    def _print_zero_if_finite(self, e):
        return r"0_{\mathrm{NaN}}\left(%s\right)" % self._print(e.args[0])


@lru_cache(maxsize=None)                    # the same series recur in many functions
def latex(e) -> str:
    """LaTeX of e; a polynomial in one symbol (a Taylor branch, emitted in
    Horner form) as the sum of its terms."""
    e = sp.sympify(e)
    if isinstance(e, sp.Expr) and len(e.free_symbols) == 1 and e.is_polynomial() \
            and count_ops(e) > 4:
        e = sp.expand(e)
    return Latex(dict(order="none", mul_symbol="dot")).doprint(e)


@lru_cache(maxsize=None)
def mathml(tex: str) -> str:
    return latex2mathml.converter.convert(tex)


@dataclass(frozen=True)
class Line:
    """One line of a block: depth, kind ('let', 'branch', 'result', 'choose'),
    the text (a label) and the formula in LaTeX."""
    depth: int
    kind: str
    text: str
    tex: str

    @property
    def mathml(self) -> str:
        return mathml(self.tex) if self.tex else ""


def block_lines(block: Block, outputs, depth: int = 0) -> list[Line]:
    """The block as indented lines: lets, chosen values, branches, results."""
    lines = []
    for let in block.lets:
        if isinstance(let, Choose):
            names = ", ".join(latex(s) for s in let.symbols)
            lines.append(Line(depth, "choose", "chosen by branch", names))
            lines += block_lines(let.block, [latex(s) for s in let.symbols], depth + 1)
        else:
            lines.append(Line(depth, "let", "", f"{latex(let.symbol)} = {latex(let.value)}"))
    if block.result is not None:
        lines += [Line(depth, "result", "", f"{name} = {latex(value)}")
                  for name, value in zip(outputs, block.result)]
    for b in block.branches or ():
        condition = "" if b.condition is sp.true else latex(b.condition)
        lines.append(Line(depth, "branch", b.label, condition))
        lines += block_lines(b.body, outputs, depth + 1)
    return lines


def output_names(f: Function) -> list[str]:
    names = []
    for a in f.outputs:
        name = a.name if "_" not in a.name else r"\mathrm{" + a.name.replace("_", r"\_") + "}"
        names += [name] if a.size == 1 else [f"{name}_{{{i}}}" for i in range(a.size)]
    return names


def operation_counts(block: Block, lowered_paths) -> list[tuple[str, int, int]]:
    """(branch labels, operations as the math is written, after CSE) per path:
    the lets and outputs of the definition, then the emitted C (c.variant)."""
    written = {labels: sum(count_ops(let.value) for let in lets)
               + sum(count_ops(sp.sympify(r)) for r in result)
               for labels, lets, result in block.leaves()}
    return [(" / ".join(labels) or "one branch", written[labels], ops)
            for labels, ops in lowered_paths]


def function_view(f: Function, prefix: str, c_view) -> dict:
    """`c_view`: the function's view from the C emitter (its double variant's
    operation counts after CSE)."""
    block = f.block(DOUBLE)
    doc = f.doc.splitlines()
    return dict(name=f.name, module=f.module, summary=doc[0] if doc else "",
                doc=[line for line in doc[1:]], note=f.note,
                signatures=[signature(f, prefix, p) for p in PRECISIONS],
                lines=[dict(depth=line.depth, kind=line.kind, text=line.text, tex=line.tex,
                            mathml=line.mathml) for line in block_lines(block, output_names(f))],
                ops=operation_counts(block, c_view.variants[0].paths),
                float_switches=[b for b in _labels(f.block(FLOAT)) if "Taylor" in b or "polynomials" in b])


def _labels(block: Block) -> list[str]:
    return sorted({label for labels, _, _ in block.leaves() for label in labels})


def accuracy(path: Path) -> dict:
    """generated/report/accuracy.json, written by `make report`: {function:
    {precision: {band: worst error}}}, {} before the first run."""
    return json.loads(path.read_text()) if path.exists() else {}


def identity_view(ident) -> dict:
    result = ("holds exactly" if ident.method == "exact"
              else f"holds within {ident.tol:g}" + (" u" if ident.tol >= 1 else ""))
    return dict(name=ident.name, equation=ident.equation, source=ident.source,
                method=ident.method, result=result, where=ident.where)


BOUND = {"double": 1e-14, "float": 2e-6}


def accuracy_rows(measured: dict, functions) -> tuple[list[dict], list[str]]:
    """(rows, bands): per function and precision measured, the worst error
    per band of the function and the worst over its bands; every band seen."""
    rows = []
    bands = []
    for f in functions:
        for precision in ("double", "float"):
            cells = measured.get(f.name, {}).get(precision)
            if cells:
                bands += [b for b in cells if b not in bands]
                bound = measured[f.name].get("bound", BOUND)[precision]
                rows.append(dict(name=f.name, precision=precision, cells=cells,
                                 worst=max(cells.values()), bound=bound))
    return rows, bands


def view(functions, function_views, identities, measured: dict, prefix: str,
         plots: list[str], proved: list[dict] = (), libm: str = "") -> dict:
    """Everything the report templates show; function_views: function_view of
    each; proved: {name, text} of each C function with a proved bound, libm
    what the bounds assume of the math library."""
    rows, bands = accuracy_rows(measured, functions)
    missing = [f.name for f in functions if f.name not in measured]
    return dict(functions=list(function_views),
                identities=[identity_view(i) for i in identities],
                accuracy=rows, bands=bands, missing=missing, plots=plots, prefix=prefix,
                proved=list(proved), libm=libm)
