"""The participant interface of the lockstep co-simulation (FMI co-simulation pattern), free of ROS.

A participant is one model (track, vehicle, cargo, an example) seen from the runtime:

- ``name`` and declared ``parameters`` (:class:`ParameterSpec`): the ROS adapter declares
  them as ROS parameters; the in-process runner takes them from the scenario;
- ``inputs`` and ``outputs`` (:class:`Port`: topic, record type, index offset);
- ``configure(config)`` once, with a plain dict (parameters and the scenario section);
- ``initialize(t0_ns, inputs) -> {topic: record}``: the outputs belonging to t_0 (index 0)
  of every output port with offset 1, plus every latched output;
- ``do_step(k, t_ns, dt_ns, inputs) -> {topic: record}`` (or a :class:`StepResult`): advance
  from t_k to t_k+1 = t_k + dt_ns; returns the non-latched outputs of step k;
- the end of the run is signalled by returning ``StepResult(outputs, end_of_run=True)``;
  an error by raising any exception (the runtime reports its text, naming the participant
  and the step, and aborts the run).

Index offsets (docs/cosim.md, "Index offsets"): an output port with offset 0 is produced
during step k with index k; with offset 1 during step k with index k+1, and at
INITIALIZE with index 0. An input port with offset ``i`` wants, during step k, the record
with index k+i; with ``at_initialize=True`` it also wants index 0 at INITIALIZE. An input
whose offset equals its producer's output offset is a same-step dependency: the producer
must step first. Data dependencies, not timing, fix the order.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from tankcar_cosim.messages import record_class

__all__ = [
    "ConfigurationError",
    "ParameterSpec",
    "Participant",
    "Port",
    "StepResult",
]

_PARAMETER_TYPES = (bool, int, float, str, list)
#: Parameters every ROS node has (rclpy declares them); a scenario may set them for a node,
#: the participant never sees them (and the in-process runner ignores them).
ROS_ONLY_PARAMETERS = ("use_sim_time",)


class ConfigurationError(ValueError):
    """A participant parameter or configuration value is missing or wrong (names it)."""


@dataclass(frozen=True)
class Port:
    """One input or output of a participant.

    ``type_name`` is the ROS type ('tankcar_msgs/msg/TankMotion'); ``offset`` is 0 or 1
    (see the module docstring); ``latched``: published once at INITIALIZE, transient local
    (CargoProperties), never stepped; ``at_initialize`` (inputs only): also needed at
    INITIALIZE, with index 0 (a latched input is always needed at INITIALIZE); ``window``
    (inputs only): the participant takes every record of its coupling window, as a tuple in
    index order (:mod:`tankcar_cosim.multirate`; a 1-tuple when it is stepped every macro
    step), instead of one record.
    """

    topic: str
    type_name: str
    offset: int = 0
    latched: bool = False
    at_initialize: bool = False
    window: bool = False

    def __post_init__(self):
        if not self.topic.startswith("/"):
            raise ConfigurationError(f"port topic must be absolute, got '{self.topic}'")
        if self.offset not in (0, 1):
            raise ConfigurationError(
                f"port {self.topic}: offset must be 0 or 1, got {self.offset!r}"
            )
        if self.window and self.latched:
            raise ConfigurationError(f"port {self.topic}: a latched port has no window")
        record_class(self.type_name)  # refuse unknown types early

    @functools.cached_property
    def record_type(self) -> type:  # cached: checked for every output of every step
        return record_class(self.type_name)

    @property
    def needed_at_initialize(self) -> bool:
        return self.at_initialize or self.latched

    def describe(self) -> dict[str, Any]:
        """Plain description (JSON/YAML): what the READY announcement carries."""
        description = {
            "topic": self.topic,
            "type": self.type_name,
            "offset": self.offset,
            "latched": self.latched,
            "at_initialize": self.at_initialize,
        }
        if self.window:  # only then: a single-rate port's READY text is unchanged
            description["window"] = True
        return description

    @classmethod
    def from_description(cls, description: Mapping[str, Any]) -> Port:
        return cls(
            topic=description["topic"],
            type_name=description["type"],
            offset=int(description.get("offset", 0)),
            latched=bool(description.get("latched", False)),
            at_initialize=bool(description.get("at_initialize", False)),
            window=bool(description.get("window", False)),
        )


@dataclass(frozen=True)
class ParameterSpec:
    """A participant parameter: ROS parameter in a node, scenario key in-process.

    ``type`` is one of bool, int, float, str, list (a list of scalars of one type).
    ``minimum``/``maximum`` (inclusive, int and float) and ``choices`` bound the value in
    every mode; a ROS node also shows them (ParameterDescriptor ranges and
    ``additional_constraints``). A ``default`` of None means "not given": the
    participant decides what applies (its description says what).
    """

    name: str
    default: Any
    type: type
    description: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple = ()
    item_type: type | None = None  # of a list whose default is empty (its ROS array type)

    def __post_init__(self):
        if self.type not in _PARAMETER_TYPES:
            raise ConfigurationError(
                f"parameter '{self.name}': type must be one of bool, int, float, str, list"
            )

    def coerce(self, value: Any, where: str = "") -> Any:
        """Check and convert a value for this parameter (int accepted for float)."""
        where = f" ({where})" if where else ""
        if self.type is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if self.type is list and isinstance(value, tuple):
            value = list(value)
        if not isinstance(value, self.type) or (self.type is int and isinstance(value, bool)):
            raise ConfigurationError(
                f"parameter '{self.name}'{where}: expected {self.type.__name__}, "
                f"got {type(value).__name__} {value!r}"
            )
        low, high = self.minimum, self.maximum
        if self.type in (int, float) and (
            (low is not None and not value >= low) or (high is not None and not value <= high)
        ):
            bounds = f"[{'-inf' if low is None else low}, {'inf' if high is None else high}]"
            raise ConfigurationError(
                f"parameter '{self.name}'{where}: must be in {bounds}, got {value!r}"
            )
        if self.choices and value not in self.choices:
            raise ConfigurationError(
                f"parameter '{self.name}'{where}: must be one of "
                f"{', '.join(str(c) for c in self.choices)}, got {value!r}"
            )
        return value


@dataclass
class StepResult:
    """Outputs of a step, with the participant's wish to end the run after it."""

    outputs: dict[str, Any] = field(default_factory=dict)
    end_of_run: bool = False
    message: str = ""


