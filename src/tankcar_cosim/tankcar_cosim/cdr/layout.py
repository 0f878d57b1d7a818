"""Message layouts parsed from ``.msg`` definitions: what a type's CDR sample holds. No ROS import.

A ``.msg`` file (ROS 2 interface definition, design.ros2.org "Interface definition") is a
list of lines ``TYPE NAME [DEFAULT]`` (a field) or ``TYPE NAME=VALUE`` (a constant), with
``#`` comments. TYPE is a primitive (``bool byte char float32 float64 int8 uint8 int16
uint16 int32 uint32 int64 uint64 string``, a bounded ``string<=N``), a message type
(``pkg/Type``, ``Type`` of the same package, ``Header`` = ``std_msgs/Header``), with an
optional array suffix: ``[N]`` (fixed), ``[]`` (unbounded sequence), ``[<=N]`` (bounded
sequence). :func:`parse_msg` turns that text into a :class:`MessageLayout`.

Where the text comes from:

- :func:`msg_text` / :func:`installed_layout`: the installed ``share/<pkg>/msg/<Type>.msg``
  of any message package, found through the ament resource index (no ROS runtime);
- :func:`schema_texts` / :func:`schema_layouts`: a ``ros2msg`` schema as rosbag2 stores it in
  a bag (the root type's text, then per dependency a line of 80 ``=``, ``MSG: pkg/Type`` and
  its text), so a bag is read with the definitions it was recorded with.

:mod:`tankcar_cosim.cdr.codec` builds the encoders and decoders from these layouts.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

#: primitive -> size in bytes on the wire (plain CDR); ``string`` has none (variable)
PRIMITIVE_SIZES = {
    "bool": 1,
    "byte": 1,
    "char": 1,
    "int8": 1,
    "uint8": 1,
    "int16": 2,
    "uint16": 2,
    "int32": 4,
    "uint32": 4,
    "float32": 4,
    "int64": 8,
    "uint64": 8,
    "float64": 8,
}
PRIMITIVES = frozenset(PRIMITIVE_SIZES) | {"string", "wstring"}
SCHEMA_SEPARATOR = "=" * 80

_TYPE = re.compile(
    r"^(?P<base>[A-Za-z][A-Za-z0-9_/]*)(?:<=(?P<string_bound>\d+))?"
    r"(?:\[(?P<bounded><=)?(?P<count>\d*)\])?$"
)
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


class UnknownMessageTypeError(LookupError):
    """The type is not installed (no share/<pkg>/msg/<Type>.msg in the ament index) or not
    in the schema given."""


class MsgSyntaxError(ValueError):
    """A ``.msg`` line that is neither a field nor a constant (names the type and line)."""


@dataclass(frozen=True)
class FieldLayout:
    """One field of a message type, as on the wire."""

    name: str
    type: str  # a primitive ('float64', 'string', ...) or a message type 'pkg/msg/Type'
    array: str  # '' (scalar), 'fixed' ([N]) or 'sequence' ([] or [<=N])
    count: int | None  # fixed: N; sequence: its bound N, None when unbounded; scalar: None
    string_bound: int | None = None  # string<=N: N

    @property
    def is_primitive(self) -> bool:
        return self.type in PRIMITIVES

    @property
    def ros_type(self) -> str:
        """The type as a ``.msg`` writes it: ``float64[5]``, ``string[]``, ``pkg/msg/T[<=3]``."""
        text = self.type + (f"<={self.string_bound}" if self.string_bound is not None else "")
        if self.array == "fixed":
            return f"{text}[{self.count}]"
        if self.array == "sequence":
            return f"{text}[<={self.count}]" if self.count is not None else f"{text}[]"
        return text


@dataclass(frozen=True)
class ConstantLayout:
    name: str
    type: str
    value: Any


@dataclass(frozen=True)
class MessageLayout:
    """A message type: its fields in order and its constants."""

    type_name: str  # 'pkg/msg/Type'
    fields: tuple[FieldLayout, ...]
    constants: tuple[ConstantLayout, ...] = ()

    def dependencies(self) -> list[str]:
        """The message types of its fields, in order of appearance, each once."""
        found: list[str] = []
        for field in self.fields:
            if not field.is_primitive and field.type not in found:
                found.append(field.type)
        return found


def split_type_name(type_name: str) -> tuple[str, str]:
    """'pkg/msg/Type' or 'pkg/Type' -> ('pkg', 'Type')."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg" and all(parts):
        return parts[0], parts[2]
    if len(parts) == 2 and all(parts):
        return parts[0], parts[1]
    raise UnknownMessageTypeError(f"not a message type name: '{type_name}' (want pkg/msg/Type)")


def canonical_type_name(type_name: str) -> str:
    """'pkg/Type' or 'pkg/msg/Type' -> 'pkg/msg/Type'."""
    package, name = split_type_name(type_name)
    return f"{package}/msg/{name}"


def _constant_value(type_: str, text: str) -> Any:
    text = text.strip()
    if type_ in ("string", "wstring"):
        if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
            return text[1:-1]
        return text
    if type_ == "bool":
        return text.lower() in ("true", "1")
    if type_ in ("float32", "float64"):
        return float(text)
    return int(text, 0)


