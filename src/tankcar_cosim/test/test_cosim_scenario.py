"""Scenario format 1: validation with messages naming key and file, overrides, defaults."""

from __future__ import annotations

import pytest
import yaml

from tankcar_cosim.resources import package_file
from tankcar_cosim.scenario import ScenarioError, load_scenario

OSCILLATOR = package_file("tankcar_cosim", "examples/oscillator.yaml")


def write(tmp_path, document) -> str:
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return str(path)


def base() -> dict:
    return yaml.safe_load(OSCILLATOR.read_text())


def test_oscillator_example_is_valid():
    scenario = load_scenario(OSCILLATOR)
    assert scenario.name == "oscillator"
    assert scenario.macro_step_ns == 2_000_000 and scenario.end_time_ns == 1_000_000_000
    assert [p.name for p in scenario.participants] == ["mass", "spring"]
    assert scenario.participants[0].parameters["mass"] == 1.0
    assert scenario.participants[0].config_section is None  # no 'mass' section


def test_overrides_are_applied_and_typed(tmp_path):
    scenario = load_scenario(
        OSCILLATOR, ["run.macro_step_ms=1", "participants.0.parameters.mass=2.5"]
    )
    assert scenario.macro_step_ns == 1_000_000
    assert scenario.participants[0].parameters["mass"] == 2.5
    assert "macro_step_ms: 1" in scenario.resolved_yaml()


def test_default_participants_from_domain_sections(tmp_path):
    path = write(tmp_path, {"format": 1, "name": "x", "track": {}, "cargo": {"fill_ratio": 0.6}})
    scenario = load_scenario(path, ["cargo.fill_ratio=0.7"])
    assert [(p.name, p.package, p.executable) for p in scenario.participants] == [
        ("track", "tankcar_track", "track_node"),
        ("cargo", "tankcar_slosh", "slosh_node"),
    ]
    assert scenario.section("cargo") == {"fill_ratio": 0.7}
    assert scenario.run["macro_step_ms"] == 2.0 and scenario.run["recorder"] is True


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(colour="red"), r"key 'colour': unknown key"),
        (lambda d: d["run"].update(macro_step=2), r"key 'run.macro_step': unknown key"),
        (lambda d: d["run"].update(macro_step_ms=-2), r"key 'run.macro_step_ms': .*> 0"),
        (lambda d: d["run"].update(end_time_s="long"), r"key 'run.end_time_s': must be a number"),
        (lambda d: d["run"].update(seed=-1), r"key 'run.seed'"),
        (lambda d: d["run"].update(recorder="yes"), r"key 'run.recorder'"),
        (lambda d: d.update(format=2), r"key 'format': must be 1"),
        (lambda d: d.update(name="has space"), r"key 'name'"),
        (lambda d: d["participants"][0].update(colour=1), r"key 'participants\[0\].colour'"),
        (lambda d: d["participants"][1].update(name="mass"), r"duplicate names: mass"),
        (lambda d: d["participants"][0].update(name="recorder"), r"reserved"),
        (
            lambda d: d["participants"][0]["parameters"].update(nested={"a": 1}),
            r"participants\[0\].parameters.nested",
        ),
        (lambda d: d["participants"][0].update(required="no"), r"participants\[0\].required"),
        (lambda d: d["participants"][0].update(config_section="nowhere"), r"no top-level section"),
    ],
)
def test_bad_scenarios_are_refused_naming_key_and_file(tmp_path, change, message):
    document = base()
    change(document)
    path = write(tmp_path, document)
    with pytest.raises(ScenarioError, match=message) as error:
        load_scenario(path)
    assert str(path) in str(error.value)


def test_unreadable_and_bad_override(tmp_path):
    with pytest.raises(ScenarioError, match=r"cannot read"):
        load_scenario(tmp_path / "missing.yaml")
    with pytest.raises(ScenarioError, match=r"expected KEY=VALUE"):
        load_scenario(OSCILLATOR, ["run.seed"])
    with pytest.raises(ScenarioError, match=r"'9' is not an index"):
        load_scenario(OSCILLATOR, ["participants.9.name=x"])


