"""Rendezvous as a Python agent: each robot moves towards the mean of its communicating
neighbours' positions, each shifted by the desired offset c_ij (examples/rendezvous.rs in
Python, in the same order of operations, so it writes the same trajectory)."""
import sys

from swarm_agent import run

GAIN = float(sys.argv[sys.argv.index("--gain") + 1]) if "--gain" in sys.argv else 1.0


def rendezvous(obs):
    """u_i = GAIN * (mean over N_i of (q_j + c_ij) - q_i)."""
    (x, y), sx, sy, n = obs.position, 0.0, 0.0, 0.0
    for robot in obs.neighbours():
        sx += robot.position[0] + robot.offset[0] - x
        sy += robot.position[1] + robot.offset[1] - y
        n += 1.0
    return (0.0, 0.0) if n == 0.0 else (sx * (GAIN / n), sy * (GAIN / n))


run(rendezvous)
