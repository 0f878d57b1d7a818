"""The `tankcar` dispatcher loads only the subcommand it is asked for (tankcar_cosim.cli):
``tankcar bag ...`` must not pay for importing the vehicle (numba, scipy), while the
top-level help and an unknown name still see every registered subcommand."""

import subprocess
import sys

import pytest

from tankcar_cosim import cli

pytest.importorskip("tankcar_vehicle")


def _registered(parser) -> set[str]:
    action = next(a for a in parser._actions if a.dest == "command")
    return set(action.choices)


def test_a_named_subcommand_registers_only_itself():
    assert _registered(cli.build_parser(["bag", "info", "x.mcap"])) == {"bag"}
    everything = _registered(cli.build_parser([]))
    assert {"bag", "run", "vehicle", "metrics", "sweep"} <= everything
    assert _registered(cli.build_parser(["--help"])) == everything
    assert _registered(cli.build_parser(["no-such-command"])) == everything


def test_bag_help_does_not_import_the_vehicle():
    code = (
        "import sys, contextlib, io\n"
        "from tankcar_cosim import cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        "        cli.main(['bag', '--help'])\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(sorted(m for m in ('tankcar_vehicle', 'numba', 'tankcar_track')"
        " if m in sys.modules))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert result.stdout.strip() == "[]", result.stdout + result.stderr


def test_an_unknown_subcommand_is_refused_with_the_valid_choices(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["no-such-command"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert "no-such-command" in error and "'vehicle'" in error
