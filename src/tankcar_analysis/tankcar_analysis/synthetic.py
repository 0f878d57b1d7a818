"""Synthetic runs and bags with known answers, for tests and benchmarks.

`uniform_run` makes a run at constant speed with every wheel at its static load and no lateral
force; a test then shapes the arrays it needs (a Y/Q pulse, an unloading ramp) and
`write_run_bag` writes them as a rosbag2-style MCAP bag with the message types of the contract
(schema text from the installed tankcar_msgs via tankcar_cosim.bag.schema), exactly as the
recorder would, so that the whole path bag -> measures -> summary is exercised.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from mcap_ros2.writer import Writer

from tankcar_cosim.topics import STEP_TOPIC

from .liquid_force import SLOSH_WRENCH_FIELDS, TANK_MOTION_FIELDS
from .run_data import (
    CARGO_PROPERTIES_TOPIC,
    RUN_INFO_TOPIC,
    SLOSH_WRENCH_TOPIC,
    TANK_MOTION_TOPIC,
    TRACK_INPUT_TOPIC,
    VEHICLE_STATE_TOPIC,
    WHEEL_RAIL_TOPIC,
    RunData,
)

#: Static wheel load of the loaded car, SPEC 2.2 (about 98.6 kN).
LOADED_STATIC_WHEEL_LOAD_N = 98.6e3
DEFAULT_STEP_NS = 2_000_000  # SPEC 4.3 default macro step


def uniform_run(
    sample_count: int,
    speed: float = 17.0,
    step_ns: int = DEFAULT_STEP_NS,
    static_vertical_force: float = LOADED_STATIC_WHEEL_LOAD_N,
) -> RunData:
    """A run at constant speed, wheels at their static load, no lateral force, no roll."""
    t_ns = np.arange(sample_count, dtype=np.int64) * step_ns
    wheels = np.full((sample_count, 8), static_vertical_force)
    return RunData(
        t_ns=t_ns,
        lateral_force=np.zeros((sample_count, 8)),
        vertical_force=wheels.copy(),
        static_vertical_force=wheels.copy(),
        contact_angle=np.full((sample_count, 8), 0.05),
        flange_contact=np.zeros((sample_count, 8), dtype=bool),
        wheelset_lateral_displacement=np.zeros((sample_count, 4)),
        angle_of_attack=np.zeros((sample_count, 4)),
        distance=speed * t_ns * 1e-9,
        speed=np.full(sample_count, float(speed)),
        car_body_roll=np.zeros(sample_count),
        car_body_lateral_displacement=np.zeros(sample_count),
        slosh_lateral_force=np.zeros(sample_count),
        macro_step_ns=step_ns,
    )


def message_definition(type_name: str) -> str:
    """The ros2msg schema text of a contract type, as rosbag2 writes it.

    From the installed tankcar_msgs (tankcar_cosim.bag.schema). Without a sourced workspace
    (AMENT_PREFIX_PATH unset, a bare checkout) it falls back to the ``.msg`` file of the source
    tree, which is the same text: the step messages of the contract have no nested types.
    """
    from tankcar_cosim.bag import schema

    try:
        return schema.message_definition(type_name)
    except (schema.UnknownMessageTypeError, OSError):
        name = type_name.rsplit("/", 1)[-1]
        source = Path(__file__).resolve().parents[2] / "tankcar_msgs" / "msg" / f"{name}.msg"
        if not source.is_file():
            raise
        return source.read_text()


def _schema(writer: Writer, type_name: str):
    return writer.register_msgdef(type_name, message_definition(type_name))


def _floats(row) -> list[float]:
    return [float(v) for v in row]


def write_run_bag(
    path: str | Path,
    run: RunData,
    layout: str = "folder",
    with_vehicle_state: bool = True,
    with_track_input: bool = False,
    with_slosh: bool = True,
    run_id: str = "synthetic",
    skip_last_steps: dict[str, int] | None = None,
    chunk_size: int = 1024 * 1024,
    end_command: str | None = None,
    vehicle_state_at_initialize: dict | None = None,
    every_steps: dict[str, int] | None = None,
) -> Path:
    """Write ``run`` as a bag: layout "folder" (rosbag2: NAME/NAME_0.mcap + metadata.yaml) or
    "file" (a single NAME.mcap). Returns the path to hand to `load_run`.

    skip_last_steps: topic -> number of final steps not written on that topic (as the track
    node, which publishes no input for the last step). chunk_size: MCAP chunk size [bytes]
    (small chunks make a short bag that can be cut between chunks, as a killed recorder does).
    end_command: None writes no /tankcar/step (as a bag of another tool); else StepCommands
    as the coordinator sends them, INITIALIZE and STEP k before each step's data, then
    "END", "ABORT:<reason>" (ABORT at the step after the last, with that reason) or "none"
    (no end: a run whose recorder or coordinator was killed).
    vehicle_state_at_initialize: fields of VehicleState(0) that differ from the run's step 0,
    e.g. ``{"distance": 0.0, "speed": 0.0}`` as the vehicle publishes it at INITIALIZE, before
    TrackInput(0) has placed it on the route. The TrackInput points carry the run's
    ``route_curvature`` and ``route_cant`` when the run has one row of them per sample.
    every_steps: topic -> N, written only at the steps whose index is a multiple of N (a
    participant coupled every N macro steps, docs/cosim.md "Multi-rate coupling").
    """
    skip = skip_last_steps or {}
    every = every_steps or {}
    if end_command not in (None, "none") and end_command.partition(":")[0] not in ("END", "ABORT"):
        raise ValueError(f"end_command must be END, ABORT:<reason> or none, got {end_command!r}")
    path = Path(path)
    if layout == "folder":
        path.mkdir(parents=True, exist_ok=True)
        mcap_path = path / f"{path.name}_0.mcap"
    elif layout == "file":
        mcap_path = path.with_suffix(".mcap")
        mcap_path.parent.mkdir(parents=True, exist_ok=True)
    else:
        raise ValueError(f"layout must be 'folder' or 'file', got {layout!r}")
    n = run.sample_count
    zeros8 = [0.0] * 8
    with open(mcap_path, "wb") as stream:
        writer = Writer(stream, chunk_size=chunk_size)
        run_info_schema = _schema(writer, "tankcar_msgs/msg/RunInfo")
        writer.write_message(
            RUN_INFO_TOPIC,
            run_info_schema,
            {
                "run_id": run_id,
                "scenario_name": "synthetic",
                "scenario_yaml": "",
                "participant_names": [],
                "participant_parameters": [],
                "versions": [],
                "seed": 0,
                "macro_step_ns": int(run.macro_step_ns or run.sample_step_ns),
                "end_time_ns": int(run.t_ns[-1]),
                "start_wall_time_ns": 0,
                "host": "synthetic",
            },
            log_time=0,
        )
        if run.cargo:
            cargo = {
                "model": "synthetic",
                "fill_ratio": 0.0,
                "density": 0.0,
                "kinematic_viscosity": 0.0,
                "radius": 0.0,
                "length": 0.0,
                "total_mass": 0.0,
                "rigid_mass": 0.0,
                "rigid_center_of_mass": [0.0] * 3,
                "rigid_inertia": [0.0] * 9,
                "wrench_convention": "",
                "roll_inertia_treatment": "not_applicable",
                "section_position": [],
                "mode_frequency_hz": [],
                "parameters_yaml": "",
                "surface_point_y": [],
                "surface_mode_shape": [],
            }
            cargo.update(run.cargo)
            cargo["rigid_center_of_mass"] = _floats(cargo["rigid_center_of_mass"])
            cargo["rigid_inertia"] = _floats(np.ravel(cargo["rigid_inertia"]))
            writer.write_message(
                CARGO_PROPERTIES_TOPIC,
                _schema(writer, "tankcar_msgs/msg/CargoProperties"),
                cargo,
                log_time=0,
            )
        motion_schema = (
            _schema(writer, "tankcar_msgs/msg/TankMotion") if run.tank_motion is not None else None
        )
        wheel_schema = _schema(writer, "tankcar_msgs/msg/WheelRailContacts")
        state_schema = (
            _schema(writer, "tankcar_msgs/msg/VehicleState") if with_vehicle_state else None
        )
        track_schema = _schema(writer, "tankcar_msgs/msg/TrackInput") if with_track_input else None
        slosh_schema = _schema(writer, "tankcar_msgs/msg/SloshWrench") if with_slosh else None
        route_rows = run.route_curvature is not None and run.route_curvature.shape[0] == n
        distance = run.distance if run.distance is not None else np.zeros(n)
        speed = run.speed if run.speed is not None else np.zeros(n)
        step_ns = int(run.macro_step_ns or run.sample_step_ns)
        command_schema = (
            _schema(writer, "tankcar_msgs/msg/StepCommand") if end_command is not None else None
        )

        def command(phase: int, step: int, reason: str = "") -> None:
            message = {"run_id": run_id, "phase": phase, "step": step, "t_ns": step * step_ns}
            message.update(dt_ns=step_ns, reason=reason, wall_time_ns=0)
            writer.write_message(STEP_TOPIC, command_schema, message, log_time=step * step_ns)

        def wanted(topic: str, i: int) -> bool:
            return i < n - skip.get(topic, 0) and int(run.step[i]) % every.get(topic, 1) == 0

        if command_schema is not None:
            command(0, 0)  # INITIALIZE
        for i in range(n):
            step, t_ns = int(run.step[i]), int(run.t_ns[i])
            if command_schema is not None and i > 0:
                command(1, step - 1)  # STEP k-1 produces the data of index k
            writer.write_message(
                WHEEL_RAIL_TOPIC,
                wheel_schema,
                {
                    "step": step,
                    "t_ns": t_ns,
                    "lateral_force": _floats(run.lateral_force[i]),
                    "vertical_force": _floats(run.vertical_force[i]),
                    "static_vertical_force": _floats(run.static_vertical_force[i]),
                    "normal_force": _floats(run.vertical_force[i]),
                    "longitudinal_creep_force": zeros8,
                    "lateral_creep_force": zeros8,
                    "contact_angle": _floats(run.contact_angle[i]),
                    "flange_contact": [bool(v) for v in run.flange_contact[i]],
                    "longitudinal_creepage": zeros8,
                    "lateral_creepage": zeros8,
                    "spin_creepage": zeros8,
                    "wheelset_lateral_displacement": _floats(run.wheelset_lateral_displacement[i]),
                    "wheelset_yaw": [0.0] * 4,
                    "angle_of_attack": _floats(run.angle_of_attack[i]),
                },
                log_time=t_ns,
            )
            if state_schema is not None and wanted(VEHICLE_STATE_TOPIC, i):
                state = {
                    "step": step,
                    "t_ns": t_ns,
                    "distance": float(distance[i]),
                    "speed": float(speed[i]),
                    "position": [0.0] * 114,
                    "velocity": [0.0] * 114,
                    "wheelset_spin_rate": [0.0] * 4,
                    "car_body_roll": float(run.car_body_roll[i]),
                    "car_body_lateral_displacement": float(run.car_body_lateral_displacement[i]),
                }
                if i == 0 and vehicle_state_at_initialize:
                    state.update(vehicle_state_at_initialize)
                writer.write_message(VEHICLE_STATE_TOPIC, state_schema, state, log_time=t_ns)
            if track_schema is not None and wanted(TRACK_INPUT_TOPIC, i):
                five = [0.0] * 5
                message = {"step": step, "t_ns": t_ns, "distance": float(distance[i])}
                message.update(speed=float(speed[i]), acceleration=0.0, end_of_route=False)
                for name in (
                    "s curvature curvature_rate cant cant_rate lateral_irregularity_left "
                    "lateral_irregularity_right vertical_irregularity_left "
                    "vertical_irregularity_right lateral_irregularity_rate_left "
                    "lateral_irregularity_rate_right vertical_irregularity_rate_left "
                    "vertical_irregularity_rate_right"
                ).split():
                    message[name] = five
                if route_rows:
                    message["curvature"] = _floats(run.route_curvature[i])
                    message["cant"] = _floats(run.route_cant[i])
                writer.write_message(TRACK_INPUT_TOPIC, track_schema, message, log_time=t_ns)
            if motion_schema is not None and wanted(TANK_MOTION_TOPIC, i):
                motion = {"step": step, "t_ns": t_ns}
                motion.update(zip(TANK_MOTION_FIELDS, _floats(run.tank_motion[i]), strict=True))
                writer.write_message(TANK_MOTION_TOPIC, motion_schema, motion, log_time=t_ns)
            if slosh_schema is not None and wanted(SLOSH_WRENCH_TOPIC, i):
                wrench = dict.fromkeys(SLOSH_WRENCH_FIELDS, 0.0)
                if run.slosh_wrench is not None:
                    values = _floats(run.slosh_wrench[i])
                    wrench.update(zip(SLOSH_WRENCH_FIELDS, values, strict=True))
                wrench["force_y"] = float(run.slosh_lateral_force[i])
                writer.write_message(
                    SLOSH_WRENCH_TOPIC,
                    slosh_schema,
                    {
                        "step": step,
                        "t_ns": t_ns,
                        **wrench,
                        "section_lateral_force": [],
                        "mode_count": 0,
                        "modal_amplitude": [],
                        "wall_elevation_left": [],
                        "wall_elevation_right": [],
                        "surface_shape_amplitude": [],
                    },
                    log_time=t_ns,
                )
        if command_schema is not None and end_command != "none":
            phase, _, reason = end_command.partition(":")
            command(2 if phase == "END" else 3, int(run.step[-1]), reason)
        writer.finish()
    if layout == "folder":
        metadata = {
            "rosbag2_bagfile_information": {
                "version": 9,
                "storage_identifier": "mcap",
                "relative_file_paths": [mcap_path.name],
                "message_count": 0,
            }
        }
        (path / "metadata.yaml").write_text(yaml.safe_dump(metadata))
        return path
    return mcap_path
