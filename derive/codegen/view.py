"""Plain data the templates see: per function, its names, signature pieces,
documentation lines and body lines.  Templates only loop and interpolate."""
from __future__ import annotations

import inspect
import math
import re
import textwrap
from dataclasses import dataclass

from ..catalogue.spec import Arg, Function
from ..geometry.series import PRECISIONS
from .lower import Lowered


@dataclass(frozen=True)
class Variant:
    """One C function: `rbm_so3_exp` (double) or `rbm_so3_exp_f` (float)."""
    name: str
    ctype: str
    signature: str
    ops: tuple[str, ...]          # "36 operations after CSE: <branch labels>"
    body: tuple[str, ...]
    guard: str | None = None      # left out where this macro is defined (RBM_FLOAT_ONLY)
    paths: tuple[tuple[tuple[str, ...], int], ...] = ()   # (branch labels, operations)
    bound: tuple[str, ...] = ()   # the proved error bound, as comment lines (bounds.py)

    @property
    def program(self):
        """The body as statements whose expressions are operation trees in
        C's order of evaluation (program.py): what the rounding-error analysis
        reads.  Each prints back to its line of the body, byte for byte."""
        from .program import parse
        statements = parse(self.body)
        for st, line in zip(statements, self.body):
            if str(st) != line:
                raise AssertionError(f"{self.name}: the operation tree of {line!r} prints "
                                     f"as {str(st)!r}")
        return statements


@dataclass(frozen=True)
class FunctionView:
    name: str
    doc: tuple[str, ...]          # docstring, note and the shapes, as comment lines
    variants: tuple[Variant, ...]


# Comments in the generated C are ASCII: some embedded compilers reject
# multibyte characters.  Docstrings keep their mathematics; these are its
# spellings in ASCII.
ASCII = {"θ": "theta", "ω": "w", "π": "pi", "§": "sec. ", "×": "x", "ᵀ": "^T", "−": "-",
         "²": "^2", "³": "^3", "ⁱ": "^i", "⁻¹": "^-1", "≤": "<=", "≥": ">=", "⊕": "(+)",
         "⊖": "(-)", "·": ".", "√": "sqrt ", "±": "+/-", "…": "...", "Σ": "sum ",
         "≈": "~", "∈": "in", "→": "->", "≠": "!=", "φ": "phi", "⁻": "^-", "–": "-",
         "₀": "0", "⇔": "<=>", "ₖ": "_k", "α": "alpha", "β": "beta", "⊗": "*",
         "δ": "d", "ε": "e", "ξ": "xi", "∂": "d", "⁴": "^4", "⁵": "^5", "ⁿ": "^n",
         "½": "1/2 ", "ü": "ue", "σ": "sigma", "₁": "_1", "ℓ": "l", "Φ": "Phi", "ȧ": "a_dot", "Ṙ": "R_dot",
         "‖": "|", "⅜": "3/8 ", "λ": "lambda", "∏": "prod "}


def ascii_lines(lines) -> tuple[str, ...]:
    """`lines` spelled in ASCII (table ASCII); an unknown character is an error."""
    out = []
    for line in lines:
        for k in sorted(ASCII, key=len, reverse=True):
            line = line.replace(k, ASCII[k])
        bad = sorted({c for c in line if ord(c) > 127})
        if bad:
            raise ValueError(f"no ASCII spelling for {bad} in {line!r}: add it to "
                             f"derive/codegen/view.py ASCII")
        out.append(line)
    return tuple(out)


def doc_lines(f: Function, bad_input: bool = False) -> tuple[str, ...]:
    """The docstring, the note, the parameter shapes and (for C) the
    bad-input contract, one list of lines; for C without the sentences
    about CasADi ("In CasADi, ...")."""
    lines = f.doc.splitlines() if not bad_input else without_casadi(f.doc).splitlines()
    if f.note:
        lines += [""] + textwrap.wrap(f.note, 76)
    lines += [""] + [f"{a.name}: {shape(a)}" for a in f.inputs + f.outputs]
    lines += [f"{j.name}: {jacobian_shape(j, o, i)}" for j, o, i in f.jacobian_pairs]
    if bad_input:
        lines += [""] + textwrap.wrap("Bad input: " + " ".join(contract(f)), 76)
    return tuple(lines)


