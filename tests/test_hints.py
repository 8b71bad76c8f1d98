"""Every public function and method of the package carries type hints: on each parameter and on its return.

Checked, in every module of bevelsweep/: the functions of a module (also those defined under a module-level ``if``,
``try`` or ``with``) and the methods of its public classes (classes nested in those included), properties among
them.  Public means a name that does not start with ``_``, plus ``__init__`` and ``__call__``: the constructor's
parameters and the call's are how a caller uses the object, so they are part of the contract as much as a named
method.  The other dunders are exempt, as their signatures are fixed by the protocol they implement, and so are
closures and the methods of private classes, which no caller outside their module sees.

``self`` and ``cls`` (the first parameter of a method that is not a ``staticmethod``) need no hint; ``*args`` and
``**kwargs`` need one, ``Any`` being enough; ``__init__`` may omit ``-> None``.  The check reads the source (``ast``),
so it imports nothing and costs a few tens of milliseconds.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "bevelsweep"
CONTRACT_DUNDERS = ("__init__", "__call__")


def _public(name):
    return not name.startswith("_") or name in CONTRACT_DUNDERS


def _decorators(node):
    """The decorators' last names (``staticmethod``, ``property``, ``setter`` for ``@x.setter``)."""
    names = []
    for d in node.decorator_list:
        d = d.func if isinstance(d, ast.Call) else d
        names.append(d.attr if isinstance(d, ast.Attribute) else getattr(d, "id", ""))
    return names


def _missing(node, method):
    """The parameters of a function without a hint, and ``return`` when its return has none."""
    args = node.args
    positional = [*args.posonlyargs, *args.args]
    if method and "staticmethod" not in _decorators(node) and positional:
        positional = positional[1:]  # self, cls
    params = [*positional, *args.kwonlyargs, *(a for a in (args.vararg, args.kwarg) if a is not None)]
    missing = [p.arg for p in params if p.annotation is None]
    if node.returns is None and node.name != "__init__":
        missing.append("return")
    return missing


def _body_defs(body):
    """The statements of a module or class body, through module-level ``if``/``try``/``with`` blocks."""
    for stmt in body:
        if isinstance(stmt, (ast.If, ast.Try, ast.With)):
            nested = [*stmt.body, *getattr(stmt, "orelse", []), *getattr(stmt, "finalbody", [])]
            nested += [s for handler in getattr(stmt, "handlers", []) for s in handler.body]
            yield from _body_defs(nested)
        else:
            yield stmt


def _offenders_in(tree, where):
    """``where:line name (missing: ...)`` for every public function or method of a module without full hints."""
    found = []

    def visit(body, owner):
        for stmt in _body_defs(body):
            if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef)) and _public(stmt.name):
                missing = _missing(stmt, method=owner is not None)
                if missing:
                    name = f"{owner}.{stmt.name}" if owner else stmt.name
                    found.append(f"{where}:{stmt.lineno} {name} (missing: {', '.join(missing)})")
            elif isinstance(stmt, ast.ClassDef) and not stmt.name.startswith("_"):
                visit(stmt.body, f"{owner}.{stmt.name}" if owner else stmt.name)

    visit(tree.body, None)
    return found


def offenders(package=PACKAGE):
    found = []
    for path in sorted(package.rglob("*.py")):
        where = f"bevelsweep/{path.relative_to(package)}"
        found += _offenders_in(ast.parse(path.read_text(encoding="utf-8")), where)
    return found


def test_every_public_function_and_method_has_type_hints():
    found = offenders()
    assert not found, f"{len(found)} public functions or methods lack type hints:\n" + "\n".join(found)


def test_the_check_sees_each_kind_of_missing_hint(tmp_path):
    """The check itself: each gap it must report is reported, and nothing it exempts is."""
    (tmp_path / "m.py").write_text(
        "from typing import Any\n"
        "def bare(x, *args, **kwargs): pass\n"
        "def full(x: int, *args: Any, k: str = '', **kwargs: Any) -> None: pass\n"
        "def _private(x): pass\n"
        "def outer() -> None:\n"
        "    def closure(y): pass\n"
        "if True:\n"
        "    def hidden(z) -> int: return 0\n"
        "class Thing:\n"
        "    def __init__(self, a): pass\n"
        "    def __call__(self, b: int): pass\n"
        "    def __repr__(self): return ''\n"
        "    @property\n"
        "    def size(self): return 0\n"
        "    @staticmethod\n"
        "    def make(first: int): return 0\n"
        "    @classmethod\n"
        "    def build(cls) -> 'Thing': return cls(1)\n"
        "    def _helper(self, c): pass\n"
        "    class Inner:\n"
        "        def go(self, d: int) -> None: pass\n"
        "        def stop(self, e) -> None: pass\n"
        "class _Private:\n"
        "    def method(self, f): pass\n")
    assert offenders(tmp_path) == [
        "bevelsweep/m.py:2 bare (missing: x, args, kwargs, return)",
        "bevelsweep/m.py:8 hidden (missing: z)",
        "bevelsweep/m.py:10 Thing.__init__ (missing: a)",
        "bevelsweep/m.py:11 Thing.__call__ (missing: return)",
        "bevelsweep/m.py:14 Thing.size (missing: return)",
        "bevelsweep/m.py:16 Thing.make (missing: return)",
        "bevelsweep/m.py:22 Thing.Inner.stop (missing: e)",
    ]
