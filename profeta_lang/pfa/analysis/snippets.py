"""The names a Python snippet of a plan reads and assigns, parsed once per text.

The checker (:mod:`.check`: variables, unknown names) and the reference index
(:mod:`.index`: constants and entities a guard reads) both need the names in
every guard, statement and ``if`` condition; a program repeats the same
snippet in many plans (a guard such as ``L < M``), and a 10,000-plan file
has thousands. Each distinct text is parsed and walked once here, and the
answer is an immutable tuple that both readers share.
"""

from __future__ import annotations

import ast
from functools import lru_cache

__all__ = ["snippet_names"]

Name = tuple  # (identifier, assigned or deleted, line, column in UTF-8 bytes, as ast counts)


@lru_cache(maxsize=8192)
def snippet_names(text: str, mode: str) -> tuple[tuple[Name, ...], frozenset[str]]:
    """``(names, inner)`` of the snippet ``text`` (``mode``: ``"eval"`` or ``"exec"``).

    ``names``: each :class:`ast.Name` in :func:`ast.walk` order, as
    ``(id, stored, lineno, col_offset)`` (``stored``: assigned or deleted);
    ``inner``: the names a nested scope binds (comprehension targets, lambda
    parameters), which are neither plan variables nor module names. Raises
    what :func:`ast.parse` raises (failures are not cached).
    """
    tree = ast.parse(text, mode=mode)
    names = []
    inner: set[str] = set()
    for node in _walk(tree):
        if isinstance(node, ast.Name):
            names.append((node.id, isinstance(node.ctx, (ast.Store, ast.Del)), node.lineno, node.col_offset))
        elif isinstance(node, ast.comprehension):
            inner.update(n.id for n in ast.walk(node.target) if isinstance(n, ast.Name))
        elif isinstance(node, ast.Lambda):
            inner.update(a.arg for a in node.args.args + node.args.kwonlyargs + node.args.posonlyargs)
    return tuple(names), frozenset(inner)


def _walk(tree: ast.AST) -> list[ast.AST]:
    """Every node of ``tree`` in :func:`ast.walk`'s order (breadth first), as a list.

    ast.walk makes a generator per node (``iter_child_nodes``); this reads the
    fields in place, at about half the cost, for the thousands of distinct
    statements of a big program.
    """
    out = [tree]
    is_node = isinstance
    node_type, list_type = ast.AST, list
    k = 0
    while k < len(out):
        node = out[k]
        k += 1
        for name in node._fields:
            field = getattr(node, name, None)
            if is_node(field, node_type):
                out.append(field)
            elif is_node(field, list_type):
                out.extend(item for item in field if is_node(item, node_type))
    return out
