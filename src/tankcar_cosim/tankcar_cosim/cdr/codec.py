"""CDR encoders and decoders built from message layouts (:mod:`tankcar_cosim.cdr.layout`).
No ROS import.

Wire format: plain CDR (OMG XCDR1) little endian, as rmw_fastrtps (Fast CDR) writes for
ROS 2: a 4-byte encapsulation header ``00 01 00 00``; then the fields in order, a primitive
of size n aligned to n counted from the end of the header; a nested message is its fields
in order (no alignment of its own); a string is a uint32 length including the NUL, its
UTF-8 bytes and the NUL; a sequence is a uint32 count, then its elements (aligned to the
element size only when there is at least one, as Fast CDR does); a fixed array is its
elements. Alignment gaps are zero and the sample is zero-padded to a multiple of 4 bytes,
as a sample received from a Fast DDS publisher is (``rclpy.serialization.serialize_message``
leaves the gaps uninitialized; :func:`zero_padding` gives what a publisher sends).

For each type the codec generates, once, the Python source of one encoding and one decoding
function (compiled with ``exec``): nested messages are inlined; the alignment known at build
time (offset modulo 8, tracked through the fields) puts every run of scalars into one
``struct`` with its gaps as pad bytes; a primitive array is one ``numpy.frombuffer`` (a run
of fixed arrays of one type: one read, the fields views of one copy). The generated source
is :attr:`CdrCodec.source` (for reading, and for the error messages' line numbers).

Python values: a scalar is ``int``/``float``/``bool``; a string ``str``; a primitive array a
numpy array of its element type (``bool`` for ``bool[]``; the encoder takes any array-like);
a string array a list of ``str``; a nested message an object with the fields as attributes
(decoded: built by the factory given for its type, by default a named tuple); an array of
messages a list. ``byte`` and ``char`` are integers 0..255 (rclpy's ``bytes`` of length 1 for
``byte`` is not accepted). ``wstring`` is refused when the codec is built.
"""

from __future__ import annotations

import collections
import functools
import keyword
import re
import struct
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from tankcar_cosim.cdr.layout import (
    PRIMITIVE_SIZES,
    FieldLayout,
    MessageLayout,
    canonical_type_name,
    installed_layouts,
)

HEADER = b"\x00\x01\x00\x00"  # CDR little endian, no options
_ZEROS = bytes(8)

#: primitive -> struct code (little endian)
STRUCT_CODES = {
    "bool": "?",
    "byte": "B",
    "char": "B",
    "int8": "b",
    "uint8": "B",
    "int16": "h",
    "uint16": "H",
    "int32": "i",
    "uint32": "I",
    "float32": "f",
    "int64": "q",
    "uint64": "Q",
    "float64": "d",
}
#: primitive -> numpy dtype on the wire (bool read as uint8 and converted)
NUMPY_DTYPES = {
    "bool": np.dtype("u1"),
    "byte": np.dtype("u1"),
    "char": np.dtype("u1"),
    "int8": np.dtype("i1"),
    "uint8": np.dtype("u1"),
    "int16": np.dtype("<i2"),
    "uint16": np.dtype("<u2"),
    "int32": np.dtype("<i4"),
    "uint32": np.dtype("<u4"),
    "float32": np.dtype("<f4"),
    "int64": np.dtype("<i8"),
    "uint64": np.dtype("<u8"),
    "float64": np.dtype("<f8"),
}


class CdrEncodingError(ValueError):
    """A value does not fit its CDR field (names the type, and the field where known)."""


class CdrDecodingError(ValueError):
    """A buffer does not fit its message type (truncated, another type, bad string)."""


class _Knowledge:
    """What the generator knows of the body offset at a point: offset = residue mod modulus
    (modulus 1, 2, 4 or 8)."""

    __slots__ = ("exact", "modulus", "residue")

    def __init__(self, modulus: int = 8, residue: int = 0):
        self.modulus, self.residue = modulus, residue
        self.exact: int | None = 0  # the offset itself while no field of variable size came

    def advance(self, size: int) -> None:
        self.residue = (self.residue + size) % self.modulus
        if self.exact is not None:
            self.exact += size

    def static_gap(self, to: int) -> int | None:
        """The pad bytes before a field aligned to ``to`` if known at build time."""
        if self.modulus >= to:
            return -self.residue & (to - 1)
        return None

    def aligned(self, to: int) -> None:
        """After a runtime alignment to ``to``."""
        self.exact = None
        if to > self.modulus:
            self.modulus, self.residue = to, 0
        else:
            self.residue = (self.residue + (-self.residue & (to - 1))) % self.modulus

    def forget(self, keep: int = 1) -> None:
        """Only ``offset mod keep`` (which must be 0) stays known."""
        self.modulus, self.residue, self.exact = keep, 0, None


