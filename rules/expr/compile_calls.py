"""Compiling calls to library functions: the function looked up, its arguments bound and
checked at compile time (:func:`rules.expr.calls.bind_arguments`), literal strings checked against
a parameter's choices, special-form arguments compiled with ``it`` bound.
"""

from __future__ import annotations

import ast

from ..errors import Location, hint
from .calls import Fn, bind_arguments, call_closure, lazy_thunk, list_thunk
from .compiler import CONSTANT_NAMES, Compiled, Compiler, Handler, constant
from .library import FUNCTIONS
from .param_types import mismatch
from .vocabulary import Vocabulary, string_literals

__all__ = ["HANDLERS", "compile_call"]


def compile_call(c: Compiler, node: ast.Call, depth: int, bound: bool) -> Compiled:
    """``f(args)``: a library function, its arguments bound and checked now."""
    if not isinstance(node.func, ast.Name):
        raise c.error(
            "only library functions can be called, like norm(v) (not methods or values)",
            node,
        )
    name = node.func.id
    if name.startswith("_"):
        raise c.error(f"names starting with '_' are not allowed ('{name}')", node.func)
    f = FUNCTIONS.get(name)
    if f is None:
        if name in c.names or name in CONSTANT_NAMES or (bound and name == "it"):
            raise c.error(f"'{name}' is not a function", node.func)
        raise c.error(f"unknown function '{name}'" + hint(name, FUNCTIONS), node.func)
    for a in node.args:
        if isinstance(a, ast.Starred):
            raise c.error("'*' unpacking is not allowed", a)
    for k in node.keywords:
        if k.arg is None:
            raise c.error("'**' unpacking is not allowed", k)
    given = bind_arguments(f, node, c.error)
    loc = c.loc(node)
    arg_locs: dict[str | None, Location] = {None: loc}
    thunks: list[Fn] = []
    parts: list[Compiled] = []
    lazy = False
    for i, p in enumerate(f.params):
        arg = given.get(p.name)
        if f.varargs and i == 0:
            assert isinstance(arg, list)
            elts = [c.compile(a, depth, bound) for a in arg]
            parts.extend(elts)
            thunks.append(list_thunk([e.fn for e in elts]))
            continue
        if arg is None:
            thunks.append(constant(p.default).fn)
            continue
        assert isinstance(arg, ast.AST)
        arg_locs[p.name] = c.loc(arg)
        choices = f.choices.get(p.name)
        if choices is not None:
            words = Vocabulary(f"a value of {f.name}()'s {p.name}", choices)
            for word, at in string_literals(arg):
                words.check(word, c.loc(at))
        if p.lazy:
            lazy = True
            before = c.size
            sub = c.compile(arg, depth, True)
            thunks.append(lazy_thunk(sub.fn, max(c.size - before, 1), loc))
        else:
            compiled = c.compile(arg, depth, bound)
            # A literal of the wrong kind (or a list written out) is a load error.
            known = compiled.value if compiled.const else None
            if isinstance(arg, ast.List) and not compiled.const:
                known = [None] * len(arg.elts)
            if (compiled.const or known is not None) and (wrong := mismatch(f.name, p.name, known)):
                raise c.error(wrong, arg)
            parts.append(compiled)
            thunks.append(compiled.fn)
    if f.needs_field and "field" in c.names:
        c.free.add("field")
    fn = call_closure(f, thunks, loc, arg_locs)
    result = c.fold(fn, parts) if f.pure and not lazy else Compiled(fn)
    if f.returns is not None:
        result.vocab = Vocabulary(f"what {f.name}() gives", f.returns)
    return result


HANDLERS: dict[type, Handler] = {ast.Call: compile_call}
"""The handler of this module, by node type."""
