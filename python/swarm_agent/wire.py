"""The messages of the tick protocol as ctypes structs (docs/PROTOCOL.md §3).

Each struct has the exact ``#[repr(C)]`` layout of its Rust twin in ``src/wire/messages.rs``
and the same iceoryx2 type name (its ``type_name()`` classmethod, which the iceoryx2 Python
bindings read through ``iceoryx2.get_type_name``): iceoryx2 compares name, size and
alignment when a port opens a service, so a mismatch is refused at open, never misread.
Also here: the Unix-socket transport's datagrams (``src/wire/uds.rs``). Native byte order.
"""

import ctypes
import struct

#: Entry flag: a robot of the communication set N_i (a formation neighbour).
FLAG_COMMUNICATION = 1
#: Entry flag: a robot or obstacle inside the sensing threshold (beta < d).
FLAG_SENSED = 2
#: Entry flag: the entry is an obstacle, not a robot.
FLAG_OBSTACLE = 4
#: Entry flag: the robot itself, with its motion state (unicycles and double integrators
#: only; always the last entry).
FLAG_SELF = 8
#: Entry flag: a unicycle; ``offset`` is its heading (cos theta, sin theta). With FLAG_SELF
#: the robot itself (``radius`` the point offset l; the command means (v, omega)); without
#: it a sensed robot's motion entry (``radius`` its body radius).
FLAG_UNICYCLE = 16
#: Entry flag: a double integrator; ``offset`` is its velocity. With FLAG_SELF the robot
#: itself (the command means an acceleration); without it a sensed robot's motion entry.
FLAG_DOUBLE_INTEGRATOR = 32

#: The protocol version these layouts belong to (``transport::protocol::PROTOCOL_VERSION``).
PROTOCOL_VERSION = 1

Vec2 = ctypes.c_double * 2


class ObservationHeader(ctypes.Structure):
    """User header of ``swarm/agent/I/obs``: what robot I knows of itself (56 bytes)."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("position", Vec2),
        ("goal", Vec2),
        ("has_goal", ctypes.c_uint32),
        ("entries", ctypes.c_uint32),
        ("sent_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, as the Rust ``#[type_name]`` attribute gives it."""
        return "swarm::ObservationHeader"


class Neighbour(ctypes.Structure):
    """One entry of an observation's payload slice: a robot or an obstacle (48 bytes)."""

    _fields_ = [
        ("id", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("position", Vec2),
        ("radius", ctypes.c_double),
        ("offset", Vec2),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, as the Rust ``#[type_name]`` attribute gives it."""
        return "swarm::Neighbour"


class Command(ctypes.Structure):
    """Payload of ``swarm/agent/I/cmd``: the velocity answering one tick (40 bytes)."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("velocity", Vec2),
        ("observation_received_ns", ctypes.c_uint64),
        ("sent_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, as the Rust ``#[type_name]`` attribute gives it."""
        return "swarm::Command"


# The layout table of docs/PROTOCOL.md: (struct, size, {field: offset}).
_LAYOUTS = [
    (ObservationHeader, 56, {"tick": 0, "position": 8, "goal": 24, "has_goal": 40,
                             "entries": 44, "sent_ns": 48}),
    (Neighbour, 48, {"id": 0, "flags": 4, "position": 8, "radius": 24, "offset": 32}),
    (Command, 40, {"tick": 0, "velocity": 8, "observation_received_ns": 24, "sent_ns": 32}),
]
for _t, _size, _offsets in _LAYOUTS:
    assert ctypes.sizeof(_t) == _size and ctypes.alignment(_t) == 8, _t
    for _name, _offset in _offsets.items():
        assert getattr(_t, _name).offset == _offset, (_t, _name)

HEADER_SIZE = ctypes.sizeof(ObservationHeader)
ENTRY_SIZE = ctypes.sizeof(Neighbour)

#: Tag of an agent's hello datagram (``HELO``).
UDS_HELLO = 0x48454C4F
#: Tag of an agent's command datagram (``CMND``).
UDS_COMMAND = 0x434D4E44


class DecodeError(ValueError):
    """An observation datagram whose size does not fit its header (``wire::uds``)."""


def encode_hello(index: int) -> bytes:
    """An agent's hello datagram: tag ``HELO`` and its robot index (8 bytes)."""
    return struct.pack("=II", UDS_HELLO, index)


def encode_command(index: int, command: Command) -> bytes:
    """An agent's command datagram: tag ``CMND``, robot index, the command's 40 bytes."""
    return struct.pack("=II", UDS_COMMAND, index) + bytes(command)


def decode_observation(data: bytes):
    """Splits an observation datagram into its header and its entries (ctypes copies).

    Raises :class:`DecodeError` for a datagram shorter than a header, with a partial entry,
    or whose header counts another number of entries than it holds, as the world would.
    """
    n = len(data)
    if n < HEADER_SIZE or (n - HEADER_SIZE) % ENTRY_SIZE:
        raise DecodeError(f"observation datagram of {n} bytes is malformed")
    header = ObservationHeader.from_buffer_copy(data, 0)
    held = (n - HEADER_SIZE) // ENTRY_SIZE
    if header.entries != held:
        raise DecodeError(f"observation datagram says {header.entries} entries but holds {held}")
    entries = (Neighbour * held).from_buffer_copy(data, HEADER_SIZE) if held else ()
    return header, entries
