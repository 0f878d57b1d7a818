"""Multi-rate coupling: participants stepped every N macro steps (SPEC 4.3). No ROS import.

A participant's *coupling step* is a whole number N >= 1 of macro steps (the scenario's
``run.coupling_step_ms``, docs/cosim.md "Multi-rate coupling"). With N > 1:

- it is stepped only at the last macro step of each window, k = jN - 1 (j = 1, 2, ...),
  with ``t_ns`` = the window's start (k + 1 - N) dt and ``dt_ns`` = N dt, so that it
  advances from t_(k+1-N) to t_(k+1) and publishes its offset-1 outputs with index k + 1
  (a multiple of N). It does not answer the other steps' commands and nobody waits for it
  there. A last window cut by the end of the run is not stepped (its outputs would feed
  nothing); the bag's last record of the participant is then up to N - 1 steps before the end;
- an input port with ``window=True`` receives the tuple of the N records of the window
  (indices k + o - N + 1 .. k + o for input offset o, in index order); any other input
  receives the record of the window's end (index k + o). At N = 1 a window input is a
  1-tuple;
- a consumer of its outputs gets the last one (the runtime holds it; what the consumer makes
  of it is its business: the vehicle extrapolates the cargo's wrench): the input of index i
  is the record with index (i // N) N (the newest one published at or before i).

Restrictions (refused with the participant's name): the non-latched outputs of a coarse
participant have offset 1 (an offset-0 output would not exist at the steps between), and
it has at least one window input (else it would see one sample in N and alias).

These rules are a function of the configuration alone, never of timing: the in-process
runner, the ROS nodes, the coordinator and the recorder apply the same functions below.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from tankcar_cosim.participant import ConfigurationError, Port

__all__ = [
    "check_coarse_participant",
    "format_coupling_steps",
    "held_index",
    "is_stepped",
    "parse_coupling_steps",
    "window_indices",
]


def is_stepped(k: int, every: int) -> bool:
    """Is a participant with coupling step ``every`` stepped at macro step ``k``?"""
    return every == 1 or (k + 1) % every == 0


def window_start(k: int, every: int) -> int:
    """First macro step of the window that ends at step ``k``."""
    return k + 1 - every


def held_index(index: int, every: int) -> int:
    """Index of the record a consumer holds at ``index`` of an offset-1 output published
    every ``every`` macro steps: the newest one at or before it, (index // every) every."""
    return index if every == 1 else (index // every) * every


def window_indices(k: int, offset: int, every: int) -> range:
    """Indices of a window input at step ``k`` (input offset ``offset``), in order."""
    return range(k + offset - every + 1, k + offset + 1)


def parse_coupling_steps(entries: Iterable[str], where: str = "coupling_steps") -> dict[str, int]:
    """["cargo=10", ...] (the nodes' and coordinator's parameter) -> {name: N}; N = 1 entries
    may be left out. A malformed entry raises :class:`ConfigurationError` naming it."""
    steps: dict[str, int] = {}
    for entry in entries:
        name, separator, count = str(entry).partition("=")
        try:
            every = int(count)
        except ValueError:
            every = 0
        if not separator or not name or every < 1 or str(every) != count.strip():
            raise ConfigurationError(
                f"parameter '{where}': entry {entry!r} is not PARTICIPANT=N (N a whole "
                f"number of macro steps >= 1)"
            )
        if name in steps:
            raise ConfigurationError(f"parameter '{where}': participant {name!r} given twice")
        steps[name] = every
    return steps


def format_coupling_steps(steps: Mapping[str, int]) -> list[str]:
    """{name: N} -> ["name=N", ...] for N > 1 (what ``tankcar run`` passes to the nodes)."""
    return [f"{name}={every}" for name, every in steps.items() if every > 1]


def check_coarse_participant(
    name: str, inputs: Iterable[Port], outputs: Iterable[Port], every: int
) -> None:
    """Refuse a coupling step the participant cannot take (module docstring)."""
    if every == 1:
        return
    offset_0 = [p.topic for p in outputs if not p.latched and p.offset != 1]
    if offset_0:
        raise ConfigurationError(
            f"participant {name}: coupling step of {every} macro steps, but its output(s) "
            f"{', '.join(offset_0)} have offset 0 (a coarse participant's outputs need "
            f"offset 1: they are held between its steps)"
        )
    if not any(p.window for p in inputs):
        raise ConfigurationError(
            f"participant {name}: coupling step of {every} macro steps, but none of its "
            f"inputs takes the window's samples (Port window=True): it cannot be coupled "
            f"at a coarser step than the macro step"
        )
