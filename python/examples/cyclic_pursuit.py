"""Cyclic pursuit: u_i = k R(theta) (q_{i+1} - q_i), robot i chasing the one robot it hears
(configs/cyclic-pursuit-python.toml: a directed ring, k and theta in [agent] params)."""
import math

from swarm_agent import Settings, run

PARAMS = Settings.from_env().params
K, C, S = PARAMS["k"], math.cos(PARAMS["theta"]), math.sin(PARAMS["theta"])


def pursue(obs):
    """Turn the vector to the pursued robot by theta and scale it by k."""
    (x, y), (leader,) = obs.position, list(obs.neighbours())
    dx, dy = leader.position[0] - x, leader.position[1] - y
    return (K * (C * dx - S * dy), K * (S * dx + C * dy))


run(pursue)
