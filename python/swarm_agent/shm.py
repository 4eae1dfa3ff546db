"""The agent's end of the control loop over iceoryx2 shared memory, event path
(``--transport iceoryx2-events``): the Python twin of ``serve_events`` in the Rust agent.

The node lives in the run's own namespace (prefix, root, dead-node scans off, as
``transport::namespace::Namespace::config`` sets them). Ports open in the protocol's order
(docs/PROTOCOL.md §4): wake listener, observation subscriber, world-wake notifier, and last
the command publisher, which the world takes for "this agent is ready". Waiting follows the
drain-then-wait rule of §5, because iceoryx2 0.10 can drop a wake-up that arrives while a
listener drains.
"""

from typing import Callable, Optional

from .errors import ConnectError, LinkError, Refusals, TransportError
from .wire import Command, Neighbour, ObservationHeader

try:
    import iceoryx2 as iox
except ImportError as e:  # pragma: no cover - depends on the venv
    iox = None
    _IMPORT_ERROR: Optional[ImportError] = e
else:
    _IMPORT_ERROR = None

#: How long one blocking wait lasts before the agent looks for a stop request or a world
#: that went away (seconds).
STOP_CHECK = 0.1


def config(prefix: str, root: str):
    """The iceoryx2 config of a run's namespace, like ``Namespace::config`` in Rust.

    Built in code from ``iceoryx2.config.default()``: ``global_cfg.prefix`` (a
    ``FileName``), ``global_cfg.root_path`` (a ``Path``, with a trailing ``/``) and the three
    dead-node scans off (the supervisor cleans dead nodes itself; with the scans on, every
    node creation and service open walks every node of the run).
    """
    if iox is None:
        raise TransportError(f"the iceoryx2 Python bindings are not installed ({_IMPORT_ERROR}); "
                             "pip install ./python")
    if not prefix or not all(c.isascii() and (c.isalnum() or c == "_") for c in prefix):
        raise ConnectError(f"iceoryx2 prefix {prefix!r} must be non-empty letters, digits and _")
    cfg = iox.config.default()
    g = cfg.global_cfg
    try:
        g.prefix = iox.FileName.new(prefix)
        g.root_path = iox.Path.new(root if root.endswith("/") else root + "/")
    except Exception as e:
        raise ConnectError(f"iceoryx2 namespace prefix={prefix!r} root={root!r}: {e!r}") from e
    g.node.cleanup_dead_nodes_on_creation = False
    g.node.cleanup_dead_nodes_on_destruction = False
    g.service.cleanup_dead_nodes_on_open = False
    return cfg


