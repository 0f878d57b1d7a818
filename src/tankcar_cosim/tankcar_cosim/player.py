"""The player node: replays a bag's messages (all topics or chosen ones) with /clock.

Parameters: ``bag`` (folder or .mcap), ``topics`` (list; empty: every topic except the
lockstep control topics /tankcar/step, /tankcar/step_done), ``rate`` (> 0: simulated
time runs ``rate`` times the wall clock; 0: as fast as possible, waiting for the
subscribers' acknowledgements every 100 messages so that none is lost), ``clock``
(publish the recorded /clock too, default true), ``wait_subscribers`` (play only once
every replayed topic has that many subscribers, at most 30 s; default 0). The serialized
payloads are published as recorded (no decoding). Exits 0 at the end of the bag, 130/143
on a signal.

Open-loop replay of a recorded run into a live cargo node is not done by this node but
by a lockstep run with :class:`tankcar_cosim.replay.BagReplayParticipant`
(``tankcar bag open-loop``), so that the cargo node steps exactly as in the full run.
"""

from __future__ import annotations

import sys
import time

from rclpy.duration import Duration
from rclpy.node import Node

from tankcar_cosim.bag.reader import BagReader, BagReadError
from tankcar_cosim.lockstep_node import declare_dynamic
from tankcar_cosim.participant import ConfigurationError
from tankcar_cosim.qos import qos_for
from tankcar_cosim.ros_conversion import ros_message_class
from tankcar_cosim.ros_runtime import EXIT_FAILED, EXIT_OK, fail, init_ros, node_main

CONTROL = ("/tankcar/step", "/tankcar/step_done")


class Player(Node):
    def __init__(self):
        super().__init__("player")
        bag = declare_dynamic(self, "bag", "bag to replay")
        topics = declare_dynamic(self, "topics", "topics to replay (empty: all data)") or []
        self.rate = float(declare_dynamic(self, "rate", "rate factor; 0: as fast as possible") or 0)
        clock = declare_dynamic(self, "clock", "publish the recorded /clock")
        self.wait_subscribers = int(
            declare_dynamic(self, "wait_subscribers", "subscribers per topic before playing") or 0
        )
        self.clock = True if clock is None else bool(clock)
        if not bag:
            raise ConfigurationError("parameter 'bag' is required")
        if self.rate < 0:
            raise ConfigurationError(f"parameter 'rate' must be >= 0, got {self.rate}")
        try:
            self.reader = BagReader(str(bag))
        except BagReadError as error:
            raise ConfigurationError(f"parameter 'bag': {error}") from None
        recorded = self.reader.topics()
        chosen = list(topics) or [t for t in recorded if t not in CONTROL]
        missing = [t for t in chosen if t not in recorded]
        if missing:
            raise ConfigurationError(f"parameter 'topics': bag {bag} lacks {', '.join(missing)}")
        if self.clock and "/clock" in recorded and "/clock" not in chosen:
            chosen.append("/clock")
        if not self.clock and "/clock" in chosen:
            chosen.remove("/clock")
        self.topics = chosen
        self.output = {
            t: self.create_publisher(ros_message_class(recorded[t]), t, qos_for(t)) for t in chosen
        }

    def play(self, flag) -> int:
        deadline = time.monotonic() + 30.0
        while self.wait_subscribers > 0 and any(
            p.get_subscription_count() < self.wait_subscribers
            for t, p in self.output.items()
            if t != "/clock"
        ):
            if flag.signum is not None:
                return flag.exit_code
            if time.monotonic() > deadline:
                self.get_logger().error(
                    f"fewer than {self.wait_subscribers} subscriber(s) after 30 s; not playing"
                )
                return EXIT_FAILED
            time.sleep(0.05)
        start_wall = time.monotonic()
        start_log = None
        for count, message in enumerate(self.reader.raw_messages(self.topics), 1):
            if flag.signum is not None:
                return flag.exit_code
            if self.rate > 0:
                start_log = message.log_time_ns if start_log is None else start_log
                due = start_wall + (message.log_time_ns - start_log) * 1e-9 / self.rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            self.output[message.topic].publish(message.data)
            if self.rate == 0 and count % 100 == 0:
                for publisher in self.output.values():
                    publisher.wait_for_all_acked(Duration(seconds=5.0))
        for publisher in self.output.values():
            publisher.wait_for_all_acked(Duration(seconds=5.0))
        return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    flag, _ = init_ros(argv, usage=__doc__)
    return node_main(lambda holder: _run(flag, holder))


def _run(flag, holder: list) -> int:
    try:
        node = Player()
    except (ConfigurationError, ValueError) as error:
        return fail(f"configuration error: {error}", "player")
    holder.append(node)
    return node.play(flag)


def console_main() -> None:
    sys.exit(main())


if __name__ == "__main__":
    console_main()
