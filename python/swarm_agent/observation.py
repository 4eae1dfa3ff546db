"""What a controller is given each tick: plain Python copies of the world's observation.

The same shape as the Rust API's ``swarm::agent::Observation``: the robot's id, the tick
and its time, its own position, its goal if it has one, and the entries in the world's
order (obstacles by index, then robots by index). Values are Python floats read from the
message exactly as the world wrote them, so a controller computing in the Rust order of
operations gets the Rust agent's bits.
"""

from typing import Iterator, List, Optional, Sequence, Tuple

from .wire import (FLAG_COMMUNICATION, FLAG_DOUBLE_INTEGRATOR, FLAG_OBSTACLE, FLAG_SELF,
                   FLAG_SENSED, FLAG_UNICYCLE)

Point = Tuple[float, float]


class Entry:
    """One thing the robot may know: a communication neighbour, a sensed robot or a sensed
    obstacle (a ``Neighbour`` of docs/PROTOCOL.md §3)."""

    __slots__ = ("id", "flags", "position", "radius", "offset")

    def __init__(self, id: int, flags: int, position: Point, radius: float, offset: Point):
        #: Robot id as in the config, or the obstacle's index from 0.
        self.id = id
        #: ``FLAG_*`` bits saying why the entry is here.
        self.flags = flags
        #: The robot's position or the obstacle's centre, ``(x, y)``.
        self.position = position
        #: The obstacle's radius, or the robot's body radius.
        self.radius = radius
        #: Desired ``q_i - q_j`` (c_ij) for a communication neighbour, else ``(0.0, 0.0)``.
        self.offset = offset

    @classmethod
    def from_wire(cls, n) -> "Entry":
        """Copies a ctypes ``Neighbour`` (in shared memory or a datagram) into an Entry."""
        p = n.position
        o = n.offset
        return cls(n.id, n.flags, (p[0], p[1]), n.radius, (o[0], o[1]))

    @property
    def is_communication(self) -> bool:
        """Whether the robot is in the communication set N_i."""
        return self.flags & FLAG_COMMUNICATION != 0

    @property
    def is_sensed(self) -> bool:
        """Whether the robot or obstacle is inside the sensing threshold (beta < d)."""
        return self.flags & FLAG_SENSED != 0

    @property
    def is_obstacle(self) -> bool:
        """Whether the entry is an obstacle rather than a robot."""
        return self.flags & FLAG_OBSTACLE != 0

    @property
    def is_motion(self) -> bool:
        """Whether the entry is a sensed robot's motion entry (its heading or velocity)."""
        return (self.flags & (FLAG_UNICYCLE | FLAG_DOUBLE_INTEGRATOR) != 0
                and self.flags & FLAG_SELF == 0)

    @property
    def heading(self) -> Optional[Point]:
        """A unicycle's heading (cos theta, sin theta), from a motion or self entry; else None."""
        return self.offset if self.flags & FLAG_UNICYCLE else None

    @property
    def velocity(self) -> Optional[Point]:
        """A double integrator's velocity, from a motion or self entry; else None."""
        return self.offset if self.flags & FLAG_DOUBLE_INTEGRATOR else None

    def __repr__(self) -> str:
        return (f"Entry(id={self.id}, flags={self.flags}, position={self.position}, "
                f"radius={self.radius}, offset={self.offset})")


class Observation:
    """Everything robot i knows at tick k: its own state and the entries the world chose
    for it (its communication set and whatever is inside its sensing threshold)."""

    __slots__ = ("robot", "tick", "time", "position", "goal", "entries", "sent_ns")

    def __init__(self, robot: int, tick: int, time: float, position: Point,
                 goal: Optional[Point], entries: List[Entry], sent_ns: int = 0):
        #: The robot's id, as in the config.
        self.robot = robot
        #: The tick k this observation belongs to (the command echoes it).
        self.tick = tick
        #: Simulated time k * dt.
        self.time = time
        #: The robot's own position q_i(k), ``(x, y)``.
        self.position = position
        #: The navigation goal ``(x, y)``, or None for a formation robot.
        self.goal = goal
        #: Every entry, in the world's order (obstacles by index, then robots by index).
        self.entries = entries
        #: CLOCK_MONOTONIC ns when the world sent it (latency only).
        self.sent_ns = sent_ns

    @classmethod
    def from_wire(cls, robot: int, dt: float, header, entries: Sequence) -> "Observation":
        """Copies a ctypes ``ObservationHeader`` and its ``Neighbour`` entries."""
        p = header.position
        goal = (header.goal[0], header.goal[1]) if header.has_goal == 1 else None
        tick = header.tick
        return cls(robot, tick, tick * dt, (p[0], p[1]), goal,
                   [Entry.from_wire(n) for n in entries], header.sent_ns)

    def neighbours(self) -> Iterator[Entry]:
        """The robots of the communication set N_i, with their desired offsets."""
        return (e for e in self.entries
                if e.flags & (FLAG_COMMUNICATION | FLAG_OBSTACLE) == FLAG_COMMUNICATION)

    def sensed_robots(self) -> Iterator[Entry]:
        """The robots inside the sensing threshold (beta < d)."""
        return (e for e in self.entries
                if e.flags & (FLAG_SENSED | FLAG_OBSTACLE) == FLAG_SENSED)

    def obstacles(self) -> Iterator[Entry]:
        """The obstacles inside the sensing threshold."""
        return (e for e in self.entries if e.flags & FLAG_OBSTACLE)

    def sensed_motions(self) -> Iterator[Entry]:
        """The motion entries of the robots it senses, in the world's order: each with the
        robot's ``id``, its ``position`` as its robot entry has it, and its ``heading``
        (unicycles) or ``velocity`` (double integrators), as of the tick the observation
        shows. None in a single-integrator run, and none for a robot left out."""
        return (e for e in self.entries if e.is_motion)

    def motion_of(self, id: int) -> Optional[Entry]:
        """The motion entry of the sensed robot ``id``, or None when it is not sensed."""
        return next((e for e in self.sensed_motions() if e.id == id), None)

    def own(self) -> Optional[Entry]:
        """The robot's self entry (its heading or velocity; docs/PROTOCOL.md §3), or None
        for a single integrator."""
        return next((e for e in reversed(self.entries) if e.flags & FLAG_SELF), None)

    def __repr__(self) -> str:
        return (f"Observation(robot={self.robot}, tick={self.tick}, time={self.time}, "
                f"position={self.position}, goal={self.goal}, entries={self.entries})")
