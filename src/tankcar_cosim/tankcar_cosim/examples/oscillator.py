"""A linear mass-spring-damper split across the coupling: the runtime's reference example.

Monolithic system: m x'' + c x' + k x = 0, x(0) = x0, x'(0) = v0.

Split: :class:`Mass` integrates m x'' = F over [t_k, t_k+1] exactly, with the force held
at F_k (zero-order hold, one-step delay); :class:`SpringDamper` returns
F_{k+1} = -k x_{k+1} - c v_{k+1} from the mass state at k+1 (same-step dependency).
Holding F over the step makes the coupled solution first-order accurate in the macro
step (explicit coupling: local error O(dt^2), global O(dt)); :func:`closed_form` is the
exact solution of the monolithic system it converges to (docs/cosim.md, "Example").

Multi-rate (docs/cosim.md, "Multi-rate coupling"): the spring's input is a window input, so
it may be coupled every N macro steps (``run.coupling_step_ms.spring``); it then returns
the force of the window's last state, which the mass holds for N macro steps. The mass
integrates exactly under a constant force, so that run equals, at every N-th step, the
single-rate run at a macro step N times longer (a test checks it).

Topics: /tankcar/example/mass_state (Signal: position [m], velocity [m/s]; offset 1) and
/tankcar/example/spring_force (Signal: force [N]; offset 1).
"""

from __future__ import annotations

import math

import numpy as np

from tankcar_cosim.messages import Signal
from tankcar_cosim.participant import ConfigurationError, ParameterSpec, Participant, Port
from tankcar_cosim.topics import EXAMPLE_MASS_STATE_TOPIC, EXAMPLE_SPRING_FORCE_TOPIC

MASS_STATE = EXAMPLE_MASS_STATE_TOPIC
SPRING_FORCE = EXAMPLE_SPRING_FORCE_TOPIC
SIGNAL = "tankcar_msgs/msg/Signal"


def _positive(config, name: str) -> float:
    value = float(config[name])
    if not (math.isfinite(value) and value > 0.0):
        raise ConfigurationError(f"parameter '{name}' must be a finite number > 0, got {value}")
    return value


def _finite(config, name: str) -> float:
    value = float(config[name])
    if not math.isfinite(value):
        raise ConfigurationError(f"parameter '{name}' must be finite, got {value}")
    return value


class Mass(Participant):
    """m x'' = F_k on [t_k, t_k+1]: x += v dt + F dt^2 / (2 m), v += F dt / m (exact)."""

    name = "mass"
    parameters = (
        ParameterSpec("mass", 1.0, float, "mass m [kg]"),
        ParameterSpec("initial_position", 0.1, float, "x(0) [m]"),
        ParameterSpec("initial_velocity", 0.0, float, "x'(0) [m/s]"),
    )
    inputs = (Port(SPRING_FORCE, SIGNAL, offset=0),)
    outputs = (Port(MASS_STATE, SIGNAL, offset=1),)

    def configure(self, config):
        self.mass = _positive(config, "mass")
        self.position = _finite(config, "initial_position")
        self.velocity = _finite(config, "initial_velocity")

    def _state(self, index: int, t_ns: int) -> dict:
        return {
            MASS_STATE: Signal(
                step=index,
                t_ns=t_ns,
                names=["position", "velocity"],
                values=np.array([self.position, self.velocity]),
            )
        }

    def initialize(self, t0_ns, inputs):
        return self._state(0, t0_ns)

    def do_step(self, k, t_ns, dt_ns, inputs):
        force = float(inputs[SPRING_FORCE].values[0])
        dt = dt_ns * 1e-9
        acceleration = force / self.mass
        self.position += self.velocity * dt + 0.5 * acceleration * dt * dt
        self.velocity += acceleration * dt
        return self._state(k + 1, t_ns + dt_ns)


class SpringDamper(Participant):
    """F = -k x - c v from the mass state of the same index (k+1 during step k)."""

    name = "spring"
    parameters = (
        ParameterSpec("stiffness", 4.0 * math.pi**2, float, "spring stiffness k [N/m]"),
        ParameterSpec("damping", 0.4, float, "damping coefficient c [N s/m]"),
    )
    inputs = (Port(MASS_STATE, SIGNAL, offset=1, at_initialize=True, window=True),)
    outputs = (Port(SPRING_FORCE, SIGNAL, offset=1),)

    def configure(self, config):
        self.stiffness = _positive(config, "stiffness")
        self.damping = float(config["damping"])
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            raise ConfigurationError(f"parameter 'damping' must be >= 0, got {self.damping}")

    def _force(self, state: Signal) -> dict:
        position, velocity = state.values
        force = -self.stiffness * position - self.damping * velocity
        return {
            SPRING_FORCE: Signal(
                step=state.step, t_ns=state.t_ns, names=["force"], values=np.array([force])
            )
        }

    def initialize(self, t0_ns, inputs):
        return self._force(inputs[MASS_STATE])

    def do_step(self, k, t_ns, dt_ns, inputs):
        return self._force(inputs[MASS_STATE][-1])  # a window: its last state


def closed_form(
    t: np.ndarray, mass: float, stiffness: float, damping: float, x0: float, v0: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact x(t), v(t) of m x'' + c x' + k x = 0 (underdamped: zeta < 1).

    x = e^(-zeta w t) (x0 cos(wd t) + (v0 + zeta w x0)/wd sin(wd t)), w = sqrt(k/m),
    zeta = c / (2 sqrt(k m)), wd = w sqrt(1 - zeta^2) (any vibration text, e.g. Rao,
    Mechanical Vibrations, eq. 2.72).
    """
    omega = math.sqrt(stiffness / mass)
    zeta = damping / (2.0 * math.sqrt(stiffness * mass))
    if zeta >= 1.0:
        raise ValueError(f"closed_form covers the underdamped case only (zeta = {zeta})")
    omega_d = omega * math.sqrt(1.0 - zeta * zeta)
    t = np.asarray(t, dtype=float)
    decay = np.exp(-zeta * omega * t)
    b = (v0 + zeta * omega * x0) / omega_d
    cos, sin = np.cos(omega_d * t), np.sin(omega_d * t)
    x = decay * (x0 * cos + b * sin)
    v = decay * ((-zeta * omega) * (x0 * cos + b * sin) + (-x0 * omega_d * sin + b * omega_d * cos))
    return x, v
