"""The C99 emitter: one header and one source per module, from the catalogue
and templates/c_header.h.j2, templates/c_source.c.j2."""
from __future__ import annotations

import dataclasses
import re

import sympy as sp

from ..catalogue.spec import Function
from ..geometry.series import PRECISIONS, Precision
from .lower import Assign, Lowered, Select, live, lower
from .printers import CPrinter, float_literal
from .view import FunctionView, Variant, ascii_lines, doc_lines, ops_lines

INDENT = "    "


def signature(f: Function, prefix: str, p: Precision) -> str:
    t = p.ctype
    params = []
    for a in f.inputs:
        params.append(f"{t} {a.name}" if a.passing == "value" else f"const {t} {a.name}[{a.size}]")
    for a in f.results:
        if a.passing == "array":
            params.append(f"{t} {a.name}[{a.size}]")
        elif a.passing == "pointer":
            params.append(f"{t} *{a.name}")
    ret = f.returns
    rtype = "void" if ret is None else ("int" if ret.ctype == "int" else t)
    return f"{rtype} {prefix}{f.name}{p.suffix}({', '.join(params)})"


def _targets(f: Function) -> list[str]:
    """Where each output entry goes: R[0] …, *angle, or the return value."""
    out = []
    for a in f.results:
        if a.passing == "array":
            out += [f"{a.name}[{i}]" for i in range(a.size)]
        elif a.passing == "pointer":
            out.append(f"*{a.name}")
        else:
            out.append("return status" if a.ctype == "int" else "return")
    return out


def _shape(e):
    """The form of an expression with its symbols and constants left out
    (−1 kept: a negated term is a subtraction)."""
    if e.is_Symbol:
        return "x"
    if e.is_Number:
        return -1 if e == -1 else "k"
    return (type(e).__name__,) + tuple(_shape(a) for a in e.args)


def _paired(targets, outputs, printer: CPrinter) -> list[str]:
    """Each output entry printed.  Entries 2m and 2m + 1 of an array (double)
    or 4m to 4m + 3 (float) are one SSE2/NEON register: where one of them is
    another's sum of products plus a lone symbol (the translation in A B), the
    others of that form get `+ 0.0` in that place, so that all have one form
    and compilers evaluate them in vector operations (rbm_se3_compose: 159
    instructions a call become 90; rbm_se3_compose_f: 133 become 64).  A −0
    there becomes +0; an FPU without vectors (the Cortex-M4F) pays the adds."""
    printed = [printer.doprint(e) for e in outputs]
    lanes = 2 if printer.precision.ctype == "double" else 4
    index = [re.fullmatch(r"(\w+)\[(\d+)\]", t) for t in targets]
    for k in range(len(targets) - lanes + 1):
        group = index[k:k + lanes]
        if not (all(group) and len({g[1] for g in group}) == 1 and int(group[0][2]) % lanes == 0
                and [int(g[2]) for g in group] == list(range(int(group[0][2]),
                                                             int(group[0][2]) + lanes))):
            continue
        entries = range(k, k + lanes)
        for long in (n for n in entries if outputs[n].is_Add):
            t = printer.terms(outputs[long])
            for i in (i for i, x in enumerate(t) if x.is_Symbol):
                rest = [_shape(x) for x in t[:i] + t[i + 1:]]
                short = [n for n in entries if n != long and outputs[n].is_Add
                         and [_shape(x) for x in printer.terms(outputs[n])] == rest]
                if len(short) == lanes - 1:
                    zero = float_literal(sp.Integer(0), printer.precision)
                    for n in short:
                        s = printer.terms(outputs[n])
                        printed[n] = printer.sum(s[:i] + [zero] + s[i:])
                    break
    return printed


VALUE = ""          # the need of what the outputs read (Jacobians are needed by their names)


def needs(lowered: Lowered, groups) -> dict:
    """{symbol: the set of groups that read it}: VALUE for the outputs and the
    branch conditions, a Jacobian's name for its entries (`groups`, one per
    target); through Selects to the bodies that choose the symbols."""
    need: dict = {}
    changed = [True]

    def read(expr, n):
        for s in expr.free_symbols:
            have = need.setdefault(s, set())
            if not n <= have:
                have.update(n)
                changed[0] = True

    def walk(low: Lowered, target_needs):
        if low.outputs is not None:
            for e, n in zip(low.outputs, target_needs):
                read(e, n)
        for cond, body, _ in low.branches or ():
            read(cond, {VALUE})
            walk(body, target_needs)
        for a in reversed(low.assigns):
            if isinstance(a, Select):
                walk(a.body, [set(need.get(t, set())) for t in a.targets])
            elif need.get(a.name):
                read(a.expr, need[a.name])
    while changed[0]:             # again until nothing changes: a name bound in two
        changed[0] = False        # branches gathers its needs from both
        walk(lowered, groups)
    return need


def _guard(groups) -> str:
    return " || ".join(sorted(groups))


