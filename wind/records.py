"""Strict conversion between plain mappings (YAML) and frozen dataclass records.

Every field of a record dataclass may carry metadata that drives validation:

``unit``, ``doc``
    Documentation (echoed in errors).
``min``, ``max``, ``min_exclusive``, ``max_exclusive``
    Range of a number, or of every item of a number table.
``choices``
    Allowed values of a string.
``increasing``
    A table must increase strictly.
``min_length``, ``same_length_as``
    Table length rules.

``max_length``
    Most entries of a table.
``read_by``
    The field is not a key of the file: the record's ``normalise_mapping`` builds it (already checked) from
    another key.
``pairs``
    The field holds (name, record) pairs, written as a mapping by :func:`as_dict`.

A record class may define ``normalise_mapping(data, file, path)`` (a static method) to read a second spelling of
its keys: :func:`from_mapping` passes the parsed mapping through it first (the scenario's ``wind:`` block); it
returns the mapping in the record's own spelling and ``{own key: the key path as written}``, so that errors name
the key as the file spells it.

Errors name the file, the key path, the value found (shortened: an error text never grows with the
input) and what was expected, and list every missing key at once. Numbers must be finite: NaN and inf
are refused everywhere, and so are integers beyond the floating-point range.

YAML files are read strictly (:func:`read_yaml`): a key given twice is refused with both lines; numbers
are plain decimal or scientific notation only (``47800``, ``4.78e4``; YAML 1.1 forms such as
``13:16:40``, ``47_800``, ``0x1F``, ``0o17`` or ``017`` stay strings, so the record says it expected a
number); only ``true`` and ``false`` are booleans (``yes``, ``no``, ``on``, ``off`` stay strings);
dates stay strings. Documents larger than :data:`MAX_FILE_BYTES`, nested deeper than
:data:`MAX_DEPTH` levels or with more than :data:`MAX_NODES` values once their aliases are expanded
(an "alias bomb" of a few hundred bytes can expand to billions) are refused before they are built.
"""
import dataclasses
import math
import os
import re
import reprlib
import stat
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

SCHEMA_VERSION = 1
T = TypeVar("T")

MAX_FILE_BYTES = 1024 * 1024
"""Largest YAML input file read (the shipped files are below 20 kB)."""
MAX_DEPTH = 50
"""Deepest nesting of a YAML document, aliases expanded (the records nest about 5 levels)."""
MAX_NODES = 50_000
"""Most values (scalars, lists, mappings, keys) of a YAML document, also with its aliases expanded: room for
the longest lists of a scenario (10000 train speeds, 10000 a_q values), and few enough that the YAML reader,
whose time grows with the number of values, refuses a larger document within seconds (docs/benchmarks.md,
"Reading inputs")."""
_MAX_INT_BITS = 1000
"""Integers beyond 2**1000 (about 1e301) are refused: they cannot become floats."""


class InputError(ValueError):
    """Bad input: carries the file, the key path and what was expected."""

    def __init__(self, message: str, file: str | Path | None = None, key_path: str | None = None):
        self.file = str(file) if file is not None else None
        self.key_path = key_path
        self.detail = message
        where = ": ".join(p for p in (self.file, key_path) if p)
        super().__init__(f"{where}: {message}" if where else message)


class FieldError(ValueError):
    """A cross-field check of a record's ``__post_init__`` failed at one of its keys.

    :func:`from_mapping` reports it with the key path of that key (a plain ValueError is reported at
    the record's own path).
    """

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(message)


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlong = 40
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6
_REPR.maxlevel = 3


