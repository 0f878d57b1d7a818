"""The liquid cargo as a lockstep participant (:class:`tankcar_cosim.participant.Participant`).

Pure Python (no ROS): the generic ROS adapter (``tankcar_cosim.ros.lockstep_node``) or the
in-process runner wraps :class:`SloshParticipant` (dotted path
``tankcar_slosh.participant:SloshParticipant``, the scenario default for ``cargo``); the ROS
executable ``slosh_node`` (``tankcar_slosh.slosh_node``) runs it through the adapter.

Ports (SPEC 4.2, 4.3):
- input ``/tankcar/tank_motion`` (TankMotion), offset 1, a window input
  (:mod:`tankcar_cosim.multirate`): during step k the cargo needs TankMotion(k+1), which the
  vehicle produces in the same step (the vehicle steps first); TankMotion(k) is the one kept
  from the previous step. Coupled every N macro steps (``run.coupling_step_ms``), it gets
  the N motions TankMotion(k+2-N) .. TankMotion(k+1) of its window and advances over each
  macro step in turn: the first-order-hold discretization is exact for input linear between
  the samples (:mod:`tankcar_slosh.discretization`), so the liquid's state at the end of a
  window is the one of the single-rate run, bit for bit, given the same motions; only the
  wrench the vehicle applies inside the window differs (an extrapolation, docs/cosim.md);
- output ``/tankcar/slosh_wrench`` (SloshWrench), offset 1: SloshWrench(0) at INITIALIZE,
  SloshWrench(k+1) during step k;
- output ``/tankcar/cargo_properties`` (CargoProperties), latched, at INITIALIZE.

INITIALIZE needs no TankMotion: the vehicle needs CargoProperties (the rigid part) to find its
static equilibrium, so the cargo initializes first, at rest; SloshWrench(0) is then the
static wrench (zero beyond the rigid part in any steady state with the exact treatment, except
the frozen lever of a static pitch, not known yet). At step 0 the liquid is put in static
equilibrium for TankMotion(1) (the vehicle starts from equilibrium, so TankMotion(0) equals it
to O(dt^2)) and advanced from there: no spurious start transient from a cant or a curve.

The records in and out are those of :mod:`tankcar_cosim.messages` (the cargo core uses them
directly, :mod:`tankcar_slosh.interface`), so nothing is converted here.

Parameters: the cargo keys of config/cargo.yaml. Those without a universal default
(fill_ratio, density, total_mass, kinematic_viscosity, section_count, basis_degree, fluid)
are declared with default None, meaning "not given": then the shipped default or the fluid
preset applies. A given value is always used, so ``-p fill_ratio:=0.0`` is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from tankcar_cosim.participant import ConfigurationError, ParameterSpec, Participant, Port
from tankcar_cosim.topics import CARGO_PROPERTIES_TOPIC, SLOSH_WRENCH_TOPIC, TANK_MOTION_TOPIC

from .errors import CargoParameterError
from .interface import TankMotion
from .models import create_cargo
from .parameters import (
    COUPLING_PREDICTORS,
    MODEL_NAMES,
    ROLL_INERTIA_TREATMENTS,
    fluid_names,
    shipped_config,
)

TANK_MOTION_TYPE = "tankcar_msgs/msg/TankMotion"
SLOSH_WRENCH_TYPE = "tankcar_msgs/msg/SloshWrench"
CARGO_PROPERTIES_TYPE = "tankcar_msgs/msg/CargoProperties"


def _parameter_specs() -> tuple[ParameterSpec, ...]:
    """The cargo's parameters. Ranges are what the ROS parameter descriptors show; the
    model's own checks (create_cargo) refuse the open ends (a fill of 0 or 1, a mass of 0)."""
    defaults = shipped_config()["defaults"]
    return (
        ParameterSpec("model", defaults["model"], str, "cargo model", choices=MODEL_NAMES),
        ParameterSpec(
            "fill_ratio",
            None,
            float,
            "H / 2R, in (0, 1); not given: default or fluid preset",
            minimum=0.0,
            maximum=1.0,
        ),
        ParameterSpec("density", None, float, "[kg/m^3]; not given: from total_mass", minimum=0.0),
        ParameterSpec(
            "total_mass", None, float, "[kg]; not given: 58 550 kg (SPEC 2.1)", minimum=0.0
        ),
        ParameterSpec(
            "kinematic_viscosity",
            None,
            float,
            "[m^2/s]; not given: default/preset",
            minimum=0.0,
        ),
        ParameterSpec("radius", float(defaults["radius"]), float, "tank radius R [m]", minimum=0.0),
        ParameterSpec("length", float(defaults["length"]), float, "tank length L [m]", minimum=0.0),
        ParameterSpec(
            "mode_count", int(defaults["mode_count"]), int, "antisymmetric modes", minimum=1
        ),
        ParameterSpec("section_count", None, int, "yaw sections; not given: 12 or 1", minimum=1),
        ParameterSpec(
            "roll_inertia_treatment",
            defaults["roll_inertia_treatment"],
            str,
            "roll inertia of the liquid (SPEC 3.3)",
            choices=ROLL_INERTIA_TREATMENTS,
        ),
        ParameterSpec(
            "coupling_predictor",
            defaults["coupling_predictor"],
            str,
            "explicit-coupling predictor of the wrench",
            choices=COUPLING_PREDICTORS,
        ),
        ParameterSpec(
            "basis_degree", None, int, "Ritz basis degree; not given: by fill", minimum=1
        ),
        ParameterSpec(
            "fluid",
            None,
            str,
            "Table 3.1 preset (fill, density, viscosity); not given: none",
            choices=fluid_names(),
        ),
    )


