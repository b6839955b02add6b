"""Configuration: dataclasses to and from plain dicts, files and ``--set key=value``.

Generic over dataclasses (nothing here knows one configuration class):

* :func:`to_dict` / :func:`from_dict` — a strict round trip of nested dataclasses with
  tuples, lists, ``X | None``, ``dict[str, V]`` (e.g. ``dict[str, list[Spec]]``), lists
  of dataclasses and free-form ``dict[str, Any]`` fields.  Unknown keys raise
  :class:`~kinova_splat.errors.ConfigError` naming the key by its dotted path and listing
  the valid keys at that level; values of the wrong type (a string for an int, a float
  for an int, ...) raise it with the path, the expected type and the value.  An int is
  accepted for a float field; a bool is never taken for a number.
* :func:`merge` — a partial dict (e.g. a config file) laid over an existing config.
* :func:`apply_overrides` — ``["a.b=1", "c.d=[1,2]", ...]``: values parsed as JSON, else
  taken as a plain string; a path reaches nested dataclass fields, dict keys and list
  elements (by index, or by ``name`` for lists of dataclasses with a ``name`` field; an
  element with a ``params`` dict takes the rest of the path inside ``params`` unless it
  names one of the element's own fields).
* :func:`load_config` / :func:`read_config_file` — ``.json`` and ``.toml`` files.

Every returned config is new (the input is not modified) and is built through the
dataclass constructor, so ``__post_init__`` checks run again.

A dataclass may define ``to_dict()`` to customise how it is written when nested in
another one (e.g. a portable relative path); its result must load back with
:func:`from_dict`.  :func:`fields_dict` is the plain conversion such a method can use.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import json
import os
import sys
import types
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from kinova_splat.errors import ConfigError

T = TypeVar("T")

__all__ = [
    "apply_overrides",
    "fields_dict",
    "from_dict",
    "load_config",
    "merge",
    "parse_override",
    "read_config_file",
    "set_value",
    "to_dict",
]


# ---------------------------------------------------------------------------- to dict
def to_dict(cfg) -> dict:
    """``cfg`` (a dataclass instance) as plain JSON-able data (tuples become lists)."""
    if not _is_instance(cfg):
        raise TypeError(f"to_dict expects a dataclass instance, got {type(cfg).__name__}")
    return _encode(cfg)


def fields_dict(cfg) -> dict:
    """Like :func:`to_dict`, without calling ``cfg``'s own ``to_dict`` (for use inside it)."""
    return {f.name: _encode(getattr(cfg, f.name)) for f in _fields(type(cfg))}


def _encode(v):
    if _is_instance(v):
        own = getattr(v, "to_dict", None)
        return _encode(own()) if callable(own) else fields_dict(v)
    if isinstance(v, Mapping):
        return {k: _encode(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_encode(x) for x in v]
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    if hasattr(v, "tolist") and type(v).__module__ == "numpy":  # numpy scalars and arrays
        return v.tolist()
    return v


# ---------------------------------------------------------------------------- helpers
def _is_instance(v) -> bool:
    return dataclasses.is_dataclass(v) and not isinstance(v, type)


def _is_dataclass_type(tp) -> bool:
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def _fields(cls) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(cls) if f.init]


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls) -> dict[str, Any]:
    """Resolved field types of a dataclass (string annotations evaluated)."""
    if cls not in _HINTS:
        try:
            hints = typing.get_type_hints(cls)
        except Exception:  # noqa: BLE001 - unresolvable annotation: fall back to the raw ones
            module = sys.modules.get(cls.__module__)
            ns = dict(vars(module)) if module else {}
            hints = {}
            for f in dataclasses.fields(cls):
                tp = f.type
                if isinstance(tp, str):
                    try:
                        tp = eval(tp, ns)  # noqa: S307 - the class's own annotation
                    except Exception:  # noqa: BLE001
                        tp = Any
                hints[f.name] = tp
        _HINTS[cls] = hints
    return _HINTS[cls]


def _field_type(cls, name: str):
    return _hints(cls).get(name, Any)


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _where(path: str) -> str:
    return f"at {path!r}" if path else "at the top level"


def _type_name(tp) -> str:
    if tp is Any:
        return "any"
    if tp is type(None):
        return "null"
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " | ".join(_type_name(a) for a in typing.get_args(tp))
    if origin is typing.Literal:
        return " | ".join(repr(a) for a in typing.get_args(tp))
    if origin is not None:
        args = typing.get_args(tp)
        name = getattr(origin, "__name__", str(origin))
        if not args:
            return name
        return f"{name}[{', '.join('...' if a is Ellipsis else _type_name(a) for a in args)}]"
    return getattr(tp, "__name__", str(tp))


