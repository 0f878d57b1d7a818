"""Workspace-wide pytest configuration (the one top-level conftest).

pytest accepts ``pytest_plugins`` only in the top-level conftest, so the shared
fixtures (``ros_domain``, ``ros_processes``: tankcar_cosim.pytest_plugin) are
enabled here for every package's tests and the cross-package tests in tests/.
Slow validation runs are marked ``@pytest.mark.slow`` and run only with
``--run-slow`` (not in CI).

Parallel runs (pytest-xdist, ``make test`` uses ``-n 2 --dist loadgroup``): every test that
starts DDS participants (the ``ros_domain`` or ``ros_processes`` fixture, or the ``ros``
marker) is put in one group, so these run one after another on one worker, beside the
in-process tests on the other. Two lockstep runs over DDS at once on a 2-core machine
starve each other's processes past the 2 s step timeouts some tests use (measured: a
recorder's StepDone missing for 2 s at step 20 of test_killed_participant...). The other
tests are grouped by file, so that a module's fixtures are built on one worker only.
"""

import pytest

pytest_plugins = ["tankcar_cosim.pytest_plugin"]


def pytest_addoption(parser):
    parser.addoption(
        "--run-slow", action="store_true", default=False, help="also run tests marked slow"
    )


ROS_FIXTURES = ("ros_domain", "ros_processes")


def _uses_dds(item) -> bool:
    return "ros" in item.keywords or any(f in item.fixturenames for f in ROS_FIXTURES)


def pytest_collection_modifyitems(config, items):
    if config.pluginmanager.hasplugin("xdist"):
        for item in items:
            group = "dds" if _uses_dds(item) else item.nodeid.split("::", 1)[0]
            item.add_marker(pytest.mark.xdist_group(name=group))
    if config.getoption("--run-slow"):
        return
    skip_slow = pytest.mark.skip(reason="slow validation run: use --run-slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip_slow)