class _Generator:
    """Shared state of one codec's source generation."""

    def __init__(self, layouts: Mapping[str, MessageLayout], root: str):
        self.layouts = layouts
        self.root = root
        self.namespace: dict[str, Any] = {
            "np": np,
            "struct": struct,
            "ZEROS": _ZEROS,
            "HEADER": HEADER,
            "U32": struct.Struct("<I"),
            "CdrEncodingError": CdrEncodingError,
            "CdrDecodingError": CdrDecodingError,
        }
        self._names = 0
        self._constants: dict[Any, str] = {}

    def local(self, prefix: str = "v") -> str:
        self._names += 1
        return f"{prefix}{self._names}"

    def constant(self, value: Any, prefix: str) -> str:
        key = (prefix, type(value), value if not isinstance(value, np.dtype) else value.str)
        name = self._constants.get(key)
        if name is None:
            name = self._constants[key] = f"{prefix}{len(self._constants)}"
            self.namespace[name] = (
                struct.Struct(value) if prefix == "S" and isinstance(value, str) else value
            )
        return name

    def layout(self, type_name: str) -> MessageLayout:
        try:
            return self.layouts[type_name]
        except KeyError:
            raise CdrEncodingError(
                f"{self.root}: no layout for nested type '{type_name}'"
            ) from None


def _flat_primitive(gen: _Generator, type_name: str) -> tuple[str, int] | None:
    """(primitive, count) when a message type is, flattened, ``count`` scalars of one
    primitive type (no strings, arrays or mixed sizes); else None."""
    primitives: list[str] = []

    def walk(name: str) -> bool:
        for field in gen.layout(name).fields:
            if field.array or field.type == "string":
                return False
            if field.is_primitive:
                primitives.append(field.type)
            elif not walk(field.type):
                return False
        return True

    if not walk(type_name) or not primitives or len(set(primitives)) != 1:
        return None
    return primitives[0], len(primitives)


def _sequence_gap(known: _Knowledge, size: int) -> int | None:
    """The gap before a primitive sequence's first item (after its count: the offset is
    4-aligned, so items of up to 4 bytes need none); None when only known at run time."""
    return 0 if size <= 4 else known.static_gap(size)


def _after_sequence(known: _Knowledge, size: int, gap: int | None) -> None:
    """What stays known after a primitive sequence of items of ``size`` bytes: without a gap
    before its first item, any number of 8-byte items keeps the offset modulo 8."""
    if size > 4 and gap == 0:
        return
    known.forget(min(size, 4))


def _check_supported(layouts: Mapping[str, MessageLayout]) -> None:
    for layout in layouts.values():
        for field in layout.fields:
            if field.type == "wstring":
                raise NotImplementedError(
                    f"{layout.type_name}.{field.name}: wstring is not supported by the CDR layer"
                )


class _SourceWriter:
    """Lines of one generated function, the pending run of scalars (its struct format) and
    what is known of the offset; ``RUNTIME_GAP`` is the statement that aligns the offset at
    run time (``{mask}``: alignment - 1)."""

    RUNTIME_GAP = ""
    STATIC_GAP = ""  # the same for a gap known at build time ({gap} bytes)

    def __init__(self, gen: _Generator, indent: int):
        self.gen = gen
        self.lines: list[str] = []
        self.indent = indent
        self.known = _Knowledge()
        self.run_format = ""  # pending scalar run: its struct format

    def emit(self, line: str) -> None:
        self.lines.append("    " * self.indent + line)

    def flush(self) -> None:
        raise NotImplementedError

    def align(self, to: int) -> None:
        gap = self.known.static_gap(to)
        if gap is None:
            self.flush()
            self.emit(self.RUNTIME_GAP.format(mask=to - 1))
            self.known.aligned(to)
        elif gap:
            self.run_format += f"{gap}x"
            self.known.advance(gap)

    def sequence_gap(self, nonempty: str, size: int) -> None:
        """The gap before the first item of a primitive sequence (after its count), taken
        only when ``nonempty`` (the count, or the items' bytes) is true; the knowledge of the
        offset after the items."""
        gap = _sequence_gap(self.known, size)
        if gap is None:
            self.emit(f"if {nonempty}:")
            self.emit("    " + self.RUNTIME_GAP.format(mask=size - 1))
        elif gap:
            self.emit(f"if {nonempty}:")
            self.emit("    " + self.STATIC_GAP.format(gap=gap))
        _after_sequence(self.known, size, gap)


