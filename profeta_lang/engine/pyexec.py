"""Embedded Python: guards (R03) and statements (R13), compiled once, run with bindings.

Both front ends build their :class:`~profeta_lang.core.ir.Guard` and
:class:`~profeta_lang.core.ir.Statement` nodes here, so that a guard means the
same thing whether it was a Python ``lambda`` in the DSL or text in a
``.pfa`` file: the plan's bindings are laid over the globals of the module
(or file) that defines the plan.
"""

from __future__ import annotations

import ast
import builtins
import functools
import linecache
import operator
import types
from typing import Any, Callable, Mapping

from ..core.errors import ProfetaSyntaxError
from ..core.ir import Guard, Span, Statement
from ..core.terms import is_var_name

__all__ = [
    "scope_class",
    "guard_from_lambda",
    "guard_from_source",
    "statement_from_source",
    "run_statement",
    "statement_runner",
    "statement_parts",
    "guard_fast_form",
    "fast_arguments",
    "pure_expression",
]


# The class made for a namespace is kept in the namespace itself, under this
# name: it lives exactly as long as the namespace (a table keyed by id()
# grew by one entry per compile, for ever: a REPL or server that reloads
# programs leaked).
_SCOPE_KEY = "__profeta_scope__"


def scope_class(namespace: dict) -> type:
    """A :class:`dict` subclass of bindings whose missing names come from ``namespace``.

    CPython looks names up through ``__getitem__`` (hence ``__missing__``)
    when a function's globals are a dict subclass, so a guard or statement
    run with ``scope_class(ns)(bindings)`` as its globals sees ``C`` from the
    bindings and ``N`` from its module without the module dict being copied.
    The class is made once per namespace and built by dict's own (C)
    constructor: this is the hot path of every guard and statement.
    """
    cls = namespace.get(_SCOPE_KEY)
    if cls is not None:
        return cls

    def __missing__(self: dict, key: str) -> Any:
        return namespace[key]

    cls = type("BoundScope", (dict,), {"__slots__": (), "__missing__": __missing__})
    namespace[_SCOPE_KEY] = cls
    return cls


# ---------------------------------------------------------------- fast forms
#
# Laying the bindings over the namespace costs a dict copy and an eval() per
# run. When an expression only reads names, the same expression compiled as
# ``lambda X, Y: <expr>`` (its variable-named names as parameters, every
# other name still looked up in the namespace) gives the same value when the
# variables it reads are bound, and runs in a fifth of the time. Guards and
# statements carry this "fast form" as ``(function, parameters, shadows)``:
# the caller passes ``bindings[name]`` for each parameter and falls back to
# the general form when one is unbound (then the name comes from the
# namespace, as before, or is an error). Variable-named names the namespace
# (or builtins) defines already, constants such as ``LIMIT``, are read as
# globals instead; they are the "shadows": should a plan bind one, the
# binding must win, so the general form runs then.

FastForm = tuple  # (function, parameter names, shadow names)


def _fast_form(expr: ast.expr, namespace: dict, filename: str) -> FastForm | None:
    """``(lambda P1, P2: expr, ("P1", "P2"), shadows)``, or None when ``expr`` binds a name itself."""
    names: list[str] = []
    for node in ast.walk(expr):
        if isinstance(node, (ast.Lambda, ast.arg)):
            return None  # its own parameters could shadow a variable: keep the general form
        if isinstance(node, ast.Name):
            if not isinstance(node.ctx, ast.Load):
                return None  # a walrus or a comprehension target
            if is_var_name(node.id) and node.id not in names:
                names.append(node.id)
    known = vars(builtins)
    params = [n for n in names if n not in namespace and n not in known]
    shadows = tuple(n for n in names if n in namespace or n in known)
    args = ast.arguments(posonlyargs=[], args=[ast.arg(n) for n in params], kwonlyargs=[], kw_defaults=[], defaults=[])
    tree = ast.Expression(ast.Lambda(args=args, body=expr))
    try:
        ast.fix_missing_locations(tree)  # recursive in Python: a very deep expression keeps the general form
        module = compile(tree, filename, "eval")
    except (SyntaxError, RecursionError):
        return None
    code = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    fn = types.FunctionType(code, namespace)
    fn._profeta_expr = expr  # type: ignore[attr-defined]  # for pure_expression
    return fn, tuple(params), shadows


