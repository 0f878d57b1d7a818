"""Plain records of the tankcar_msgs types: what participants exchange, free of ROS.

One dataclass per message type of ``tankcar_msgs`` (and ``rosgraph_msgs/Clock``), with
the field names of the ``.msg`` files, SI units, numpy arrays for numeric array fields
(float64 arrays as ``float64``, ``bool[N]`` as ``bool``), lists of ``str`` for string
arrays. Each field carries its ROS type in ``metadata["ros_type"]`` (``float64``,
``float64[5]``, ``string[]``, ...); ``test_cosim_messages.py`` compares every record
field for field with the installed ``.msg`` definition so that they cannot drift.

Conversion to and from ROS messages lives in :mod:`tankcar_cosim.ros.ros_conversion` (the
only place that imports the generated message classes).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

__all__ = [
    "CargoProperties",
    "Clock",
    "InvalidRecordError",
    "NonFiniteValueError",
    "RECORD_TYPES",
    "RunInfo",
    "Signal",
    "SloshWrench",
    "StepCommand",
    "StepDone",
    "TankMotion",
    "TrackInput",
    "VehicleState",
    "WheelRailContacts",
    "check_record",
    "field_specs",
    "record_class",
]

_NUMPY_DTYPES = {"float64": np.float64, "float32": np.float32, "bool": np.bool_}
_INT_TYPES = frozenset("byte char int8 uint8 int16 uint16 int32 uint32 int64 uint64".split())


class InvalidRecordError(ValueError):
    """A record does not fit its message type (wrong array size, wrong type, missing)."""


class NonFiniteValueError(InvalidRecordError):
    """A float field holds NaN or infinity."""


def _scalar(ros_type: str, default: Any):
    return field(default=default, metadata={"ros_type": ros_type})


def _u8():
    return _scalar("uint8", 0)


def _u32():
    return _scalar("uint32", 0)


def _u64():
    return _scalar("uint64", 0)


def _i64():
    return _scalar("int64", 0)


def _f64():
    return _scalar("float64", 0.0)


def _flag():
    return _scalar("bool", False)


def _text():
    return _scalar("string", "")


def _array(element: str, size: int | None = None):
    """A numeric array field: fixed size ``size`` or unbounded (``None``)."""
    dtype = _NUMPY_DTYPES[element]
    n = 0 if size is None else size
    suffix = "[]" if size is None else f"[{size}]"
    return field(
        default_factory=lambda: np.zeros(n, dtype=dtype),
        metadata={"ros_type": element + suffix},
    )


def _texts():
    return field(default_factory=list, metadata={"ros_type": "string[]"})


#: ROS type name -> record class, filled by :func:`_record`.
RECORD_TYPES: dict[str, type] = {}


def _record(ros_type: str):
    def register(cls):
        cls.ROS_TYPE = ros_type
        RECORD_TYPES[ros_type] = cls
        return cls

    return register


@dataclass(frozen=True)
class FieldSpec:
    """What a record field is on the wire."""

    name: str
    ros_type: str  # as in the .msg file: float64, float64[5], string[], ...
    element: str  # float64, bool, string, uint64, ...
    size: int | None  # fixed array size; None for unbounded; 0 for scalars
    is_array: bool

    @property
    def is_float(self) -> bool:
        return self.element in ("float64", "float32")


def _parse_ros_type(ros_type: str) -> tuple[str, int | None, bool]:
    match = re.fullmatch(r"(\w+)(?:\[(\d*)\])?", ros_type)
    if match is None:  # pragma: no cover - the specs below are static
        raise InvalidRecordError(f"unsupported ROS type '{ros_type}'")
    element, size = match.group(1), match.group(2)
    if size is None:
        return element, 0, False
    return element, (int(size) if size else None), True


@functools.cache
def field_specs(cls: type) -> tuple[FieldSpec, ...]:
    """The wire description of every field of a record class, in .msg order."""
    specs = []
    for f in dataclasses.fields(cls):
        element, size, is_array = _parse_ros_type(f.metadata["ros_type"])
        specs.append(FieldSpec(f.name, f.metadata["ros_type"], element, size, is_array))
    return tuple(specs)


#: The fields every data message of the contract starts with (docs/protocol.md, "Data
#: messages"): the run it belongs to and the participant that produced it; a stepped type
#: continues with ``step`` and ``t_ns``.
DATA_HEADER_FIELDS = ("run_id", "sender")
STEPPED_HEADER_FIELDS = (*DATA_HEADER_FIELDS, "step", "t_ns")


def payload_fields(cls: type) -> tuple[str, ...]:
    """Names of a stepped data record's fields after its ``run_id``, ``sender``, ``step``
    and ``t_ns`` header, in .msg order (e.g. the 13 TankMotion quantities): the one list
    consumers index arrays by."""
    names = tuple(f.name for f in dataclasses.fields(cls))
    if names[:4] != STEPPED_HEADER_FIELDS:
        raise ValueError(f"{cls.__name__} has no run_id/sender/step/t_ns header")
    return names[4:]


def is_data_record(cls: type) -> bool:
    """A data type of the contract: it starts with ``string run_id, string sender``."""
    specs = field_specs(cls)
    return len(specs) >= 2 and all(
        (spec.name, spec.ros_type) == (name, "string")
        for spec, name in zip(specs, DATA_HEADER_FIELDS, strict=False)
    )


def is_stepped_record(cls: type) -> bool:
    """A stepped data type: the data header, then ``uint64 step`` and ``int64 t_ns``."""
    specs = field_specs(cls)
    return (
        is_data_record(cls)
        and len(specs) >= 4
        and (specs[2].name, specs[2].ros_type) == ("step", "uint64")
        and (specs[3].name, specs[3].ros_type) == ("t_ns", "int64")
    )


def record_class(type_name: str) -> type:
    """The record class of a ROS type name ('pkg/msg/Type' or 'pkg/Type')."""
    parts = type_name.split("/")
    canonical = f"{parts[0]}/msg/{parts[-1]}" if len(parts) in (2, 3) else type_name
    try:
        return RECORD_TYPES[canonical]
    except KeyError:
        known = ", ".join(sorted(RECORD_TYPES))
        raise InvalidRecordError(
            f"no record class for message type '{type_name}' (known: {known})"
        ) from None


@functools.cache
def _checks(cls: type) -> tuple[tuple, tuple, tuple]:
    """Per class, precomputed: float scalars, numeric arrays (name, size, is_float), ints."""
    floats, arrays, ints = [], [], []
    for spec in field_specs(cls):
        if spec.is_array and spec.element != "string":
            arrays.append((spec.name, spec.size, spec.is_float, spec.ros_type))
        elif spec.is_float:
            floats.append(spec.name)
        elif spec.element in _INT_TYPES and not spec.is_array:
            ints.append((spec.name, spec.ros_type))
    return tuple(floats), tuple(arrays), tuple(ints)


@functools.lru_cache(maxsize=256)  # sequences vary in length: keep the cache bounded
def _zeros(size: int) -> np.ndarray:
    zeros = np.zeros(size)
    zeros.flags.writeable = False
    return zeros


def check_record(record: Any, topic: str) -> None:
    """Refuse a record that does not fit its type: sizes, element types, NaN/inf.

    Raises :class:`NonFiniteValueError` naming the topic and the field for a NaN or an
    infinity in any float field, :class:`InvalidRecordError` for a wrong array size or a
    non-integer integer field.

    Two paths, one verdict: a generated per-type function (:func:`_fast_check`) accepts a
    record in one expression (exact types and sizes, one NaN probe over every float); any
    record it does not accept goes through the field-by-field check
    (:func:`check_record_fields`), which accepts the looser forms (lists, numpy integers)
    and names the bad field. The fast path never accepts what the field check refuses
    (tested on every type and fault).
    """
    fast = _FAST_CHECKS.get(type(record))
    if fast is None:
        fast = _fast_check(type(record))
    try:
        if fast(record):
            return
    except Exception:  # noqa: BLE001 - whatever it is, the field check says what is wrong
        pass
    check_record_fields(record, topic)


_FAST_CHECKS: dict[type, Any] = {}


def _reject(record: Any) -> bool:
    return False


def _fast_check(cls: type):
    """The fast acceptance test of a record class (``_reject`` for a non-record class).

    Generated straight-line code: every numeric array must be an ``ndarray`` of the
    declared size (``ndim`` 1 when unbounded), every integer field a Python ``int``, and
    two sums are tested for NaN: ``x * 0.0`` of every float scalar, ``a . 0`` of every
    float array. IEEE 754: ``x * 0`` is NaN exactly for a NaN or an infinity, and a sum of
    zeros and NaNs is NaN iff one term is, so no overflow can hide a bad value.
    """
    if cls not in _RECORD_CLASSES:
        _FAST_CHECKS[cls] = _reject
        return _reject
    floats, arrays, ints = _checks(cls)
    env: dict[str, Any] = {"_nd": np.ndarray, "_isnan": math.isnan, "_zeros": _zeros}
    lines = ["def accept(r):"]
    probe = []
    for i, (name, size, is_float, _ros_type) in enumerate(arrays):
        lines.append(f"    a{i} = r.{name}")
        if size is None:
            lines.append(f"    if type(a{i}) is not _nd or a{i}.ndim != 1: return False")
            if is_float:
                probe.append(f"a{i}.dot(_zeros(a{i}.shape[0]))")
        else:
            lines.append(f"    if type(a{i}) is not _nd or a{i}.shape != ({size},): return False")
            if is_float:
                env[f"_z{i}"] = _zeros(size)
                probe.append(f"a{i}.dot(_z{i})")
    for name, _ros_type in ints:
        lines.append(f"    if type(r.{name}) is not int: return False")
    # the scalars apart: a complex scalar must raise in isnan (the field check refuses it),
    # not be cast by a numpy sum
    if floats:
        terms = " + ".join(f"r.{name} * 0.0" for name in floats)
        lines.append(f"    if _isnan({terms}): return False")
    lines.append(f"    return not _isnan({' + '.join(probe)})" if probe else "    return True")
    exec("\n".join(lines), env)  # noqa: S102 - code generated from the type's own fields
    _FAST_CHECKS[cls] = env["accept"]
    return env["accept"]


def check_record_fields(record: Any, topic: str) -> None:
    """:func:`check_record` field by field: the check that names what is wrong, and the
    reference the fast path is tested against."""
    cls = type(record)
    if cls not in _RECORD_CLASSES:
        raise InvalidRecordError(f"topic {topic}: {cls.__name__} is not a message record")
    floats, arrays, ints = _checks(cls)
    for name in floats:
        value = getattr(record, name)
        try:
            finite = math.isfinite(value)
        except TypeError:
            raise InvalidRecordError(
                f"topic {topic}: field {cls.__name__}.{name} must be a number, got {value!r}"
            ) from None
        if not finite:
            raise NonFiniteValueError(
                f"topic {topic}: field {cls.__name__}.{name} is {value} "
                f"(a finite number is required)"
            )
    for name, size, is_float, ros_type in arrays:
        array = getattr(record, name)
        if not isinstance(array, np.ndarray):
            array = np.asarray(array)
        if array.ndim != 1 or (size is not None and array.shape[0] != size):
            raise InvalidRecordError(
                f"topic {topic}: field {cls.__name__}.{name} must be {ros_type}, "
                f"got shape {array.shape}"
            )
        # x * 0 is NaN exactly for a NaN or an infinity (IEEE 754), so one dot product with
        # zeros tests a whole array (a fifth of isfinite().all()'s cost, per step per field)
        if is_float and array.size and math.isnan(array.dot(_zeros(array.shape[0]))):
            bad = int(np.flatnonzero(~np.isfinite(array))[0])
            raise NonFiniteValueError(
                f"topic {topic}: field {cls.__name__}.{name}[{bad}] is "
                f"{array[bad]} (a finite number is required)"
            )
    for name, ros_type in ints:
        value = getattr(record, name)
        if not isinstance(value, int | np.integer) or isinstance(value, bool):
            raise InvalidRecordError(
                f"topic {topic}: field {cls.__name__}.{name} must be an integer "
                f"({ros_type}), got {value!r}"
            )


# --- the records -------------------------------------------------------------------------


@_record("rosgraph_msgs/msg/Clock")
@dataclass
class Clock:
    """rosgraph_msgs/Clock, flattened: the simulated time in integer nanoseconds.

    (The ROS message holds builtin_interfaces/Time: sec = t_ns // 10^9, nanosec = rest.)
    """

    ROS_TYPE: ClassVar[str]
    t_ns: int = _i64()


@_record("tankcar_msgs/msg/StepCommand")
@dataclass
class StepCommand:
    ROS_TYPE: ClassVar[str]
    PHASE_INITIALIZE: ClassVar[int] = 0
    PHASE_STEP: ClassVar[int] = 1
    PHASE_END: ClassVar[int] = 2
    PHASE_ABORT: ClassVar[int] = 3
    run_id: str = _text()
    phase: int = _u8()
    step: int = _u64()
    t_ns: int = _i64()
    dt_ns: int = _i64()
    reason: str = _text()
    wall_time_ns: int = _i64()


@_record("tankcar_msgs/msg/StepDone")
@dataclass
class StepDone:
    ROS_TYPE: ClassVar[str]
    STATUS_OK: ClassVar[int] = 0
    STATUS_READY: ClassVar[int] = 1
    STATUS_ERROR: ClassVar[int] = 2
    STATUS_END: ClassVar[int] = 3
    run_id: str = _text()
    participant: str = _text()
    step: int = _u64()
    phase: int = _u8()
    status: int = _u8()
    message: str = _text()
    wall_time_ns: int = _i64()
    compute_time_ns: int = _i64()


@_record("tankcar_msgs/msg/RunInfo")
@dataclass
class RunInfo:
    ROS_TYPE: ClassVar[str]
    run_id: str = _text()
    scenario_name: str = _text()
    scenario_yaml: str = _text()
    participant_names: list[str] = _texts()
    participant_parameters: list[str] = _texts()
    versions: list[str] = _texts()
    seed: int = _u64()
    macro_step_ns: int = _i64()
    end_time_ns: int = _i64()
    start_wall_time_ns: int = _i64()
    host: str = _text()


@_record("tankcar_msgs/msg/Signal")
@dataclass
class Signal:
    ROS_TYPE: ClassVar[str]
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    names: list[str] = _texts()
    values: np.ndarray = _array("float64")


@_record("tankcar_msgs/msg/TrackInput")
@dataclass
class TrackInput:
    ROS_TYPE: ClassVar[str]
    POINT_COUNT: ClassVar[int] = 5
    CAR_BODY: ClassVar[int] = 4
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    distance: float = _f64()
    speed: float = _f64()
    acceleration: float = _f64()
    end_of_route: bool = _flag()
    s: np.ndarray = _array("float64", 5)
    curvature: np.ndarray = _array("float64", 5)
    curvature_rate: np.ndarray = _array("float64", 5)
    cant: np.ndarray = _array("float64", 5)
    cant_rate: np.ndarray = _array("float64", 5)
    lateral_irregularity_left: np.ndarray = _array("float64", 5)
    lateral_irregularity_right: np.ndarray = _array("float64", 5)
    vertical_irregularity_left: np.ndarray = _array("float64", 5)
    vertical_irregularity_right: np.ndarray = _array("float64", 5)
    lateral_irregularity_rate_left: np.ndarray = _array("float64", 5)
    lateral_irregularity_rate_right: np.ndarray = _array("float64", 5)
    vertical_irregularity_rate_left: np.ndarray = _array("float64", 5)
    vertical_irregularity_rate_right: np.ndarray = _array("float64", 5)


@_record("tankcar_msgs/msg/TankMotion")
@dataclass
class TankMotion:
    ROS_TYPE: ClassVar[str]
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    longitudinal_acceleration: float = _f64()
    lateral_acceleration: float = _f64()
    vertical_acceleration: float = _f64()
    roll: float = _f64()
    pitch: float = _f64()
    yaw: float = _f64()
    roll_rate: float = _f64()
    pitch_rate: float = _f64()
    yaw_rate: float = _f64()
    roll_acceleration: float = _f64()
    pitch_acceleration: float = _f64()
    yaw_acceleration: float = _f64()
    forward_speed: float = _f64()


@_record("tankcar_msgs/msg/SloshWrench")
@dataclass
class SloshWrench:
    ROS_TYPE: ClassVar[str]
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    force_x: float = _f64()
    force_y: float = _f64()
    force_z: float = _f64()
    moment_x: float = _f64()
    moment_y: float = _f64()
    moment_z: float = _f64()
    section_lateral_force: np.ndarray = _array("float64")
    mode_count: int = _u32()
    modal_amplitude: np.ndarray = _array("float64")
    wall_elevation_left: np.ndarray = _array("float64")
    wall_elevation_right: np.ndarray = _array("float64")
    surface_shape_amplitude: np.ndarray = _array("float64")


@_record("tankcar_msgs/msg/CargoProperties")
@dataclass
class CargoProperties:
    ROS_TYPE: ClassVar[str]
    run_id: str = _text()
    sender: str = _text()
    model: str = _text()
    fill_ratio: float = _f64()
    density: float = _f64()
    kinematic_viscosity: float = _f64()
    radius: float = _f64()
    length: float = _f64()
    total_mass: float = _f64()
    rigid_mass: float = _f64()
    rigid_center_of_mass: np.ndarray = _array("float64", 3)
    rigid_inertia: np.ndarray = _array("float64", 9)
    wrench_convention: str = _text()
    roll_inertia_treatment: str = _text()
    section_position: np.ndarray = _array("float64")
    mode_frequency_hz: np.ndarray = _array("float64")
    parameters_yaml: str = _text()
    surface_point_y: np.ndarray = _array("float64")
    surface_mode_shape: np.ndarray = _array("float64")


@_record("tankcar_msgs/msg/WheelRailContacts")
@dataclass
class WheelRailContacts:
    ROS_TYPE: ClassVar[str]
    WHEEL_COUNT: ClassVar[int] = 8
    WHEELSET_COUNT: ClassVar[int] = 4
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    lateral_force: np.ndarray = _array("float64", 8)
    vertical_force: np.ndarray = _array("float64", 8)
    static_vertical_force: np.ndarray = _array("float64", 8)
    normal_force: np.ndarray = _array("float64", 8)
    longitudinal_creep_force: np.ndarray = _array("float64", 8)
    lateral_creep_force: np.ndarray = _array("float64", 8)
    contact_angle: np.ndarray = _array("float64", 8)
    flange_contact: np.ndarray = _array("bool", 8)
    longitudinal_creepage: np.ndarray = _array("float64", 8)
    lateral_creepage: np.ndarray = _array("float64", 8)
    spin_creepage: np.ndarray = _array("float64", 8)
    wheelset_lateral_displacement: np.ndarray = _array("float64", 4)
    wheelset_yaw: np.ndarray = _array("float64", 4)
    angle_of_attack: np.ndarray = _array("float64", 4)


@_record("tankcar_msgs/msg/VehicleState")
@dataclass
class VehicleState:
    ROS_TYPE: ClassVar[str]
    BODY_COUNT: ClassVar[int] = 19
    run_id: str = _text()
    sender: str = _text()
    step: int = _u64()
    t_ns: int = _i64()
    distance: float = _f64()
    speed: float = _f64()
    position: np.ndarray = _array("float64", 114)
    velocity: np.ndarray = _array("float64", 114)
    wheelset_spin_rate: np.ndarray = _array("float64", 4)
    car_body_roll: float = _f64()
    car_body_lateral_displacement: float = _f64()


_RECORD_CLASSES = frozenset(RECORD_TYPES.values())