class _Encoder(_SourceWriter):
    """Generates ``encode(v)``: appends to ``buf`` (a bytearray starting with the header)."""

    RUNTIME_GAP = "buf += ZEROS[:(4 - len(buf)) & {mask}]"
    STATIC_GAP = "buf += ZEROS[:{gap}]"

    def __init__(self, gen: _Generator):
        super().__init__(gen, indent=1)
        self.run_values: list[str] = []  # the pending run's value expressions
        self.prefix = b""  # the bytes after the header that are constants (specialize)

    def flush(self) -> None:
        if not self.run_format:
            return
        if self.run_values:
            packer = self.gen.constant("<" + self.run_format, "S")
            self.emit(f"buf += {packer}.pack({', '.join(self.run_values)})")
        else:  # pad bytes only
            self.emit(f"buf += ZEROS[:{struct.calcsize('<' + self.run_format)}]")
        self.run_format, self.run_values = "", []

    def scalar(self, primitive: str, expression: str) -> None:
        size = PRIMITIVE_SIZES[primitive]
        self.align(size)
        self.run_format += STRUCT_CODES[primitive]
        self.run_values.append(expression)
        self.known.advance(size)

    def count(self, expression: str) -> None:
        self.scalar("uint32", expression)

    def constant_string(self, text: str) -> None:
        """A string known when the codec is built: its length and bytes in the struct run, or
        in :attr:`prefix` while nothing else came before it."""
        data = text.encode() + b"\x00"
        if not self.lines and not self.run_format and self.known.exact is not None:
            gap = -self.known.exact & 3
            self.prefix += bytes(gap) + struct.pack("<I", len(data)) + data
            self.known.advance(gap + 4 + len(data))
            return
        self.align(4)
        self.run_format += f"I{len(data)}s"
        self.run_values += [str(len(data)), self.gen.constant(data, "B")]
        self.known.advance(4 + len(data))

    def string(self, expression: str, bound: int | None, label: str) -> None:
        text = self.gen.local("t")
        self.emit(f"{text} = ({expression}).encode()")
        if bound is not None:
            self.emit(f"if len({text}) > {bound}:")
            self.emit(f"    raise CdrEncodingError('{label}: longer than {bound} bytes')")
        self.count(f"len({text}) + 1")
        self.flush()
        self.emit(f"buf += {text}")
        self.emit("buf.append(0)")
        self.known.forget()

    def message(self, type_name: str, expression: str, label: str) -> None:
        for field in self.gen.layout(type_name).fields:
            self.field(field, f"{expression}.{field.name}", f"{label}.{field.name}")

    def field(self, field: FieldLayout, expression: str, label: str) -> None:
        if not field.array:
            if field.type == "string":
                self.string(expression, field.string_bound, label)
            elif field.is_primitive:
                self.scalar(field.type, expression)
            else:
                self.message(field.type, expression, label)
            return
        if field.is_primitive and field.type != "string":
            self.primitive_array(field, expression, label)
            return
        items = self.gen.local("items")
        self.flush()
        self.emit(f"{items} = {expression}")
        flat = None if field.type == "string" else _flat_primitive(self.gen, field.type)
        if flat is not None:  # elements of one primitive type: a numpy array is taken whole
            self.emit(f"if isinstance({items}, np.ndarray):")
            self.indent += 1
            self.flat_array(field, items, flat, label)
            self.indent -= 1
            self.emit("else:")
            self.indent += 1
            self.known.forget()
        self.length_check(field, f"len({items})", label)
        if field.array == "sequence":
            self.count(f"len({items})")
        self.flush()
        element = self.gen.local("e")
        self.emit(f"for {element} in {items}:")
        self.indent += 1
        self.known.forget()
        if field.type == "string":
            self.string(element, field.string_bound, f"{label}[]")
        else:
            self.message(field.type, element, f"{label}[]")
        self.flush()
        self.emit("pass")
        self.indent -= 1
        if flat is not None:
            self.indent -= 1
        self.known.forget()

    def flat_array(self, field: FieldLayout, items: str, flat: tuple[str, int], label: str) -> None:
        """An array of messages whose fields are all of one primitive type (Point, Pose,
        ColorRGBA...) given as a numpy array of shape (n, fields): its bytes at once, as the
        elements' fields in order would be written (no gap can fall inside an element)."""
        primitive, per_element = flat
        size = PRIMITIVE_SIZES[primitive]
        dtype = self.gen.constant(NUMPY_DTYPES[primitive], "D")
        data, count = self.gen.local("a"), self.gen.local("count")
        if primitive == "bool":
            self.emit(f"{data} = np.asarray({items}, dtype=np.bool_).tobytes()")
        else:
            self.emit(f"{data} = np.ascontiguousarray({items}, dtype={dtype}).tobytes()")
        self.emit(f"if len({data}) % {per_element * size}:")
        self.emit(
            f"    raise CdrEncodingError('{label}: a numpy array of {per_element} "
            f"{primitive} per element is wanted')"
        )
        self.emit(f"{count} = len({data}) // {per_element * size}")
        self.length_check(field, count, label)
        if field.array == "sequence":
            self.emit("buf += ZEROS[:(4 - len(buf)) & 3]")
            self.emit(f"buf += U32.pack({count})")
        if size > 1:
            self.emit(f"if {data}:")
            self.emit(f"    buf += ZEROS[:(4 - len(buf)) & {size - 1}]")
        self.emit(f"buf += {data}")

    def length_check(self, field: FieldLayout, length: str, label: str) -> None:
        if field.array == "fixed":
            self.emit(f"if {length} != {field.count}:")
            self.emit(
                f"    raise CdrEncodingError(f'{label}: {{{length}}} elements, "
                f"not the {field.count} of the type')"
            )
        elif field.count is not None:
            self.emit(f"if {length} > {field.count}:")
            self.emit(
                f"    raise CdrEncodingError(f'{label}: {{{length}}} elements, "
                f"more than the bound {field.count}')"
            )

    def root_fields(self, fields: tuple[FieldLayout, ...], constants: Mapping[str, Any]) -> None:
        """The root type's fields: arguments ``f_<name>``, or the value in ``constants``."""
        for field in fields:
            label = f"{self.gen.root}.{field.name}"
            if field.name not in constants:
                self.field(field, f"f_{field.name}", label)
            elif field.type == "string" and not field.array:
                self.constant_string(constants[field.name])
            elif field.is_primitive and not field.array:
                self.scalar(field.type, self.gen.constant(constants[field.name], "K"))
            else:
                raise ValueError(f"{label}: only a string or a scalar can be a constant")

    def primitive_array(self, field: FieldLayout, expression: str, label: str) -> None:
        size = PRIMITIVE_SIZES[field.type]
        data = self.gen.local("a")
        if field.type == "bool":
            self.emit(f"{data} = np.asarray({expression}, dtype=np.bool_).tobytes()")
        else:
            dtype = self.gen.constant(NUMPY_DTYPES[field.type], "D")
            self.emit(f"{data} = np.ascontiguousarray({expression}, dtype={dtype}).tobytes()")
        length = f"len({data})" if size == 1 else f"(len({data}) >> {size.bit_length() - 1})"
        self.length_check(field, length, label)
        if field.array == "fixed":
            if field.count:
                self.align(size)
                self.flush()
                self.emit(f"buf += {data}")
                self.known.advance(size * field.count)
            return
        self.count(length)
        self.flush()
        self.sequence_gap(data, size)
        self.emit(f"buf += {data}")