# The nodes of an expression the plan compiler may write out inline: operators
# over its parameters and literals. No name is looked up in a namespace, nothing
# is called or subscripted by the expression itself (an operand's own operator
# method may still run: that is what the fast form does too).
_PURE_NODES = (
    ast.Name, ast.Constant, ast.BinOp, ast.UnaryOp, ast.BoolOp, ast.Compare, ast.IfExp, ast.Tuple, ast.List,
    ast.operator, ast.unaryop, ast.boolop, ast.cmpop, ast.Load,
)


def pure_expression(fn: Callable[..., Any]) -> ast.expr | None:
    """The expression of a fast form's function when it reads only its parameters, literals and operators; else None.

    The plan compiler (codegen) writes such an expression into the
    generated code over its own locals, where the fast form would be
    called: the same value, one Python call less. Any other expression
    (a global, a call, an attribute, a subscript) keeps the call.
    """
    expr = getattr(fn, "_profeta_expr", None)
    if expr is None:
        return None
    params = set(fn.__code__.co_varnames[: fn.__code__.co_argcount])
    for node in ast.walk(expr):
        if not isinstance(node, _PURE_NODES):
            return None
        if isinstance(node, ast.Name) and node.id not in params:
            return None
    return expr


_UNSET = object()


def guard_fast_form(evaluate: Callable[[Mapping[str, Any]], Any]) -> FastForm | None:
    """The fast form of a guard's ``evaluate`` made here, or None; made on first use and kept.

    Made lazily so that compiling a program (``profeta check``, W7) does not
    pay for it: the engine asks when it loads the plan.
    """
    made = getattr(evaluate, "_fast", _UNSET)
    if made is _UNSET:
        maker = getattr(evaluate, "make_fast", None)
        made = maker() if maker is not None else None
        if maker is not None:
            evaluate._fast = made  # type: ignore[attr-defined]
    return made


def _lambda_fast_form(fn: Callable[[], Any]) -> FastForm | None:
    """A DSL lambda's fast form, from its AST node once that node is known to be its own."""
    code = fn.__code__
    node = _lambda_node(fn)
    if node is None or not _same_code(node, code):
        return None
    return _fast_form(node.body, fn.__globals__, code.co_filename)


def _fast_form_of_text(expr: str, namespace: dict, filename: str) -> FastForm | None:
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except (SyntaxError, RecursionError):
        return None
    return _fast_form(tree.body, namespace, filename)


@functools.lru_cache(maxsize=4096)  # a program repeats its guards (W7: one text in 2,500 plans); parse + unparse is ~50 us
def _canonical(expr: str) -> str:
    try:
        return ast.unparse(ast.parse(expr.strip(), mode="eval"))
    except (SyntaxError, RecursionError):  # too deep for unparse, which recurses in Python
        return expr.strip()


# ---------------------------------------------------------------- guards


def guard_from_lambda(fn: Callable[[], Any], span: Span | None = None) -> Guard:
    """A guard from a zero-argument Python function (the DSL's ``lambda: P >= 50``)."""
    code = fn.__code__
    if code.co_argcount or code.co_kwonlyargcount:
        raise TypeError("a guard takes no parameters: write (lambda: <condition>)")
    make_scope = scope_class(fn.__globals__)
    closure = fn.__closure__
    defaults = fn.__defaults__
    function_type = types.FunctionType

    if not code.co_freevars:
        # No closure: run the lambda's code object directly with the scope as
        # its globals (what calling a fresh function would do, minus making it).
        def evaluate(bindings: Mapping[str, Any]) -> Any:
            return eval(code, make_scope(bindings))

        evaluate.eval_parts = (code, make_scope)  # type: ignore[attr-defined]
        evaluate.make_fast = lambda: _lambda_fast_form(fn)  # type: ignore[attr-defined]
        return Guard(_lambda_source(fn), evaluate, span or _code_span(code))

    def evaluate(bindings: Mapping[str, Any]) -> Any:
        return function_type(code, make_scope(bindings), None, defaults, closure)()

    return Guard(_lambda_source(fn), evaluate, span or _code_span(code))


def guard_from_source(expr: str, namespace: dict, span: Span | None = None) -> Guard:
    """A guard from expression text (the ``.pfa`` front end); a syntax error carries its position."""
    code = _compile(expr, "eval", span)
    make_scope = scope_class(namespace)

    # Bindings laid over the namespace *as globals*, as for a DSL lambda:
    # eval(code, namespace, bindings) would hide them from comprehensions.
    def evaluate(bindings: Mapping[str, Any]) -> Any:
        return eval(code, make_scope(bindings))

    evaluate.eval_parts = (code, make_scope)  # type: ignore[attr-defined]
    evaluate.make_fast = lambda: _fast_form_of_text(expr, namespace, code.co_filename)  # type: ignore[attr-defined]
    return Guard(_canonical(expr), evaluate, span)


