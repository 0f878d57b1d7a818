"""The vehicle as a lockstep participant (:class:`tankcar_cosim.participant.Participant`).

No ROS here: ``vehicle_node`` (the generic ROS adapter) and the in-process runner wrap
:class:`VehicleParticipant` (dotted path ``tankcar_vehicle.participant:VehicleParticipant``).

Ports (SPEC 4.2, 4.3, docs/cosim.md "Index offsets"):
- inputs ``/tankcar/track_input`` (TrackInput, offset 0: TrackInput(k) during step k, the track
  steps first), ``/tankcar/slosh_wrench`` (SloshWrench, offset 0: SloshWrench(k), produced by
  the cargo during step k-1 or at INITIALIZE; with the cargo coupled every N macro steps the
  runtime hands over the newest one, SloshWrench(j), j = (k // N) N, and the vehicle
  extrapolates it linearly over the window, :func:`extrapolated_wrench`),
  ``/tankcar/cargo_properties`` (CargoProperties,
  latched: read at INITIALIZE for the rigid part). With ``cargo_coupling: false`` the two cargo
  inputs are dropped (the vehicle file's own cargo then stays rigid, e.g. for the bench).
- outputs ``/tankcar/tank_motion``, ``/tankcar/wheel_rail``, ``/tankcar/vehicle_state``
  (offset 1: index 0 at INITIALIZE from the static equilibrium, k+1 during step k).

Configuration: the scenario's ``vehicle:`` section (keys of
:data:`tankcar_vehicle.on_track.CONFIG_KEYS`: ``overrides`` and ``wheelrail`` are nested
mappings) plus the declared parameters below. Sentinels mean "not given": ``rail_inclination``
"" (the tank-car default 0; "1/40" for the empty-wagon study), ``friction`` 0 (0.25).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from tankcar_cosim.messages import TankMotion, VehicleState, WheelRailContacts
from tankcar_cosim.participant import ConfigurationError, ParameterSpec, Participant, Port
from tankcar_cosim.topics import (
    CARGO_PROPERTIES_TOPIC,
    SLOSH_WRENCH_TOPIC,
    TANK_MOTION_TOPIC,
    TRACK_INPUT_TOPIC,
    VEHICLE_STATE_TOPIC,
    WHEEL_RAIL_TOPIC,
)

from .integrator import INTEGRATORS
from .on_track import DEFAULT_INTEGRATOR, DEFAULT_SUBSTEPS, TankCarOnTrack
from .params import VehicleParameterError
from .vehicle import DEFAULT_FAST_SUBSTEP_S

_DEFAULT_SUBSTEPS_TEXT = ", ".join(f"{k} {v:g}" for k, v in DEFAULT_SUBSTEPS.items())
TRACK_PORT = Port(TRACK_INPUT_TOPIC, "tankcar_msgs/msg/TrackInput", offset=0)
CARGO_PORTS = (
    Port(SLOSH_WRENCH_TOPIC, "tankcar_msgs/msg/SloshWrench", offset=0),
    Port(CARGO_PROPERTIES_TOPIC, "tankcar_msgs/msg/CargoProperties", latched=True),
)


def tank_wrench(record) -> tuple[np.ndarray, np.ndarray]:
    """SloshWrench record -> (force, moment) at O in tank axes."""
    force = np.array([record.force_x, record.force_y, record.force_z], float)
    moment = np.array([record.moment_x, record.moment_y, record.moment_z], float)
    return force, moment


def extrapolated_wrench(
    held: tuple[np.ndarray, np.ndarray],
    held_index: int,
    previous: tuple[np.ndarray, np.ndarray] | None,
    previous_index: int | None,
    k: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The cargo wrench the vehicle applies over [t_k, t_k+1] when the cargo is coupled
    coarser than the macro step (docs/cosim.md, "Multi-rate coupling").

    ``held`` is SloshWrench(j) (j = ``held_index`` <= k), ``previous`` the one before it
    (index j - N). Linear extrapolation through the two, W(k) = W_j + (k - j)/N (W_j - W_j-N),
    N = j - (j - N); at k = j (every macro step at a single rate), or without a previous
    wrench (the first window), W_j itself (hold). Chosen over the hold by the SPEC 4.4 test
    of the crossover (tankcar_vehicle/test/test_vehicle_cargo_multirate.py): the hold delays
    the wrench's acceleration feedthrough by up to N macro steps and raised the peak slosh
    force by 2.3 % at 10 ms, the extrapolation keeps every peak within 1 % of 1 ms.
    """
    if k == held_index or previous is None or previous_index is None:
        return held
    fraction = (k - held_index) / (held_index - previous_index)
    return (
        held[0] + fraction * (held[0] - previous[0]),
        held[1] + fraction * (held[1] - previous[1]),
    )


def output_records(car: TankCarOnTrack, step: int, t_ns: int) -> dict[str, Any]:
    """The three output records of the car's current state, index ``step``."""
    return {
        TANK_MOTION_TOPIC: TankMotion(step=step, t_ns=t_ns, **car.tank_motion()),
        WHEEL_RAIL_TOPIC: WheelRailContacts(step=step, t_ns=t_ns, **car.wheel_rail()),
        VEHICLE_STATE_TOPIC: VehicleState(step=step, t_ns=t_ns, **car.vehicle_state()),
    }