class _Decoder(_SourceWriter):
    """Generates ``decode(data)``: reads ``data`` (bytes) from absolute offset ``o``; the body
    starts at 4 (alignment is relative to it)."""

    RUNTIME_GAP = "o += (4 - o) & {mask}"
    STATIC_GAP = "o += {gap}"

    def __init__(self, gen: _Generator, factories: Mapping[str, Callable]):
        super().__init__(gen, indent=2)
        self.factories = factories
        self.run_names: list[str] = []  # the pending run's local names
        self.checks: list[str] = []  # specialized decoders: the constants' conditions
        self._spans: list[tuple[int, int]] = []  # (start, size) of constant bytes to compare
        self._span_bytes: list[bytes] = []

    def flush(self) -> None:
        if not self.run_format:
            return
        size = struct.calcsize("<" + self.run_format)
        if self.run_names:
            reader = self.gen.constant("<" + self.run_format, "S")
            self.emit(f"({', '.join(self.run_names)},) = {reader}.unpack_from(data, o)")
        self.emit(f"o += {size}")
        self.run_format, self.run_names = "", []

    def scalar(self, primitive: str) -> str:
        size = PRIMITIVE_SIZES[primitive]
        self.align(size)
        name = self.gen.local()
        self.run_format += STRUCT_CODES[primitive]
        self.run_names.append(name)
        self.known.advance(size)
        return name

    def count(self, field: FieldLayout, label: str) -> str:
        name = self.scalar("uint32")
        self.flush()
        if field.count is not None:
            self.emit(f"if {name} > {field.count}:")
            self.emit(
                f"    raise CdrDecodingError(f'{label}: {{{name}}} elements, "
                f"more than the bound {field.count}')"
            )
        return name

    def string(self, label: str, bound: int | None) -> str:
        length = self.scalar("uint32")
        self.flush()
        end, name = self.gen.local("end"), self.gen.local()
        self.emit(f"{end} = o + {length}")
        self.emit(f"if {length} == 0 or {end} > n or data[{end} - 1] != 0:")
        self.emit(f"    raise CdrDecodingError(f'{label}: not a CDR string (length {{{length}}})')")
        if bound is not None:
            self.emit(f"if {length} > {bound + 1}:")
            self.emit(f"    raise CdrDecodingError('{label}: longer than {bound} bytes')")
        self.emit(f"{name} = str(data[o : {end} - 1], 'utf-8')")
        self.emit(f"o = {end}")
        self.known.forget()
        return name

    def root_fields(self, fields: tuple[FieldLayout, ...], constants: Mapping[str, Any]) -> list:
        """Reads the root type's fields; a field in ``constants`` must hold that value (else
        the sample is not of the specialization: :attr:`checks`)."""
        values = []
        plain: list[FieldLayout] = []
        for field in (*fields, None):
            if field is not None and field.name not in constants:
                plain.append(field)
                continue
            values.extend(self.fields(tuple(plain), self.gen.root))
            plain = []
            if field is None:
                break
            value = self.gen.constant(constants[field.name], "K")
            if field.type == "string" and not field.array:
                self._constant_string(constants[field.name])
            elif field.is_primitive and not field.array:
                self.checks.append(f"{self.scalar(field.type)} == {value}")
            else:
                raise ValueError(
                    f"{self.gen.root}.{field.name}: only a string or a scalar can be a constant"
                )
            values.append(value)
        return values

    def _constant_string(self, text: str) -> None:
        """A string of known value: compared as bytes of the sample (``startswith``) when it
        starts the sample's constant bytes or follows them (the zero gap before it
        included, as a publisher writes it); else its length and bytes read with the struct
        run and compared."""
        data = text.encode() + b"\x00"
        exact = self.known.exact
        if exact is not None and (not self._spans or sum(self._spans[-1]) == 4 + exact):
            gap = -exact & 3
            self.run_format += f"{gap + 4 + len(data)}x"
            self.known.advance(gap + 4 + len(data))
            self._constant_bytes(4 + exact, bytes(gap) + struct.pack("<I", len(data)) + data)
            return
        self.align(4)
        length, content = self.gen.local(), self.gen.local()
        self.run_names += [length, content]
        self.known.advance(4 + len(data))
        if len(data) == 1:  # the empty string: length 1, the NUL
            self.run_format += "IB"
            self.checks += [f"{length} == 1", f"{content} == 0"]
        else:
            self.run_format += f"I{len(data)}s"
            self.checks += [
                f"{length} == {len(data)}",
                f"{content} == {self.gen.constant(data, 'B')}",
            ]

    def _constant_bytes(self, start: int, data: bytes) -> None:
        """Check that the sample holds ``data`` at ``start`` (joined to the previous span
        when they touch: one slice comparison)."""
        if self._spans and sum(self._spans[-1]) == start:
            previous_start, _ = self._spans[-1]
            self._span_bytes[-1] += data
            self._spans[-1] = (previous_start, start + len(data) - previous_start)
        else:
            self._spans.append((start, len(data)))
            self._span_bytes.append(data)

    def prefix_starts_at_body(self) -> bool:
        return bool(self._spans) and self._spans[0][0] == 4

    def prepend_span(self, data: bytes) -> None:
        """Compare ``data`` at the sample's start too (the header: with the first span)."""
        start, size = self._spans[0]
        self._spans[0] = (0, start + size)
        self._span_bytes[0] = data + self._span_bytes[0]

    def span_checks(self) -> list[str]:
        return [
            f"data.startswith({self.gen.constant(data, 'B')}, {start})"
            for (start, size), data in zip(self._spans, self._span_bytes, strict=True)
        ]

    def message(self, type_name: str, label: str) -> str:
        """Reads a message's fields; the expression that builds it."""
        layout = self.gen.layout(type_name)
        values = self.fields(layout.fields, label)
        factory = self.gen.constant(self.factories[type_name], "F")
        return f"{factory}({', '.join(values)})"

    def fields(self, fields: tuple[FieldLayout, ...], label: str) -> list[str]:
        values: list[str] = []
        index = 0
        while index < len(fields):
            field = fields[index]
            where = f"{label}.{field.name}"
            if field.array == "fixed" and field.is_primitive and field.type != "string":
                # a run of fixed arrays of one type: one read (no gaps can fall between them)
                block = [field]
                while (
                    index + len(block) < len(fields)
                    and fields[index + len(block)].array == "fixed"
                    and fields[index + len(block)].type == field.type
                ):
                    block.append(fields[index + len(block)])
                values.extend(self.fixed_arrays(block, where))
                index += len(block)
                continue
            values.append(self.field(field, where))
            index += 1
        return values

    def field(self, field: FieldLayout, label: str) -> str:
        if not field.array:
            if field.type == "string":
                return self.string(label, field.string_bound)
            if field.is_primitive:
                return self.scalar(field.type)
            return self.message(field.type, label)
        if field.is_primitive and field.type != "string":
            return self.sequence(field, label)
        if field.array == "fixed":
            count = str(field.count)
        else:
            count = self.count(field, label)
        self.flush()
        items = self.gen.local("items")
        self.emit(f"{items} = []")
        self.emit(f"for _ in range({count}):")
        self.indent += 1
        self.known.forget()
        if field.type == "string":
            element = self.string(f"{label}[]", field.string_bound)
        else:
            element = self.message(field.type, f"{label}[]")
        self.flush()
        self.emit(f"{items}.append({element})")
        self.indent -= 1
        self.known.forget()
        return items

    def _array_read(self, primitive: str, count: str, label: str) -> str:
        """numpy array of ``count`` items at ``o`` (aligned), a writable copy; ``o`` after."""
        size = PRIMITIVE_SIZES[primitive]
        dtype = self.gen.constant(NUMPY_DTYPES[primitive], "D")
        end, name = self.gen.local("end"), self.gen.local()
        self.emit(f"{end} = o + {count} * {size}" if size > 1 else f"{end} = o + {count}")
        self.emit(f"if {end} > n:")
        self.emit(f"    raise CdrDecodingError(f'{label}: {{{count}}} elements exceed the sample')")
        convert = ".astype(np.bool_)" if primitive == "bool" else ".copy()"
        self.emit(f"{name} = np.frombuffer(data, {dtype}, {count}, o){convert}")
        self.emit(f"o = {end}")
        return name

    def fixed_arrays(self, block: list[FieldLayout], label: str) -> list[str]:
        primitive = block[0].type
        size = PRIMITIVE_SIZES[primitive]
        total = sum(field.count for field in block)
        if not total:
            return [f"np.zeros(0, {self.gen.constant(NUMPY_DTYPES[primitive], 'D')})"] * len(block)
        self.align(size)
        self.flush()
        whole = self._array_read(primitive, str(total), label)
        self.known.advance(size * total)
        if len(block) == 1:
            return [whole]
        names, start = [], 0
        for field in block:
            name = self.gen.local()
            self.emit(f"{name} = {whole}[{start}:{start + field.count}]")
            names.append(name)
            start += field.count
        return names

    def sequence(self, field: FieldLayout, label: str) -> str:
        size = PRIMITIVE_SIZES[field.type]
        count = self.count(field, label)
        self.sequence_gap(count, size)
        return self._array_read(field.type, count, label)