def describe(value: Any) -> str:
    """A short text of a value for error messages: at most about 200 characters, whatever the value.

    Containers show their first entries and ``...``; long strings and integers are shortened in the
    middle. Never builds the whole ``repr`` of a value (which, for a value with shared references,
    can be far larger than the value's memory).
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits"
    text = _REPR.repr(value)
    return text if len(text) <= 200 else text[:197] + "..."


def spec(unit: str, doc: str, default: Any = dataclasses.MISSING, **rules: Any) -> Any:
    """A dataclass field with validation metadata (see the module docstring)."""
    return dataclasses.field(default=default, metadata={"unit": unit, "doc": doc, **rules})


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


_describe = describe

_YAML11_NUMBER = re.compile(r"""^[-+]?(?:[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?   # sexagesimal
                               |[0-9_]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?    # 47_800
                               |0[xX][0-9a-fA-F_]+|0[oO]?[0-7_]+|0[bB][01_]+        # hex, octal, binary
                               |[0-9]{400,})$""", re.X)                              # too many digits
_YAML11_BOOLEAN = re.compile(r"^(?:y|Y|yes|Yes|YES|n|N|no|No|NO|on|On|ON|off|Off|OFF)$")


def _hint(value, expected_bool=False):
    """Why a string that looks like a number (or a boolean) is not read as one."""
    if not isinstance(value, str):
        return ""
    if expected_bool and _YAML11_BOOLEAN.match(value):
        return " (only true and false are booleans)"
    if _YAML11_NUMBER.match(value.strip()):
        return (" (numbers are read in plain decimal or scientific notation only, e.g. 47800 or 4.78e4; "
                "YAML 1.1 forms such as 13:16:40, 47_800, 0x1F, 0o17 or 017 are not)")
    return ""


def _unwrap_optional(tp):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def _number(value, meta, file, path, integer=False):
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected {kind}{_unit(meta)}, found {_describe(value)}{_hint(value)}", file, path)
    if isinstance(value, int):
        if value.bit_length() > _MAX_INT_BITS:
            raise InputError(f"expected {kind}{_unit(meta)}, found {_describe(value)} (beyond the range of "
                             "floating-point numbers)", file, path)
    elif not math.isfinite(value):
        raise InputError(f"expected a finite number{_unit(meta)}, found {value}", file, path)
    elif integer and not value.is_integer():
        raise InputError(f"expected an integer, found {_describe(value)}", file, path)
    _check_range(value, meta, file, path)
    return int(value) if integer else float(value)


def _unit(meta):
    unit = meta.get("unit")
    return f" in [{unit}]" if unit and unit != "-" else ""


def _check_range(value, meta, file, path):
    bounds = (("min", lambda v, b: v >= b, ">="), ("max", lambda v, b: v <= b, "<="),
              ("min_exclusive", lambda v, b: v > b, ">"), ("max_exclusive", lambda v, b: v < b, "<"))
    for key, ok, sym in bounds:
        if key in meta and not ok(value, meta[key]):
            raise InputError(f"expected a value {sym} {meta[key]}{_unit(meta)}, found {_describe(value)}", file,
                             path)


def _table(value, meta, file, path, item_type):
    if not isinstance(value, (list, tuple)):
        raise InputError(f"expected a list{_unit(meta)}, found {_describe(value)}", file, path)
    if len(value) < meta.get("min_length", 0):
        raise InputError(f"expected at least {meta['min_length']} entries, found {len(value)}", file, path)
    if "max_length" in meta and len(value) > meta["max_length"]:
        raise InputError(f"expected at most {meta['max_length']} entries, found {len(value)}", file, path)
    if "length" in meta and len(value) != meta["length"]:
        raise InputError(f"expected exactly {meta['length']} entries, found {len(value)}", file, path)
    if dataclasses.is_dataclass(item_type):
        return tuple(from_mapping(item_type, v, file=file, path=f"{path}[{i}]") for i, v in enumerate(value))
    if item_type is str:
        return tuple(_convert(v, str, meta, file, f"{path}[{i}]") for i, v in enumerate(value))
    items = tuple(_number(v, meta, file, f"{path}[{i}]") for i, v in enumerate(value))
    if meta.get("increasing") and any(b <= a for a, b in zip(items, items[1:], strict=False)):
        raise InputError(f"expected strictly increasing values, found {_describe(list(items))}", file, path)
    return items


def _convert(value, tp, meta, file, path):
    if meta.get("read_by"):     # built by the record's normalise_mapping from another key (already checked)
        return value
    tp, optional = _unwrap_optional(tp)
    if value is None:
        if optional:
            return None
        raise InputError(f"expected a value{_unit(meta)}, found null", file, path)
    if dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, file=file, path=path)
    if tp is bool:
        if not isinstance(value, bool):
            raise InputError(f"expected true or false, found {_describe(value)}{_hint(value, True)}", file, path)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise InputError(f"expected a string, found {_describe(value)}", file, path)
        if "choices" in meta and value not in meta["choices"]:
            raise InputError(f"expected one of {list(meta['choices'])}, found {_describe(value)}", file, path)
        return value
    if tp is float:
        return _number(value, meta, file, path)
    if tp is int:
        return _number(value, meta, file, path, integer=True)
    if tp is tuple or typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        return _table(value, meta, file, path, args[0] if args else float)
    raise TypeError(f"unsupported field type {tp!r} at {path}")  # a programming error, not input


def from_mapping(cls: type[T], data: Any, *, file: str | Path | None = None, path: str = "") -> T:
    """Build record ``cls`` from a mapping, refusing unknown keys and listing all missing ones.

    Parameters
    ----------
    cls : type
        A dataclass whose fields carry validation metadata.
    data : mapping
        Parsed YAML.
    file : str or Path, optional
        Named in errors.
    path : str
        Key path of ``data`` inside the file, named in errors.
    """
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of keys for {cls.__name__}, found {_describe(data)}", file,
                         path or None)
    normalise = getattr(cls, "normalise_mapping", None)   # a record that reads a second spelling of its keys
    if normalise is not None:
        data, written = normalise(data, file, path)
        try:
            return _from_mapping(cls, data, file, path)
        except InputError as err:   # name the key as the file spells it
            key = err.key_path or ""
            for top, where in written.items():
                full = _join(path, top)
                if key == full or key.startswith(full + "."):
                    raise InputError(err.detail, err.file, where + key[len(full):]) from None
            raise
    return _from_mapping(cls, data, file, path)


def _from_mapping(cls: type[T], data: dict, file: str | Path | None, path: str) -> T:
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(map(_key_text, data)) - set(fields))
    if unknown:
        shown = unknown[:10] + ([f"... ({len(unknown) - 10} more)"] if len(unknown) > 10 else [])
        raise InputError(f"unknown key(s) {shown}; valid keys are {sorted(fields)}", file, path or None)
    required = [n for n, f in fields.items()
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [n for n in required if n not in data]
    if missing:
        raise InputError(f"missing key(s) {[_join(path, m) for m in missing]}", file, path or None)
    hints = typing.get_type_hints(cls)
    values = {n: _convert(data[n], hints[n], fields[n].metadata, file, _join(path, n))
              for n in fields if n in data}
    _check_lengths(cls, values, fields, file, path)
    try:
        return cls(**values)
    except InputError:
        raise
    except FieldError as err:  # cross-field check of __post_init__ at one key
        raise InputError(str(err), file, _join(path, err.key)) from None
    except ValueError as err:  # cross-field checks in __post_init__
        raise InputError(str(err), file, path or None) from None


def _key_text(key):
    return key if isinstance(key, str) else describe(key)


def _check_lengths(cls, values, fields, file, path):
    for name, value in values.items():
        other = fields[name].metadata.get("same_length_as")
        if other and other in values and value is not None and len(value) != len(values[other]):
            raise InputError(f"expected {len(values[other])} entries (as many as {other}), found {len(value)}",
                             file, _join(path, name))


def as_dict(record: Any) -> Any:
    """Plain-data (YAML-ready) mapping of a record, recursively; tuples become lists."""
    if dataclasses.is_dataclass(record):
        return {f.name: ({k: as_dict(v) for k, v in getattr(record, f.name)} if f.metadata.get("pairs")
                         else as_dict(getattr(record, f.name))) for f in dataclasses.fields(record) if f.init}
    if isinstance(record, (tuple, list)):
        return [as_dict(v) for v in record]
    return record


_STRICT_TAGS = ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:int", "tag:yaml.org,2002:float",
                "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:value")
_BOOL_RE = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_INT_RE = re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$")
_FLOAT_RE = re.compile(r"""^(?:[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?
                          |[-+]?[0-9]+[eE][-+]?[0-9]+
                          |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
_MAX_INT_DIGITS = 4000   # Python refuses int() of longer digit strings; such a text stays a string


class _LimitError(yaml.MarkedYAMLError):
    """A document over one of the limits of :func:`read_yaml` (not a syntax error)."""


def _too_deep(mark, aliases=False):
    return _LimitError(None, None, f"nested deeper than {MAX_DEPTH} levels"
                       + (" once its aliases are expanded" if aliases else ""), mark)


class _Loader(yaml.SafeLoader):
    """Safe loader with the strict rules of :func:`read_yaml` (YAML 1.2 core numbers and booleans,
    no duplicate keys, bounded nesting)."""

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag not in _STRICT_TAGS]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = self._nodes = 0

    def fetch_flow_collection_start(self, token_class):
        # the scanner looks ahead over flow collections (each "[" may start a key): refused at once, as
        # thousands of "[" would otherwise take it quadratic time before the composer sees any depth
        if self.flow_level >= MAX_DEPTH:
            raise _too_deep(self.get_mark())
        super().fetch_flow_collection_start(token_class)

    def compose_node(self, parent, index):
        self._depth += 1
        self._nodes += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _too_deep(self.peek_event().start_mark)
            if self._nodes > MAX_NODES:     # before they are all built: each node costs memory
                raise _LimitError(None, None, f"more than {MAX_NODES} values", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            lines = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = lines.get(key)
                except TypeError:   # unhashable: the base class says so
                    continue
                line = key_node.start_mark.line + 1
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {describe(key)} (first at line {first}, again at line "
                        f"{line}): give each key once", key_node.start_mark)
                lines[key] = line
        return super().construct_mapping(node, deep=deep)

    def construct_strict_bool(self, node):
        text = self.construct_scalar(node)
        if not _BOOL_RE.match(text):
            raise yaml.constructor.ConstructorError(None, None, f"expected true or false, found {describe(text)}",
                                                    node.start_mark)
        return text.lower() == "true"

    def construct_strict_int(self, node):
        text = self.construct_scalar(node)
        if not _INT_RE.match(text):
            raise yaml.constructor.ConstructorError(
                None, None, f"expected an integer in plain decimal notation, found {describe(text)}", node.start_mark)
        return int(text) if len(text) <= _MAX_INT_DIGITS else text

    def construct_strict_float(self, node):
        text = self.construct_scalar(node)
        if _INT_RE.match(text):
            return float(text) if len(text) <= _MAX_INT_DIGITS else text
        if not _FLOAT_RE.match(text):
            raise yaml.constructor.ConstructorError(
                None, None, f"expected a number in plain decimal or scientific notation, found {describe(text)}",
                node.start_mark)
        lowered = text.lower()
        if lowered.endswith(".inf"):
            return -math.inf if lowered.startswith("-") else math.inf
        return math.nan if lowered == ".nan" else float(text)


_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", _BOOL_RE, list("tTfF"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:int", _INT_RE, list("-+0123456789"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_RE, list("-+0123456789."))
_Loader.add_constructor("tag:yaml.org,2002:bool", _Loader.construct_strict_bool)
_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_strict_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _Loader.construct_strict_float)


def _check_expanded_size(root) -> None:
    """Refuse a node graph that is too deep or too large with its aliases expanded, or that refers
    to itself. Each node is visited once (sizes are memoised), so an alias bomb is found at once."""
    sizes, active = {}, set()

    def visit(node, depth):
        if depth > MAX_DEPTH:
            raise _too_deep(node.start_mark, aliases=True)
        key = id(node)
        if key in active:
            raise _LimitError(None, None, "an alias refers to a value that contains it", node.start_mark)
        if key in sizes:
            size, height = sizes[key]
            if depth + height - 1 > MAX_DEPTH:
                raise _too_deep(node.start_mark, aliases=True)
            return size
        if isinstance(node, yaml.ScalarNode):
            sizes[key] = (1, 1)
            return 1
        children = ([c for pair in node.value for c in pair] if isinstance(node, yaml.MappingNode)
                    else list(node.value))
        active.add(key)
        size, height = 1, 1
        for child in children:
            size += visit(child, depth + 1)
            height = max(height, 1 + sizes[id(child)][1])
            if size > MAX_NODES:
                raise _LimitError(None, None, f"more than {MAX_NODES} values once its aliases are expanded",
                                  node.start_mark)
        active.discard(key)
        sizes[key] = (size, height)
        return size

    visit(root, 1)


def parse_yaml(text: str) -> Any:
    """Parse YAML text strictly (the rules of :func:`read_yaml`); raises ``yaml.YAMLError``."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expanded_size(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def check_regular_file(path: str | Path) -> None:
    """Refuse an input that is not a regular file before it is opened: opening a FIFO blocks until a writer
    comes, a device may never end. Raises InputError (FileNotFoundError and IsADirectoryError pass through, for
    the caller's own messages)."""
    info = os.stat(path)    # follows links: a link to a regular file is fine
    if stat.S_ISDIR(info.st_mode):
        raise IsADirectoryError(str(path))
    if not stat.S_ISREG(info.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(info.st_mode) else "a socket" if stat.S_ISSOCK(info.st_mode)
                else "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else "not a regular file")
        raise InputError(f"is {kind}; expected a regular file", path)


def read_yaml(path: str | Path) -> dict:
    """Parse a YAML file strictly; errors name the file (and the line for syntax errors).

    Refused: files over :data:`MAX_FILE_BYTES`, text that is not UTF-8, YAML syntax errors, keys given
    twice, documents nested deeper than :data:`MAX_DEPTH` or holding more than :data:`MAX_NODES`
    values with their aliases expanded, and a top level that is not a mapping. Numbers are plain
    decimal or scientific notation only and booleans only true/false (see the module docstring).
    """
    path = Path(path)
    try:
        check_regular_file(path)
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except IsADirectoryError:
        raise InputError("is a folder; expected a YAML file", path) from None
    except InputError:
        raise
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read file: {err}", path) from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(f"file larger than {MAX_FILE_BYTES} bytes; expected a YAML input file", path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"cannot read file: not UTF-8 text ({err.reason} at byte {err.start})", path) from None
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        refused = isinstance(err, (_LimitError, yaml.constructor.ConstructorError))
        raise InputError(f"{'refused YAML' if refused else 'YAML syntax error'}{where}: {problem}", path) from None
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of keys at the top level, found {_describe(data)}", path)
    return data


def load_record(cls: type[T], path: str | Path, *, data: dict | None = None) -> T:
    """Read a versioned YAML file (``schema_version`` key) into record ``cls``."""
    data = dict(read_yaml(path) if data is None else data)
    version = data.pop("schema_version", None)
    if version != SCHEMA_VERSION:
        raise InputError(f"expected schema_version: {SCHEMA_VERSION}, found {_describe(version)}{_hint(version)}",
                         path, "schema_version")
    return from_mapping(cls, data, file=path)


def dump_record(record: Any) -> dict:
    """Mapping with ``schema_version`` first, for writing a record back to YAML."""
    return {"schema_version": SCHEMA_VERSION, **as_dict(record)}
