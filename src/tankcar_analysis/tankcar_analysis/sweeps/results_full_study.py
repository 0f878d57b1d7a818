"""The results document's "The full study" section: for every study sweep file, the summary
rows it gives, how many of them the document's result files hold, and its cost measured by
``python -m tankcar_analysis.sweeps.study_cost measure`` (the CSV ``study_cost.csv`` beside the
copied result files; :mod:`tankcar_analysis.sweeps.study_cost`).

Nothing here is typed: the row counts come from the study files (results_summary.
expected_rows) and the summary rows written from the result files, the cost from the cost
CSV's cells, the estimate from both as study_cost.estimates computes it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

COST_FILE_NAME = "study_cost.csv"
STUDY_COMMAND = "tankcar sweep src/tankcar_analysis/config/sweeps/study_<case>.yaml --workers N"
COST_COMMAND = (
    "python -m tankcar_analysis.sweeps.study_cost measure "
    "src/tankcar_analysis/config/sweeps/study_*.yaml"
)


#: SPEC 7, last bullet, quoted beside the cargo load of each study file
SPEC_CARGO_LOAD_QUOTE = (
    "Every study holds the cargo load constant across fill ratios by adjusting the density "
    "(2.1: 58 550 kg; the curving chapter quotes 569 kN, the hunting chapter 596 kN)"
)
CARGO_MASS_MEASURE = "cargo_total_mass_kg"


def cargo_load_text(path: Path) -> str:
    """The cargo load a study file's base scenario holds (``cargo.total_mass`` [kg]), 'no
    cargo' for the empty wagon, 'fixed density' where a density is given instead."""
    from .file import load_sweep

    cargo = load_sweep(path).base_document.get("cargo")
    if not isinstance(cargo, dict):
        return "no cargo"
    if cargo.get("density") is not None or cargo.get("total_mass") is None:
        return "fixed density (not the study's case)"
    return f"{float(cargo['total_mass']):.7g} kg"


def unrecorded_cargo_load(folders: list[Any]) -> list[str]:
    """Names of the sweeps with cargo whose runs did not record their cargo load."""
    names = []
    for folder in folders:
        runs = folder.runs or folder.results
        if not runs or CARGO_MASS_MEASURE in runs[0]:
            continue
        with_cargo = any("cargo." in column for column in runs[0]) or any(
            key.startswith("cargo.") for key in (folder.sweep.get("overrides") or {})
        )
        if with_cargo:
            names.append(folder.name)
    return names


def _relative(path: Path, root: Path | None) -> str:
    if root is not None and path.is_relative_to(root):
        return str(path.relative_to(root))
    return str(path)


