"""``python -m tankcar_cosim.ros.roundtrip``: a command-line entry like the others (--help,
bad arguments refused naming the argument, ROS arguments left to rclpy). Nothing is started."""

from __future__ import annotations

import pytest

pytest.importorskip("rclpy")

from tankcar_cosim.ros import roundtrip  # noqa: E402


def test_help_describes_the_modes(capsys):
    with pytest.raises(SystemExit) as exit_info:
        roundtrip.main(["roundtrip", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "usage: python -m tankcar_cosim.ros.roundtrip" in text
    assert "measure" in text and "pong" in text and "--count" in text


@pytest.mark.parametrize(
    "argv, named",
    [(["--count", "0"], "--count"), (["--count", "x"], "--count"), (["bogus"], "mode")],
)
def test_bad_arguments_are_refused_naming_them(argv, named, capsys):
    with pytest.raises(SystemExit) as exit_info:
        roundtrip.main(["roundtrip", *argv])
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err


def test_ros_arguments_are_not_parsed_here(monkeypatch):
    seen = []
    monkeypatch.setattr(roundtrip, "_pong_main", lambda argv: seen.append(argv) or 0)
    argv = ["roundtrip", "pong", "--ros-args", "-r", "__node:=x"]
    assert roundtrip.main(argv) == 0
    assert seen == [argv]
