"""A Python program as one robot's agent in a ``swarm`` run.

The supervisor starts the program with ``SWARM_*`` environment variables
(:class:`Settings`); :func:`run` joins the run over ``iceoryx2-events`` (iceoryx2 shared
memory, one event per observation and per command) or ``uds`` (Unix datagram sockets) and
answers each :class:`Observation` with the controller's ``(vx, vy)``::

    from swarm_agent import run

    def controller(obs):
        return (0.0, 0.0)

    run(controller)

See python/README.md and docs/PROTOCOL.md.
"""

from .agent import open_link, run
from .env import Law, Settings
from .errors import (AgentError, ConnectError, ControllerError, EnvError, LinkError,
                     TransportError)
from .observation import Entry, Observation
from .wire import (FLAG_COMMUNICATION, FLAG_DOUBLE_INTEGRATOR, FLAG_OBSTACLE, FLAG_SELF,
                   FLAG_SENSED, FLAG_UNICYCLE, PROTOCOL_VERSION)

__all__ = [
    "run", "open_link", "Settings", "Law", "Observation", "Entry",
    "AgentError", "EnvError", "TransportError", "ConnectError", "LinkError",
    "ControllerError", "FLAG_COMMUNICATION", "FLAG_SENSED", "FLAG_OBSTACLE", "FLAG_SELF",
    "FLAG_UNICYCLE", "FLAG_DOUBLE_INTEGRATOR",
    "PROTOCOL_VERSION",
]
