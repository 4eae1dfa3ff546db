"""The agent's end of the control loop over Unix datagram sockets (``--transport uds``):
the Python twin of the Rust agent's ``UdsAgent``.

Agent K binds ``<root>/uds/aK``, says hello to ``<root>/uds/world``, then answers each
observation datagram with a command datagram (docs/PROTOCOL.md §7).
"""

import errno
import os
import socket
from typing import Callable

from .errors import ConnectError, LinkError, Refusals
from .wire import decode_observation, encode_command, encode_hello, DecodeError

#: Receive timeout (seconds): how soon a stop request is seen while idle.
STOP_CHECK = 0.05
#: Largest observation datagram taken (the Rust agent's buffer, 512 KiB: any run of up to
#: 5,000 robots and obstacles, motion entries included; docs/PROTOCOL.md section 7).
MAX_DATAGRAM = 1 << 19


class UdsLink:
    """Robot ``robot_id``'s socket and the world's address."""

    def __init__(self, robot_id: int, robot_index: int, root: str):
        """Binds the agent's socket (replacing a stale one) and says hello to the world.

        Raises :class:`ConnectError` naming the socket path that failed.
        """
        self.robot = robot_id
        self.index = robot_index
        #: Malformed observation datagrams, dropped and counted (never fatal).
        self.refused = Refusals(robot_id)
        directory = os.path.join(root, "uds")
        self.path = os.path.join(directory, f"a{robot_index}")
        self.world = os.path.join(directory, "world")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        try:
            try:
                os.remove(self.path)
            except FileNotFoundError:
                pass
            self.sock.bind(self.path)
        except OSError as e:
            self.close()
            raise ConnectError(f"robot {robot_id}: bind {self.path}: {e}") from e
        self.sock.settimeout(STOP_CHECK)
        try:
            self.sock.sendto(encode_hello(robot_index), self.world)
        except OSError as e:
            self.close()
            raise ConnectError(f"robot {robot_id}: hello to {self.world}: {e}") from e

    def serve(self, answer: Callable, stopped: Callable[[], bool]) -> None:
        """Answers observation datagrams until ``stopped()`` or the world stops."""
        buf = bytearray(MAX_DATAGRAM)
        view = memoryview(buf)
        while not stopped():
            try:
                n = self.sock.recv_into(buf)
            except (socket.timeout, InterruptedError):
                if self._world_gone():
                    return
                continue
            except OSError as e:
                raise LinkError(f"robot {self.robot}: receive on {self.path}: {e}") from e
            try:
                header, entries = decode_observation(view[:n])
            except DecodeError as e:
                self.refused.record("observation datagram", e)
                continue
            command = answer(header, entries)
            try:
                self.sock.sendto(encode_command(self.index, command), self.world)
            except OSError as e:
                gone = e.errno in (errno.ENOENT, errno.ECONNREFUSED)
                if gone and (stopped() or self._world_gone()):
                    return
                raise LinkError(f"robot {self.robot}: send command to {self.world}: {e}") from e

    def _world_gone(self) -> bool:
        """Whether nobody listens on the world's socket any more (it stopped): a connect
        of a fresh datagram socket is refused, and nothing is sent to a live world."""
        probe = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        try:
            probe.connect(self.world)
        except (ConnectionRefusedError, FileNotFoundError):
            return True
        except OSError:
            return False
        finally:
            probe.close()
        return False

    def close(self) -> None:
        """Closes the socket (its file stays, as the Rust agent's does: a successor's bind
        replaces it and the supervisor removes the run's root). Idempotent."""
        self.sock.close()