# ---------------------------------------------------------------- statements


def statement_from_source(source: str, span: Span | None = None) -> Statement:
    """Compile a body statement once (R13); a syntax error carries its position."""
    return Statement(source, _compile(source, "exec", span), span)


_VAR_NAMES: dict[types.CodeType, tuple[str, ...]] = {}


def run_statement(stmt: Statement, namespace: dict, bindings: Mapping[str, Any]) -> dict[str, Any]:
    """Run ``stmt`` with ``bindings`` over ``namespace``; return the new bindings (R13).

    The bindings afterwards are exactly the variable-named entries of the
    statement's local scope; other names it assigns are scratch.
    """
    return statement_runner(stmt, namespace)(bindings)


def statement_runner(stmt: Statement, namespace: dict, assigned: Any = _UNSET) -> Callable[[Mapping[str, Any]], dict[str, Any]]:
    """``run(bindings) -> new bindings``: :func:`run_statement` for one statement and namespace, set up once.

    ``assigned``: what :func:`_single_assignment` says of it, when known already.
    """
    code = stmt.code
    make_scope = scope_class(namespace)
    # Only the names the statement's own code stores or deletes can change
    # (the others in co_names are only read), so only its variable-named ones
    # need looking at.
    names = _VAR_NAMES.get(code)
    if names is None:
        names = _VAR_NAMES[code] = _stored_var_names(code)

    def run(bindings: Mapping[str, Any]) -> dict[str, Any]:
        scope = make_scope(bindings)
        exec(code, scope)
        out = dict(bindings)
        for name in names:
            if name in scope:
                out[name] = scope[name]
            else:
                out.pop(name, None)
        return out

    if assigned is _UNSET:
        assigned = _single_assignment(stmt.source, namespace, code.co_filename)
    if assigned is None:
        return run
    target, (fn, params, shadows) = assigned
    arguments = fast_arguments(params)
    unshadowed = frozenset(shadows).isdisjoint

    # `New = <expr>`, the commonest statement: its fast form (see _fast_form).
    def run_assignment(bindings: Mapping[str, Any]) -> dict[str, Any]:
        if shadows and not unshadowed(bindings):
            return run(bindings)
        try:
            values = arguments(bindings)
        except KeyError:
            return run(bindings)
        out = dict(bindings)
        out[target] = fn(*values)
        return out

    return run_assignment


def statement_parts(stmt: Statement, namespace: dict) -> tuple[Callable, tuple[str, tuple] | None, tuple[str, ...]]:
    """What the plan compiler needs of a statement (codegen): ``(runner, assignment, stored names)``.

    ``runner`` is :func:`statement_runner`'s; ``assignment`` is ``(target,
    fast form)`` when the statement is one ``Var = <expr>``, else None;
    ``stored`` names the variables the statement may bind or unbind.
    """
    names = _VAR_NAMES.get(stmt.code)
    if names is None:
        names = _VAR_NAMES[stmt.code] = _stored_var_names(stmt.code)
    assigned = _single_assignment(stmt.source, namespace, stmt.code.co_filename)
    return statement_runner(stmt, namespace, assigned), assigned, names


def fast_arguments(params: tuple[str, ...]) -> Callable[[Mapping[str, Any]], tuple]:
    """``get(bindings) -> the values of params``, as a tuple (C-level); KeyError when one is unbound."""
    if not params:
        return lambda bindings: ()
    if len(params) == 1:
        (only,) = params
        return lambda bindings: (bindings[only],)
    return operator.itemgetter(*params)


def _single_assignment(source: str, namespace: dict, filename: str) -> tuple[str, tuple] | None:
    """``(target, fast form)`` when ``source`` is one ``Var = <expr>``, else None."""
    try:
        tree = ast.parse(_dedent(source), mode="exec")
    except (SyntaxError, RecursionError):
        return None
    if len(tree.body) != 1 or not isinstance(tree.body[0], ast.Assign):
        return None
    assign = tree.body[0]
    if len(assign.targets) != 1 or not isinstance(assign.targets[0], ast.Name) or not is_var_name(assign.targets[0].id):
        return None
    fast = _fast_form(assign.value, namespace, filename)
    return None if fast is None else (assign.targets[0].id, fast)


_STORES = frozenset({"STORE_NAME", "DELETE_NAME", "STORE_GLOBAL", "DELETE_GLOBAL"})


