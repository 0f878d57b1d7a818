"""Scenario files, format 1 (docs/cosim.md, "Scenario format"). No ROS import.

A scenario is one YAML mapping::

    format: 1
    name: curve_600m            # identifier of the run (bag names, RunInfo)
    description: free text
    run:                        # all keys optional
      macro_step_ms: 2          # 1e-6 .. 1000, a whole number of ns
      coupling_step_ms:         # per participant: a whole multiple of the macro step
        cargo: 10               #   (multirate, docs/cosim.md); default: the shipped cargo
                                #   10 ms, every other participant the macro step
      end_time_s: 20            # 1e-6 .. 1e6, or omitted/null: a participant ends the run
      seed: 0                   # 0 .. 2**64-1, every random generator of the run
      start_timeout_s: 30       # 0.1 .. 3600
      step_timeout_s: 10        # 0.1 .. 3600
      recorder: true
      visual_rate_hz: 25        # >= 0: the bag's visual channel (0: none), docs/cosim.md
      log_time_epoch: sim       # sim | run_start: the bag's log times, docs/cosim.md
    participants:               # optional; default: one per domain section present
      - name: track             # identifier, unique, not 'recorder' or 'coordinator'
        package: tankcar_track
        executable: track_node
        class: tankcar_track.participant:TrackParticipant   # for --in-process / participant_node
        parameters: {}          # scalars or lists of scalars -> ROS parameters
        config_section: track   # section handed to the node (null: none; "": whole file)
        required: true
    track: {...}                # domain sections: content checked by their participants
    vehicle: {...}
    cargo: {...}

Unknown keys and bad values raise :class:`ScenarioError` naming the key and the file.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from tankcar_cosim.yaml_numbers import safe_load

FORMAT = 1
TOP_LEVEL_KEYS = ("format", "name", "description", "run", "participants")
RUN_DEFAULTS: dict[str, Any] = {
    "macro_step_ms": 2.0,
    "end_time_s": None,
    "seed": 0,
    "start_timeout_s": 30.0,
    "step_timeout_s": 10.0,
    "recorder": True,
    "visual_rate_hz": 25.0,
    "log_time_epoch": "sim",
    "coupling_step_ms": None,
}
#: The shipped cargo's default coupling step [ms], rounded down to a whole number of macro
#: steps (at least one); None: the macro step. None because a coarser cargo step is not
#: stable for every cargo model: the pendulum cargo at 97 % fill diverges at 10 ms
#: (docs/cosim.md "Multi-rate coupling", "Default"), although the multimodal cargo on the
#: crossover stays within 1 % of 1 ms up to 20 ms. A scenario opts in per run.
DEFAULT_CARGO_STEP_MS: float | None = None
#: The role (participant name or configuration section) the default applies to
CARGO_ROLE = "cargo"
#: Bounds of the run keys (inclusive; docs/cosim.md "Scenario format 1"). They refuse what
#: cannot be meant before any process starts: a macro step beyond 1 s couples nothing this
#: runtime models (the vehicle would sub-step for ever: 1e9 ms with its 0.1 ms sub-step is
#: 1e10 sub-steps in one macro step), below 1 ns it is not an integer time; times must
#: stay far inside int64 nanoseconds (9.2e9 s), and a timeout beyond an hour is a hang.
RUN_BOUNDS: dict[str, tuple[float, float]] = {
    "macro_step_ms": (1e-6, 1000.0),
    "end_time_s": (1e-6, 1e6),
    "start_timeout_s": (0.1, 3600.0),
    "step_timeout_s": (0.1, 3600.0),
}
#: RunInfo.seed is uint64; every random generator of the run takes it.
SEED_MAX = 2**64 - 1
PARTICIPANT_KEYS = (
    "name",
    "package",
    "executable",
    "class",
    "parameters",
    "config_section",
    "required",
)
RESERVED_NAMES = ("recorder", "coordinator")

#: Default participant of each domain section (SPEC 4.1); the domain packages provide
#: the executable (a lockstep node) and the participant class (for --in-process).
DEFAULT_PARTICIPANTS: dict[str, dict[str, str]] = {
    "track": {
        "package": "tankcar_track",
        "executable": "track_node",
        "class": "tankcar_track.participant:TrackParticipant",
    },
    "vehicle": {
        "package": "tankcar_vehicle",
        "executable": "vehicle_node",
        "class": "tankcar_vehicle.participant:VehicleParticipant",
    },
    "cargo": {
        "package": "tankcar_slosh",
        "executable": "slosh_node",
        "class": "tankcar_slosh.participant:SloshParticipant",
    },
}
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


class ScenarioError(ValueError):
    """A scenario file is not valid: the message names the file and the key."""


@dataclass
class ParticipantEntry:
    name: str
    package: str
    executable: str
    participant_class: str | None
    parameters: dict[str, Any]
    config_section: str | None
    required: bool = True


@dataclass
class Scenario:
    path: Path
    document: dict[str, Any]  # with overrides and run defaults applied
    name: str
    run: dict[str, Any]
    participants: list[ParticipantEntry] = field(default_factory=list)

    @property
    def macro_step_ns(self) -> int:
        return round(self.run["macro_step_ms"] * 1_000_000)

    @property
    def coupling_steps(self) -> dict[str, int]:
        """{participant name: N macro steps} of the participants coupled coarser (N > 1)."""
        steps = {}
        for name, step_ms in (self.run["coupling_step_ms"] or {}).items():
            every = round(round(step_ms * 1_000_000) / self.macro_step_ns)
            if every > 1:
                steps[name] = every
        return steps

    def coupling_text(self) -> str:
        """'macro step 2 ms, cargo every 10 ms' (the banner and END lines)."""
        text = f"macro step {self.run['macro_step_ms']:g} ms"
        for name, step_ms in (self.run["coupling_step_ms"] or {}).items():
            if round(step_ms * 1_000_000) != self.macro_step_ns:
                text += f", {name} every {step_ms:g} ms"
        return text

    @property
    def end_time_ns(self) -> int | None:
        end = self.run["end_time_s"]
        return None if end is None else round(end * 1e9)

    def resolved_yaml(self) -> str:
        header = f"# resolved from {self.path} (overrides and defaults applied)\n"
        return header + yaml.safe_dump(self.document, sort_keys=False)

    def section(self, name: str | None) -> dict[str, Any]:
        """The configuration a participant gets: a section, the whole scenario ("") or {}."""
        if name is None:
            return {}
        if name == "":
            return copy.deepcopy(self.document)
        return dict(self.document.get(name) or {})


def _fail(path: Path, key: str, problem: str) -> ScenarioError:
    return ScenarioError(f"{path}: key '{key}': {problem}")


def parse_override(text: str) -> tuple[list[str], Any]:
    """'cargo.fill_ratio=0.6' -> (['cargo', 'fill_ratio'], 0.6); the value is YAML."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set '{text}': expected KEY=VALUE (e.g. cargo.fill_ratio=0.6)")
    try:
        parsed = safe_load(value) if value.strip() else ""
    except yaml.YAMLError as error:
        raise ScenarioError(f"--set '{text}': value is not valid YAML ({error})") from None
    return key.strip().split("."), parsed