def cargo_values(config: Mapping[str, Any]) -> dict[str, Any]:
    """create_cargo() values from a participant configuration ("not given" dropped).

    A parameter nobody gave is None (its declared default): then the shipped default or the
    fluid preset applies. Any given value, 0 included, goes to create_cargo, which refuses
    what is out of range (a fill ratio of 0 is an error, not "default").
    """
    values = {}
    for spec in _parameter_specs():
        value = config.get(spec.name, spec.default)
        if value is None:
            continue
        values[spec.name] = value
    return values


class SloshParticipant(Participant):
    """A library cargo model (create_cargo) stepped in lockstep."""

    name = "cargo"
    parameters = _parameter_specs()
    inputs = (Port(TANK_MOTION_TOPIC, TANK_MOTION_TYPE, offset=1, window=True),)
    outputs = (
        Port(SLOSH_WRENCH_TOPIC, SLOSH_WRENCH_TYPE, offset=1),
        Port(CARGO_PROPERTIES_TOPIC, CARGO_PROPERTIES_TYPE, latched=True),
    )

    def __init__(self):
        self.cargo = None
        self._previous: TankMotion | None = None

    def configure(self, config: Mapping[str, Any]) -> None:
        known = {spec.name for spec in self.parameters}
        unknown = sorted(set(config) - known)
        if unknown:
            raise ConfigurationError(
                f"participant {self.name}: unknown cargo key(s) {', '.join(unknown)}; "
                f"known: {', '.join(sorted(known))}"
            )
        try:
            self.cargo = create_cargo(cargo_values(config))
        except CargoParameterError as error:
            raise ConfigurationError(f"participant {self.name}: {error}") from error

    def resolved_parameters(self) -> dict[str, Any]:
        """The values the cargo model chose for parameters not given (fill ratio, density,
        viscosity, section count from the defaults or the fluid preset; total mass)."""
        if self.cargo is None:
            return {}
        resolved = {
            name: getattr(self.cargo.parameters, name)
            for name in ("fill_ratio", "density", "kinematic_viscosity", "section_count")
        }
        resolved["total_mass"] = float(self.cargo.total_mass)
        return {name: value for name, value in resolved.items() if value is not None}

    def initialize(self, t0_ns: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        if self.cargo is None:
            raise ConfigurationError(f"participant {self.name}: configure() was not called")
        wrench = self.cargo.initialize(TankMotion(step=0, t_ns=t0_ns))
        self._previous = None
        self._t0_ns = t0_ns
        return {
            SLOSH_WRENCH_TOPIC: wrench,
            CARGO_PROPERTIES_TOPIC: self.cargo.properties,
        }

    def do_step(self, k: int, t_ns: int, dt_ns: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """Advance over the window [t_ns, t_ns + dt_ns] macro step by macro step with its
        motions (one record, as a caller outside the runtime may pass, is a window of one)."""
        motions = inputs[TANK_MOTION_TOPIC]
        if isinstance(motions, TankMotion):
            motions = (motions,)
        if self._previous is None:
            # equilibrium with the first motion, put at the window's start (index and time),
            # as at a single rate
            start = k + 1 - len(motions)
            self._previous = replace(motions[0], step=start, t_ns=t_ns)
            self.cargo.initialize(self._previous)
        if dt_ns % len(motions):
            raise ValueError(
                f"participant {self.name}: window of {dt_ns} ns is not a whole number of "
                f"{len(motions)} macro steps"
            )
        step_s = dt_ns // len(motions) * 1e-9
        for motion in motions:
            wrench = self.cargo.step(step_s, self._previous, motion)
            self._previous = motion
        return {SLOSH_WRENCH_TOPIC: wrench}