class VehicleParticipant(Participant):
    """The tank car on the track (TankCarOnTrack) stepped in lockstep."""

    name = "vehicle"
    parameters = (
        ParameterSpec("vehicle", "tankcar_loaded", str, "vehicle file: shipped name or path"),
        ParameterSpec("variant", "", str, "shipped variant file whose keys go on top"),
        ParameterSpec(
            "integrator",
            DEFAULT_INTEGRATOR,
            str,
            "symplectic_euler (reference) or multirate (bolsters and wedges sub-cycled)",
            choices=INTEGRATORS,
        ),
        ParameterSpec(
            "substep_s",
            None,
            float,
            "integrator sub-step [s] (multirate: of car body, side frames, wheelsets); "
            f"not given: the integrator's default ({_DEFAULT_SUBSTEPS_TEXT})",
            minimum=1e-9,
        ),
        ParameterSpec(
            "fast_substep_s",
            DEFAULT_FAST_SUBSTEP_S,
            float,
            "multirate: longest sub-cycle of the bolsters and wedges [s]",
            minimum=1e-9,
        ),
        ParameterSpec("rail_inclination", "", str, "'1/40', '0'; '': 0 (tank-car studies)"),
        ParameterSpec(
            "friction",
            0.0,
            float,
            "wheel-rail friction, tread and flange; 0: 0.25",
            minimum=0.0,
            maximum=1.0,
        ),
        ParameterSpec("cargo_coupling", True, bool, "take CargoProperties and SloshWrench"),
    )
    inputs = (TRACK_PORT,) + CARGO_PORTS
    outputs = (
        Port(TANK_MOTION_TOPIC, "tankcar_msgs/msg/TankMotion", offset=1),
        Port(WHEEL_RAIL_TOPIC, "tankcar_msgs/msg/WheelRailContacts", offset=1),
        Port(VEHICLE_STATE_TOPIC, "tankcar_msgs/msg/VehicleState", offset=1),
    )

    def __init__(self):
        self.car: TankCarOnTrack | None = None
        self.cargo_coupling = True
        # the two newest distinct cargo wrenches [(index, (force, moment))]: extrapolation
        self._wrenches: list[tuple[int, tuple[np.ndarray, np.ndarray]]] = []

    def configure(self, config: Mapping[str, Any]) -> None:
        section = dict(config)
        self.cargo_coupling = bool(section.pop("cargo_coupling", True))
        if not self.cargo_coupling:
            self.inputs = (TRACK_PORT,)
        inclination = section.pop("rail_inclination", "")
        if inclination not in ("", None):
            section["rail_inclination"] = inclination
        if section.get("substep_s") is None:
            section.pop("substep_s", None)  # not given: the integrator's default
        friction = section.pop("friction", 0.0)
        if friction:
            section["friction"] = friction
        try:
            self.car = TankCarOnTrack.from_dict(section)
        except (VehicleParameterError, ValueError) as error:
            raise ConfigurationError(f"participant {self.name}: {error}") from error

    def resolved_parameters(self) -> dict[str, Any]:
        """The sub-step the integrator chose when ``substep_s`` was not given."""
        if self.car is None:
            return {}
        return {"substep_s": float(self.car.vehicle.substep)}

    def _configured(self) -> TankCarOnTrack:
        if self.car is None:
            raise ConfigurationError(f"participant {self.name}: configure() was not called")
        return self.car

    def initialize(self, t0_ns: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        car = self._configured()
        if self.cargo_coupling:
            properties = inputs[CARGO_PROPERTIES_TOPIC]
            car.set_cargo_rigid_part(
                properties.rigid_mass, properties.rigid_center_of_mass, properties.rigid_inertia
            )
        car.initialize()
        self._wrenches = []
        return output_records(car, 0, t0_ns)

    def _cargo_wrench(self, k: int, record) -> tuple[np.ndarray, np.ndarray]:
        """SloshWrench(k), or, with a coarser cargo, the extrapolation of the newest one."""
        index = int(record.step)
        if not self._wrenches or self._wrenches[-1][0] != index:
            self._wrenches = [*self._wrenches[-1:], (index, tank_wrench(record))]
        previous_index, previous = self._wrenches[0] if len(self._wrenches) == 2 else (None, None)
        # at a single rate index == k: the wrench itself, bit for bit
        return extrapolated_wrench(self._wrenches[-1][1], index, previous, previous_index, k)

    def do_step(self, k: int, t_ns: int, dt_ns: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        car = self._configured()
        wrench = self._cargo_wrench(k, inputs[SLOSH_WRENCH_TOPIC]) if self.cargo_coupling else None
        car.do_step(dt_ns * 1e-9, inputs[TRACK_INPUT_TOPIC], wrench)
        return output_records(car, k + 1, (k + 1) * dt_ns)
