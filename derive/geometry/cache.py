"""Derivations kept between runs: the closed forms and series that SymPy
derives (sums, simplifications, Taylor and Chebyshev coefficients) are the
same every time the package's source is, so `derived` keeps each result in
memory, as lru_cache does, and on disk, under ~/.cache/rbm-derive/ (or
$RBM_CACHE), in a folder named by a hash of the package's source: a changed
formula never reads an old result.  Where the folder cannot be written, it
derives again; RBM_CACHE=off turns the disk off."""
from __future__ import annotations

import functools
import hashlib
import os
import pickle
import tempfile
from pathlib import Path

import sympy as sp

_PACKAGE = Path(__file__).resolve().parent.parent


@functools.lru_cache(maxsize=None)
def _folder() -> Path | None:
    root = os.environ.get("RBM_CACHE", "")
    if root == "off":
        return None
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0" + path.read_bytes())
    base = Path(root) if root else Path.home() / ".cache" / "rbm-derive"
    return base / digest.hexdigest()[:16]


def _key(func, args, kwargs) -> str:
    def text(x):
        return sp.srepr(x) if isinstance(x, sp.Basic) else repr(x)
    parts = [func.__module__, func.__qualname__] + [text(a) for a in args] + \
        [f"{k}={text(v)}" for k, v in sorted(kwargs.items())]
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()[:32]


def derived(func):
    """lru_cache(maxsize=None), and the result kept on disk between runs."""
    @functools.lru_cache(maxsize=None)
    @functools.wraps(func)
    def cached(*args, **kwargs):
        folder = _folder()
        path = folder / f"{func.__name__}-{_key(func, args, kwargs)}.pickle" if folder else None
        if path is not None and path.is_file():
            try:
                return pickle.loads(path.read_bytes())
            except Exception:              # a damaged file: derive again
                pass
        value = func(*args, **kwargs)
        if path is not None:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                with tempfile.NamedTemporaryFile(dir=folder, delete=False) as tmp:
                    tmp.write(pickle.dumps(value))
                os.replace(tmp.name, path)
            except Exception:              # read-only home, unpicklable: memory only
                pass
        return value
    return cached
