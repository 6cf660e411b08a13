"""ROS 2 interface types by name, and field paths into their messages.

A declaration names its type as ROS writes it (``"geometry_msgs/msg/Twist"``,
``"test_msgs/srv/BasicTypes"``, ``"test_msgs/action/Fibonacci"``) and the
arguments of a belief or an action as field paths (``"linear.x"``). Both
are checked when the declaration is made, so that a misspelt type or field
is an error at ``file:line`` before anything runs.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["resolve_type", "leaf_paths", "check_path", "read_field", "write_field", "plain"]

_FLOATS = frozenset({"float", "double", "float32", "float64"})
_INTS = frozenset({"int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "char", "byte"})
_KINDS = ("msg", "srv", "action")


class TypeLookupError(ValueError):
    """A type name or field path that does not name anything; the message says why."""


def resolve_type(name: str, kind: str) -> type:
    """The Python class of ``pkg/kind/Type`` (``pkg/Type`` is read as ``pkg/<kind>/Type``)."""
    if not isinstance(name, str):
        raise TypeLookupError(f"a ROS type is written as a string like 'std_msgs/{kind}/String', not {name!r}")
    parts = name.split("/")
    if len(parts) == 2:
        parts = [parts[0], kind, parts[1]]
    if len(parts) != 3 or not all(parts) or parts[1] not in _KINDS:
        raise TypeLookupError(f"'{name}' is not a ROS type name: write 'package/{kind}/Type'")
    package, found_kind, type_name = parts
    if found_kind != kind:
        raise TypeLookupError(f"'{name}' is a {_KIND_WORDS[found_kind]} type; this declaration needs a {_KIND_WORDS[kind]} type "
                              f"('{package}/{kind}/...')")
    try:
        module = importlib.import_module(f"{package}.{kind}")
    except ImportError as exc:
        raise TypeLookupError(f"cannot import ROS package '{package}' for '{name}' ({exc}); "
                              f"is its message package installed (pip install ros-{package.replace('_', '-')})?") from None
    cls = getattr(module, type_name, None)
    if cls is None:
        known = sorted(n for n in dir(module) if n[:1].isupper() and not n.startswith("_"))
        raise TypeLookupError(f"package '{package}' has no {kind} type '{type_name}'"
                              + (f"; it has: {', '.join(known[:12])}" if known else ""))
    return cls


_KIND_WORDS = {"msg": "message", "srv": "service", "action": "action"}


def _fields(cls: type) -> dict[str, str]:
    return dict(cls.get_fields_and_field_types())


def _nested(type_name: str) -> type | None:
    """The class of a nested message field type (``geometry_msgs/Vector3``), None for a leaf."""
    if "<" in type_name or "[" in type_name or "/" not in type_name:
        return None  # primitives, strings, sequences and arrays are leaves
    package, _, name = type_name.rpartition("/")
    package = package.split("/")[0]
    return resolve_type(f"{package}/msg/{name}", "msg")


def check_path(cls: type, path: str) -> str:
    """The ROS type of the leaf field ``path`` of message class ``cls``; raises if it names none."""
    if not isinstance(path, str) or not path:
        raise TypeLookupError(f"a field path is a string like 'linear.x', not {path!r}")
    current = cls
    walked: list[str] = []
    parts = path.split(".")
    for i, part in enumerate(parts):
        fields = _fields(current)
        if part not in fields:
            where = ".".join(walked) or type_label(cls)
            raise TypeLookupError(f"{where} has no field '{part}' (fields: {', '.join(fields) or 'none'})")
        walked.append(part)
        nested = _nested(fields[part])
        if nested is None:
            if i != len(parts) - 1:
                raise TypeLookupError(f"'{'.'.join(walked)}' is a {fields[part]}, it has no field '{parts[i + 1]}'")
            return fields[part]
        current = nested
    raise TypeLookupError(f"'{path}' is a whole {type_label(current)} message; name one of its fields "
                          f"({', '.join(leaf_paths(current, path + '.'))})")


def leaf_paths(cls: type, prefix: str = "") -> list[str]:
    """Every leaf field of ``cls``, depth first: the default arguments of a declaration."""
    out: list[str] = []
    for name, type_name in _fields(cls).items():
        nested = _nested(type_name)
        if nested is None:
            out.append(prefix + name)
        else:
            out.extend(leaf_paths(nested, prefix + name + "."))
    return out


def type_label(cls: type) -> str:
    """``geometry_msgs/msg/Pose2D``: how messages name an interface class."""
    module = cls.__module__.split(".")
    return f"{module[0]}/{module[1]}/{cls.__name__}" if len(module) >= 2 else cls.__name__


def plain(value: Any) -> Any:
    """A field value as a plain Python term: sequences and arrays become tuples."""
    if isinstance(value, (str, bytes, bool, int, float)):
        return value
    if hasattr(value, "tolist"):  # numpy arrays
        value = value.tolist()
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        return tuple(plain(v) for v in value)
    return value


def read_field(msg: Any, path: tuple[str, ...]) -> Any:
    """The value at ``path`` (split already) in ``msg``, as a plain term."""
    for part in path:
        msg = getattr(msg, part)
    return plain(msg)


_INT_RANGES = {
    "int8": (-(2**7), 2**7 - 1), "uint8": (0, 2**8 - 1), "int16": (-(2**15), 2**15 - 1), "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1), "uint32": (0, 2**32 - 1), "int64": (-(2**63), 2**63 - 1), "uint64": (0, 2**64 - 1),
    "char": (0, 255), "byte": (0, 255),
}


def _convert(type_name: str, value: Any) -> Any:
    """``value`` as field type ``type_name`` wants it; raises ``ValueError`` saying why it does not fit.

    Checked here because rosidl checks field types only when asked to
    (``ROS_PYTHON_CHECK_FIELDS``): unchecked, a wrong value is published
    as garbage or fails deep inside the middleware.
    """
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if type_name in _FLOATS:
        if is_int or isinstance(value, float):
            return float(value)
        raise ValueError("a number is needed")
    if type_name in _INT_RANGES:
        if isinstance(value, float) and value.is_integer():
            value, is_int = int(value), True
        if not is_int:
            raise ValueError("a whole number is needed")
        low, high = _INT_RANGES[type_name]
        if not low <= value <= high:
            raise ValueError(f"out of range {low}..{high}")
        return value
    if type_name == "boolean":
        if isinstance(value, bool) or (is_int and value in (0, 1)):
            return bool(value)
        raise ValueError("True or False is needed")
    if type_name.startswith(("string", "wstring")):
        if isinstance(value, str):
            return value
        raise ValueError("a string is needed")
    if "sequence<" in type_name or "[" in type_name:
        if isinstance(value, (tuple, list)):
            return list(value)
        raise ValueError("a tuple or list is needed")
    return value


def write_field(msg: Any, path: tuple[str, ...], type_name: str, value: Any) -> None:
    """Set the leaf ``path`` of ``msg`` to ``value``, converting numbers the way a plan writes them."""
    target = msg
    for part in path[:-1]:
        target = getattr(target, part)
    try:
        setattr(target, path[-1], _convert(type_name, value))
    except (AssertionError, TypeError, ValueError) as exc:
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise TypeError(f"field '{'.'.join(path)}' is a {type_name}; {value!r} does not fit ({detail})") from None