def _show(value) -> str:
    text = repr(value)
    text = text if len(text) <= 80 else text[:77] + "..."
    return f"{type(value).__name__} {text}"


def _bad_type(path: str, tp, value) -> ConfigError:
    return ConfigError(f"{path or 'value'}: expected {_type_name(tp)}, got {_show(value)}")


def _unknown_key(path: str, key, valid: Iterable[str], what: str = "key") -> ConfigError:
    valid = [str(v) for v in valid]
    hint = difflib.get_close_matches(str(key), valid, n=1)
    did = f" (did you mean {hint[0]!r}?)" if hint else ""
    listed = ", ".join(valid) if valid else "(none)"
    return ConfigError(
        f"unknown {what} {_join(path, key)!r}{did}; valid keys {_where(path)}: {listed}"
    )


# ---------------------------------------------------------------------------- from dict
def from_dict(cls: type[T], data: Mapping, path: str = "") -> T:
    """A ``cls`` instance from ``data`` (strict: unknown keys and wrong types raise).

    Fields missing from ``data`` take their defaults; a field without a default must
    be present.  ``path`` prefixes the dotted key paths of error messages.
    """
    if not _is_dataclass_type(cls):
        raise TypeError(f"from_dict expects a dataclass type, got {cls!r}")
    if _is_instance(data) and isinstance(data, cls):
        data = to_dict(data)
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path or cls.__name__}: expected a table of {cls.__name__} keys, "
                          f"got {_show(data)}")  # fmt: skip
    names = [f.name for f in _fields(cls)]
    for key in data:
        if key not in names:
            raise _unknown_key(path, key, names)
    kwargs = {}
    for f in _fields(cls):
        if f.name in data:
            kwargs[f.name] = convert(_field_type(cls, f.name), data[f.name], _join(path, f.name))
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f"missing key {_join(path, f.name)!r} ({cls.__name__} needs it)")
    return _build(cls, kwargs, path)


def _build(cls, kwargs: dict, path: str):
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:  # a __post_init__ check
        raise ConfigError(f"{path or cls.__name__}: {exc}") from exc


def convert(tp, value, path: str = ""):
    """``value`` checked against (and converted to) the type annotation ``tp``."""
    if tp is Any or tp is object or isinstance(tp, typing.TypeVar):
        return copy.deepcopy(value)
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arm in args:
            if arm is type(None):
                continue
            try:
                return convert(arm, value, path)
            except ConfigError as exc:
                errors.append(exc)
        # one non-None arm: its own (more precise) message
        arms = [a for a in args if a is not type(None)]
        if len(arms) == 1 and errors and value is not None and _is_container_type(arms[0]):
            raise errors[0]
        raise _bad_type(path, tp, value)
    if origin is typing.Literal:
        if value in args:
            return value
        raise _bad_type(path, tp, value)
    if tp is type(None):
        if value is None:
            return None
        raise _bad_type(path, tp, value)
    if _is_dataclass_type(tp):
        if isinstance(value, tp):
            return copy.deepcopy(value)
        if not isinstance(value, Mapping):
            raise _bad_type(path, tp, value)
        return from_dict(tp, value, path)
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise _bad_type(path, tp, value)
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return int(value)
        if hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0 and value.dtype.kind in "iu":
            return int(value)
        raise _bad_type(path, tp, value)
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0 and value.dtype.kind in "iuf":
            return float(value)
        raise _bad_type(path, tp, value)
    if tp is str:
        if isinstance(value, str):
            return value
        if isinstance(value, os.PathLike):
            return os.fspath(value)
        raise _bad_type(path, tp, value)
    if isinstance(tp, type) and issubclass(tp, os.PathLike):  # Path and friends
        if isinstance(value, (str, os.PathLike)):
            return tp(value)  # type: ignore[call-arg]
        raise _bad_type(path, tp, value)
    if tp is tuple or origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise _bad_type(path, tp, value)
        if not args:
            return tuple(copy.deepcopy(list(value)))
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(convert(args[0], v, _join(path, i)) for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(
                f"{path or 'value'}: expected {_type_name(tp)} ({len(args)} items), "
                f"got {len(value)} items {list(value)!r}"
            )
        return tuple(convert(a, v, _join(path, i)) for i, (a, v) in enumerate(zip(args, value)))
    if tp is list or origin is list:
        if not isinstance(value, (list, tuple)):
            raise _bad_type(path, tp, value)
        item = args[0] if args else Any
        return [convert(item, v, _join(path, i)) for i, v in enumerate(value)]
    if tp is dict or origin in (dict, Mapping, typing.Mapping):
        if not isinstance(value, Mapping):
            raise _bad_type(path, tp, value)
        kt, vt = args if args else (Any, Any)
        out = {}
        for k, v in value.items():
            kk = convert(kt, k, _join(path, k))
            out[kk] = convert(vt, v, _join(path, k))
        return out
    if isinstance(tp, type):
        if isinstance(value, tp):
            return copy.deepcopy(value)
        raise _bad_type(path, tp, value)
    return copy.deepcopy(value)  # an annotation this module does not interpret


def _is_container_type(tp) -> bool:
    origin = typing.get_origin(tp) or tp
    return _is_dataclass_type(tp) or origin in (list, tuple, dict)


# ---------------------------------------------------------------------------- merge
def merge(cfg: T, data: Mapping, path: str = "", fallback: str | None = None) -> T:
    """A copy of ``cfg`` with the keys of ``data`` laid over it (a partial config).

    Nested dataclass fields merge key by key; any other value (lists, dicts, tuples)
    is replaced whole.  ``fallback``: the name of a dataclass field of ``cfg`` whose keys
    are also accepted at the top level (e.g. ``iterations`` for ``protocol.iterations``).
    """
    if not _is_instance(cfg):
        raise TypeError(f"merge expects a dataclass instance, got {type(cfg).__name__}")
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path or 'config'}: expected a table of keys, got {_show(data)}")
    cls = type(cfg)
    names = [f.name for f in _fields(cls)]
    data = dict(data)
    if fallback is not None:
        sub = getattr(cfg, fallback)
        sub_names = {f.name for f in _fields(type(sub))}
        moved = {k: data.pop(k) for k in list(data) if k not in names and k in sub_names}
        if moved:
            inner = dict(data.get(fallback, {}))
            inner.update(moved)
            data[fallback] = inner
    for key in data:
        if key not in names:
            valid = names
            if fallback is not None:
                valid = names + [n for n in _sub_names(cfg, fallback) if n not in names]
            raise _unknown_key(path, key, valid)
    kwargs = {}
    for key, value in data.items():
        current = getattr(cfg, key)
        sub = _join(path, key)
        if _is_instance(current) and isinstance(value, Mapping):
            kwargs[key] = merge(current, value, sub)
        else:
            kwargs[key] = convert(_field_type(cls, key), value, sub)
    return _replace(cfg, kwargs, path)


