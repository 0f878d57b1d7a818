"""The study's sweep measures (sweeps.study_measures), the study sweep files and the results
document (sweeps.report), on synthetic bags and folders with known answers and on a small
oscillator sweep."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parents[3]
SWEEPS = REPO / "src/tankcar_analysis/config/sweeps"

# the empty-wagon scenario's car (SPEC 2.1 hunting study): the car body point is
# (8.65 + 1.85) / 2 = 5.25 m ahead of the last wheelset
CAR = {"bogie_centre_distance": 8.65, "wheel_base": 1.85}


def _hunting_bag(tmp_path: Path, t_end_s: float, lateral, speed, position_m=10.0) -> Path:
    """A synthetic bag (tankcar_analysis.synthetic) whose leading wheelset runs y(t) at
    speed v(t), with a scenario.yaml holding a 5 mm / 9 m half-sine at ``position_m``."""
    from tankcar_analysis.synthetic import uniform_run, write_run_bag

    n = round(t_end_s / 0.002) + 1
    run = uniform_run(n)
    t = run.time_s
    run.speed = np.asarray(speed(t), dtype=float)
    run.distance = np.concatenate([[0.0], np.cumsum(0.5 * (run.speed[1:] + run.speed[:-1]))])
    run.distance *= 0.002
    run.wheelset_lateral_displacement[:, 0] = lateral(t)
    bag = write_run_bag(tmp_path / "bag", run)
    scenario = {
        "track": {
            "car": CAR,
            "irregularities": [
                {
                    "type": "single",
                    "direction": "lateral",
                    "rails": "both",
                    "shape": "half_sine",
                    "amplitude_mm": 5.0,
                    "wavelength": 9.0,
                    "position": position_m,
                }
            ],
        }
    }
    (bag / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    return bag


def test_disturbance_clear_distance_from_the_scenario():
    """position + wavelength / 2 (half-sine) or + wavelength (sine) + (8.65 + 1.85) / 2."""
    from tankcar_analysis.sweeps.measures import MeasureError
    from tankcar_analysis.sweeps.study_measures import disturbance_clear_distance_m

    entry = {"type": "single", "shape": "half_sine", "wavelength": 11.0, "position": 60.0}
    scenario = {"track": {"car": CAR, "irregularities": [entry]}}
    assert disturbance_clear_distance_m(scenario) == pytest.approx(60.0 + 5.5 + 5.25)
    entry["shape"] = "sine"
    assert disturbance_clear_distance_m(scenario) == pytest.approx(60.0 + 11.0 + 5.25)
    with pytest.raises(MeasureError, match="single lateral disturbance"):
        disturbance_clear_distance_m({"track": {"car": CAR, "irregularities": []}})
    with pytest.raises(MeasureError, match="track.car.bogie_centre_distance"):
        disturbance_clear_distance_m({"track": {"irregularities": [entry]}})


def test_growth_ratio_and_frequency_on_a_synthetic_bag(tmp_path):
    """y = 10 mm while the car is on the kick (excluded), then 4 mm at 3 Hz until 6 s, then
    1 mm at 3 Hz: early amplitude 4 mm, late 1 mm, ratio 0.25, 3 Hz (sampling at 2 ms
    misses a sine peak by at most 1 - cos(pi 3 Hz 2 ms) = 1.8e-4 relative)."""
    from tankcar_analysis.sweeps.measures import RunArtifacts, evaluate_measures

    # at 20 m/s the car leaves the kick at (10 + 4.5 + 5.25) / 20 = 0.9875 s
    def lateral(t):
        wave = np.sin(2 * np.pi * 3.0 * t)
        return np.where(t < 0.98, 10e-3, np.where(t < 6.0, 4e-3, 1e-3) * wave)

    bag = _hunting_bag(tmp_path, 10.0, lateral, lambda t: np.full_like(t, 20.0))
    values = evaluate_measures(
        RunArtifacts(bag=bag),
        [
            "hunting_early_amplitude_m",
            "hunting_late_amplitude_m",
            "hunting_growth_ratio",
            "hunting_late_frequency_hz",
            "hunting_peak_amplitude_m",
        ],
    )
    assert values["hunting_early_amplitude_m"] == pytest.approx(4e-3, rel=2e-4)
    assert values["hunting_late_amplitude_m"] == pytest.approx(1e-3, rel=2e-4)
    assert values["hunting_growth_ratio"] == pytest.approx(0.25, rel=5e-4)
    assert values["hunting_late_frequency_hz"] == pytest.approx(3.0, rel=2e-3)
    assert values["hunting_peak_amplitude_m"] == pytest.approx(4e-3, rel=2e-4)


def test_growth_ratio_of_a_stationary_cycle_is_one_and_run_too_short_is_refused(tmp_path):
    """A limit cycle reached at once (the flange-bounded case): late = early, ratio 1, above
    the 0.5 threshold (grown). A run that ends before both windows fit is an error."""
    from tankcar_analysis.sweeps.measures import MeasureError, RunArtifacts, evaluate_measures
    from tankcar_analysis.sweeps.study_measures import GROWTH_THRESHOLD, growth_amplitudes

    bag = _hunting_bag(
        tmp_path, 8.0, lambda t: 6e-3 * np.sin(2 * np.pi * 2.5 * t), lambda t: 20.0 + 0 * t
    )
    ratio = evaluate_measures(RunArtifacts(bag=bag), ["hunting_growth_ratio"])
    assert ratio["hunting_growth_ratio"] == pytest.approx(1.0, abs=1e-3)
    assert ratio["hunting_growth_ratio"] > GROWTH_THRESHOLD
    t = np.arange(0, 3.0, 0.002)
    with pytest.raises(MeasureError, match="run too short"):
        growth_amplitudes(t, np.sin(t), t0_s=1.0)


def test_saddle_node_speed_on_a_synthetic_deceleration(tmp_path):
    """v = 16 - 0.2 t; a 6 mm / 2.5 Hz cycle until v = 12.3 m/s (t = 18.5 s), then a static
    0.2 mm offset: the cycle dies at 12.3 m/s; the 0.5 s window lets the measure see it up to
    0.5 s late, reported at the window centre: within 0.25 s x 0.2 m/s^2 = 0.05 m/s."""
    from tankcar_analysis.sweeps.measures import RunArtifacts, evaluate_measures

    def speed(t):
        return 16.0 - 0.2 * t

    def lateral(t):
        return np.where(speed(t) > 12.3, 6e-3 * np.sin(2 * np.pi * 2.5 * t), 0.2e-3)

    bag = _hunting_bag(tmp_path, 30.0, lateral, speed)
    values = evaluate_measures(RunArtifacts(bag=bag), ["saddle_node_speed_m_per_s"])
    assert values["saddle_node_speed_m_per_s"] == pytest.approx(12.3, abs=0.05)


def test_saddle_node_speed_undefined_without_cycle_or_when_alive_at_the_end():
    """No cycle (peak 0.5 mm < 1 mm): undefined; a cycle alive at the last sample: the
    critical speed is below the final speed, undefined (an empty cell, not a number)."""
    from tankcar_analysis.sweeps.study_measures import limit_cycle_death_speed

    t = np.arange(0.0, 20.0, 0.002)
    speed = 16.0 - 0.2 * t
    wave = np.sin(2 * np.pi * 2.5 * t)
    assert limit_cycle_death_speed(t, 0.5e-3 * wave, speed, t0_s=1.0) is None
    assert limit_cycle_death_speed(t, 6e-3 * wave, speed, t0_s=1.0) is None


def test_saddle_node_speed_undefined_for_a_kick_that_decays():
    """The loaded car kicked at 40 m/s without starting a cycle: a 2.8 mm, 3 Hz response
    decaying with a 0.4 s time constant (below a quarter of its peak about 0.6 s later) is no
    limit cycle, so no critical speed; the same response with a 4 s time constant lives
    ln(4) x 4 = 5.5 s above a quarter of its peak (> MIN_CYCLE_DURATION_S = 5 s) and is read
    as a cycle dying at 40 - 0.2 x (t0 + 5.5 s) (within the window's lag)."""
    from tankcar_analysis.sweeps.study_measures import (
        MIN_CYCLE_DURATION_S,
        limit_cycle_death_speed,
    )

    t = np.arange(0.0, 30.0, 0.002)
    speed = 40.0 - 0.2 * t
    t0 = 1.0
    wave = np.sin(2 * np.pi * 3.0 * t)
    fast = 2.8e-3 * np.exp(-np.maximum(t - t0, 0.0) / 0.4) * wave
    assert limit_cycle_death_speed(t, fast, speed, t0_s=t0) is None
    slow = 2.8e-3 * np.exp(-np.maximum(t - t0, 0.0) / 4.0) * wave
    death = limit_cycle_death_speed(t, slow, speed, t0_s=t0)
    assert MIN_CYCLE_DURATION_S < math.log(4.0) * 4.0
    assert death == pytest.approx(40.0 - 0.2 * (t0 + math.log(4.0) * 4.0), abs=0.1)


def test_dominant_frequency_of_a_sine():
    from tankcar_analysis.sweeps.study_measures import dominant_frequency_hz

    t = np.arange(0.0, 2.0, 0.002)
    assert dominant_frequency_hz(t, 1e-3 * np.sin(2 * np.pi * 3.2 * t + 0.3)) == pytest.approx(
        3.2, rel=1e-3
    )
    assert dominant_frequency_hz(t, np.zeros_like(t) + 1e-4 * (t > 1.0)) is None


def test_every_shipped_sweep_file_is_valid_and_the_study_is_complete():
    """Every file under config/sweeps/ loads (scenario, paths, measures, report entries);
    the study files cover SPEC 6: hunting (Hopf, saddle-node), curving, both switches, over
    fill ratios and cargo models, and the empty wagon."""
    from tankcar_analysis.sweeps.file import load_sweep

    files = sorted(SWEEPS.glob("*.yaml"))
    specs = {path.stem: load_sweep(path) for path in files}
    for name in (
        "study_switch_300_1_11",
        "study_switch_200_1_9",
        "study_curving_600",
        "study_hunting_hopf",
        "study_hunting_saddle_node",
        "study_empty_wagon_hopf",
        "study_empty_wagon_saddle_node",
    ):
        assert name in specs, name
    models = {"rigid", "pendulum", "multimodal", "multimodal_yaw"}
    fills = {0.45, 0.6, 0.74, 0.97}
    for name in ("study_switch_300_1_11", "study_switch_200_1_9"):
        (search,) = specs[name].searches
        assert set(search.grid["cargo.model"]) == models
        assert set(search.grid["cargo.fill_ratio"]) == fills
    # curving: 40-95 % (the cargo load and fluids of every study run: test_analysis_study_files)
    (search,) = specs["study_curving_600"].searches
    assert set(search.grid["cargo.model"]) == models
    assert set(search.grid["cargo.fill_ratio"]) == {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95}
    for name, spec in specs.items():
        if name.startswith("reduced_"):
            assert spec.report.get("reduced"), name
            assert (SWEEPS / spec.report["full_study"]).is_file(), name


def test_bad_report_entries_are_refused_naming_the_key(tmp_path):
    from tankcar_analysis.sweeps.file import SweepFileError, load_sweep

    base = (SWEEPS / "oscillator_example.yaml").read_text()
    scenario = str(REPO / "src/tankcar_cosim/examples/oscillator.yaml")
    base = base.replace("../../../tankcar_cosim/examples/oscillator.yaml", scenario)
    cases = [
        ("    report: {reference: {value: 2.7}}\n", "searches[0].report.reference.source"),
        ("    report: {reference: {value: 1, range: [1, 2], source: x}}\n", "reference"),
        ("    report: {quantity: speed}\n", "searches[0].report.quantity"),
        ("    report: {colour: red}\n", "searches[0].report.colour"),
    ]
    for text, key in cases:
        path = tmp_path / "bad.yaml"
        path.write_text(base + text)
        with pytest.raises(SweepFileError, match=re.escape(key)):
            load_sweep(path)
    path.write_text(base + "report: {references: {no_measure: {value: 1, source: x}}}\n")
    with pytest.raises(SweepFileError, match="report.references.no_measure"):
        load_sweep(path)


# --- the results document ------------------------------------------------------------------

_NUMBER = re.compile(r"(?<![\w.`/-])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w`/])")


def _csv_cells(folder: Path) -> set[str]:
    cells = set()
    for path in folder.glob("*.csv"):
        with open(path, newline="") as handle:
            for row in csv.reader(handle):
                cells.update(row)
    return cells


def _table_numbers(text: str) -> list[str]:
    """Numbers in the cells of the document's tables (not the first column: case names)."""
    found = []
    for line in text.splitlines():
        if not line.startswith("| ") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip("|").split(" | ")]
        for cell in cells[1:]:
            cell = cell.replace("v^2/Rc", "").replace("m/s^2", "")
            found += _NUMBER.findall(cell)
    return found