# The generated functions; the bodies come from _Encoder and _Decoder. Errors name the type
# (and the field where the generated code checks it).
_ENCODE_FIELDS = """\
def encode_fields({arguments}):
{guard}\
    try:
{encode_body}\
    except CdrEncodingError:
        raise
    except (struct.error, TypeError, ValueError, OverflowError, AttributeError) as error:
        raise CdrEncodingError(f"{label}: {{error}}") from None
"""

_SOURCE = (
    _ENCODE_FIELDS
    + """

def encode(v):
    try:
        pass
{unpack}\
    except AttributeError as error:
        raise CdrEncodingError(f"{label}: {{error}}") from None
    return encode_fields({arguments})


def decode(data):
    n = len(data)
    if n < 4 or data[0] != 0 or data[1] != 1:
        raise CdrDecodingError(f"{label}: {{n}} bytes, not a little-endian CDR sample")
    o = 4
    try:
        pass
{decode_body}\
    except CdrDecodingError:
        raise
    except (struct.error, UnicodeDecodeError, ValueError) as error:
        raise CdrDecodingError(f"{label}: {{error}}") from None
    if o > n:
        raise CdrDecodingError(f"{label}: sample of {{n}} bytes ends inside the data")
    return {factory}({values})
"""
)

_FINISH = """\
        buf += ZEROS[: -len(buf) & 3]
        return bytes(buf)
"""

