"""The player node: replays a bag's messages (all topics or chosen ones) with /clock.

Parameters: ``bag`` (folder or .mcap), ``topics`` (list; empty: every topic except the
lockstep control topics /tankcar/step, /tankcar/step_done), ``rate`` (> 0: simulated
time runs ``rate`` times the wall clock; 0: as fast as possible, waiting for the
subscribers' acknowledgements every 100 messages so that none is lost), ``clock``
(publish the recorded /clock too, default true), ``wait_subscribers`` (N: play only once
some replayed topic other than /clock has N subscribers; default 0: do not wait),
``wait_topics`` (list: play only once each of these replayed topics has
``wait_subscribers`` subscribers, 1 if that is 0), ``wait_timeout_s`` (give up waiting and
exit 1 after that long; default 30); typed, bounded, read-only, an unknown one refused
(:mod:`tankcar_cosim.ros.ros_parameters`). The serialized payloads are published as recorded (no
decoding), so a bag whose stored type definitions differ from the installed ones (recorded
before the data messages carried run_id and sender) is refused, naming the types. At the
end it prints what it played: per topic the message count, the simulated
time span and the wall time taken. Exits 0 at the end of the bag, 130/143 on a signal.

Decision: "N subscribers on every played topic" (the former rule) waits forever for a
subscriber of a topic nobody listens to, e.g. /clock or a diagnostic output; a user who
wants a particular topic served names it in ``wait_topics``.

Open-loop replay of a recorded run into a live cargo node is not done by this node but
by a lockstep run with :class:`tankcar_cosim.replay.BagReplayParticipant`
(``tankcar bag open-loop``), so that the cargo node steps exactly as in the full run.
"""

from __future__ import annotations

import sys
import time

from rclpy.duration import Duration
from rclpy.node import Node

from tankcar_cosim.bag import schema
from tankcar_cosim.bag.reader import BagReader, BagReadError
from tankcar_cosim.participant import ConfigurationError, ParameterSpec
from tankcar_cosim.ros.qos import qos_for
from tankcar_cosim.ros.ros_conversion import ros_message_class
from tankcar_cosim.ros.ros_parameters import declare_all, refuse_unknown
from tankcar_cosim.ros.ros_runtime import EXIT_FAILED, EXIT_OK, fail, init_ros, node_main
from tankcar_cosim.topics import CLOCK_TOPIC, CONTROL_TOPICS

CONTROL = CONTROL_TOPICS


#: The player's parameters: typed, described, bounded, read-only (ros_parameters).
PLAYER_SPECS = (
    ParameterSpec("bag", "", str, "bag folder or .mcap file to replay (required)"),
    ParameterSpec(
        "topics",
        [],
        list,
        "topics to replay (empty: every topic but the control ones)",
        item_type=str,
    ),
    ParameterSpec("rate", 0.0, float, "rate factor; 0: as fast as possible", minimum=0.0),
    ParameterSpec("clock", True, bool, "publish the recorded /clock"),
    ParameterSpec("wait_subscribers", 0, int, "subscribers to wait for before playing", minimum=0),
    ParameterSpec(
        "wait_topics", [], list, "replayed topics that need wait_subscribers", item_type=str
    ),
    ParameterSpec(
        "wait_timeout_s", 30.0, float, "how long to wait for subscribers [s]", minimum=0.0
    ),
)


