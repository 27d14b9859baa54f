"""The emitted C of a function as an operation tree: what the compiler
evaluates, operation by operation, in its order.

The C emitter (c.py) prints a function's body as lines of C; `parse` reads
those lines back into statements whose expressions are trees of single
operations in C's order of evaluation (left to right, by C's precedence), so
that what reads the tree (the rounding-error analysis, the op counts) sees
the code that ships, sums in their printed order, Horner forms and the
`+ 0.0` of paired lanes included.  `str` of a statement prints it back; the
emitter checks that every body prints back to its own text, byte for byte
(`Variant.program`), so the tree and the text are one thing.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

# binary operators: C's precedence (higher binds tighter) and their spacing as printed
BINARY = {"||": (1, " || "), "&&": (2, " && "), "==": (3, " == "), "!=": (3, " != "),
          "<": (4, " < "), ">": (4, " > "), "<=": (4, " <= "), ">=": (4, " >= "),
          "+": (5, " + "), "-": (5, " - "), "*": (6, "*"), "/": (6, "/")}
_TOKEN = re.compile(r"\s*(?:(?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?F?)"
                    r"|(?P<name>[A-Za-z_]\w*)"
                    r"|(?P<op>\|\||&&|==|!=|<=|>=|[-+*/<>!?:(),]))")


@dataclass(frozen=True)
class Node:
    """One operation: `op` is "num" (a literal, `text`), "var" (a name), "call"
    (`text` the function, `args` its arguments), "neg", "not", "cast" (`text`
    the type), "?:" (condition, then, else) or a binary operator of BINARY.
    `parens`: how many pairs of parentheses enclose it in the text."""
    op: str
    args: tuple = ()
    text: str = ""
    parens: int = 0

    def __str__(self) -> str:
        if self.op in ("num", "var"):
            s = self.text
        elif self.op == "call":
            s = f"{self.text}({', '.join(map(str, self.args))})"
        elif self.op == "neg":
            s = f"-{self.args[0]}"
        elif self.op == "not":
            s = f"!{self.args[0]}"
        elif self.op == "cast":
            s = f"({self.text}){self.args[0]}"
        elif self.op == "?:":
            s = f"{self.args[0]} ? {self.args[1]} : {self.args[2]}"
        else:
            s = f"{self.args[0]}{BINARY[self.op][1]}{self.args[1]}"
        return "(" * self.parens + s + ")" * self.parens

    @property
    def value(self) -> float:
        """A literal's binary value (F: the float's)."""
        import numpy as np
        return float(np.float32(self.text[:-1])) if self.text.endswith("F") else float(self.text)

    def nodes(self):
        """Every node of the tree, children first."""
        for a in self.args:
            yield from a.nodes()
        yield self


class _Parser:
    def __init__(self, text: str):
        self.text, self.tokens, pos = text, [], 0
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                raise ValueError(f"cannot read C expression {text!r} at {text[pos:]!r}")
            kind = m.lastgroup
            self.tokens.append((kind, m.group(kind)))
            pos = m.end()
        self.i = 0

    def peek(self, k: int = 0):
        j = self.i + k
        return self.tokens[j] if j < len(self.tokens) else (None, None)

    def take(self, want: str | None = None) -> str:
        kind, tok = self.peek()
        if want is not None and tok != want:
            raise ValueError(f"in C expression {self.text!r}: expected {want!r}, got {tok!r}")
        self.i += 1
        return tok

    def expression(self) -> Node:
        cond = self.binary(1)
        if self.peek()[1] == "?":
            self.take("?")
            then = self.expression()
            self.take(":")
            return Node("?:", (cond, then, self.expression()))
        return cond

    def binary(self, level: int) -> Node:
        if level > 6:
            return self.unary()
        left = self.binary(level + 1)
        while True:
            kind, tok = self.peek()
            if kind != "op" or tok not in BINARY or BINARY[tok][0] != level:
                return left
            self.take()
            left = Node(tok, (left, self.binary(level + 1)))     # left to right

    def unary(self) -> Node:
        kind, tok = self.peek()
        if tok == "-":
            self.take()
            return Node("neg", (self.unary(),))
        if tok == "!":
            self.take()
            return Node("not", (self.unary(),))
        if tok == "(" and self.peek(1)[1] in ("int", "double", "float") and \
                self.peek(2)[1] == ")":
            self.take()
            ctype = self.take()
            self.take(")")
            return Node("cast", (self.unary(),), ctype)
        return self.primary()

    def primary(self) -> Node:
        kind, tok = self.peek()
        if kind == "num":
            self.take()
            return Node("num", text=tok)
        if kind == "name":
            self.take()
            if self.peek()[1] != "(":
                return Node("var", text=tok)
            self.take("(")
            args = [self.expression()]
            while self.peek()[1] == ",":
                self.take(",")
                args.append(self.expression())
            self.take(")")
            return Node("call", tuple(args), tok)
        self.take("(")
        inner = self.expression()
        self.take(")")
        return Node(inner.op, inner.args, inner.text, inner.parens + 1)


def parse_expression(text: str) -> Node:
    p = _Parser(text)
    node = p.expression()
    if p.i != len(p.tokens):
        raise ValueError(f"cannot read C expression {text!r}: {p.tokens[p.i:]} left over")
    return node


@dataclass(frozen=True)
class Stmt:
    """One line of a body: `kind` is "let" (const T name = expr), "declare"
    (T a, b; or T a = 0, b = 0: `names`), "load" (const T x = X[i]: `source`), "set" (target = expr: a chosen
    value or an output entry), "return", "if" / "elif" (expr the condition),
    "else", "open" ({), "close" (}), "comment" or "void" (an unread input);
    `indent` its depth and `text` the line itself."""
    kind: str
    indent: str
    target: str = ""
    expr: Node | None = None
    ctype: str = ""
    names: tuple = ()
    source: str = ""
    text: str = ""

    def __str__(self) -> str:
        i, e = self.indent, self.expr
        return {"let": lambda: f"{i}const {self.ctype} {self.target} = {e};",
                "set": lambda: f"{i}{self.target} = {e};",
                "return": lambda: f"{i}return {e};",
                "if": lambda: f"{i}if ({e}) {{",
                "elif": lambda: f"{i}}} else if ({e}) {{"}.get(self.kind, lambda: self.text)()


_LINE = [("load", re.compile(r"const (?P<ctype>double|float) (?P<target>\w+) = (?P<source>\w+\[\d+\]);")),
         ("let", re.compile(r"const (?P<ctype>double|float) (?P<target>\w+) = (?P<expr>.*);")),
         ("declare", re.compile(r"(?P<ctype>double|float) (?P<names>[\w ,=.F]+);")),
         ("return", re.compile(r"return (?P<expr>.*);")),
         ("set", re.compile(r"(?P<target>\*?\w+(?:\[\d+\])?) = (?P<expr>.*);")),
         ("if", re.compile(r"if \((?P<expr>.*)\) \{")),
         ("elif", re.compile(r"\} else if \((?P<expr>.*)\) \{")),
         ("else", re.compile(r"\} else \{")),
         ("open", re.compile(r"\{")), ("close", re.compile(r"\}")),
         ("comment", re.compile(r"/\*.*\*/")),
         ("void", re.compile(r"\(void\)\w+;\s*/\*.*\*/"))]


def parse(lines) -> tuple[Stmt, ...]:
    """The statements of a body (c.py's lines), each expression a tree."""
    out = []
    for line in lines:
        body = line.lstrip(" ")
        indent = line[:len(line) - len(body)]
        for kind, pattern in _LINE:
            m = pattern.fullmatch(body)
            if m:
                break
        else:
            raise ValueError(f"cannot read the C line {line!r}")
        g = m.groupdict()
        names = tuple(n.split("=")[0].strip() for n in g["names"].split(",")) \
            if kind == "declare" else ()
        expr = parse_expression(g["expr"]) if "expr" in g else None
        out.append(Stmt(kind, indent, g.get("target", ""), expr, g.get("ctype", ""), names,
                        g.get("source", ""), line))
    return tuple(out)