def _stored_var_names(code: types.CodeType) -> tuple[str, ...]:
    import dis

    stored = {i.argval for i in dis.get_instructions(code) if i.opname in _STORES}
    return tuple(n for n in code.co_names if n in stored and is_var_name(n))


def _compile(text: str, mode: str, span: Span | None) -> types.CodeType:
    filename = span.file if span else "<plan>"
    try:
        return compile(text.strip() if mode == "eval" else _dedent(text), filename, mode)
    except SyntaxError as exc:
        raise _syntax_error(exc, text, span, mode) from None
    except RecursionError:
        what = "guard" if mode == "eval" else "Python statement"
        raise ProfetaSyntaxError(
            f"this {what} nests too deeply for Python to compile",
            span,
            "split it: compute parts in earlier statements (\"A = ...\") and combine them",
        ) from None


def _dedent(text: str) -> str:
    """A snippet without the indentation common to its lines, nor blank lines around it."""
    if "\n" not in text:  # one line (nearly every statement): what dedent makes of it, without its regexes
        return text.lstrip(" \t")
    import textwrap

    return textwrap.dedent(text).strip("\n")


def _syntax_error(exc: SyntaxError, text: str, span: Span | None, mode: str) -> ProfetaSyntaxError:
    what = "guard" if mode == "eval" else "Python statement"
    where = None
    if span is not None:
        # Map the offset inside the snippet onto the file; snippets on one
        # line are the common case, so only that one is exact.
        line_in = (exc.lineno or 1) - 1
        col_in = (exc.offset or 1) - 1
        if not exc.offset and line_in == 0:
            # Python says offset 0 when the snippet ends too early: point past its end.
            col_in = len(text.strip())
        line = span.line + line_in
        column = (span.column + col_in) if line_in == 0 else col_in + 1
        where = Span(span.file, line, column)
    msg = exc.msg or "invalid syntax"
    if not exc.offset and msg == "invalid syntax":
        msg = "the expression ends too early" if mode == "eval" else "the statement ends too early"
    hint = None
    if mode == "eval" and "=" in text and "==" not in text and "invalid syntax" in msg:
        hint = "a guard compares with `==`; `=` is assignment"
    return ProfetaSyntaxError(f"Python syntax error in {what}: {msg}", where, hint)


# ---------------------------------------------------------------- lambda source

_AST_CACHE: dict[str, ast.AST | None] = {}


def _code_span(code: types.CodeType) -> Span:
    return Span(code.co_filename, code.co_firstlineno, 1)


def _lambda_source(fn: Callable[[], Any]) -> str:
    """The canonical text of a lambda's body, found in its file's AST; a stable stand-in otherwise."""
    node = _lambda_node(fn)
    if node is None:
        code = fn.__code__
        return f"<guard {code.co_name} at {code.co_filename}:{code.co_firstlineno}>"
    return ast.unparse(node.body)


def _same_code(node: ast.Lambda, code: types.CodeType) -> bool:
    """True when compiling ``node`` gives ``code`` again: the node found is the lambda's own."""
    tree = ast.Expression(node)
    try:
        module = compile(tree, code.co_filename, "eval")
    except (SyntaxError, ValueError, TypeError):
        return False
    again = next((c for c in module.co_consts if isinstance(c, types.CodeType)), None)
    return again is not None and again.co_code == code.co_code and again.co_names == code.co_names and again.co_consts == code.co_consts


def _lambda_node(fn: Callable[[], Any]) -> ast.Lambda | None:
    """The ``ast.Lambda`` of a no-argument lambda, found in its file's AST, or None."""
    code = fn.__code__
    tree = _AST_CACHE.get(code.co_filename, ...)
    if tree is ...:
        text = "".join(linecache.getlines(code.co_filename))
        try:
            tree = ast.parse(text) if text else None
        except SyntaxError:
            tree = None
        _AST_CACHE[code.co_filename] = tree
    if tree is None:
        return None
    candidates = [
        n for n in ast.walk(tree) if isinstance(n, ast.Lambda) and n.lineno == code.co_firstlineno and not n.args.args
    ]
    if not candidates:
        return None
    if len(candidates) > 1:
        positions = [(ln, col) for ln, _, col, _ in code.co_positions() if ln is not None and col is not None]

        def inside(node: ast.Lambda) -> bool:
            body = node.body
            start = (body.lineno, body.col_offset)
            end = (body.end_lineno or body.lineno, body.end_col_offset or 0)
            return any(start <= p < end for p in positions)

        candidates = [n for n in candidates if inside(n)] or candidates[:1]
    return candidates[0]