class Player(Node):
    def __init__(self):
        super().__init__("player")
        where = f"node {self.get_name()}"
        refuse_unknown(self, [spec.name for spec in PLAYER_SPECS], where)
        values = declare_all(self, PLAYER_SPECS, where)
        bag = values["bag"]
        topics = values["topics"]
        self.rate = values["rate"]
        self.clock = values["clock"]
        self.wait_subscribers = values["wait_subscribers"]
        wait_topics = values["wait_topics"]
        self.wait_timeout_s = values["wait_timeout_s"]
        if not bag:
            raise ConfigurationError("parameter 'bag' is required")
        try:
            self.reader = BagReader(str(bag))
        except BagReadError as error:
            raise ConfigurationError(f"parameter 'bag': {error}") from None
        recorded = self.reader.topics()
        chosen = list(topics) or [t for t in recorded if t not in CONTROL]
        missing = [t for t in chosen if t not in recorded]
        if missing:
            raise ConfigurationError(f"parameter 'topics': bag {bag} lacks {', '.join(missing)}")
        if self.clock and CLOCK_TOPIC in recorded and CLOCK_TOPIC not in chosen:
            chosen.append(CLOCK_TOPIC)
        if not self.clock and CLOCK_TOPIC in chosen:
            chosen.remove(CLOCK_TOPIC)
        stale = _stale_types(self.reader, chosen)
        if stale:
            raise ConfigurationError(
                f"parameter 'bag': {bag} was recorded with other definitions of "
                f"{', '.join(stale)} than the installed ones (e.g. before the data messages "
                f"carried run_id and sender): its payloads cannot be replayed as they are; "
                f"record it again, or leave those topics out (parameter 'topics')"
            )
        self.topics = chosen
        not_played = [t for t in wait_topics if t not in chosen]
        if not_played:
            raise ConfigurationError(
                f"parameter 'wait_topics': {', '.join(not_played)} not played "
                f"(played: {', '.join(chosen)})"
            )
        self.wait_topics = list(wait_topics)
        if self.wait_topics and self.wait_subscribers == 0:
            self.wait_subscribers = 1
        self.output = {
            t: self.create_publisher(ros_message_class(recorded[t]), t, qos_for(t)) for t in chosen
        }

    def _subscribers_present(self) -> bool:
        """``wait_topics`` each have ``wait_subscribers`` subscribers; without
        ``wait_topics``, any played topic but /clock has."""
        if self.wait_subscribers <= 0:
            return True
        if self.wait_topics:
            return all(
                self.output[t].get_subscription_count() >= self.wait_subscribers
                for t in self.wait_topics
            )
        return any(
            p.get_subscription_count() >= self.wait_subscribers
            for t, p in self.output.items()
            if t != CLOCK_TOPIC
        )

    def play(self, flag) -> int:
        deadline = time.monotonic() + self.wait_timeout_s
        while not self._subscribers_present():
            if flag.signum is not None:
                return flag.exit_code
            if time.monotonic() > deadline:
                where = ", ".join(self.wait_topics) if self.wait_topics else "any played topic"
                self.get_logger().error(
                    f"fewer than {self.wait_subscribers} subscriber(s) on {where} after "
                    f"{self.wait_timeout_s:g} s; not playing"
                )
                return EXIT_FAILED
            time.sleep(0.05)
        start_wall = time.monotonic()
        played: dict[str, list[int]] = {}  # topic -> [count, first log time, last log time]
        try:
            code = self._publish_all(flag, start_wall, played)
        finally:
            print(played_summary(played, time.monotonic() - start_wall), flush=True)
        return code

    def _publish_all(self, flag, start_wall: float, played: dict[str, list[int]]) -> int:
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
            entry = played.get(message.topic)
            if entry is None:
                played[message.topic] = [1, message.log_time_ns, message.log_time_ns]
            else:
                entry[0] += 1
                entry[2] = message.log_time_ns
            if self.rate == 0 and count % 100 == 0:
                self._wait_for_acknowledgements()
        self._wait_for_acknowledgements()
        return EXIT_OK

    def _wait_for_acknowledgements(self) -> None:
        """Wait up to 5 s per topic for every matched reader's acknowledgement; a topic
        still unacknowledged is named on stderr (a subscriber gone or stalled may miss
        messages: said, not silent)."""
        for topic, publisher in self.output.items():
            if not publisher.wait_for_all_acked(Duration(seconds=5.0)):
                self.get_logger().warning(
                    f"{topic}: not every subscriber acknowledged the messages within 5 s; "
                    "a subscriber may have missed some"
                )


def _stale_types(reader: BagReader, topics: list[str]) -> list[str]:
    """Types of ``topics`` whose schema in the bag is not the installed definition (the
    player publishes recorded bytes: they must fit the type its publishers announce)."""
    recorded = reader.topics()
    stale = []
    for type_name in sorted({recorded[t] for t in topics}):
        try:
            stored = reader.schema_text(type_name)
        except BagReadError:  # a channel without a stored schema: nothing to compare
            continue
        try:
            installed = schema.message_definition(type_name)
        except Exception:  # noqa: BLE001 - a type this runtime does not know: not checked
            continue
        if _fields(stored) != _fields(installed):
            stale.append(type_name)
    return stale


def _fields(definition: str) -> list[str]:
    """The declarations of a ros2msg text, comments and blank lines left out."""
    lines = (line.split("#", 1)[0].split() for line in definition.splitlines())
    return [" ".join(words) for words in lines if words]


def played_summary(played: dict[str, list[int]], wall_s: float) -> str:
    """What was played: total, simulated span and wall time, then per topic the count and
    simulated span (``played``: topic -> [count, first log time, last log time] [ns])."""
    if not played:
        return f"played nothing ({wall_s:.2f} s)"
    first = min(entry[1] for entry in played.values()) * 1e-9
    last = max(entry[2] for entry in played.values()) * 1e-9
    total = sum(entry[0] for entry in played.values())
    lines = [
        f"played {total} messages on {len(played)} topics, simulated t = {first:.6f} .. "
        f"{last:.6f} s, in {wall_s:.2f} s wall time"
    ]
    width = max(len(topic) for topic in played)
    for topic, (count, start, end) in sorted(played.items()):
        lines.append(
            f"  {topic:<{width}}  {count:>8}  t = {start * 1e-9:.6f} .. {end * 1e-9:.6f} s"
        )
    return "\n".join(lines)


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