def _sub_names(cfg, name: str) -> list[str]:
    return [f.name for f in _fields(type(getattr(cfg, name)))]


def _replace(cfg, changes: dict, path: str):
    kwargs = {f.name: getattr(cfg, f.name) for f in _fields(type(cfg))}
    kwargs.update(changes)
    return _build(type(cfg), kwargs, path)


# ---------------------------------------------------------------------------- overrides
def parse_override(text: str) -> tuple[str, Any, str]:
    """``"a.b=VALUE"`` -> ``("a.b", parsed, raw)``: VALUE as JSON, else the raw string."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE (e.g. filter.velocity_scale=0.5)")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not p for p in key.split(".")):
        raise ConfigError(f"--set {text!r}: empty key")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return key, value, raw


def apply_overrides(cfg: T, overrides: Iterable[str], fallback: str | None = None) -> T:
    """A new config with each ``KEY=VALUE`` of ``overrides`` applied in order.

    ``fallback``: as in :func:`merge` (``"protocol"`` lets ``iterations=2`` mean
    ``protocol.iterations=2``).
    """
    for text in overrides:
        key, value, raw = parse_override(text)
        try:
            cfg = set_value(cfg, key, value, fallback=fallback)
        except ConfigError:
            if isinstance(value, str):
                raise
            try:  # JSON read it as a number/bool/null but the field may want the text
                cfg = set_value(cfg, key, raw, fallback=fallback)
            except ConfigError:
                pass
            else:
                continue
            raise
    return cfg


def set_value(cfg: T, key: str, value, fallback: str | None = None) -> T:
    """A new config with the dotted ``key`` set to ``value`` (type-checked)."""
    parts = key.split(".")
    names = [f.name for f in _fields(type(cfg))]
    if fallback is not None and parts[0] not in names and parts[0] in _sub_names(cfg, fallback):
        parts = [fallback, *parts]
    elif fallback is not None and parts[0] not in names:
        valid = names + [n for n in _sub_names(cfg, fallback) if n not in names]
        raise _unknown_key("", parts[0], valid)
    return _set(cfg, type(cfg), parts, value, "")


def _set(obj, tp, parts: list[str], value, path: str):
    """``obj`` (of declared type ``tp``) with ``parts`` set to ``value``; returns a new one."""
    key, rest = parts[0], parts[1:]
    here = _join(path, key)
    if _is_instance(obj):
        cls = type(obj)
        names = [f.name for f in _fields(cls)]
        if key not in names:
            raise _unknown_key(path, key, names)
        ftype = _field_type(cls, key)
        new = convert(ftype, value, here) if not rest else _set(
            getattr(obj, key), ftype, rest, value, here
        )  # fmt: skip
        return _replace(obj, {key: new}, path)
    if isinstance(obj, Mapping):
        kt, vt = _dict_types(tp)
        if key not in obj and not rest:
            k = _dict_key(kt, key, here)
        else:
            k = _find_key(obj, kt, key, path)
        new = convert(vt, value, here) if not rest else _set(obj[k], vt, rest, value, here)
        out = dict(obj)
        out[k] = new
        return out
    if isinstance(obj, (list, tuple)):
        i = _index(obj, key, path)
        item_tp = _item_type(tp, i)
        element = obj[i]
        if rest and _is_instance(element):
            names = [f.name for f in _fields(type(element))]
            params = getattr(element, "params", None)
            if rest[0] not in names and "params" in names and isinstance(params, Mapping):
                rest = ["params", *rest]
        new = convert(item_tp, value, here) if not rest else _set(
            element, item_tp, rest, value, here
        )  # fmt: skip
        out_list = list(obj)
        out_list[i] = new
        return tuple(out_list) if isinstance(obj, tuple) else out_list
    raise ConfigError(
        f"cannot set {_join(path, '.'.join(parts))!r}: {path!r} is a {type(obj).__name__}, "
        "not a table or a list"
    )


def _dict_types(tp):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for arm in typing.get_args(tp):
            if arm is not type(None):
                return _dict_types(arm)
    args = typing.get_args(tp)
    if (origin in (dict, Mapping, typing.Mapping)) and len(args) == 2:
        return args
    return Any, Any


def _dict_key(kt, key: str, path: str):
    if kt is int:
        try:
            return int(key)
        except ValueError:
            raise ConfigError(f"{path}: expected an int key, got {key!r}") from None
    return key


def _find_key(obj: Mapping, kt, key: str, path: str):
    if key in obj:
        return key
    if kt is int or any(isinstance(k, int) for k in obj):
        try:
            if int(key) in obj:
                return int(key)
        except ValueError:
            pass
    raise _unknown_key(path, key, [str(k) for k in obj])


def _item_type(tp, i: int):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for arm in typing.get_args(tp):
            if arm is not type(None):
                return _item_type(arm, i)
    args = typing.get_args(tp)
    if origin is list and args:
        return args[0]
    if origin is tuple and args:
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0]
        return args[i] if i < len(args) else Any
    return Any


def _index(seq, key: str, path: str) -> int:
    try:
        i = int(key)
    except ValueError:
        i = None
    if i is not None:
        if -len(seq) <= i < len(seq):
            return i % len(seq)
        raise ConfigError(f"index {_join(path, key)!r} out of range: {path!r} has {len(seq)} items")
    named = [str(e.name) for e in seq if _is_instance(e) and hasattr(e, "name")]
    for j, e in enumerate(seq):
        if _is_instance(e) and getattr(e, "name", None) == key:
            return j
    if named:
        raise _unknown_key(path, key, named, what="element")
    raise ConfigError(
        f"{_join(path, key)!r}: {path!r} is a list of {len(seq)} items; use an integer index"
    )


# ---------------------------------------------------------------------------- files
PRESETS = Path(__file__).parent / "presets"


def presets() -> list[str]:
    """Names of the packaged configuration presets (``--config NAME``)."""
    return sorted(p.stem for p in PRESETS.glob("*.toml"))


def read_config_file(path: str | Path) -> dict:
    """The table of a ``.json`` or ``.toml`` file, or of a packaged preset named without a
    suffix (``paper``: :data:`PRESETS`/``paper.toml``) when no such file exists."""
    p = Path(path)
    if not p.exists() and not p.suffix and (PRESETS / f"{p.name}.toml").exists():
        p = PRESETS / f"{p.name}.toml"
    if not p.exists():
        raise ConfigError(
            f"config file {str(p)!r} not found (packaged presets: {', '.join(presets())})"
        )
    suffix = p.suffix.lower()
    try:
        if suffix == ".json":
            data = json.loads(p.read_text())
        elif suffix == ".toml":
            if sys.version_info >= (3, 11):
                import tomllib
            else:  # pragma: no cover - Python 3.10
                import tomli as tomllib
            with open(p, "rb") as f:
                data = tomllib.load(f)
        else:
            raise ConfigError(f"config file {str(p)!r}: expected .json or .toml")
    except ConfigError:
        raise
    except Exception as exc:  # noqa: BLE001 - JSON/TOML parser errors
        raise ConfigError(f"config file {str(p)!r}: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"config file {str(p)!r}: expected a table at the top level")
    return data


def load_config(cls: type[T], path: str | Path) -> T:
    """A ``cls`` from a ``.json`` or ``.toml`` file (strict, see :func:`from_dict`)."""
    return from_dict(cls, read_config_file(path))