def _strip_comment(line: str) -> str:
    """The line without its ``#`` comment (a ``#`` inside a quoted value is kept)."""
    quote = ""
    for index, char in enumerate(line):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char == "#":
            return line[:index].strip()
    return line.strip()


def _is_constant(rest: str) -> bool:
    """``NAME=VALUE`` or ``NAME = VALUE`` (a field's default follows after a space)."""
    name = rest.split(None, 1)[0]
    return "=" in name or rest[len(name) :].lstrip().startswith("=")


def parse_msg(type_name: str, text: str) -> MessageLayout:
    """The layout of ``type_name`` from its ``.msg`` text (only its own part of a schema)."""
    root = canonical_type_name(type_name)
    package, _ = split_type_name(root)
    fields: list[FieldLayout] = []
    constants: list[ConstantLayout] = []
    for number, raw_line in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw_line)
        if not line:
            continue
        parts = line.split(None, 1)
        if len(parts) < 2:
            raise MsgSyntaxError(f"{root}, line {number}: '{raw_line}' has no field name")
        type_text, rest = parts
        where = f"{root}, line {number}"
        match = _TYPE.match(type_text)
        if match is None:
            raise MsgSyntaxError(f"{where}: '{type_text}' is not a field type")
        base = match["base"]
        if _is_constant(rest):
            name, value = (piece.strip() for piece in rest.split("=", 1))
            if not _NAME.match(name) or base not in PRIMITIVES or match["count"] is not None:
                raise MsgSyntaxError(f"{where}: bad constant '{line}'")
            constants.append(ConstantLayout(name, base, _constant_value(base, value)))
            continue
        name = rest.split(None, 1)[0]
        if not _NAME.match(name):
            raise MsgSyntaxError(f"{where}: '{name}' is not a field name")
        if base not in PRIMITIVES:
            if base == "Header":
                base = "std_msgs/Header"
            base = canonical_type_name(base if "/" in base else f"{package}/{base}")
        elif match["string_bound"] is not None and base not in ("string", "wstring"):
            raise MsgSyntaxError(f"{where}: only strings take a bound <=N ('{type_text}')")
        array_suffix = type_text.endswith("]")
        if not array_suffix:
            array, count = "", None
        elif match["bounded"]:
            array, count = "sequence", int(match["count"])
        elif match["count"]:
            array, count = "fixed", int(match["count"])
        else:
            array, count = "sequence", None
        string_bound = int(match["string_bound"]) if match["string_bound"] else None
        fields.append(FieldLayout(name, base, array, count, string_bound))
    return MessageLayout(root, tuple(fields), tuple(constants))


def installed_file(type_name: str, suffix: str) -> Path:
    """``share/<pkg>/msg/<Type><suffix>`` of an installed type (``.msg``, ``.json``)."""
    package, name = split_type_name(type_name)
    try:
        share = Path(get_package_share_directory(package))
    except PackageNotFoundError as error:
        raise UnknownMessageTypeError(
            f"message package '{package}' of type '{type_name}' is not installed"
        ) from error
    path = share / "msg" / f"{name}{suffix}"
    if not path.is_file():
        raise UnknownMessageTypeError(f"type '{type_name}' has no definition file {path}")
    return path


@functools.cache
def msg_text(type_name: str) -> str:
    """The ``.msg`` text of a type, as installed."""
    return installed_file(type_name, ".msg").read_text()


@functools.cache
def installed_layout(type_name: str) -> MessageLayout:
    """The layout of an installed type (its own fields; nested types by name)."""
    return parse_msg(type_name, msg_text(type_name))


def closure(root: str, layout_of: Callable[[str], MessageLayout]) -> dict[str, MessageLayout]:
    """``root`` and every type it depends on (breadth first, each once), by canonical name."""
    root = canonical_type_name(root)
    found: dict[str, MessageLayout] = {}
    pending = [root]
    while pending:
        name = pending.pop(0)
        if name in found:
            continue
        found[name] = layout = layout_of(name)
        pending.extend(dep for dep in layout.dependencies() if dep not in found)
    return found


@functools.cache
def installed_layouts(type_name: str) -> Mapping[str, MessageLayout]:
    """The layouts of an installed type and of every type it uses."""
    return closure(type_name, installed_layout)


def schema_texts(root: str, schema: str) -> dict[str, str]:
    """The ``.msg`` text of every type in a ``ros2msg`` schema, by canonical name."""
    texts: dict[str, str] = {}
    current, lines = canonical_type_name(root), []
    for line in schema.splitlines():
        if line.startswith("=" * 10):
            texts[current] = "\n".join(lines)
            current, lines = "", []
            continue
        if not current and line.startswith("MSG:"):
            current = canonical_type_name(line[4:].strip())
            continue
        lines.append(line)
    if current:
        texts[current] = "\n".join(lines)
    return texts


def schema_layouts(root: str, schema: str) -> dict[str, MessageLayout]:
    """The layouts of ``root`` and its dependencies from a bag's ``ros2msg`` schema text."""
    texts = schema_texts(root, schema)

    def layout_of(name: str) -> MessageLayout:
        if name not in texts:
            raise UnknownMessageTypeError(f"the schema of '{root}' does not define '{name}'")
        return parse_msg(name, texts[name])

    return closure(root, layout_of)
