"""``python -m swarm_agent --help``: how to write a controller with this package and how the
supervisor starts it. The package is a library; its programs are your scripts."""

import argparse
import sys
from typing import List, Optional

from .wire import PROTOCOL_VERSION

USAGE = f"""\
swarm_agent lets a Python program be one robot's agent in a swarm run: the supervisor
starts one process per robot, and swarm_agent.run(controller) answers each observation
with the velocity your controller returns, until the run ends.

A controller (save as my_controller.py):

    from swarm_agent import run

    def controller(obs):
        # obs.position (x, y); obs.goal (x, y) or None; obs.neighbours(),
        # obs.sensed_robots(), obs.obstacles(): entries with .position, .offset, ...
        x, y = obs.position
        return (-x, -y)  # (vx, vy)

    run(controller)

A config naming it (paths relative to the config file):

    [agent]
    command = ["../python/.venv/bin/python", "my_controller.py"]
    transports = ["iceoryx2-events", "uds"]

then: supervisor run my_config.toml

The environment the supervisor sets for every agent process (Settings.from_env() reads it):
  SWARM_ROBOT_ID       the robot's id in the config
  SWARM_ROBOT_INDEX    its 0-based index
  SWARM_ROBOTS         the number of robots in the run
  SWARM_PARAMS         the robot's params as a JSON object
  SWARM_IOX_PREFIX     the run's iceoryx2 file prefix
  SWARM_IOX_ROOT       the run's iceoryx2 root directory (also where the sockets are)
  SWARM_TRANSPORT      iceoryx2, iceoryx2-events or uds (this package: the last two)
  SWARM_WAIT           event, spin or adaptive
  SWARM_DT             seconds per tick
  SWARM_CONFIG         absolute path of the config file
  SWARM_LAW            navigation or formation, with SWARM_GAIN, SWARM_K_R, SWARM_C,
                       SWARM_D and SWARM_ROBOT_RADIUS (the paper's tasks)

The wire protocol (version {PROTOCOL_VERSION}) is docs/PROTOCOL.md in the swarm repository;
python/README.md there describes this package, and python/examples/ holds controllers.
"""


def main(argv: Optional[List[str]] = None) -> int:
    """Prints the usage (for ``--help``, or no arguments); 2 for any other argument."""
    parser = argparse.ArgumentParser(
        prog="python -m swarm_agent",
        description=USAGE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.parse_args(argv)
    parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
