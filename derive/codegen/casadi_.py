"""The CasADi emitter: generated/casadi/rbm_casadi.py, one casadi.Function per
catalogue function, from the same lowered expressions as the C code (in
double, with every branch guarded; see geometry/piecewise.py)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..catalogue.spec import Function
from ..geometry.series import CASADI
from .lower import Lowered, Select, lower
from .printers import CasadiPrinter
from .view import doc_lines, ops_lines

INDENT = "    "


@dataclass(frozen=True)
class CasadiView:
    name: str                    # so3_exp
    function: str                # rbm_so3_exp
    doc: tuple[str, ...]
    inputs: tuple[tuple[str, int, int], ...]
    outputs: tuple[tuple[str, int, int], ...]
    body: tuple[str, ...]


def _body(lowered: Lowered, printer, result: str, counter: list) -> list[str]:
    lines = []
    for a in lowered.assigns:
        if isinstance(a, Select):
            counter[0] += 1
            name = f"_chosen{counter[0]}"
            lines += _body(a.body, printer, name, counter)
            lines.append(f"{', '.join(map(str, a.targets))}, = {name}")
        else:
            lines.append(f"{a.name} = {printer.doprint(a.expr)}")
    if lowered.outputs is not None:
        values = ", ".join(printer.doprint(e) for e in lowered.outputs)
        return lines + [f"{result} = [{values}]"]
    cases = []
    for cond, body, label in lowered.branches:
        counter[0] += 1
        name = f"_branch{counter[0]}"
        lines += [f"# {label}"] + _body(body, printer, name, counter)
        cases.append((printer.doprint(cond), name))
    *taken, (_, otherwise) = cases
    pairs = ", ".join(f"({c}, {n})" for c, n in taken)
    return lines + [f"{result} = _select([{pairs}], {otherwise})"]


def view(f: Function, prefix: str) -> CasadiView:
    lowered = lower(f.block(CASADI), guarded=True)
    body = []
    used = lowered.free_symbols()
    for a in f.inputs:
        body += [f"{s} = {a.name}[{i // a.cols}, {i % a.cols}]"
                 for i, s in enumerate(a.symbols()) if s in used]
    body += _body(lowered, CasadiPrinter(), "_out", [0])
    doc = doc_lines(f) + ("",) + ops_lines(lowered)
    return CasadiView(f.name, prefix + f.name, doc,
                      tuple((a.name, a.rows, a.cols) for a in f.inputs),
                      tuple((a.name, a.rows, a.cols) for a in f.results), tuple(body))


def saved(module_text: str) -> dict[str, str]:
    """{name: the text of Function.save} for every function of the generated
    module, for users of CasADi from C++ (casadi::Function::load) or MATLAB
    (casadi.Function.load): the same functions, without Python."""
    import tempfile

    import casadi as ca
    namespace = {}
    exec(compile(module_text, "rbm_casadi.py", "exec"), namespace)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in namespace["__all__"]:
            f: ca.Function = namespace[name]
            path = Path(tmp) / f"{name}.casadi"
            f.save(str(path))
            out[name] = path.read_text()
    return out