def _body(lowered: Lowered, targets, printer: CPrinter, ctype: str, depth: int,
          need: dict, groups) -> list[str]:
    """Lines of C for `lowered`, assigning `targets` (whose needs are
    `groups`).  What only Jacobians read is computed after the values, under
    `if (J)` for the Jacobians that read it, so that a NULL Jacobian costs
    nothing: first what several read (under any of them), then each one's."""
    ind = INDENT * depth
    lines = []

    def guarded(x):
        n = need.get(x) if isinstance(x, sp.Symbol) else x
        return bool(n) and VALUE not in n

    def assign(a, ind):
        return f"{ind}const {ctype} {a.name} = {printer.doprint(a.expr)};"
    later = [a for a in lowered.assigns if isinstance(a, Assign) and guarded(a.name)]
    deferred = {id(a) for a in later}
    for a in lowered.assigns:                         # all read (lower.live)
        if isinstance(a, Select):                     # values chosen by branch
            plain = [t for t in a.targets if not guarded(t)]
            zeroed = [t for t in a.targets if guarded(t)]
            if plain:
                lines.append(f"{ind}{ctype} {', '.join(map(str, plain))};")
            zero = float_literal(sp.Integer(0), printer.precision)
            if zeroed:
                lines.append(f"{ind}{ctype} {', '.join(f'{t} = {zero}' for t in zeroed)};")
            scoped = any(isinstance(b, Assign) for b in a.body.assigns)
            body = _body(a.body, [str(t) for t in a.targets], printer, ctype, depth + scoped,
                         need, [need.get(t, set()) for t in a.targets])
            lines += [f"{ind}{{"] + body + [f"{ind}}}"] if scoped else body
        elif id(a) not in deferred:
            lines.append(assign(a, ind))
    if lowered.outputs is None:
        assert not later, "derivatives are bound in the leaves"
        last = len(lowered.branches) - 1
        for i, (cond, body, label) in enumerate(lowered.branches):
            head = "if" if i == 0 else "} else if"
            lines.append(f"{ind}}} else {{" if i == last else
                         f"{ind}{head} ({printer.doprint(cond)}) {{")
            lines.append(f"{ind}{INDENT}/* {label} */")
            lines += _body(body, targets, printer, ctype, depth + 1, need, groups)
        lines.append(f"{ind}}}")
        return lines
    ret = None
    printed = _paired(targets, lowered.outputs, printer)
    late = []
    for target, e, text, n in zip(targets, lowered.outputs, printed, groups):
        if guarded(n):
            late.append((target, text, n))
        elif target == "return":
            ret = printer.doprint(e)
        elif target == "return status":          # an int: 0, 1, ...
            ret = str(int(e)) if e.is_Integer else f"(int)({printer.doprint(e)})"
        else:
            lines.append(f"{ind}{target} = {text};")
    if later or late:
        lines += _guarded_lines(later, late, need, assign, ind)
    if ret is not None:
        lines.append(f"{ind}return {ret};")
    return lines


def _guarded_lines(assigns, outputs, need, assign, ind) -> list[str]:
    """The derivatives of a leaf: under `if (any)`, what several Jacobians
    read; then under `if (J)` what J alone reads, and J's entries."""
    every = set().union(*(need[a.name] for a in assigns), *(n for _, _, n in outputs))
    shared = [a for a in assigns if len(need[a.name]) > 1]
    multi = [(t, text) for t, text, n in outputs if len(n) > 1]
    together = len(every) > 1 and (shared or multi)      # under one `if (any)`
    inner = ind + INDENT if together else ind
    lines = []
    for a in shared:
        lines.append(assign(a, inner))
    for g in sorted(every):
        own = [assign(a, inner + INDENT) for a in assigns if need[a.name] == {g}]
        own += [f"{inner + INDENT}{t} = {text};" for t, text, n in outputs if n == {g}]
        if own:
            lines += [f"{inner}if ({g}) {{"] + own + [f"{inner}}}"]
    lines += [f"{inner}{t} = {text};" for t, text in multi]
    if together:
        return [f"{ind}if ({_guard(every)}) {{"] + lines + [f"{ind}}}"]
    return lines


def _loads(f: Function, lowered: Lowered, ctype: str) -> list[str]:
    used = lowered.free_symbols()
    lines = []
    for a in f.inputs:
        if not any(s in used for s in a.symbols()):
            lines.append(f"{INDENT}(void){a.name};                /* not read */")
        for i, s in enumerate(a.symbols()):
            if s in used:
                src = a.name if a.passing == "value" else f"{a.name}[{i}]"
                lines.append(f"{INDENT}const {ctype} {s} = {src};")
    return lines


def variant(f: Function, prefix: str, p: Precision, macro: str | None = None) -> Variant:
    lowered = live(lower(f.block(p)))
    groups = [{VALUE}] * sum(a.size for a in f.outputs)
    groups += [{a.name} for a in f.jacobian_outputs for _ in range(a.size)]
    need = needs(lowered, groups)
    body = _loads(f, lowered, p.ctype) + _body(lowered, _targets(f), CPrinter(p), p.ctype, 1,
                                               need, groups)
    guard = f"{prefix.upper() if macro is None else macro}FLOAT_ONLY" if p.ctype == "double" \
        else None
    v = Variant(prefix + f.name + p.suffix, p.ctype, signature(f, prefix, p),
                ops_lines(lowered), tuple(body), guard, tuple(lowered.paths()))
    v.program                  # its operation tree prints back to the body (or raises)
    if not f.module.endswith(".py"):          # a catalogue function: its proved bound
        from .. import bounds
        v = dataclasses.replace(v, bound=bounds.stated(f.name, v))
    return v


def view(f: Function, prefix: str, macro: str | None = None) -> FunctionView:
    """`macro`: the prefix of the FLOAT_ONLY macro (by default the function prefix's)."""
    return FunctionView(f.name, ascii_lines(doc_lines(f, bad_input=True)),
                        tuple(variant(f, prefix, p, macro) for p in PRECISIONS))