_SPECIALIZED_SOURCE = (
    _ENCODE_FIELDS
    + """

def decode(data):
    n = len(data)
    if {size_check}{header_check}:
        return None
    o = 4
    try:
        pass
{decode_body}\
        if o > n or not ({checks}):
            return None
    except (struct.error, UnicodeDecodeError, ValueError, AttributeError):
        return None
    return {factory}({values})
"""
)


_FIXED_SPECIALIZED_SOURCE = (
    _ENCODE_FIELDS
    + """

def decode(data):
    try:
        if {size_check}{header_check} or not ({span_checks}):
            return None
    except AttributeError:  # not bytes (a memoryview has no startswith): the general decoder
        return None
{decode_body}\
    if {value_checks}:
        return {factory}({values})
    return None
"""
)


def _decoder_with_fallback(source: str) -> str:
    """The source of ``decoder_with_fallback(FALLBACK)``: the specialized ``decode`` of
    ``source`` with each ``return None`` made ``return FALLBACK(data)``."""
    decode = source[source.index("def decode(data):") :]
    decode = decode.replace("return None", "return FALLBACK(data)")
    decode = decode.replace("def decode(data):", "def decode_else(data):", 1)
    inner = "".join(f"    {line}\n" if line else "\n" for line in decode.splitlines())
    return f"\n\ndef decoder_with_fallback(FALLBACK):\n{inner}    return decode_else\n"