def apply_override(document: dict[str, Any], path: list[str], value: Any, where: str) -> None:
    """Set ``document[path...] = value``; list items by index (participants.0.name)."""
    node: Any = document
    for depth, key in enumerate(path[:-1]):
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                raise ScenarioError(f"--set {where}: '{key}' is not an index of a list here")
            node = node[int(key)]
        else:
            if key not in node or node[key] is None:
                node[key] = {}
            node = node[key]
            if not isinstance(node, dict | list):
                raise ScenarioError(
                    f"--set {where}: '{'.'.join(path[: depth + 1])}' is not a mapping"
                )
    last = path[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ScenarioError(f"--set {where}: '{last}' is not an index of a list here")
        node[int(last)] = value
    else:
        node[last] = value


def _number(path: Path, key: str, value: Any, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(path, key, f"must be a number, got {value!r}")
    if not math.isfinite(value) or (positive and value <= 0):
        raise _fail(path, key, f"must be a finite number > 0, got {value!r}")
    return float(value)


def _validate_run(path: Path, run: Any) -> dict[str, Any]:
    if run is None:
        run = {}
    if not isinstance(run, dict):
        raise _fail(path, "run", "must be a mapping")
    unknown = sorted(set(run) - set(RUN_DEFAULTS))
    if unknown:
        raise _fail(path, f"run.{unknown[0]}", f"unknown key (known: {', '.join(RUN_DEFAULTS)})")
    resolved = dict(RUN_DEFAULTS)
    resolved.update(run)
    for key in ("macro_step_ms", "start_timeout_s", "step_timeout_s", "end_time_s"):
        if key == "end_time_s" and resolved[key] is None:
            continue
        resolved[key] = _number(path, f"run.{key}", resolved[key])
        low, high = RUN_BOUNDS[key]
        if not low <= resolved[key] <= high:
            raise _fail(path, f"run.{key}", f"must be in [{low:g}, {high:g}], got {run.get(key)!r}")
    seed = resolved["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise _fail(path, "run.seed", f"must be an integer in [0, 2**64 - 1], got {seed!r}")
    if not isinstance(resolved["recorder"], bool):
        raise _fail(path, "run.recorder", f"must be true or false, got {resolved['recorder']!r}")
    resolved["visual_rate_hz"] = _number(
        path, "run.visual_rate_hz", resolved["visual_rate_hz"], positive=False
    )
    if resolved["visual_rate_hz"] < 0:
        raise _fail(path, "run.visual_rate_hz", "must be >= 0 (0: no visual channel)")
    if resolved["log_time_epoch"] not in ("sim", "run_start"):
        raise _fail(
            path,
            "run.log_time_epoch",
            f"must be sim or run_start, got {resolved['log_time_epoch']!r}",
        )
    step_ns = resolved["macro_step_ms"] * 1_000_000
    if abs(step_ns - round(step_ns)) > 1e-6:
        raise _fail(path, "run.macro_step_ms", "must be a whole number of nanoseconds")
    return resolved


def _scalar_or_list(value: Any) -> bool:
    scalar = (bool, int, float, str)
    if isinstance(value, scalar):
        return True
    return isinstance(value, list) and all(isinstance(v, scalar) for v in value)


def _validate_participant(path: Path, index: int, entry: Any) -> ParticipantEntry:
    where = f"participants[{index}]"
    if not isinstance(entry, dict):
        raise _fail(path, where, "must be a mapping")
    unknown = sorted(set(entry) - set(PARTICIPANT_KEYS))
    if unknown:
        raise _fail(
            path, f"{where}.{unknown[0]}", f"unknown key (known: {', '.join(PARTICIPANT_KEYS)})"
        )
    name = entry.get("name")
    if not isinstance(name, str) or not _IDENTIFIER.fullmatch(name):
        raise _fail(path, f"{where}.name", f"must be an identifier, got {name!r}")
    if name in RESERVED_NAMES:
        raise _fail(path, f"{where}.name", f"'{name}' is reserved for the runtime")
    default = DEFAULT_PARTICIPANTS.get(name, {})
    package = entry.get("package", default.get("package"))
    executable = entry.get("executable", default.get("executable"))
    for key, value in (("package", package), ("executable", executable)):
        if not isinstance(value, str) or not value:
            raise _fail(path, f"{where}.{key}", f"must be a non-empty string, got {value!r}")
    participant_class = entry.get("class", default.get("class"))
    if participant_class is not None and not isinstance(participant_class, str):
        raise _fail(path, f"{where}.class", "must be 'package.module:Class'")
    parameters = entry.get("parameters") or {}
    if not isinstance(parameters, dict):
        raise _fail(path, f"{where}.parameters", "must be a mapping")
    for key, value in parameters.items():
        if not _scalar_or_list(value):
            raise _fail(
                path,
                f"{where}.parameters.{key}",
                "must be a scalar or a list of scalars (nested data goes into a section)",
            )
    config_section = entry.get("config_section", name)
    if config_section is not None and not isinstance(config_section, str):
        raise _fail(path, f"{where}.config_section", "must be a section name or null")
    required = entry.get("required", True)
    if not isinstance(required, bool):
        raise _fail(path, f"{where}.required", f"must be true or false, got {required!r}")
    return ParticipantEntry(
        name, package, executable, participant_class, dict(parameters), config_section, required
    )


def _shipped_cargo(entry: ParticipantEntry) -> bool:
    shipped = DEFAULT_PARTICIPANTS[CARGO_ROLE]
    return (
        CARGO_ROLE in (entry.name, entry.config_section)
        and entry.package == shipped["package"]
        and entry.executable == shipped["executable"]
        and entry.participant_class == shipped["class"]
    )


def _validate_coupling_steps(
    path: Path, run: dict[str, Any], given: Any, participants: list[ParticipantEntry]
) -> dict[str, float]:
    """run.coupling_step_ms: {participant: ms}, each a whole multiple (>= 1) of the macro
    step; the shipped cargo defaults to DEFAULT_CARGO_STEP_MS (rounded down to a multiple) when
    that is set, every participant else to the macro step."""
    key = "run.coupling_step_ms"
    if given is None:
        given = {}
    if not isinstance(given, dict):
        raise _fail(path, key, f"must be a mapping participant: step [ms], got {given!r}")
    names = [p.name for p in participants]
    macro_ns = round(run["macro_step_ms"] * 1_000_000)
    steps: dict[str, float] = {}
    for entry in participants:
        if DEFAULT_CARGO_STEP_MS is not None and _shipped_cargo(entry) and entry.name not in given:
            every = max(1, math.floor(DEFAULT_CARGO_STEP_MS * 1_000_000 / macro_ns + 1e-9))
            steps[entry.name] = every * macro_ns / 1_000_000
    for name, value in given.items():
        where = f"{key}.{name}"
        if name not in names:
            raise _fail(path, where, f"no participant '{name}' (participants: {', '.join(names)})")
        step_ms = _number(path, where, value)
        low, high = RUN_BOUNDS["macro_step_ms"]
        if not low <= step_ms <= high:
            raise _fail(path, where, f"must be in [{low:g}, {high:g}] ms, got {value!r}")
        every = step_ms * 1_000_000 / macro_ns
        if abs(every - round(every)) > 1e-6 or round(every) < 1:
            raise _fail(
                path,
                where,
                f"must be a whole multiple of run.macro_step_ms ({run['macro_step_ms']:g} ms), "
                f"got {value!r}",
            )
        steps[name] = float(step_ms)
    required = [p.name for p in participants if p.required]
    if required and all(
        round(steps.get(n, run["macro_step_ms"]) * 1e6) > macro_ns for n in required
    ):
        raise _fail(
            path,
            key,
            "at least one required participant must be coupled at the macro step (the macro "
            "step is the finest coupling step)",
        )
    return steps


def validate(document: Any, path: Path) -> Scenario:
    if not isinstance(document, dict):
        raise ScenarioError(f"{path}: a scenario must be a YAML mapping")
    if document.get("format") != FORMAT:
        raise _fail(path, "format", f"must be {FORMAT}, got {document.get('format')!r}")
    name = document.get("name")
    if not isinstance(name, str) or not _IDENTIFIER.fullmatch(name):
        raise _fail(path, "name", f"must be an identifier (letters, digits, _), got {name!r}")
    if not isinstance(document.get("description", ""), str):
        raise _fail(path, "description", "must be text")
    run = _validate_run(path, document.get("run"))
    sections = [k for k in document if k not in TOP_LEVEL_KEYS]
    if "participants" in document:
        entries = document["participants"]
        if not isinstance(entries, list) or not entries:
            raise _fail(path, "participants", "must be a non-empty list")
        participants = [_validate_participant(path, i, e) for i, e in enumerate(entries)]
        referenced = {p.config_section for p in participants}
        whole_file_reader = "" in referenced  # someone reads the whole scenario
        for section in sections:
            if section not in referenced and not whole_file_reader:
                raise _fail(
                    path,
                    section,
                    "unknown key (not a section any participant's config_section names)",
                )
        for i, participant in enumerate(participants):
            section = participant.config_section
            if section == "":
                continue  # the whole scenario file
            if section is not None and section != participant.name and section not in document:
                raise _fail(
                    path, f"participants[{i}].config_section", f"no top-level section '{section}'"
                )
            if section is not None and section not in document:
                participant.config_section = None  # default (its name) but no such section
    else:
        for section in sections:
            if section not in DEFAULT_PARTICIPANTS:
                known = ", ".join([*TOP_LEVEL_KEYS, *DEFAULT_PARTICIPANTS])
                raise _fail(path, section, f"unknown key (known: {known})")
        participants = [_validate_participant(path, 0, {"name": s}) for s in sections]
        if not participants:
            raise _fail(path, "participants", "no participants and no domain sections")
    names = [p.name for p in participants]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise _fail(path, "participants", f"duplicate names: {', '.join(duplicates)}")
    for section in sections:
        if document[section] is not None and not isinstance(document[section], dict):
            raise _fail(path, section, "a domain section must be a mapping")
    if not any(p.required for p in participants):
        raise _fail(path, "participants", "at least one participant must be required")
    run["coupling_step_ms"] = _validate_coupling_steps(
        path, run, run["coupling_step_ms"], participants
    )
    resolved = copy.deepcopy(document)
    resolved["run"] = run
    return Scenario(path=path, document=resolved, name=name, run=run, participants=participants)


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
    """Read, override (``--set`` strings) and validate a scenario file."""
    path = Path(path)
    try:
        document = safe_load(path.read_text())
    except OSError as error:
        raise ScenarioError(f"{path}: cannot read ({error.strerror})") from None
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML ({error})") from None
    if isinstance(document, dict):
        for text in overrides:
            key_path, value = parse_override(text)
            apply_override(document, key_path, value, f"'{text}'")
    return validate(document, path)
