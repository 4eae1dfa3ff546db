"""What the supervisor tells every agent process, through ``SWARM_*`` environment variables.

The same contract as the Rust ``swarm::agent::AgentOptions``: the robot, the run's
iceoryx2 namespace, the transport, the wait mode, the step, the config file, the swarm's
size, the robot's ``params`` and, on the paper's tasks, the paper controller's parameters. Floats are written by the supervisor in
Rust's shortest round-trip form, so ``float()`` reads back the very same number.
"""

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional

from .errors import EnvError

#: Transports the supervisor may name; this module speaks the last two.
TRANSPORTS = ("iceoryx2", "iceoryx2-events", "uds")
#: Wait modes the supervisor may name (this module blocks in every one of them).
WAIT_MODES = ("event", "spin", "adaptive")
#: The paper's control laws.
LAWS = ("navigation", "formation")


@dataclass(frozen=True)
class Law:
    """The paper controller's parameters for this robot (``SWARM_LAW`` and its gains)."""

    #: ``navigation`` (Sec. V) or ``formation`` (Sec. VI, law (8)).
    law: str
    #: k_a (navigation) or k_i (formation).
    gain: float
    #: Repulsive gain k_r of r(beta).
    k_r: float
    #: Join point c of r(beta) between k_r/beta and the quintic.
    c: float
    #: Band edge d of r(beta): it vanishes for beta >= d.
    d: float
    #: Body radius r0 of every robot (formation).
    robot_radius: float


@dataclass(frozen=True)
class Settings:
    """Where and how this agent joins its run, read by :meth:`from_env`."""

    #: The robot's id, as in the config (``SWARM_ROBOT_ID``).
    robot_id: int
    #: The robot's index in the config, from 0: its event id towards the world.
    robot_index: int
    #: The number of robots in the run (``SWARM_ROBOTS``).
    robots: int
    #: The run's iceoryx2 file prefix (``SWARM_IOX_PREFIX``).
    iox_prefix: str
    #: The run's iceoryx2 root directory (``SWARM_IOX_ROOT``).
    iox_root: str
    #: ``iceoryx2``, ``iceoryx2-events`` or ``uds`` (``SWARM_TRANSPORT``).
    transport: str
    #: ``event``, ``spin`` or ``adaptive`` (``SWARM_WAIT``).
    wait: str
    #: Seconds of simulated time per tick (``SWARM_DT``).
    dt: float
    #: Absolute path of the run's config file (``SWARM_CONFIG``), or None if not given.
    config: Optional[str]
    #: The paper controller's parameters, or None when ``SWARM_LAW`` is not set.
    law: Optional[Law]
    #: The robot's parameters (``SWARM_PARAMS``, a JSON object): the config's
    #: ``[agent] params`` with the robot's own ``params`` over them; empty without any.
    params: Dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_env(cls, env: Optional[Mapping[str, str]] = None) -> "Settings":
        """Reads the settings from ``env`` (default: ``os.environ``).

        Raises :class:`EnvError` naming the variable that is missing or unreadable.
        """
        env = os.environ if env is None else env

        def get(name: str) -> str:
            value = env.get(name)
            if value is None or value == "":
                raise EnvError(f"environment variable {name} is not set "
                               "(agents are started by `supervisor run`)")
            return value

        def number(name: str, kind):
            value = get(name)
            try:
                return kind(value)
            except ValueError:
                raise EnvError(f"environment variable {name}={value!r} is not "
                               f"{'an integer' if kind is int else 'a number'}") from None

        def choice(name: str, allowed) -> str:
            value = get(name)
            if value not in allowed:
                raise EnvError(f"environment variable {name}={value!r} is not one of "
                               f"{', '.join(allowed)}")
            return value

        params = {}
        if env.get("SWARM_PARAMS"):
            try:
                params = json.loads(env["SWARM_PARAMS"])
            except ValueError:
                params = None
            if not isinstance(params, dict):
                raise EnvError(f"environment variable SWARM_PARAMS={env['SWARM_PARAMS']!r} "
                               "is not a JSON object")
        law = None
        if env.get("SWARM_LAW"):
            law = Law(
                law=choice("SWARM_LAW", LAWS),
                gain=number("SWARM_GAIN", float),
                k_r=number("SWARM_K_R", float),
                c=number("SWARM_C", float),
                d=number("SWARM_D", float),
                robot_radius=number("SWARM_ROBOT_RADIUS", float),
            )
        return cls(
            robot_id=number("SWARM_ROBOT_ID", int),
            robot_index=number("SWARM_ROBOT_INDEX", int),
            robots=number("SWARM_ROBOTS", int),
            iox_prefix=get("SWARM_IOX_PREFIX"),
            iox_root=get("SWARM_IOX_ROOT"),
            transport=choice("SWARM_TRANSPORT", TRANSPORTS),
            wait=choice("SWARM_WAIT", WAIT_MODES) if env.get("SWARM_WAIT") else "event",
            dt=number("SWARM_DT", float),
            config=env.get("SWARM_CONFIG") or None,
            law=law,
            params=params,
        )