def full_study_lines(
    folders: list[Any],
    studies: list[Path],
    summary: list[dict[str, str]],
    data: Path,
    root: Path | None,
    link_base: str = "results",
) -> list[str]:
    """Markdown lines of the section (empty without study files)."""
    from .report import _table, number
    from .results_summary import expected_rows
    from .study_cost import estimates, read_costs

    if not studies:
        return []
    costs = {row["study_file"]: row for row in read_costs(data / COST_FILE_NAME)}
    present = {(r["study"], r["cargo_model"], r["fill_ratio"], r["quantity"]) for r in summary}
    rows, measured, total_cpu_s = [], [], 0.0
    for path in studies:
        relative = _relative(path, root)
        try:
            expected = expected_rows(path)
        except Exception as error:  # a broken study file is reported, not hidden
            rows.append([f"`{relative}`", *["-"] * 9, f"not read: {error}"])
            continue
        have = sum(1 for row in expected if row in present)
        quantities = sorted({row[3] for row in expected if row not in present})
        cost = costs.get(relative)
        if cost is None:
            from .report import study_estimate

            counted = study_estimate(path)
            estimate = {"runs": counted["runs"], "simulated_s": counted["simulated_s"]}
            cpu_text = setup_text = first_text = hours = "not measured"
        else:
            (estimate,) = estimates([cost], root)
            measured.append(cost)
            total_cpu_s += estimate["cpu_s"]
            cpu_text = number(cost["cpu_per_simulated_s"])
            setup_text = number(cost["setup_cpu_s"])
            first_text = number(cost["first_run_cpu_s"])
            hours = number(estimate["cpu_s"] / 3600.0)
        rows.append(
            [
                f"`{relative}`",
                cargo_load_text(path),
                str(estimate["runs"]),
                number(estimate["simulated_s"]),
                str(len(expected)),
                str(have),
                ", ".join(f"`{q}`" for q in quantities) or "none",
                cpu_text,
                setup_text,
                first_text,
                hours,
            ]
        )
    header = [
        "sweep file",
        "cargo load",
        "runs",
        "simulated time [s]",
        "summary rows",
        "rows computed",
        "missing quantities",
        "CPU s per simulated s",
        "setup CPU s per run",
        "first run CPU s",
        "estimated CPU time, one worker [h]",
    ]
    lines = [
        "## The full study",
        "",
        "The study's sweep files (`study_*.yaml`), each run with one command (resumable, any "
        "number of workers):",
        "",
        f"    {STUDY_COMMAND}",
        "",
        "or all of them, hunting first, and then this document and its summary table from "
        "the result files (`tankcar_analysis.sweeps.study_run`):",
        "",
        "    make study WORKERS=N",
        "",
        f"*Summary rows* are the rows each file adds to [summary.csv]({link_base}/summary.csv) "
        "once its runs are done; *rows computed* counts those the result files of this "
        "document hold (a reduced case is a different study name and does not count). "
        "*Estimated CPU time*: first run + runs x setup + simulated time x CPU per "
        "simulated second, the runs counted as `study_estimate` counts them (grid/cases runs "
        "plus 2 + ceil(log2(width / tolerance)) per search instance, each at the middle of "
        "its bracket, simulated time from the track's end-time estimate); *first run*: the "
        "one-off CPU of a fresh worker process (imports, contact tables, the cargo's mode "
        "solution, which the process keeps for its next runs); the three CPU figures "
        f"measured on one case of each file (below) by `{COST_COMMAND}`, which also prints "
        "the estimate (`python -m tankcar_analysis.sweeps.study_cost estimate` prints it again "
        "from the CSV). N free cores divide the time by about N.",
        "",
        f"*Cargo load*: `cargo.total_mass` of the file's scenario, the same in every run of "
        f"the file (the density follows the fill; test_analysis_study_files checks every run). "
        f'SPEC 7: "{SPEC_CARGO_LOAD_QUOTE}". The hunting and switch files hold SPEC 2.1\'s '
        "load (the densities of Table 3.1, the hunting study's fluids, give it back; the "
        "hunting chapter's 596 kN does not), the curving files the curving chapter's 569 kN "
        '(/ 9.81 m/s^2); docs/sweeps.md, "Cargo load of the study files".',
        "",
        *_table(header, rows),
        "",
    ]
    unrecorded = unrecorded_cargo_load(folders)
    if unrecorded:
        lines += [
            "The runs of "
            + ", ".join(f"`{name}`" for name in unrecorded)
            + " did not record their cargo load (no `cargo_total_mass_kg` column; the study "
            "files record it in every run): their rows are not evidence of the study's "
            'constant load; see docs/sweeps.md, "Not done / known limits".',
            "",
        ]
    if measured:
        lines += [
            f"Total of the measured files: {number(total_cpu_s / 3600.0)} h of CPU on one "
            f"worker. Cost measurements ([{COST_FILE_NAME}]({link_base}/{COST_FILE_NAME})):",
            "",
            *_table(
                [
                    "sweep file",
                    "case measured",
                    "simulated [s]",
                    "CPU [s]",
                    "wall [s]",
                    "1-min load",
                    "code",
                    "machine",
                    "measured",
                ],
                [
                    [
                        f"`{c['study_file']}`",
                        f"`{c['case']}`",
                        f"{number(c['short_simulated_s'])}, {number(c['long_simulated_s'])}",
                        f"{number(c['short_cpu_s'])}, {number(c['long_cpu_s'])}",
                        f"{number(c['short_wall_s'])}, {number(c['long_wall_s'])}",
                        number(c["load_average_1min"]),
                        f"`{c['commit']}`",
                        c["machine"],
                        c["measured_utc"],
                    ]
                    for c in measured
                ],
            ),
            "",
        ]
    return lines


def study_files(folders: list[Any], root: Path | None) -> list[Path]:
    """The study files to list: those the reduced sweeps name (``report.full_study``) or the
    study sweeps are (a ``study_*.yaml`` sweep file), and every ``study_*.yaml`` beside them,
    the named ones first."""
    from .report import _sweep_file

    studies: list[Path] = []
    for folder in folders:
        full = (folder.sweep.get("report") or {}).get("full_study")
        own = _sweep_file(folder, root)
        if own is None:
            continue
        if full:
            first = (own.parent / full).resolve()
        elif own.name.startswith("study_"):
            first = own.resolve()
        else:
            continue
        for path in [first, *sorted(first.parent.glob("study_*.yaml"))]:
            if path not in studies:
                studies.append(path)
    return studies
