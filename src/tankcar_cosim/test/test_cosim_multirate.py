"""Multi-rate coupling (SPEC 4.3, docs/cosim.md "Multi-rate coupling"), no ROS: the index
rules, the in-process runner with a participant coupled every N macro steps, the scenario
key ``run.coupling_step_ms`` and its errors."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from tankcar_cosim.examples.oscillator import MASS_STATE, SPRING_FORCE, Mass, SpringDamper
from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.messages import StepCommand
from tankcar_cosim.multirate import (
    held_index,
    is_stepped,
    parse_coupling_steps,
    window_indices,
)
from tankcar_cosim.participant import ConfigurationError, create_participant
from tankcar_cosim.resources import package_file
from tankcar_cosim.scenario import DEFAULT_CARGO_STEP_MS, ScenarioError, load_scenario
from tankcar_cosim.topics import STEP_DONE_TOPIC

OSCILLATOR = package_file("tankcar_cosim", "examples/oscillator.yaml")
DT_NS = 2_000_000


def test_index_rules():
    """Stepped at k = jN - 1; a window is the N indices ending at k + offset; a consumer
    holds the newest index at or before the one it wants (multiples of N)."""
    assert [k for k in range(12) if is_stepped(k, 4)] == [3, 7, 11]
    assert all(is_stepped(k, 1) for k in range(5))
    assert list(window_indices(3, 1, 4)) == [1, 2, 3, 4]
    assert list(window_indices(7, 1, 4)) == [5, 6, 7, 8]
    assert list(window_indices(5, 1, 1)) == [6]
    assert [held_index(i, 4) for i in range(9)] == [0, 0, 0, 0, 4, 4, 4, 4, 8]
    assert [held_index(i, 1) for i in range(3)] == [0, 1, 2]
    assert parse_coupling_steps(["cargo=5", "spring=1"]) == {"cargo": 5, "spring": 1}
    for bad in ("cargo", "cargo=0", "cargo=2.5", "=3", "cargo=x"):
        with pytest.raises(ConfigurationError, match=r"not PARTICIPANT=N"):
            parse_coupling_steps([bad])
    with pytest.raises(ConfigurationError, match=r"given twice"):
        parse_coupling_steps(["a=2", "a=3"])


def oscillator(dt_ns: int, end_ns: int, spring_steps: int = 1):
    mass = create_participant(Mass, "mass")
    spring = create_participant(SpringDamper, "spring")
    runner = InProcessRunner(
        [spring, mass],
        dt_ns,
        end_ns,
        keep_history=True,
        coupling_steps={"spring": spring_steps},
    )
    return runner.run()


def test_coarse_spring_equals_the_single_rate_run_at_the_coarse_macro_step():
    """Independent number: the mass integrates exactly under a constant force, so holding
    the spring force over N = 5 macro steps of 2 ms gives, at every 5th step, the states of
    the single-rate run at a 10 ms macro step (to round-off: 5 exact sub-steps vs 1)."""
    coarse = oscillator(DT_NS, 1_000_000_000, spring_steps=5)
    reference = oscillator(5 * DT_NS, 1_000_000_000)
    states = {r.step: r.values for r in coarse.history[MASS_STATE]}
    reference_states = [r.values for r in reference.history[MASS_STATE]]
    assert len(reference_states) == 101
    for j, values in enumerate(reference_states):
        assert np.allclose(states[5 * j], values, rtol=0, atol=1e-12), j
    forces = coarse.history[SPRING_FORCE]
    assert [r.step for r in forces] == list(range(0, 501, 5))  # index 0 at INITIALIZE
    reference_forces = [r.values[0] for r in reference.history[SPRING_FORCE]]
    assert np.allclose([r.values[0] for r in forces], reference_forces, rtol=0, atol=1e-10)
    # the spring answers only the last step of each window; the mass every step
    dones = [d for d in coarse.history[STEP_DONE_TOPIC] if d.phase == StepCommand.PHASE_STEP]
    assert [d.step for d in dones if d.participant == "spring"] == list(range(4, 500, 5))
    assert [d.step for d in dones if d.participant == "mass"] == list(range(500))


def test_coupling_step_of_one_is_the_single_rate_run_bit_for_bit():
    a = oscillator(DT_NS, 200_000_000, spring_steps=1)
    mass = create_participant(Mass, "mass")
    spring = create_participant(SpringDamper, "spring")
    b = InProcessRunner([spring, mass], DT_NS, 200_000_000, keep_history=True).run()
    for topic in (MASS_STATE, SPRING_FORCE):
        assert [r.values.tobytes() for r in a.history[topic]] == [
            r.values.tobytes() for r in b.history[topic]
        ]


def test_runner_passes_the_window_and_its_time_span():
    """do_step of a coarse participant: k the window's last step, t_ns its start, dt_ns N dt,
    and the N records of the window input in index order."""
    seen = []

    class Recording(SpringDamper):
        def do_step(self, k, t_ns, dt_ns, inputs):
            seen.append((k, t_ns, dt_ns, [r.step for r in inputs[MASS_STATE]]))
            return super().do_step(k, t_ns, dt_ns, inputs)

    mass = create_participant(Mass, "mass")
    spring = create_participant(Recording, "spring")
    InProcessRunner([spring, mass], DT_NS, 8 * DT_NS, coupling_steps={"spring": 4}).run()
    assert seen == [
        (3, 0, 4 * DT_NS, [1, 2, 3, 4]),
        (7, 4 * DT_NS, 4 * DT_NS, [5, 6, 7, 8]),
    ]


def test_runner_refuses_what_cannot_be_coupled_coarser():
    mass = create_participant(Mass, "mass")
    spring = create_participant(SpringDamper, "spring")
    with pytest.raises(ConfigurationError, match=r"participant mass: .*none of its inputs"):
        InProcessRunner([spring, mass], DT_NS, DT_NS, coupling_steps={"mass": 2})
    with pytest.raises(ValueError, match=r"coupling_steps: no participant 'cargo'"):
        InProcessRunner([spring, mass], DT_NS, DT_NS, coupling_steps={"cargo": 2})
    with pytest.raises(ValueError, match=r"participant spring: a whole number"):
        InProcessRunner([spring, mass], DT_NS, DT_NS, coupling_steps={"spring": 0})


def test_runner_refuses_a_coarse_participant_with_an_offset_0_output():
    """Its offset-0 output would not exist at the steps between its windows."""
    from tankcar_cosim.participant import Port

    class SameStepSpring(SpringDamper):
        outputs = (
            *SpringDamper.outputs,
            Port("/tankcar/example/spring_power", "tankcar_msgs/msg/Signal", offset=0),
        )

    mass = create_participant(Mass, "mass")
    spring = create_participant(SameStepSpring, "spring")
    with pytest.raises(
        ConfigurationError, match=r"participant spring: .*spring_power have offset 0"
    ):
        InProcessRunner([spring, mass], DT_NS, DT_NS, coupling_steps={"spring": 3})


def write(tmp_path, document) -> str:
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return str(path)


def test_scenario_coupling_steps_and_defaults(tmp_path):
    scenario = load_scenario(OSCILLATOR, ["run.coupling_step_ms.spring=10"])
    assert scenario.coupling_steps == {"spring": 5}
    assert "coupling_step_ms:\n    spring: 10.0" in scenario.resolved_yaml()
    assert scenario.coupling_text() == "macro step 2 ms, spring every 10 ms"
    assert load_scenario(OSCILLATOR).coupling_steps == {}
    # the shipped cargo: at the macro step unless the scenario opts in (DEFAULT_CARGO_STEP_MS
    # is None: the pendulum cargo at 97 % fill diverges at 10 ms, docs/cosim.md)
    assert DEFAULT_CARGO_STEP_MS is None
    document = {"format": 1, "name": "x", "track": {}, "vehicle": {}, "cargo": {}}
    cargo = load_scenario(write(tmp_path, document))
    assert cargo.coupling_steps == {}
    assert not cargo.run["coupling_step_ms"]
    coarse = load_scenario(write(tmp_path, document), ["run.coupling_step_ms.cargo=10"])
    assert coarse.coupling_steps == {"cargo": 5}
    single = load_scenario(write(tmp_path, document), ["run.coupling_step_ms.cargo=2"])
    assert single.coupling_steps == {}


@pytest.mark.parametrize(
    "override, message",
    [
        (
            "run.coupling_step_ms.spring=3",
            r"run.coupling_step_ms.spring': must be a whole multiple",
        ),
        (
            "run.coupling_step_ms.spring=1",
            r"run.coupling_step_ms.spring': must be a whole multiple",
        ),
        ("run.coupling_step_ms.spring=-2", r"run.coupling_step_ms.spring': must be a finite"),
        ("run.coupling_step_ms.spring=fast", r"run.coupling_step_ms.spring': must be a number"),
        ("run.coupling_step_ms.cargo=10", r"run.coupling_step_ms.cargo': no participant 'cargo'"),
        ("run.coupling_step_ms=10", r"run.coupling_step_ms': must be a mapping"),
        ("run.coupling_step_ms.spring=2000", r"run.coupling_step_ms.spring': must be in"),
    ],
)
def test_scenario_refuses_bad_coupling_steps_naming_the_key(override, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario(OSCILLATOR, [override])


def test_scenario_needs_one_required_participant_at_the_macro_step():
    with pytest.raises(ScenarioError, match=r"at least one required participant"):
        load_scenario(OSCILLATOR, ["run.coupling_step_ms.spring=4", "run.coupling_step_ms.mass=4"])