def without_casadi(doc: str) -> str:
    """`doc` without its sentences that begin "In CasADi", each paragraph that
    had one wrapped again to its width."""
    paragraphs = doc.split("\n\n")
    for i, p in enumerate(paragraphs):
        if "In CasADi" not in p:
            continue
        width = max(len(line) for line in p.splitlines())
        text = re.sub(r"\s*In CasADi\b.*?\.(?=\s|$)", "", " ".join(p.split()), flags=re.S)
        paragraphs[i] = "\n".join(textwrap.wrap(text.strip(), width))
    return "\n\n".join(p for p in paragraphs if p)


def power_of_ten(x: float) -> str:
    """1e152 for 10.0**152."""
    return f"1e{round(math.log10(x))}"


def contract(f: Function) -> tuple[str, ...]:
    """What the function gives for bad input, sentence by sentence: the
    catalogue's words, the range of finite results (Function.finite_bound),
    non-finite and tiny entries, the status codes.  The fuzz target checks
    the finite and non-finite claims and the codes; tests/test_c_*.py the
    entries not read."""
    double, single = (f.finite_bound(p) for p in PRECISIONS)
    if f.divides:
        finite = ("Finite input can give Inf or NaN where its own math divides by zero; "
                  "the functions it calls give finite outputs for finite arguments within "
                  "their bounds.")
    elif math.isinf(double):
        finite = "Any finite input gives finite outputs."
    else:
        finite = (f"Finite entries up to {power_of_ten(double)} in magnitude (float: "
                  f"{power_of_ten(single)}) give finite outputs; beyond, products may overflow "
                  f"to Inf or NaN.")
    unread = [f"{a.name}[{i}]" for a, read in zip(f.inputs, f.reads(PRECISIONS[0]))
              for i, r in enumerate(read) if not r]
    non_finite = "A NaN or +/-Inf in any entry it reads makes at least one output non-finite"
    verb = "is" if len(unread) == 1 else "are"
    non_finite += f" ({', '.join(unread)} {verb} not read)." if unread else "."
    status = ()
    if f.codes:
        status = ("Returns 0 for a regular result, " + ", ".join(
            f"{code} when {when}" for code, when in f.codes) + "; the outputs are finite "
                  "either way for finite input within the bound.",)
    return (f.bad_input, finite, non_finite,
            "Zero and subnormal entries are ordinary input.") + status


def shape(a: Arg) -> str:
    role = {"return": "returned", "pointer": "written through the pointer"}.get(a.passing, "")
    if a.rows == 1 and a.cols == 1:
        kind = "scalar"
    elif a.cols == 1:
        kind = f"{a.rows}-vector"
    else:
        kind = f"{a.rows}x{a.cols} matrix, row-major {a.name}[{a.cols}*i + j]"
    return ", ".join(x for x in (kind, role) if x)


PERTURBATION = {"so3": "R exp([d]x)", "se3": "T exp(d), d = (v, w)",
                "quat": "q * (1, d/2), as its rotation R exp([d]x)"}


def jacobian_shape(a: Arg, out: Arg, by: Arg) -> str:
    """`dxi_dT`: what it differentiates, by which perturbation, its shape."""
    along = (f"the tangent coordinates d of {PERTURBATION[by.manifold]}" if by.manifold
             else f"the entries of {by.name}")
    return (f"d {out.name} / d {by.name}, {a.rows}x{a.cols} row-major: rows the entries of "
            f"{out.name}, columns {along}; NULL: not computed")


def ops_lines(lowered: Lowered) -> tuple[str, ...]:
    paths = list(lowered.paths())
    if len(paths) == 1:
        return (f"{paths[0][1]} operations after CSE",)
    return tuple(f"{ops} operations after CSE: {' / '.join(labels)}" for labels, ops in paths)


REFERENCE = re.compile(r"\s*\((00[01] [^()]*)\)")
SEQUENCE = re.compile(r"(?<=euler_)[xyz]{3}")


