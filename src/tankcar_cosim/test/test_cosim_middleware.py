"""The middleware settings every tankcar process applies (ros_runtime.configure_middleware).

Reference: Fast DDS documentation, "ROS 2 > Configuring Fast DDS in ROS 2 > Changing
publication mode": rmw_fastrtps reads RMW_FASTRTPS_PUBLICATION_MODE (ASYNCHRONOUS,
SYNCHRONOUS, AUTO) when it creates the DDS participant. The runtime's choice is
synchronous (docs/cosim.md, "Middleware"); a user's explicit choice must win.
"""

from __future__ import annotations

import os
import subprocess
import sys

from tankcar_cosim.ros_runtime import (
    PUBLICATION_MODE,
    PUBLICATION_MODE_VARIABLE,
    configure_middleware,
)

PROBE = """
import os
from tankcar_cosim.ros_runtime import init_ros, shutdown
init_ros(["probe"])
print(os.environ.get("RMW_FASTRTPS_PUBLICATION_MODE", "unset"))
shutdown(None)
"""


def test_synchronous_publication_is_the_default():
    environ: dict[str, str] = {}
    configure_middleware(environ)
    assert PUBLICATION_MODE == "SYNCHRONOUS"
    assert environ == {PUBLICATION_MODE_VARIABLE: "SYNCHRONOUS"}


def test_a_users_publication_mode_is_kept():
    for mode in ("ASYNCHRONOUS", "AUTO", "SYNCHRONOUS"):
        environ = {PUBLICATION_MODE_VARIABLE: mode}
        configure_middleware(environ)
        assert environ[PUBLICATION_MODE_VARIABLE] == mode


def _probe(environ: dict[str, str]) -> str:
    done = subprocess.run(
        [sys.executable, "-c", PROBE], env=environ, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip().splitlines()[-1]


def test_every_node_sets_the_mode_before_rclpy_starts(ros_domain):
    """init_ros (what every runtime node calls first) applies it in the node's process."""
    environ = {k: v for k, v in os.environ.items() if k != PUBLICATION_MODE_VARIABLE}
    assert _probe(environ) == "SYNCHRONOUS"
    environ[PUBLICATION_MODE_VARIABLE] = "ASYNCHRONOUS"
    assert _probe(environ) == "ASYNCHRONOUS"


def test_sigusr1_prints_the_python_stacks_and_the_node_runs_on(ros_domain, tmp_path):
    """The debugging aid init_ros installs (faulthandler on SIGUSR1): a waiting participant
    node prints where its threads are (the spin loop) to stderr and keeps running; SIGINT
    then ends it as usual (130)."""
    import signal
    import time

    from tankcar_cosim.launch import executable_path
    from tankcar_cosim.testing import ros_environment

    command = [executable_path("tankcar_cosim", "participant_node"), "--ros-args"]
    command += ["-p", "participant_class:=tankcar_cosim.roundtrip:NoOpParticipant"]
    log = tmp_path / "stderr.txt"
    with open(log, "w") as stderr:
        node = subprocess.Popen(command, env=ros_environment(ros_domain), stderr=stderr)
        try:
            time.sleep(3.0)
            node.send_signal(signal.SIGUSR1)
            time.sleep(1.0)
            assert node.poll() is None  # still running
            node.send_signal(signal.SIGINT)
            assert node.wait(timeout=20) == 130
        finally:
            if node.poll() is None:
                node.kill()
    text = log.read_text()
    assert "Current thread" in text and "in spin" in text, text
