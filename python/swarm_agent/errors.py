"""Why an agent could not join its run or stopped serving it: every message names what
failed (the variable, the service, the port) and, once known, the robot."""


class AgentError(Exception):
    """Base class of every failure of this module."""


class EnvError(AgentError):
    """A ``SWARM_*`` environment variable is missing or cannot be read."""


class TransportError(AgentError):
    """The transport named by ``SWARM_TRANSPORT`` is one this module does not speak, or
    the bindings it needs are missing."""


class ConnectError(AgentError):
    """A service, port or socket of the run could not be opened."""


class LinkError(AgentError):
    """A receive, send, notification or wait failed while serving the run."""


class ControllerError(AgentError):
    """The user's controller raised, or returned something that is not a finite-size
    ``(vx, vy)`` pair, while answering a tick."""