def test_report_of_a_small_oscillator_sweep_traces_every_number(tmp_path):
    """A real sweep (2 cases, a bisection of 2 + ceil(log2(5.5 / 2)) = 4 runs) and its
    document: every number in its tables is a CSV cell of the copied results (printed to 4
    significant digits), the search's half tolerance, or the reference from the sweep file;
    the files are copied (no bags), and the document names the commit and the sweep file."""
    from tankcar_analysis.sweeps.engine import SweepOptions, run_sweep
    from tankcar_analysis.sweeps.file import load_sweep
    from tankcar_analysis.sweeps.report import number, write_report

    scenario = REPO / "src/tankcar_cosim/examples/oscillator.yaml"
    sweep_file = tmp_path / "small.yaml"
    sweep_file.write_text(
        f"""format: 1
name: small
description: oscillator, two dampings and a bisection
scenario: {scenario}
overrides: {{run.macro_step_ms: 2.0, run.end_time_s: 1.5}}
cases:
  - {{participants.spring.parameters.damping: 0.4}}
  - {{participants.spring.parameters.damping: 1.6}}
measures: [oscillator_overshoot, oscillator_peak_displacement]
report:
  references:
    oscillator_overshoot: {{value: 0.5, source: "a test reference"}}
searches:
  - name: damping_half
    parameter: participants.spring.parameters.damping
    bracket: [0.5, 6.0]
    measure: oscillator_overshoot
    threshold: 0.5
    passes: below
    tolerance: 2.0
    report:
      reference: {{value: 2.7074, source: "closed form c* = 2 zeta* sqrt(k m)"}}
"""
    )
    spec = load_sweep(sweep_file)
    out = tmp_path / "sweep"
    # --no-new-runs on an empty folder: nothing runs, grid rows not_run, search incomplete
    empty = run_sweep(spec, SweepOptions(out=out, workers=1, progress=False, run_new=False))
    assert [r["status"] for r in empty.records] == ["not_run", "not_run"]
    assert [(s.status, len(s.evaluations)) for s in empty.searches] == [("incomplete", 0)]
    assert empty.executed == 0 and not (out / "executions.log").exists()
    outcome = run_sweep(spec, SweepOptions(out=out, workers=1, progress=False))
    assert outcome.searches[0].status == "found"
    searches_text = (out / "searches.csv").read_text()
    again = run_sweep(spec, SweepOptions(out=out, workers=1, progress=False, run_new=False))
    assert again.executed == 0 and (out / "searches.csv").read_text() == searches_text
    provenance = json.loads((out / "provenance.json").read_text())
    assert provenance["runs"]["used"] == 6
    assert provenance["runs"]["simulated_time_s_total"] == pytest.approx(9.0)
    with open(out / "runs.csv", newline="") as handle:
        origins = [row["origin"] for row in csv.DictReader(handle)]
    assert origins == ["grid"] * 2 + ["search:damping_half"] * 4

    document = write_report([out], tmp_path / "docs/results.md")
    text = document.read_text()  # the reference sources are text (removed below)
    data = tmp_path / "docs/results/small"
    assert sorted(p.name for p in data.iterdir()) == sorted(
        [
            "plots",
            "provenance.json",
            "results.csv",
            "runs.csv",
            "search_damping_half.csv",
            "searches.csv",
            "sweep.yaml",
        ]
    )
    assert not (data / "runs").exists()
    allowed = {number(float(c)) for c in _csv_cells(data) if _is_float(c)}
    allowed |= _csv_cells(data)  # a parameter value is printed as its CSV text
    search = outcome.searches[0]
    half = number(0.5 * (search.upper - search.lower))  # half the final bracket
    allowed |= {half, number(2.7074), number(0.5), number(6.0)}
    tables = text
    for source in ("a test reference", "closed form c* = 2 zeta* sqrt(k m)"):
        tables = tables.replace(source, "")
    numbers = _table_numbers(tables)
    assert len(numbers) > 20
    untraced = [n for n in numbers if n not in allowed]
    assert not untraced, untraced
    assert f"{number(search.critical_value)} +- {half}" in text
    (commit,) = provenance["runs"]["commits"]  # the code of the runs (this checkout)
    assert len(commit) == 40 and f"`{commit}`" in text
    assert "src/" not in provenance["sweep_file"] or not provenance["sweep_file"].startswith("/")
    assert "(results/small/plots/search_damping_half.png)" in text


