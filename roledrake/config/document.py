"""What a scenario's YAML text may look like, checked before the typed loader.

Drake's typed loader trusts the document's structure: it recurses without a
depth limit, lets a duplicate key silently win, and reports a key ``1`` or a
scalar where a list belongs with Python's own message. :func:`read_document`
refuses all of that first, one line naming the field (or the line), so that
the loader only ever sees a mapping of field names that has the shape of the
schema.
"""

from __future__ import annotations

import dataclasses
import re
from typing import Optional

import yaml

from roledrake.config.schema import TASKS, ConfigError

#: A scenario is 3 levels deep (``task`` -> ``start`` -> its entries).
MAX_DEPTH = 8
#: Bytes of YAML text read at most (a full scenario is about 2 kB).
MAX_TEXT_BYTES = 1 << 20

_FIELD_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
# A plain scalar that YAML 1.1 may read as a number in some notation ...
_NUMBER_LIKE = re.compile(r"[-+]?[0-9][0-9a-fA-FxXoO_:.+-]*")
# ... and the only notation accepted: decimal, optionally with an exponent.
_DECIMAL = re.compile(r"[-+]?(0|[1-9][0-9]*)(\.[0-9]*)?([eE][-+]?[0-9]+)?")
_NULLS = ("", "~", "null", "Null", "NULL")


class TagTolerantLoader(yaml.SafeLoader):
    """Reads a scenario document as plain data; a tagged mapping (``task:
    !OneDofTaskConfig``) becomes a dict with its tag under ``__tag__``."""


TagTolerantLoader.add_multi_constructor(
    "!", lambda loader, tag, node: {"__tag__": tag,
                                    **loader.construct_mapping(node)})


def decode_text(data: bytes, origin: str) -> str:
    """``data`` as UTF-8 text.

    Raises:
        ConfigError: ``"<origin>: ..."`` if it is too long or not UTF-8
            (naming the line of the first bad byte).
    """
    if len(data) > MAX_TEXT_BYTES:
        raise ConfigError(f"{origin}: is {len(data)} bytes; a scenario file "
                          f"is at most {MAX_TEXT_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[:error.start].count(b"\n") + 1
        raise ConfigError(
            f"{origin}: is not UTF-8 text (byte 0x{data[error.start]:02x} "
            f"on line {line}); save it as UTF-8") from None


class _Container:
    """A mapping or sequence being scanned: its path, and for a mapping the
    keys seen so far and whether the next node is a key."""

    def __init__(self, path: str, is_mapping: bool):
        self.path, self.is_mapping = path, is_mapping
        self.keys = set()
        self.key: Optional[str] = None
        self.items = 0

    def child_path(self) -> str:
        if self.is_mapping:
            return f"{self.path}.{self.key}" if self.path else self.key
        return f"{self.path}[{self.items}]"


def _check_events(text: str, origin: str) -> bool:
    """Scans the YAML event stream (iteratively, so depth cannot overflow
    the stack); False if the document has no content (empty, comments
    only)."""
    stack = []
    documents = 0
    content = False

    def refuse(where: str, problem: str, event):
        line = event.start_mark.line + 1
        raise ConfigError(f"{origin}: {where + ': ' if where else ''}"
                          f"{problem} (line {line})")

    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.DocumentStartEvent):
            documents += 1
            if documents > 1:
                refuse("", "holds more than one YAML document", event)
            continue
        if isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            stack.pop()
            _value_done(stack)
            continue
        if not isinstance(event, yaml.NodeEvent):
            continue
        parent = stack[-1] if stack else None
        if parent is not None and parent.is_mapping and parent.key is None:
            _check_key(event, parent, refuse)
            continue
        where = parent.child_path() if parent is not None else ""
        if isinstance(event, yaml.AliasEvent):
            refuse(where, "YAML aliases (*name) are not supported", event)
        if parent is None:
            if isinstance(event, yaml.ScalarEvent) and event.style is None \
                    and event.value in _NULLS:
                continue   # an empty document
            if not isinstance(event, yaml.MappingStartEvent):
                refuse("", "must be a mapping of field names to values",
                       event)
            content = True
        if isinstance(event, yaml.ScalarEvent):
            _check_scalar(event, where, refuse)
            _value_done(stack)
        else:
            if len(stack) >= MAX_DEPTH:
                refuse(where, f"nested deeper than {MAX_DEPTH} levels",
                       event)
            stack.append(_Container(
                where, isinstance(event, yaml.MappingStartEvent)))
    return content


