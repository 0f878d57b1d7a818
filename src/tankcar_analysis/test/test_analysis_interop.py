"""The analysis reads a bag as the runtime writes it: real CDR from the ROS serializer
(rclpy.serialization, what the publishers and rosbag2 use) in the runtime's rosbag2-layout
writer (tankcar_cosim.bag.writer), not only the mcap_ros2 encoder of the synthetic bags.

rclpy is used by this test only, to produce the bytes; the analysis itself imports no ROS
(test_analysis_cli checks that).
"""

import numpy as np
import pytest

from tankcar_analysis.metrics import analyse_bag
from tankcar_analysis.run_data import load_run

pytestmark = pytest.mark.ros


def test_bag_with_ros_serialized_messages(tmp_path):
    pytest.importorskip("tankcar_msgs.msg", reason="needs the built workspace: . scripts/env.sh")
    from rclpy.serialization import serialize_message

    from tankcar_cosim.bag import schema
    from tankcar_cosim.bag.writer import BagWriter
    from tankcar_msgs.msg import SloshWrench, VehicleState, WheelRailContacts

    step_ns = 2_000_000
    writer = BagWriter(tmp_path / "ros_bag")
    for topic, cls in (
        ("/tankcar/wheel_rail", WheelRailContacts),
        ("/tankcar/vehicle_state", VehicleState),
        ("/tankcar/slosh_wrench", SloshWrench),
    ):
        type_name = f"tankcar_msgs/msg/{cls.__name__}"
        writer.add_topic(
            topic, type_name, schema.message_definition(type_name), schema.type_hash(type_name)
        )
    q0 = 98.6e3
    for k in range(60):
        contacts = WheelRailContacts(step=k, t_ns=k * step_ns)
        contacts.lateral_force = [0.25 * q0 * (k % 3)] + [0.0] * 7
        contacts.vertical_force = [q0 * (1.0 - 0.01 * k)] + [q0] * 7
        contacts.static_vertical_force = [q0] * 8
        contacts.contact_angle = [0.05] * 8
        contacts.flange_contact = [k >= 30] + [False] * 7
        state = VehicleState(step=k, t_ns=k * step_ns, distance=17.0 * k * step_ns * 1e-9)
        state.speed = 17.0
        state.car_body_roll = 1e-3 * k
        wrench = SloshWrench(step=k, t_ns=k * step_ns, force_y=-1e3 * k)
        for topic, message in (
            ("/tankcar/wheel_rail", contacts),
            ("/tankcar/vehicle_state", state),
            ("/tankcar/slosh_wrench", wrench),
        ):
            writer.write(topic, serialize_message(message), k * step_ns)
    writer.close()

    run = load_run(tmp_path / "ros_bag")
    assert run.sample_count == 60 and run.notes == []
    np.testing.assert_allclose(run.vertical_force[:, 0], q0 * (1.0 - 0.01 * np.arange(60)))
    assert run.flange_contact[:, 0].tolist() == [k >= 30 for k in range(60)]
    np.testing.assert_allclose(run.slosh_lateral_force, -1e3 * np.arange(60))
    summary = analyse_bag(tmp_path / "ros_bag", "study").summary
    wheel = summary["wheels"]["w1l"]
    # The decoded values as recorded (the headline values are low-passed, filtering.py)
    assert wheel["min_unloading_ratio_raw"] == pytest.approx(-0.59)
    # Y/Q = 0.5 q0 / (q0 (1 - 0.01 k)) is largest at the last k with k % 3 == 2: k = 59
    assert wheel["max_abs_y_over_q_raw"] == pytest.approx(0.5 / (1.0 - 0.59))
    assert summary["car_body"]["max_abs_roll_rad"] == pytest.approx(0.059)


def test_fast_and_reference_decoding_agree_on_ros_cdr(tmp_path, monkeypatch):
    """On CDR from the ROS serializer the numpy fixed-prefix path (tankcar_cosim.cdr.columns)
    is taken for the step topics and gives exactly what the per-message reference decoder
    gives."""
    from tankcar_analysis import bag_series

    test_bag_with_ros_serialized_messages(tmp_path)
    wanted = {
        "/tankcar/wheel_rail": ("lateral_force", "vertical_force", "flange_contact"),
        "/tankcar/vehicle_state": ("distance", "car_body_roll"),
        "/tankcar/slosh_wrench": ("force_y",),
    }
    fast_topics = []
    original = bag_series._columns_fast

    def counting(reader, payloads, names):
        columns = original(reader, payloads, names)
        if columns is not None:
            fast_topics.append(payloads.topic)
        return columns

    monkeypatch.setattr(bag_series, "_columns_fast", counting)
    fast = bag_series.read_series(tmp_path / "ros_bag", wanted).series
    assert sorted(fast_topics) == sorted(wanted)
    monkeypatch.setattr(bag_series, "_columns_fast", lambda reader, payloads, names: None)
    reference = bag_series.read_series(tmp_path / "ros_bag", wanted).series
    for topic, names in wanted.items():
        np.testing.assert_array_equal(fast[topic].step, reference[topic].step)
        np.testing.assert_array_equal(fast[topic].t_ns, reference[topic].t_ns)
        for name in names:
            np.testing.assert_array_equal(fast[topic].field(name), reference[topic].field(name))