class Participant:
    """Base class of every participant. Subclasses set the class attributes and override
    :meth:`initialize` and :meth:`do_step` (and :meth:`configure` to read parameters).

    ``name`` is the default participant name (the scenario may give another one).
    """

    name: str = "participant"
    parameters: tuple[ParameterSpec, ...] = ()
    inputs: tuple[Port, ...] = ()
    outputs: tuple[Port, ...] = ()

    def configure(self, config: Mapping[str, Any]) -> None:
        """Take the parameters (and, for nested configuration, the scenario section)."""

    def resolved_parameters(self) -> Mapping[str, Any]:
        """After :meth:`configure`: the values this participant chose itself for declared
        parameters that were not given and have no default (None), e.g. a density from a
        fluid preset; a ROS node shows them as its parameters' values. Default: none."""
        return {}

    def initialize(self, t0_ns: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """Outputs at t_0: index 0 of every offset-1 output, and every latched output."""
        raise NotImplementedError

    def do_step(
        self, k: int, t_ns: int, dt_ns: int, inputs: Mapping[str, Any]
    ) -> dict[str, Any] | StepResult:
        """Advance from t_k to t_k + dt_ns; outputs of step k (see the offsets)."""
        raise NotImplementedError


def build_config(
    cls: type[Participant],
    section: Mapping[str, Any] | None,
    explicit_parameters: Mapping[str, Any],
    where: str = "",
) -> dict[str, Any]:
    """The dict ``configure`` receives: the scenario section, then declared parameters.

    Rule (docs/cosim.md "Configuration"): start from the section (nested YAML, may be
    empty); every declared parameter given explicitly (scenario ``parameters``, ROS
    ``--params-file``/``-p``) overrides the section's key of the same name; a declared
    parameter given nowhere gets its default. Explicit parameters that are not declared
    are refused; section values of declared parameters are type-checked.
    """
    specs = {spec.name: spec for spec in cls.parameters}
    explicit_parameters = {
        k: v for k, v in explicit_parameters.items() if k not in ROS_ONLY_PARAMETERS
    }
    unknown = sorted(set(explicit_parameters) - set(specs))
    if unknown:
        raise ConfigurationError(
            f"unknown parameter(s) {', '.join(unknown)} for participant class "
            f"{cls.__name__}{' (' + where + ')' if where else ''}; "
            f"declared: {', '.join(sorted(specs)) or 'none'}"
        )
    config = dict(section or {})
    for name, spec in specs.items():
        if name in explicit_parameters:
            config[name] = spec.coerce(explicit_parameters[name], where)
        elif name in config:
            config[name] = spec.coerce(config[name], where)
        else:
            config[name] = spec.default
    return config


def as_step_result(returned: dict[str, Any] | StepResult | None) -> StepResult:
    """Normalize what ``do_step`` returned."""
    if isinstance(returned, StepResult):
        return returned
    if returned is None:
        return StepResult({})
    if isinstance(returned, Mapping):
        return StepResult(dict(returned))
    raise TypeError(
        f"do_step must return a dict of outputs or a StepResult, got {type(returned).__name__}"
    )


def expected_outputs(participant: Participant, phase_initialize: bool) -> dict[str, Port]:
    """Output ports expected in a phase: {topic: port}.

    At INITIALIZE: latched ports and offset-1 ports (index 0). In a step: non-latched ports.
    """
    expected = {}
    for port in participant.outputs:
        if phase_initialize and (port.latched or port.offset == 1):
            expected[port.topic] = port
        elif not phase_initialize and not port.latched:
            expected[port.topic] = port
    return expected


def check_outputs(
    participant_name: str,
    ports: Mapping[str, Port],
    outputs: Mapping[str, Any],
    index_of: Mapping[str, int],
) -> None:
    """Refuse outputs that miss a port, add an undeclared topic, or carry a wrong index.

    ``index_of[topic]`` is the index the record must carry (ignored for latched ports and
    records without a ``step`` field).
    """
    from tankcar_cosim.messages import InvalidRecordError, check_record

    if outputs.keys() != ports.keys():
        missing = sorted(set(ports) - set(outputs))
        extra = sorted(set(outputs) - set(ports))
        raise InvalidRecordError(
            f"participant {participant_name}: outputs do not match the declared ports "
            f"(missing: {', '.join(missing) or 'none'}; undeclared: {', '.join(extra) or 'none'})"
        )
    for topic, record in outputs.items():
        port = ports[topic]
        if not isinstance(record, port.record_type):
            raise InvalidRecordError(
                f"participant {participant_name}: output {topic} must be a "
                f"{port.record_type.__name__}, got {type(record).__name__}"
            )
        check_record(record, topic)
        if not port.latched and hasattr(record, "step") and record.step != index_of[topic]:
            raise InvalidRecordError(
                f"participant {participant_name}: output {topic} carries index {record.step}, "
                f"expected {index_of[topic]}"
            )


def load_participant_class(dotted_path: str) -> type[Participant]:
    """'package.module:Class' (or 'package.module.Class') -> the participant class."""
    import importlib

    module_name, _, class_name = dotted_path.replace(":", ".").rpartition(".")
    if not module_name:
        raise ConfigurationError(
            f"participant class '{dotted_path}' must be 'package.module:Class'"
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ConfigurationError(
            f"participant class '{dotted_path}': cannot import module '{module_name}' ({error})"
        ) from error
    cls = getattr(module, class_name, None)
    if not (isinstance(cls, type) and issubclass(cls, Participant)):
        raise ConfigurationError(
            f"participant class '{dotted_path}': '{class_name}' is not a Participant subclass "
            f"in {module_name}"
        )
    return cls


def create_participant(
    cls: type[Participant],
    name: str,
    section: Mapping[str, Any] | None = None,
    explicit_parameters: Mapping[str, Any] | None = None,
    where: str = "",
) -> Participant:
    """Instantiate, name and configure a participant (what every runtime does first)."""
    participant = cls()
    participant.name = name
    participant.configure(build_config(cls, section, explicit_parameters or {}, where))
    return participant


def scenario_participants(scenario: Any) -> list[Participant]:
    """Every participant of a loaded scenario (:func:`tankcar_cosim.scenario.load_scenario`),
    created and configured from its section and parameters, in the scenario's order: what
    ``tankcar run --in-process`` runs, and what a test or benchmark that runs a scenario in
    one process should run."""
    participants = []
    for entry in scenario.participants:
        if not entry.participant_class:
            raise ConfigurationError(
                f"{scenario.path}: participant '{entry.name}' has no 'class' (needed in-process)"
            )
        participants.append(
            create_participant(
                load_participant_class(entry.participant_class),
                entry.name,
                scenario.section(entry.config_section),
                entry.parameters,
                f"{scenario.path}, participant {entry.name}",
            )
        )
    return participants
