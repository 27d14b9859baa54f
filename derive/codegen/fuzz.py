"""The libFuzzer target of a set of functions (templates/fuzz.c.j2): the
catalogue's modules (tests/test_fuzz.py) and your own (rbm-derive --fuzz).
Each function, double and float, is called on arbitrary bytes, and its
result must keep the header's bad-input contract (Function.finite_bound,
Function.reads)."""
from __future__ import annotations

import math

from ..geometry.series import PRECISIONS
from .view import power_of_ten


def call(f, prefix: str, precision, source: str = "{}") -> str:
    """The C call: rbm_so3_exp(w, R), or d[0] = rbm_so3_dist(R1, R2); input
    `x` is read from source.format(x)."""
    args = [source.format(a.name) + ("[0]" if a.passing == "value" else "") for a in f.inputs]
    args += [a.name for a in f.results if a.passing != "return"]
    c = f"{prefix}{f.name}{precision.suffix}({', '.join(args)})"
    ret = f.returns
    return f"{ret.name}[0] = {c}" if ret is not None else c


def outputs(f, precision) -> list[dict]:
    return [dict(name=a.name, size=a.size, ctype="int" if a.ctype == "int" else precision.ctype)
            for a in f.results]


def source(env, functions, header: str, prefix: str, claims=None, read_all=()) -> str:
    """The target.  To test the target itself, false claims: `claims`
    (function name -> bound) replaces the bound of finite results, and the
    functions in `read_all` are taken to read every entry."""
    variants = []
    for f in functions:
        for p in PRECISIONS:
            bound = (claims or {}).get(f.name, f.finite_bound(p))
            if bound == 0:                        # no claim: every entry is beyond
                text, c_bound = "no bound", "-1.0" + ("f" if p.ctype == "float" else "")
            else:
                text = "any magnitude" if math.isinf(bound) else power_of_ten(bound)
                c_bound = ("HUGE_VAL" if p.ctype == "double" else "HUGE_VALF") \
                    if math.isinf(bound) else text + ("f" if p.ctype == "float" else "")
            ins = [dict(name=a.name, size=a.size, read=[int(r or f.name in read_all) for r in read])
                   for a, read in zip(f.inputs, f.reads(p))]
            variants.append(dict(id=f.name + p.suffix, name=prefix + f.name + p.suffix,
                                 ctype=p.ctype, inputs=ins, bound=c_bound, bound_text=text,
                                 outputs=outputs(f, p), call=call(f, prefix, p),
                                 status=f.returns.name if f.codes else None,
                                 codes=[0] + [code for code, _ in f.codes]))
    return env.get_template("fuzz.c.j2").render(header=header, variants=variants)