class ShmLink:
    """Robot ``robot_id``'s ports on the run's iceoryx2 services, event path."""

    def __init__(self, robot_id: int, robot_index: int, prefix: str, root: str):
        """Creates the node ``agent-<id>`` and opens the ports in the protocol's order.

        Raises :class:`ConnectError` naming the service or port that failed.
        """
        self.robot = robot_id
        #: Observation samples whose header disagrees with their length, dropped and counted.
        self.refused = Refusals(robot_id)
        cfg = config(prefix, root)
        iox.set_log_level(iox.LogLevel.Error)
        self._closed = False
        self._ports = []  # everything to release, in opening order
        disabled = iox.SignalHandlingMode.Disabled  # Python's own handlers stay in charge
        node_name = f"agent-{robot_id}"
        self.node = self._step(f"iceoryx2 node {node_name!r} in prefix {prefix!r}", lambda: (
            iox.NodeBuilder.new().name(iox.NodeName.new(node_name)).config(cfg)
            .signal_handling_mode(disabled).create(iox.ServiceType.Ipc)))
        wake_name = f"swarm/agent/{robot_id}/wake"
        wake_service = self._event(wake_name)
        self.wake = self._step(f"listener of {wake_name}",
                               lambda: wake_service.listener_builder().create())
        obs_name = f"swarm/agent/{robot_id}/obs"
        self.obs_service = self._step(f"open {obs_name}", lambda: (
            self.node.service_builder(iox.ServiceName.new(obs_name))
            .publish_subscribe(iox.Slice[Neighbour]).user_header(ObservationHeader).open()))
        self.observations = self._step(f"subscriber of {obs_name}",
                                       lambda: self.obs_service.subscriber_builder().create())
        world_name = "swarm/world/wake"
        world_service = self._event(world_name)
        self.world_wake = self._step(f"notifier of {world_name}", lambda: (
            world_service.notifier_builder().default_event_id(iox.EventId.new(robot_index))
            .create()))
        cmd_name = f"swarm/agent/{robot_id}/cmd"
        cmd_service = self._step(f"open {cmd_name}", lambda: (
            self.node.service_builder(iox.ServiceName.new(cmd_name))
            .publish_subscribe(Command).open()))
        self.commands = self._step(
            f"publisher of {cmd_name} (is another process publishing as robot {robot_id}?)",
            lambda: cmd_service.publisher_builder().create())
        self.waitset = self._step("WaitSet", lambda: (
            iox.WaitSetBuilder.new().signal_handling_mode(disabled).create(iox.ServiceType.Ipc)))
        self._guard = self._step("attach the wake listener to the WaitSet",
                                 lambda: self.waitset.attach_notification(self.wake))
        self._timeout = iox.Duration.from_secs_f64(STOP_CHECK)
        self._seen_world = False

    def _step(self, what: str, make):
        """Runs one opening step, keeping its result for :meth:`close`; on failure closes
        what was opened and raises a :class:`ConnectError` naming the step and the robot."""
        try:
            made = make()
        except Exception as e:
            self.close()
            raise ConnectError(f"robot {self.robot}: {what}: {type(e).__name__}: {e}") from e
        self._ports.append(made)
        return made

    def _event(self, name: str):
        """Opens the event service ``name``."""
        return self._step(f"open {name}", lambda: (
            self.node.service_builder(iox.ServiceName.new(name)).event().open()))

    def _drain(self) -> int:
        """Takes every pending wake-up until a ``try_wait`` finds none; returns how many."""
        total = 0
        while True:
            try:
                found = len(self.wake.try_wait())
            except Exception as e:
                raise LinkError(f"robot {self.robot}: drain swarm/agent/{self.robot}/wake: "
                                f"{e!r}") from e
            if found == 0:
                return total
            total += found

    def _answer_all(self, answer: Callable) -> int:
        """Answers every observation waiting with ``answer(header, entries) -> Command``,
        publishes each command and wakes the world after each; returns how many."""
        served = 0
        while True:
            try:
                sample = self.observations.receive()
            except Exception as e:
                raise LinkError(f"robot {self.robot}: receive on swarm/agent/{self.robot}/obs: "
                                f"{e!r}") from e
            if sample is None:
                return served
            try:
                header = sample.user_header().contents
                # Not sample.payload().len(): in the 0.10 bindings it counts bytes, not
                # elements (iceoryx2 issue #1533). The sample header counts elements.
                n = sample.header.number_of_elements
                if n != header.entries:
                    self.refused.record("observation sample", f"tick {header.tick} holds {n} "
                                        f"entries but its header says {header.entries}")
                    continue
                entries = (Neighbour * n).from_address(sample.payload_ptr) if n else ()
                command = answer(header, entries)
            finally:
                sample.delete()
            try:
                self.commands.send_copy(command)
                self.world_wake.notify()
            except Exception as e:
                raise LinkError(f"robot {self.robot}: send on swarm/agent/{self.robot}/cmd or "
                                f"notify swarm/world/wake: {e!r}") from e
            served += 1

    def _world_gone(self) -> bool:
        """Whether the world dropped its observation publisher (it stopped cleanly)."""
        publishers = self.obs_service.dynamic_config.number_of_publishers
        if publishers > 0:
            self._seen_world = True
        return self._seen_world and publishers == 0

    def serve(self, answer: Callable, stopped: Callable[[], bool]) -> None:
        """Answers observations until ``stopped()`` or the world goes away."""
        while True:
            # Settle: drain, then serve, until one pass finds neither (docs/PROTOCOL.md §5).
            while True:
                notified = self._drain()
                if self._answer_all(answer) == 0 and notified == 0:
                    break
            if stopped():
                return
            try:
                fired, result = self.waitset.wait_and_process_with_timeout(self._timeout)
            except Exception as e:
                raise LinkError(f"robot {self.robot}: wait on swarm/agent/{self.robot}/wake: "
                                f"{e!r}") from e
            if result in (iox.WaitSetRunResult.TerminationRequest,
                          iox.WaitSetRunResult.Interrupt) and stopped():
                return
            if not fired and (stopped() or self._world_gone()):
                return

    def close(self) -> None:
        """Releases every port, newest first (the command publisher before the rest, so
        the world sees the robot absent at once), then the node. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for item in reversed(self._ports):  # the WaitSet's guard first, then the publisher
            delete = getattr(item, "delete", None)
            if delete is not None:
                try:
                    delete()
                except Exception:
                    pass
        self._ports.clear()
        for name in ("_guard", "waitset", "commands", "world_wake", "observations",
                     "obs_service", "wake", "node"):
            self.__dict__.pop(name, None)
