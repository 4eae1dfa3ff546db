"""Why an agent could not join its run or stopped serving it: every message names what
failed (the variable, the service, the port) and, once known, the robot."""

import sys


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


class Refusals:
    """Malformed input from another process, dropped and counted, never fatal: logged to
    stderr (the agent's log) at the 1st, 2nd, 4th, 8th, … refusal, as the Rust agent does,
    so that a flood cannot fill the log."""

    def __init__(self, robot: int):
        self.robot = robot
        #: Inputs refused so far.
        self.total = 0

    def record(self, what: str, reason: object) -> None:
        """Counts one refused input (``what`` names it) and logs it if the count is a
        power of two."""
        self.total += 1
        if self.total & (self.total - 1) == 0:
            print(
                f"robot {self.robot}: refused a malformed {what} ({self.total} so far): {reason}",
                file=sys.stderr,
                flush=True,
            )
