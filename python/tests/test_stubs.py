"""The type stubs list exactly the keywords each controller accepts."""

from __future__ import annotations

import ast
from pathlib import Path

import ofastsmc

STUB = Path(ofastsmc.__file__).with_name("_ofastsmc.pyi")


def overloads():
    """{run id: keyword names} of the stub's `Controller.__init__` overloads."""
    tree = ast.parse(STUB.read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Controller")
    out = {}
    for f in cls.body:
        if isinstance(f, ast.FunctionDef) and f.name == "__init__":
            lit = f.args.args[1].annotation.slice
            ids = [e.value for e in (lit.elts if isinstance(lit, ast.Tuple) else [lit])]
            kws = {a.arg for a in f.args.kwonlyargs} - {"scalar", "model"}
            for i in ids:
                out[i] = kws
    return out


def test_stub_overloads_match_the_rust_parameter_structs():
    stub = overloads()
    assert sorted(stub) == sorted(ofastsmc.controllers())
    for controller, kws in stub.items():
        fields = set(ofastsmc.defaults(controller)) - {"law", "observer", "model"}
        assert {k.rstrip("_") for k in kws} == fields, controller


def test_every_keyword_of_the_stub_is_accepted():
    for controller, kws in overloads().items():
        defaults = ofastsmc.defaults(controller)
        args = {k: defaults[k.rstrip("_")] for k in kws}
        assert ofastsmc.Controller(controller, **args).params == defaults
