"""Lark's tree to syntax nodes: the transformer the parser has Lark apply while it parses (no tree is built).

A method per rule of the grammar makes that rule's node of :mod:`.tree`,
with its span; strings, numbers and calls are made by :mod:`.nodes`, as the
fast path makes them. A guard or an ``if`` condition reaches it masked
(:mod:`.scanner`): :attr:`_ToSyntax.originals` gives its text back.
"""

from __future__ import annotations

import re

from lark import Token, Transformer

from ...core.ir import Span
from . import tree as S
from .nodes import (
    _BadLiteral,
    _Decl,
    _DeclItem,
    _GuardText,
    _join,
    _ListV,
    _Name,
    _Num,
    _Plan,
    _span,
    _tok_span,
    _TupleV,
    call_node,
    literal_value,
    number_node,
    signed_node,
    string_node,
)
from .scanner import COND_FILL, GUARD_OPEN

_LAMBDA_HEAD = re.compile(r"\(\s*lambda\s*:")


class _ToSyntax(Transformer):
    """Lark tree -> :mod:`.tree` nodes, each with its span."""

    def __init__(self, path: str):
        super().__init__(visit_tokens=False)
        self.path = path
        #: (line, column) -> the text a masked guard or condition stands for (:mod:`.scanner`).
        self.originals: dict[tuple[int, int], str] = {}

    def _original(self, tok: Token) -> str:
        """The text of a guard or condition token, unmasked."""
        raw = str(tok)
        if raw[:1] in (GUARD_OPEN, COND_FILL):
            found = self.originals.get((tok.line, tok.column))
            if found is None:  # the control character was in the file itself
                raise _BadLiteral("unexpected control character", self._s(tok))
            return found
        return raw

    def _s(self, tok: Token) -> Span:
        return _tok_span(self.path, tok)

    # values
    def string(self, c):
        tok = c[0]
        return string_node(str(tok), self._s(tok), tok.type)

    def number(self, c):
        tok = c[0]
        return number_node(str(tok), self._s(tok))

    def _literal(self, tok: Token) -> object:
        return literal_value(str(tok), tok.type, self._s(tok))

    def signed_number(self, c):
        sign, tok = c
        value = self._literal(tok)
        if str(sign) == "-":
            value = -value
        return _Num(value, str(sign) + str(tok), _join(self.path, self._s(sign), self._s(tok)))

    def name(self, c):
        return _Name(str(c[0]), self._s(c[0]))

    def list(self, c):
        # c: values; the brackets are filtered out, so the span is the items'.
        span = c[0].span if c else None
        if c:
            span = _join(self.path, c[0].span, c[-1].span)
        return _ListV(tuple(c), span)

    def tuple(self, c):
        span = _join(self.path, c[0].span, c[-1].span) if c else None
        return _TupleV(tuple(c), span)

    def call(self, c):
        name = c[0]
        return call_node(self.path, str(name), self._s(name), tuple(c[1:]))

    def signed(self, c):
        sign, call = c
        return signed_node(self.path, str(sign), sign.line, sign.column, call)

    def guard(self, c):
        tok = c[0]
        raw = self._original(tok)
        m = _LAMBDA_HEAD.match(raw)
        inner = raw[m.end() : -1]
        lead = len(inner) - len(inner.lstrip())
        before = raw[: m.end() + lead]
        nl = before.count("\n")
        if nl:
            col = len(before) - before.rfind("\n")
        else:
            col = tok.column + len(before)
        expr_span = _span(self.path, tok.line + nl, col)
        return _GuardText(inner.strip(), raw, self._s(tok), expr_span)

    # plans
    def trigger(self, c):
        if len(c) == 2:
            return (str(c[0]), c[1], self._s(c[0]))
        return ("", c[0], c[0].span)

    def conj(self, c):
        """Conditions joined by ``&``: ``("ctx", items)``, a bracketed conjunction's items taken in (what a context is)."""
        out = []
        for item in c:
            if isinstance(item, tuple) and item and item[0] == "ctx":
                out.extend(item[1])
            else:
                out.append(item)
        return ("ctx", tuple(out))

    def context(self, c):
        """Two conjunctions or more joined by ``|`` (one is the conjunction itself: ``?context``): one :class:`~.tree.OrCond`.

        An alternative that is itself an ``|`` in brackets gives its own
        alternatives, as the Python front end does.
        """
        alternatives = []
        for _, items in c:
            if len(items) == 1 and type(items[0]) is S.OrCond:
                alternatives.extend(items[0].alternatives)
            else:
                alternatives.append(items)
        first, last = alternatives[0][0], alternatives[-1][-1]
        return ("ctx", (S.OrCond(tuple(alternatives), _join(self.path, first.span, last.span)),))

    def negation(self, c):
        word, cond = c
        items = cond[1] if isinstance(cond, tuple) else (cond,)
        end = items[-1].span if items else None
        return S.NotCond(items, _join(self.path, self._s(word), end))

    def rule(self, c):
        word, head, _arrow, body = c
        return S.RuleLine(head, body[1], self._s(word))

    def body_list(self, c):
        return tuple(c)

    def body_name(self, c):
        return _Name(str(c[0]), self._s(c[0]))

    def plan(self, c):
        sign, head, start = c[0]
        context = ()
        body = c[-1]
        if len(c) == 3:
            context = c[1][1]
        return _Plan(sign, head, context, body, _span(self.path, start.line, start.column))

    def instance(self, c):
        return S.Instance(c[0], c[0].span)

    def stage(self, c):
        return S.Stage(c[0], c[0].span and Span(self.path, c[0].span.line, max(1, c[0].span.column - 6)))

    def stage_name(self, c):
        # stage(None): the plans after it are global again. Any other name is refused by the compiler.
        tok = c[0]
        return self.stage([S.Str(None if str(tok) == "None" else str(tok), str(tok), self._s(tok))])

    # groups
    def def_block(self, c):
        name = c[0]
        params = []
        body = []
        for item in c[1:]:
            if isinstance(item, Token) and item.type == "NAME":
                params.append(item)
            else:
                body.append(item)
        return S.Def(
            str(name),
            tuple(str(p) for p in params),
            tuple(body),
            self._s(name),
            tuple(self._s(p) for p in params),
        )

    def _branch(self, c):
        cond = c[0]
        return (self._original(cond).strip(), self._s(cond), tuple(c[1:]))

    if_branch = _branch
    elif_branch = _branch

    def else_branch(self, c):
        return (None, None, tuple(c))

    def if_block(self, c):
        first = c[0][1]
        return S.If(tuple(c), first)

    def pass_(self, c):
        return S.Pass(None)

    # declarations
    def decl_kind(self, c):
        return c[0]

    def decl_item(self, c):
        return _DeclItem(str(c[0]), int(str(c[1])) if str(c[1]).isdigit() else -1, self._s(c[0]))

    def decl_missing_arity(self, c):
        return _DeclItem(str(c[0]), None, self._s(c[0]))

    def decl(self, c):
        kind = c[0]
        return _Decl(str(kind), tuple(c[1:]), self._s(kind))

    def performative(self, c):
        return c[0]

    def accept_item(self, c):
        return (str(c[0]), c[1])

    def accept(self, c):
        items = tuple(x for x in c if isinstance(x, tuple))
        senders = tuple(x.value for x in c if isinstance(x, S.Str))
        return S.Accept(items, senders or None, items[0][1].span if items else None)

    def dotted(self, c):
        return (".".join(str(t) for t in c), self._s(c[0]))

    def import_module(self, c):
        module, span = c[0]
        alias = str(c[1]) if len(c) > 1 else None
        return S.ImportModule(module, alias, span)

    def import_name(self, c):
        return (str(c[0]), str(c[1]) if len(c) > 1 else None)

    def import_from(self, c):
        module, span = c[0]
        if len(c) == 2 and isinstance(c[1], Token) and c[1].type == "STAR":
            return S.ImportFrom(module, (), True, span)
        return S.ImportFrom(module, tuple(c[1:]), False, span)

    def include(self, c):
        return S.Include(c[0], c[0].span)

    # setup
    def sensor(self, c):
        return S.SensorLine(c[0], c[0].span)

    def believe(self, c):
        return S.Believe(c[0], c[0].span)

    def achieve(self, c):
        return S.AchieveLine(c[0], c[0].span)

    def const(self, c):
        return S.Const(str(c[0]), c[1], self._s(c[0]))

    def option(self, c):
        return S.Option(str(c[0]), c[1], self._s(c[0]))

    def profeta_call(self, c):
        return S.ProfetaCall(str(c[1]), tuple(c[2:]), self._s(c[0]))

    # ROS 2 declarations
    def ros2(self, c):
        head, options = c[0], tuple(c[1:])
        kind, endpoint, type_name, type_span, belief, target, answers = head
        span = Span(self.path, endpoint.span.line, 1) if endpoint.span else None
        return S.Ros2(kind, endpoint, type_name, type_span, belief, target, answers, options, span)

    def ros2_node(self, c):
        return ("node", c[0], None, None, None, None, ())

    def ros2_topic(self, c):
        endpoint, (type_name, type_span), belief, target = c
        return ("topic", endpoint, type_name, type_span, str(belief), target, ())

    def _ros_call(kind):
        def make(self, c):
            endpoint, (type_name, type_span), target, *answers = c
            return (kind, endpoint, type_name, type_span, None, target, tuple(answers))
        return make

    ros2_publish = _ros_call("publish")
    ros2_service = _ros_call("service")
    ros2_action = _ros_call("action")
    del _ros_call

    def ros_belief(self, c):
        return c[0]

    def ros_answer_word(self, c):
        return c[0]

    def ros_answer(self, c):
        word, target = c
        return (str(word), target, self._s(word))

    def ros_type(self, c):
        first, last = self._s(c[0]), self._s(c[-1])
        return "/".join(str(t) for t in c), Span(self.path, first.line, first.column, last.end_line, last.end_column)

    def ros_path(self, c):
        first, last = self._s(c[0]), self._s(c[-1])
        return ".".join(str(t) for t in c), Span(self.path, first.line, first.column, last.end_line, last.end_column)

    def ros_fields(self, c):
        return S.RosTarget(str(c[0]), tuple(c[1:]), None, self._s(c[0]))

    def ros_all_fields(self, c):
        return S.RosTarget(str(c[0]), None, None, self._s(c[0]))

    def ros_arity(self, c):
        return S.RosTarget(str(c[0]), None, int(str(c[1])) if str(c[1]).isdigit() else -1, self._s(c[0]))

    def ros2_opt(self, c):
        word, span = c[0], self._s(c[0])
        if len(c) == 1:
            return (str(word), True, span)
        value = c[1]
        end = self._s(value) if isinstance(value, Token) else value.span
        return (str(word), str(value) if isinstance(value, Token) else value, _join(self.path, span, end))

    def start(self, c):
        return list(c)