def _check_key(event, mapping: _Container, refuse) -> None:
    where = mapping.path or "the top level"
    if not (isinstance(event, yaml.ScalarEvent)
            and _FIELD_NAME.fullmatch(event.value)):
        shown = event.value if isinstance(event, yaml.ScalarEvent) else "?"
        refuse(where, f"key {shown[:40]!r} is not a field name", event)
    if event.value in mapping.keys:
        refuse(where, f"duplicate key {event.value!r}", event)
    mapping.keys.add(event.value)
    mapping.key = event.value


def _check_scalar(event, where: str, refuse) -> None:
    if event.style is not None or event.tag is not None:
        return   # quoted or tagged: a string, not a number or null
    value = event.value
    if value in _NULLS:
        refuse(where, "has no value (an empty section or a missing value)",
               event)
    if _NUMBER_LIKE.fullmatch(value) and not _DECIMAL.fullmatch(value):
        refuse(where, f"write numbers in decimal (got {value[:40]!r})",
               event)


def _value_done(stack) -> None:
    """Marks the node just ended as the value of its parent's key."""
    if stack:
        parent = stack[-1]
        parent.key = None
        parent.items += 1


# Fields no longer in the format, with what replaced them.
REMOVED = {
    "learning.mode": "removed; choose the allocator with allocator.kind "
                     "(e.g. allocator.kind: fixed) and learning.frozen: true "
                     "for a frozen policy",
    "learning.algorithm": "removed; choose the allocator with "
                          "allocator.kind (fuzzy: allocator.kind: fuzzy_q; "
                          "crisp: q_learning, the default)",
}


def _check_shape(data: dict, defaults, path: str) -> None:
    """Every key of ``data`` is a field of the dataclass instance
    ``defaults``, sections are mappings, lists are lists, mappings
    (``allocator.params``) map names to scalars and scalars are scalars;
    a tagged section (``task: !OneDofTaskConfig``) is checked against the
    tag's class."""
    fields = [field.name for field in dataclasses.fields(defaults)]
    tags = {cls.__name__: cls for cls in TASKS.values()}
    for key, value in data.items():
        if key == "__tag__":
            continue
        where = f"{path}{key}"
        if where in REMOVED:
            raise ConfigError(f"{where}: {REMOVED[where]}")
        if key not in fields:
            raise ConfigError(f"{where}: unknown field (known: "
                              f"{', '.join(fields)})")
        default = getattr(defaults, key)
        if dataclasses.is_dataclass(default):
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: is a section: give its fields "
                                  f"as a mapping (got {_short(value)})")
            tag = str(value.get("__tag__", "")).lstrip("!")
            if tag in tags:
                default = tags[tag]()
            _check_shape(value, default, f"{where}.")
        elif isinstance(default, dict):   # a mapping of names to numbers
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: must be a mapping of names to "
                                  f"numbers (got {_short(value)})")
            for name, item in value.items():
                if isinstance(item, (dict, list)):
                    raise ConfigError(f"{where}.{name}: must be a single "
                                      f"value (got {_short(item)})")
        elif isinstance(default, list):
            if not isinstance(value, list):
                raise ConfigError(f"{where}: must be a list, e.g. [1.0, 2.0] "
                                  f"(got {_short(value)})")
            for index, item in enumerate(value):
                if isinstance(item, (dict, list)):
                    raise ConfigError(f"{where}[{index}]: must be a single "
                                      f"value (got {_short(item)})")
        elif isinstance(value, (dict, list)):
            raise ConfigError(f"{where}: must be a single value (got "
                              f"{_short(value)})")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _syntax_error(error: yaml.YAMLError) -> str:
    """A parser's error in one line: the problem, its line, and the
    construct it was in (``while parsing a flow sequence on line 2``)."""
    problem = getattr(error, "problem", None)
    if problem is None:
        return _short(str(error))
    mark = getattr(error, "problem_mark", None)
    where = [f"line {mark.line + 1}"] if mark is not None else []
    context, start = (getattr(error, "context", None),
                      getattr(error, "context_mark", None))
    if context and start is not None:
        where.append(f"{context} on line {start.line + 1}")
    return f"{problem} ({'; '.join(where)})" if where else problem


def read_document(text: str, defaults, origin: str) -> Optional[dict]:
    """The YAML ``text`` as plain data, checked against the fields of
    ``defaults`` (a Scenario; see the module doc); None if it has no
    content.

    Raises:
        ConfigError: ``"<origin>: <field>: <problem>"``.
    """
    try:
        if not _check_events(text, origin):
            return None
        document = yaml.load(text, Loader=TagTolerantLoader)
    except yaml.YAMLError as error:
        raise ConfigError(f"{origin}: YAML syntax error: "
                          f"{_syntax_error(error)}") from None
    try:
        _check_shape(document, defaults, "")
    except ConfigError as error:
        raise ConfigError(f"{origin}: {error}") from None
    return document