def _is_float(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def test_report_lateral_acceleration_and_references_from_a_synthetic_folder(tmp_path):
    """A results folder written by hand (no runs): a speed search on the 600 m curve
    reported as v^2 / Rc (= 30^2 / 600 = 1.5 m/s^2) beside the SPEC reference; a bad folder
    is refused naming it."""
    from tankcar_analysis.sweeps.report import ReportError, write_report

    folder = tmp_path / "curving"
    folder.mkdir()
    sweep = {
        "format": 1,
        "name": "curving",
        "description": "synthetic",
        "scenario": "x.yaml",
        "searches": [
            {
                "name": "lift",
                "parameter": "track.speed.speed",
                "bracket": [20.0, 40.0],
                "measure": "min_unloading_ratio",
                "threshold": -0.99,
                "passes": "above",
                "tolerance": 1.0,
                "report": {
                    "quantity": "lateral_acceleration",
                    "reference": {"range": [1.0, 2.0], "source": "a test range"},
                },
            }
        ],
    }
    (folder / "sweep.yaml").write_text(yaml.safe_dump(sweep))
    study = SWEEPS / "study_curving_600.yaml"
    (folder / "provenance.json").write_text(
        json.dumps({"sweep_file": str(study), "source": {"commit": "abc"}, "runs": {}})
    )
    (folder / "searches.csv").write_text(
        "search,status,critical_value,critical_value_interpolated,lower,upper,"
        "measure_at_lower,measure_at_upper,runs\n"
        "lift,found,30.0,30.2,29.5,30.5,-0.98,-1.0,6\n"
    )
    text = write_report([folder], tmp_path / "out/results.md").read_text()
    assert "1.5 m/s^2 (v = 30 +- 0.5)" in text  # half the bracket 29.5-30.5
    assert "(Rc = 600 m)" in text
    assert "| 1-2 | a test range |" in text
    (tmp_path / "empty").mkdir()
    with pytest.raises(ReportError, match="empty: no sweep.yaml"):
        write_report([tmp_path / "empty"], tmp_path / "out/x.md")