_UNPACK_LINE = re.compile(r"^(\s*)(\(.*\) = S\d+\.unpack_from\(data), o\)$")
_ADVANCE_LINE = re.compile(r"^\s*o \+= (\d+)$")


def _fixed_offset_reads(lines: list[str]) -> str | None:
    """The decoder's lines with literal offsets, when they are only struct reads and
    constant advances (a specialized sample of one size); else None."""
    offset, body = 4, []
    for line in lines:
        if line.strip() == "pass":
            continue
        advance = _ADVANCE_LINE.match(line)
        if advance:
            offset += int(advance[1])
            continue
        read = _UNPACK_LINE.match(line)
        if read is None:
            return None
        body.append(f"    {read[2]}, {offset})\n")
    return "".join(body)


def _default_factory(type_name: str, layout: MessageLayout) -> Callable:
    names = [f.name + "_" if keyword.iskeyword(f.name) else f.name for f in layout.fields]
    return collections.namedtuple(type_name.rsplit("/", 1)[-1], names)


class CdrCodec:
    """Encoder and decoder of one message type, generated from its layout.

    ``factories``: type name -> callable taking the field values positionally (in ``.msg``
    order), used by :meth:`decode` to build a message of that type (the root or a nested
    one); a type not given gets a named tuple of its field names.
    """

    def __init__(
        self,
        type_name: str,
        layouts: Mapping[str, MessageLayout] | None = None,
        factories: Mapping[str, Callable] | None = None,
    ):
        self.type_name = canonical_type_name(type_name)
        layouts = installed_layouts(self.type_name) if layouts is None else layouts
        _check_supported(layouts)
        self.layout = layouts[self.type_name]
        self.factories = {
            name: (factories or {}).get(name) or _default_factory(name, layout)
            for name, layout in layouts.items()
        }
        self._layouts = layouts
        self.source, namespace = self._generate({})
        #: ``encode(message) -> bytes``: the message's fields read as attributes
        self.encode: Callable[[Any], bytes] = namespace["encode"]
        #: ``encode_fields(*values) -> bytes``: the root fields given in ``.msg`` order
        self.encode_fields: Callable[..., bytes] = namespace["encode_fields"]
        #: ``decode(data) -> message`` (built by the root type's factory)
        self.decode: Callable[[bytes], Any] = namespace["decode"]
        #: a type of fixed size (no string, no sequence): the ``struct.Struct`` of its sample
        #: after the header (final padding included), its values the scalars in ``.msg``
        #: order, nested messages flattened; None for other types
        self.static_struct: struct.Struct | None = namespace["static struct"]

    def specialize(
        self,
        fixed: Mapping[str, Any],
        usual: Mapping[str, Any] | None = None,
        bounds: Mapping[str, int | float] | None = None,
    ) -> SpecializedCodec:
        """A codec for the messages whose root fields ``fixed`` and ``usual`` (strings or
        scalars) have the given values: their bytes are folded into the generated structs, so
        a message whose other fields are all of fixed size is one ``struct.pack`` /
        ``unpack``. ``encode_fields`` takes every field but the ``fixed`` ones; given a
        ``usual`` field with another value it encodes with the general codec. ``bounds``:
        the largest value of scalar fields the specialized decoder accepts (it gives None
        for a sample over them: e.g. an enumeration's largest constant)."""
        usual = dict(usual or {})
        constants = {**fixed, **usual}
        bounds = dict(bounds or {})
        unknown = (set(constants) | set(bounds)) - {field.name for field in self.layout.fields}
        if unknown:
            raise ValueError(f"{self.type_name} has no field {sorted(unknown)}")
        source, namespace = self._generate(constants, set(fixed), bounds)
        return SpecializedCodec(self, constants, source, namespace)

    def _generate(
        self,
        constants: Mapping[str, Any],
        fixed: set[str] = frozenset(),
        bounds: Mapping[str, int | float] | None = None,
    ) -> tuple[str, dict[str, Any]]:
        gen = _Generator(self._layouts, self.type_name)
        fields = self.layout.fields
        arguments = [f"f_{field.name}" for field in fields if field.name not in fixed]
        encoder = _Encoder(gen)
        encoder.root_fields(fields, constants)
        decoder = _Decoder(gen, self.factories)
        values = decoder.root_fields(fields, constants)
        for index, field in enumerate(fields):
            if field.name in (bounds or {}):
                bound = gen.constant(bounds[field.name], "K")
                decoder.checks.append(f"{values[index]} <= {bound}")
        decoder.flush()
        static_size = decoder.known.exact
        head = gen.constant(HEADER + encoder.prefix, "B")
        static_struct = None
        if static_size is not None and not encoder.lines:  # one struct: add the final padding
            encoder.run_format += f"{-(4 + static_size) & 3}x"
            packer = gen.constant("<" + encoder.run_format, "S")
            static_struct = gen.namespace[packer]
            packed = ", ".join(encoder.run_values)
            encode_body = f"        return {head} + {packer}.pack({packed})\n"
        else:
            encoder.flush()
            encode_body = f"        buf = bytearray({head})\n"
            encode_body += "".join(f"    {line}\n" for line in encoder.lines)
            encode_body += _FINISH
        format_values = {
            "label": self.type_name,
            "arguments": ", ".join(arguments),
            "encode_body": encode_body,
            "decode_body": "".join(f"{line}\n" for line in decoder.lines),
            "factory": gen.constant(self.factories[self.type_name], "F"),
            "values": ", ".join(values),
        }
        if constants:
            size_check = f"n != {4 + static_size}" if static_size is not None else "n < 4"
            header_check = " or data[0] != 0 or data[1] != 1"
            if decoder.prefix_starts_at_body():  # the header is compared with the prefix
                decoder.prepend_span(HEADER)
                header_check = ""
            gen.namespace["GENERAL"] = self.encode_fields
            general = [
                gen.constant(constants[field.name], "K")
                if field.name in fixed
                else f"f_{field.name}"
                for field in fields
            ]
            guards = " or ".join(
                f"f_{name} != {gen.constant(value, 'K')}"
                for name, value in constants.items()
                if name not in fixed
            )
            guard = f"    if {guards}:\n        return GENERAL({', '.join(general)})\n"
            fixed_reads = _fixed_offset_reads(decoder.lines) if static_size is not None else None
            if fixed_reads is not None:  # one size, fixed offsets: no offset bookkeeping
                format_values["decode_body"] = fixed_reads
                size_check = f"len(data) != {4 + static_size}"
            template = _SPECIALIZED_SOURCE if fixed_reads is None else _FIXED_SPECIALIZED_SOURCE
            source = template.format(
                size_check=size_check,
                guard=guard if guards else "",
                header_check=header_check,
                checks=" and ".join(decoder.span_checks() + decoder.checks) or "True",
                span_checks=" and ".join(decoder.span_checks()) or "True",
                value_checks=" and ".join(decoder.checks) or "True",
                **format_values,
            )
            source += _decoder_with_fallback(source)
        else:
            unpack = "".join(f"        f_{field.name} = v.{field.name}\n" for field in fields)
            source = _SOURCE.format(unpack=unpack, guard="", **format_values)
        namespace = dict(gen.namespace)
        exec(compile(source, f"<cdr codec {self.type_name}>", "exec"), namespace)  # noqa: S102
        namespace["static struct"] = static_struct if not encoder.prefix else None
        return source, namespace


