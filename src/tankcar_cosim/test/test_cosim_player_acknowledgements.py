"""The player names a topic whose subscribers have not acknowledged its messages.

rclpy's ``Publisher.wait_for_all_acked`` returns False when a matched reader has not
acknowledged within the timeout (a subscriber stopped, gone or starved); the player used to
ignore that result, so a replay that may have lost messages ended silently with exit 0.
Here the publishers are stand-ins that answer as rclpy does, so that no DDS reader has to
be stalled on purpose.
"""

from __future__ import annotations

from tankcar_cosim.pytest_plugin import needs_workspace

pytestmark = needs_workspace


class _Publisher:
    def __init__(self, acknowledged: bool):
        self.acknowledged = acknowledged
        self.timeouts = []

    def wait_for_all_acked(self, timeout):
        self.timeouts.append(timeout.nanoseconds)
        return self.acknowledged


class _Logger:
    def __init__(self):
        self.warnings = []

    def warning(self, text):
        self.warnings.append(text)


class _Player:
    def __init__(self, output):
        self.output = output
        self.logger = _Logger()

    def get_logger(self):
        return self.logger


def test_unacknowledged_topic_is_named_and_acknowledged_ones_are_not():
    from tankcar_cosim.ros.player import Player

    output = {"/tankcar/a": _Publisher(True), "/tankcar/b": _Publisher(False)}
    player = _Player(output)
    Player._wait_for_acknowledgements(player)
    assert len(player.logger.warnings) == 1
    assert player.logger.warnings[0].startswith("/tankcar/b: not every subscriber acknowledged")
    assert "within 5 s" in player.logger.warnings[0]
    # every topic waited for, 5 s each
    assert [p.timeouts for p in output.values()] == [[5_000_000_000], [5_000_000_000]]
