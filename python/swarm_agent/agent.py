"""``run(controller)``: join the run the supervisor started this process for, answer every
observation with the controller's velocity, and return when the run is over."""

import atexit
import signal
import time
from typing import Callable, Optional, Sequence, Union

from .env import Settings
from .errors import ControllerError, TransportError
from .observation import Observation
from .wire import Command

#: A controller: a function of an Observation, or an object with a ``velocity`` method.
Controller = Union[Callable[[Observation], Sequence[float]], object]


class _Stop:
    """SIGTERM/SIGINT latch: the handlers only set a flag, the link looks at it between
    waits (each wait lasts at most its ``STOP_CHECK``), so a stop takes effect within
    about 0.1 s, between two ticks, never in the middle of an answer."""

    def __init__(self):
        self.requested = False
        self._previous = {}

    def install(self) -> None:
        """Installs the handlers (only possible in the main thread; elsewhere a stop has to
        come from the world going away)."""
        for sig in (signal.SIGTERM, signal.SIGINT):
            try:
                self._previous[sig] = signal.signal(sig, self._handle)
            except ValueError:
                pass

    def _handle(self, signum, frame) -> None:
        self.requested = True

    def finish(self, clean: bool) -> None:
        """Hands the signals back when ``run`` ends: a handler the program had is put back.

        SIGTERM where the program had none stays handled. A run usually ends because the
        world went away, and the supervisor's SIGTERM follows a moment later, while this
        process is on its way out. Python's default for SIGTERM would then turn a clean exit
        into death by signal (and lose what stdout still buffers). So after a clean end,
        SIGTERM exits with status 0 (``SystemExit``). After a failure it is ignored, so the
        failure's own exit status reaches the supervisor. From the interpreter's exit on, it is
        ignored in either case (:func:`_ignore_stop_while_exiting`).
        """
        for sig, previous in self._previous.items():
            if sig == signal.SIGTERM and previous in (signal.SIG_DFL, None):
                signal.signal(sig, _exit_on_stop if clean else signal.SIG_IGN)
            elif previous is not None:
                signal.signal(sig, previous)
        self._previous.clear()

    def __call__(self) -> bool:
        return self.requested


def _exit_on_stop(signum, frame) -> None:
    """SIGTERM after a clean end of ``run``: the supervisor's stop, so exit 0."""
    raise SystemExit(0)


@atexit.register
def _ignore_stop_while_exiting() -> None:
    """While the interpreter exits, SIGTERM is ignored instead of handled: Python puts the
    default action back for signals with Python handlers as it tears down, and a stop in
    that last moment would still kill a process that is ending anyway. Registered when the
    module is imported, so it runs after the exit hooks registered later by the program."""
    if signal.getsignal(signal.SIGTERM) is _exit_on_stop:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _velocity_function(controller: Controller) -> Callable[[Observation], Sequence[float]]:
    """The function to call each tick: ``controller.velocity`` if it has one, else itself."""
    method = getattr(controller, "velocity", None)
    if callable(method):
        return method
    if callable(controller):
        return controller
    raise TypeError("controller must be a function of an Observation or have a "
                    "velocity(observation) method")


def open_link(settings: Settings):
    """Opens the transport ``settings.transport`` for the settings' robot.

    Raises :class:`TransportError` for ``iceoryx2`` (the futex wake path) and
    :class:`~swarm_agent.errors.ConnectError` when a service, port or socket cannot be
    opened.
    """
    if settings.transport == "iceoryx2-events":
        from .shm import ShmLink
        return ShmLink(settings.robot_id, settings.robot_index, settings.iox_prefix,
                       settings.iox_root)
    if settings.transport == "uds":
        from .uds import UdsLink
        return UdsLink(settings.robot_id, settings.robot_index, settings.iox_root)
    raise TransportError(
        f"robot {settings.robot_id}: SWARM_TRANSPORT={settings.transport!r}: the Python agent "
        "speaks iceoryx2-events and uds; the default iceoryx2 transport wakes agents through "
        "futex words counted down by atomic compare-and-swap in a shared file, which Python "
        "cannot do. Run with `--transport iceoryx2-events` or `--transport uds`.")


def run(controller: Controller, settings: Optional[Settings] = None) -> int:
    """Serves this process's robot until the run is over; returns the ticks answered.

    ``controller`` is a function ``f(observation) -> (vx, vy)`` or an object with a
    ``velocity(observation)`` method of that shape. ``settings`` defaults to
    :meth:`Settings.from_env`. Each observation is answered with a command echoing its
    tick, with ``observation_received_ns`` and ``sent_ns`` from ``time.monotonic_ns()``
    (CLOCK_MONOTONIC, the world's clock) and the world woken after each command.

    Returns normally when the process gets SIGTERM or SIGINT, or when the world stops;
    a SIGTERM after that exits the program with status 0 (see ``_Stop.finish``); raises an :class:`~swarm_agent.errors.AgentError` naming what failed otherwise (the
    controller's own exception becomes a :class:`ControllerError` naming robot and tick).
    """
    settings = Settings.from_env() if settings is None else settings
    velocity = _velocity_function(controller)
    robot, dt = settings.robot_id, settings.dt
    answered = 0

    def answer(header, entries) -> Command:
        nonlocal answered
        received = time.monotonic_ns()
        tick = header.tick
        try:
            observation = Observation.from_wire(robot, dt, header, entries)
            vx, vy = velocity(observation)
            vx, vy = float(vx), float(vy)
        except Exception as e:
            raise ControllerError(f"robot {robot}: controller failed at tick {tick}: "
                                  f"{type(e).__name__}: {e}") from e
        answered += 1
        return Command(tick, (vx, vy), received, time.monotonic_ns())

    stop = _Stop()
    stop.install()
    clean = False
    try:
        link = open_link(settings)
        try:
            link.serve(answer, stop)
        finally:
            link.close()
        clean = True
    finally:
        stop.finish(clean)
    return answered