class SpecializedCodec:
    """:meth:`CdrCodec.specialize`: ``encode_fields(*others)`` takes the root fields not
    fixed, in ``.msg`` order; ``decode(data)`` gives the message, or None when ``data`` is
    not one of this specialization (other constants, another size, or not decodable: the
    general decoder then says what is wrong)."""

    def __init__(self, codec: CdrCodec, constants: Mapping[str, Any], source: str, namespace):
        self.codec = codec
        self.constants = dict(constants)
        self.source = source
        self.encode_fields: Callable[..., bytes] = namespace["encode_fields"]
        self.decode: Callable[[bytes], Any | None] = namespace["decode"]
        self._with_fallback = namespace["decoder_with_fallback"]

    def decoder_with_fallback(self, fallback: Callable[[bytes], Any]) -> Callable[[bytes], Any]:
        """:attr:`decode` that calls ``fallback(data)`` where it would give None, in the same
        generated function (no call level more on the fast path)."""
        return self._with_fallback(fallback)


@functools.cache
def codec(type_name: str) -> CdrCodec:
    """The codec of an installed type (named tuples for decoded messages), built once."""
    return CdrCodec(type_name)


def zero_padding(type_name: str, data: bytes) -> bytes:
    """``data`` (a CDR sample of an installed type, e.g. from ``serialize_message``) as a
    publisher sends it: alignment gaps zero, cut at the end of the data and zero-padded to a
    multiple of 4 bytes. Decodes and re-encodes with :func:`codec`, which keeps every value's
    bits (floats go through ``struct`` or numpy unchanged)."""
    type_codec = codec(type_name)
    return type_codec.encode(type_codec.decode(data))