# The accuracy table of docs/accuracy-and-speed.md: these functions (a SEQ row
# stands for the 12 Euler sequences), and these bands of tests/cases.py, with
# their headings.
ACCURACY_FUNCTIONS = (
    "so3_exp", "so3_log", "quat_to_rot", "rot_to_quat", "quat_log", "quat_slerp",
    "rot_to_cayley", "rot_to_axis_angle", "euler_SEQ_to_rot", "euler_SEQ_to_quat",
    "rot_to_euler_SEQ", "so3_interp", "so3_jac_right", "so3_jac_right_inv", "so3_minus_jac",
    "se3_exp", "se3_log", "se3_compose", "se3_inverse", "se3_plus", "se3_minus", "se3_dist",
    "se3_interp", "se3_jac_left", "se3_jac_right_inv", "se3_plus_jac", "se3_minus_jac",
    "line_distance", "line_common_normal", "se3_to_screw", "screw_to_se3")
ACCURACY_BANDS = {"random": "random", "small": "small", "near_pi": "near π", "zero": "0",
                  "pi": "π", "large": "large", "non_unit": "non-unit", "gimbal": "gimbal",
                  "lock": "lock", "parallel": "parallel", "tiny": "tiny", "close": "close"}


def _error(e: float) -> str:
    """4.8e-16, 2.1e-7, 0 (below 1e-30): two digits, as accuracy.json keeps them."""
    return "0" if e < 1e-30 else re.sub(r"e([+-])0*(\d)", r"e\1\2", f"{e:.1e}")


def accuracy_table(functions, measured: dict) -> list[str]:
    """The table of the worst error per band (docs/accuracy-and-speed.md), from
    generated/report/accuracy.json (`make report`): ACCURACY_FUNCTIONS, the
    bands any of them has."""
    rows = []
    for key in ACCURACY_FUNCTIONS:
        names = [f.name for f in functions if SEQUENCE.sub("SEQ", f.name) == key]
        for precision in ("double", "float"):
            cells = {}
            for name in names:
                for band, e in measured.get(name, {}).get(precision, {}).items():
                    cells[band] = max(cells.get(band, 0.0), e)
            if cells:
                rows.append((key, precision, cells))
    bands = [b for b in ACCURACY_BANDS if any(b in cells for _, _, cells in rows)]
    lines = ["| function | prec | " + " | ".join(ACCURACY_BANDS[b] for b in bands) + " |",
             "| --- | --- | " + " | ".join("---" for _ in bands) + " |"]
    lines += [f"| {key} | {precision} | " + " | ".join(
        _error(cells[b]) if b in cells else "" for b in bands) + " |"
        for key, precision, cells in rows]
    return lines


def function_table(functions, prefix: str = "rbm_") -> list[str]:
    """The table of every function (docs/functions.md): name, what it computes, the
    equation it comes from, its status codes.  Functions that differ only by
    their Euler sequence share a row (euler_SEQ_to_rot), with the docstring of
    their common math."""
    rows, seen = [], {}
    for f in functions:
        key = SEQUENCE.sub("SEQ", f.name)
        if key in seen:
            seen[key] += 1
            continue
        seen[key] = 1
        math_ = getattr(f.math, "__wrapped__", f.math) if key != f.name else f.math
        doc = inspect.getdoc(math_) or ""
        first = doc.splitlines()[0] if doc else ""
        ref = REFERENCE.search(doc)
        what = REFERENCE.sub("", first).rstrip(".")
        codes = "; ".join(f"{code}: {when}" for code, when in f.codes) or "-"
        rows.append([f"`{prefix}{key}`", what, ref.group(1) if ref else "-", codes])
    lines = ["| function | computes | equation | status codes |", "| --- | --- | --- | --- |"]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    families = [k for k, n in seen.items() if n > 1]
    if families:
        lines += ["", "SEQ is any of the 12 sequences xyz xzy yxz yzx zxy zyx xyx xzx yxy yzy "
                      "zxz zyz, and E_i, E_j, E_k are the rotations about its axes: "
                      + ", ".join(f"`{prefix}{k}`" for k in families) + " are "
                      f"{sum(seen[k] for k in families)} functions."]
    return lines
