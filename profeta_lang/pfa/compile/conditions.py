"""Deciding an ``if`` condition of a ``.pfa`` file without running any of the program's code.

When a check must not run code, a condition is evaluated only if it is made
of literals, constants, plan-group parameters and entity names holding plain data (or a class,
compared by identity), joined by
comparisons, ``and``/``or``/``not``, arithmetic, ``in`` and conditional
expressions. Anything else (a call, an attribute, a name from a Python
module) is *undecided*: the compiler then checks every branch.
"""

from __future__ import annotations

import ast
import operator
from typing import Any

__all__ = ["Undecided", "decide"]


class Undecided(Exception):
    """The condition needs code of the program to be evaluated."""


_PLAIN = (type(None), bool, int, float, complex, str, bytes)
_MAX_SIZE = 10_000

_BIN = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
}
_CMP = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.In: lambda a, b: a in b,
    ast.NotIn: lambda a, b: a not in b,
    ast.Is: operator.is_,
    ast.IsNot: operator.is_not,
}


def decide(source: str, scope: dict) -> Any:
    """The value of the expression ``source`` over ``scope``; raise :class:`Undecided` when that would run code.

    A ``SyntaxError`` in ``source`` propagates (the caller reports it).
    """
    tree = ast.parse(source.strip(), mode="eval")
    return _eval(tree.body, scope)


def _plain(value: Any) -> Any:
    if isinstance(value, _PLAIN):
        return value
    if type(value) is type:
        return value  # a class compares by identity: `move_command == move_to` runs nothing
    if isinstance(value, (tuple, list, frozenset, set)) and len(value) <= _MAX_SIZE:
        for v in value:
            _plain(v)
        return value
    raise Undecided


def _sized(value: Any) -> Any:
    if isinstance(value, (str, bytes, tuple, list)) and len(value) > _MAX_SIZE:
        raise Undecided
    return value


def _eval(node: ast.expr, scope: dict) -> Any:
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.Name):
        if node.id in scope:
            return _plain(scope[node.id])
        if node.id in ("True", "False", "None"):
            return {"True": True, "False": False, "None": None}[node.id]
        raise Undecided
    if isinstance(node, ast.BoolOp):
        value: Any = None
        for item in node.values:
            value = _eval(item, scope)
            if isinstance(node.op, ast.And) and not value:
                return value
            if isinstance(node.op, ast.Or) and value:
                return value
        return value
    if isinstance(node, ast.UnaryOp):
        operand = _eval(node.operand, scope)
        if isinstance(node.op, ast.Not):
            return not operand
        if isinstance(node.op, ast.USub) and isinstance(operand, (int, float, complex)):
            return -operand
        if isinstance(node.op, ast.UAdd) and isinstance(operand, (int, float, complex)):
            return +operand
        raise Undecided
    if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
        left, right = _eval(node.left, scope), _eval(node.right, scope)
        sequences = (str, bytes, tuple, list)
        if isinstance(node.op, ast.Mult) and (isinstance(left, sequences) or isinstance(right, sequences)):
            count = right if isinstance(right, int) else left
            if isinstance(count, int) and count > _MAX_SIZE:
                raise Undecided
        try:
            return _sized(_BIN[type(node.op)](left, right))
        except Exception as exc:  # 1 / 0, "a" - 1: the condition raises when run
            raise Undecided from exc
    if isinstance(node, ast.Compare):
        left = _eval(node.left, scope)
        for op, right_node in zip(node.ops, node.comparators):
            right = _eval(right_node, scope)
            try:
                ok = _CMP[type(op)](left, right)
            except Exception as exc:
                raise Undecided from exc
            if not ok:
                return False
            left = right
        return True
    if isinstance(node, ast.IfExp):
        return _eval(node.body, scope) if _eval(node.test, scope) else _eval(node.orelse, scope)
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        items = [_eval(i, scope) for i in node.elts]
        if isinstance(node, ast.Set):
            try:
                return frozenset(items)
            except TypeError as exc:
                raise Undecided from exc
        return tuple(items) if isinstance(node, ast.Tuple) else items
    raise Undecided
