"""Helpers for tests that run ROS processes: DDS domain ids, environments, processes.

Tests that use DDS must not see each other, neither within one pytest process nor
across concurrent pytest processes (several engineers, CI jobs). :func:`unique_domain_id`
hands out a ROS_DOMAIN_ID in 1..100 that no other live process on this machine holds:
each id is reserved by an exclusive ``flock`` on a file in a per-user directory, and the
lock is held until :func:`release_domain_id` or the end of the process (the kernel drops
it when the process dies, so a crashed test run never leaks ids). The search starts at an
offset derived from the pid, so concurrent processes rarely even try the same id.

A reservation also covers the processes of its run: every child started through
:class:`tankcar_cosim.processes.ProcessGroupSet` with that ROS_DOMAIN_ID inherits the
lock's file descriptor (and passes it on to the children it starts the same way; the
variable ``TANKCAR_DOMAIN_LOCK=<id>:<fd>`` tells it which), so the id stays reserved until
the last of them has exited, even when its owner died without ending them (``timeout``
sends pytest SIGTERM and no teardown runs; a SIGKILLed ``tankcar run``). Such orphans keep
announcing READY in their domain, and a later run given the same id takes them in
(measured with an orphaned ``mass``: "spring failed at step 26: input
/tankcar/example/mass_state: expected index 28, received 0").

Enable the ``ros_domain`` fixture with ``pytest_plugins = ["tankcar_cosim.pytest_plugin"]``
in a conftest.py.
"""

from __future__ import annotations

import fcntl
import itertools
import os
import tempfile
from pathlib import Path

from tankcar_cosim.processes import ProcessGroupSet

__all__ = [
    "DOMAIN_ID_MIN",
    "DOMAIN_ID_MAX",
    "DOMAIN_LOCK_VARIABLE",
    "DomainIdsExhaustedError",
    "ProcessGroupSet",
    "domain_lock_path",
    "release_domain_id",
    "reservation_fd",
    "ros_environment",
    "running_processes",
    "unique_domain_id",
]

DOMAIN_ID_MIN = 1
DOMAIN_ID_MAX = 100
#: ``<domain id>:<fd>``: the reservation's lock descriptor a child inherited
DOMAIN_LOCK_VARIABLE = "TANKCAR_DOMAIN_LOCK"

_held_locks: dict[int, int] = {}  # domain id -> open file descriptor holding its lock
_counter = itertools.count()


class DomainIdsExhaustedError(RuntimeError):
    """Every domain id in 1..100 is held by a live process."""


def _lock_dir() -> Path:
    path = Path(tempfile.gettempdir()) / f"tankcar_ros_domains_{os.getuid()}"
    path.mkdir(mode=0o700, exist_ok=True)
    return path


def domain_lock_path(domain_id: int) -> Path:
    """The file whose exclusive ``flock`` reserves ``domain_id``."""
    return _lock_dir() / f"{int(domain_id)}.lock"


def unique_domain_id() -> int:
    """Reserve and return a ROS domain id (1..100) distinct from every other reservation.

    Distinct per call within this process and from every id held by another live process.
    """
    span = DOMAIN_ID_MAX - DOMAIN_ID_MIN + 1
    start = (os.getpid() * 7 + next(_counter)) % span
    for offset in range(span):
        domain_id = DOMAIN_ID_MIN + (start + offset) % span
        if domain_id in _held_locks:
            continue
        fd = os.open(domain_lock_path(domain_id), os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        _held_locks[domain_id] = fd
        return domain_id
    raise DomainIdsExhaustedError(
        f"all ROS domain ids {DOMAIN_ID_MIN}..{DOMAIN_ID_MAX} are held by live processes"
    )


def release_domain_id(domain_id: int) -> None:
    """Give a reserved domain id back (no-op if this process does not hold it).

    Closes this process's descriptor of the lock; the id is free once no child that
    inherited it is alive (an explicit unlock would free it for them too).
    """
    fd = _held_locks.pop(domain_id, None)
    if fd is not None:
        os.close(fd)


def reservation_fd(domain_id: int | str | None, environ=None) -> int | None:
    """The open descriptor holding the reservation of ``domain_id`` in this process.

    Its own (:func:`unique_domain_id`), else one inherited from the process that reserved
    it (``TANKCAR_DOMAIN_LOCK`` in ``environ``, default ``os.environ``; the descriptor is
    checked to be that lock file). None when the id is not reserved here.
    """
    try:
        domain_id = int(domain_id)
    except (TypeError, ValueError):
        return None
    if domain_id in _held_locks:
        return _held_locks[domain_id]
    inherited = (os.environ if environ is None else environ).get(DOMAIN_LOCK_VARIABLE, "")
    held_id, _, fd_text = inherited.partition(":")
    if held_id != str(domain_id) or not fd_text.isdigit():
        return None
    fd = int(fd_text)
    try:
        mine, lock = os.fstat(fd), os.stat(domain_lock_path(domain_id))
    except OSError:
        return None
    return fd if (mine.st_dev, mine.st_ino) == (lock.st_dev, lock.st_ino) else None


def ros_environment(domain_id: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """A copy of ``base`` (default ``os.environ``) with ROS_DOMAIN_ID set.

    Everything else (the localhost Fast DDS profile of scripts/env.sh, RMW choice,
    AMENT_PREFIX_PATH, LD_LIBRARY_PATH) is kept as it is. Python output is unbuffered so
    a test sees a child's messages as they happen.
    """
    if not DOMAIN_ID_MIN <= int(domain_id) <= 232:
        raise ValueError(f"domain_id must be in {DOMAIN_ID_MIN}..232, got {domain_id}")
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(int(domain_id))
    env["PYTHONUNBUFFERED"] = "1"
    return env


def running_processes(terminate_timeout_s: float = 5.0) -> ProcessGroupSet:
    """Context manager: start processes in their own process groups, always kill them.

    ``with running_processes() as procs: procs.start([...], env=..., name=...)``; on exit
    every group gets SIGTERM, then SIGKILL after ``terminate_timeout_s``.
    """
    return ProcessGroupSet(terminate_timeout_s=terminate_timeout_s)