def test_empty_config_section_hands_over_the_whole_scenario(tmp_path):
    """config_section "" = the whole file (e.g. the track reads run.seed from it); then no
    section counts as unknown."""
    document = {
        "format": 1,
        "name": "whole",
        "run": {"seed": 7, "end_time_s": 1},
        "participants": [{"name": "track", "config_section": ""}],
        "track": {"route": []},
        "extra": {"a": 1},
    }
    scenario = load_scenario(write(tmp_path, document))
    whole = scenario.section("")
    assert whole["run"]["seed"] == 7 and whole["track"] == {"route": []}
    assert scenario.section(None) == {}


@pytest.mark.parametrize(
    ("text", "number"),
    [
        ("1e-4", 1e-4),
        ("1E+3", 1e3),
        ("-2.5e-3", -2.5e-3),
        ("+1e3", 1e3),
        ("1.5e3", 1.5e3),
        (".5e-2", 0.5e-2),
        ("1.0e-4", 1e-4),  # YAML 1.1 already read this one
        ("2", 2),
        ("0.25", 0.25),
    ],
)
def test_scientific_notation_is_a_number_in_set_and_in_files(tmp_path, text, number):
    """YAML 1.1 (PyYAML) reads 1e-4 as the string '1e-4'; YAML 1.2, float() and the ROS
    parameter parser read a number: so do --set values and scenario files."""
    scenario = load_scenario(OSCILLATOR, [f"participants.0.parameters.mass={text}"])
    value = scenario.participants[0].parameters["mass"]
    assert value == number and type(value) is type(number)
    document = base()
    path = tmp_path / "file.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False).replace("mass: 1.0", f"mass: {text}"))
    value = load_scenario(path).participants[0].parameters["mass"]
    assert value == number and type(value) is type(number)


@pytest.mark.parametrize(
    "text", ["1e", "e5", "1e-4x", "1e+", "0.5.1", "1/40", "'1e-4'", '"2E3"', "abc"]
)
def test_strings_that_look_numeric_stay_strings(text):
    scenario = load_scenario(OSCILLATOR, [f"participants.0.parameters.mass={text}"])
    assert isinstance(scenario.participants[0].parameters["mass"], str)


def test_scientific_notation_in_a_run_key_and_in_a_node_config_file(tmp_path):
    scenario = load_scenario(OSCILLATOR, ["run.macro_step_ms=5e-1", "run.end_time_s=1E+1"])
    assert scenario.macro_step_ns == 500_000 and scenario.end_time_ns == 10 * 10**9
    pytest.importorskip("rclpy")
    from tankcar_cosim.ros.lockstep_node import load_section

    config = tmp_path / "config.yaml"
    config.write_text("vehicle:\n  substep_s: 1e-4\n  name: '1e-4'\n")
    assert load_section(str(config), "vehicle") == {"substep_s": 1e-4, "name": "1e-4"}


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("macro_step_ms", 1e13),  # int64 nanoseconds overflow in the coordinator
        ("macro_step_ms", 1e9),  # the vehicle would sub-step for ever
        ("macro_step_ms", 1e-7),  # below 1 ns
        ("end_time_s", 1e12),
        ("start_timeout_s", 1e9),
        ("step_timeout_s", 0.01),
        ("seed", 2**64),
    ],
)
def test_run_keys_out_of_bounds_are_refused_naming_the_key(tmp_path, key, value):
    with pytest.raises(ScenarioError, match=rf"key 'run.{key}': must be") as error:
        load_scenario(OSCILLATOR, [f"run.{key}={value!r}"])
    assert str(OSCILLATOR) in str(error.value)


def test_scenario_participants_in_order_configured_and_a_classless_one_named(tmp_path):
    """``scenario_participants`` (what ``tankcar run --in-process`` runs): every entry
    created in the scenario's order with its name and parameters; an entry without a
    'class' (a node given only by its executable) is refused naming file and participant."""
    from tankcar_cosim.participant import ConfigurationError, scenario_participants

    built = scenario_participants(load_scenario(OSCILLATOR, ["participants.0.parameters.mass=2.5"]))
    assert [p.name for p in built] == ["mass", "spring"]
    assert built[0].mass == 2.5  # configured with the overridden parameter
    document = base()
    del document["participants"][1]["class"]
    path = write(tmp_path, document)
    with pytest.raises(ConfigurationError, match=r"scenario\.yaml: participant 'spring' has no"):
        scenario_participants(load_scenario(path))
