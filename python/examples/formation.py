"""The paper's control laws as a Python agent: formation law (8) and the navigation law,
turned into a unicycle's or double integrator's command when the observation's self entry
says the robot is one (docs/guides/world.md).

Every expression keeps the operand order of swarm-agent/src/math/control.rs, potential.rs
and drive.rs (IEEE arithmetic is not associative), so a run with these agents writes the
very trajectory.csv the Rust agents write.
"""

import sys

from swarm_agent import FLAG_DOUBLE_INTEGRATOR, FLAG_UNICYCLE, Settings, run


def drive(u, obs, dt):
    """The command that makes the robot follow the velocity u (drive::command): u itself for
    a single integrator; (v, omega) = (h.u, h_perp.u / l) for a unicycle; (u - v)/dt for a
    double integrator."""
    own = obs.own()
    if own is None:
        return u
    if own.flags & FLAG_UNICYCLE:
        (hx, hy), (ux, uy) = own.offset, u
        return hx * ux + hy * uy, (-hy * ux + hx * uy) / own.radius
    if own.flags & FLAG_DOUBLE_INTEGRATOR:
        return (u[0] - own.offset[0]) / dt, (u[1] - own.offset[1]) / dt
    return u


class Repulsive:
    """r(beta): k_r/beta on (0, c), the C2 quintic in sigma = (d - beta)/(d - c) on [c, d)."""

    def __init__(self, k_r, c, d):
        self.k_r, self.c, self.d = k_r, c, d
        t = (d - c) / c
        scale = k_r / c
        self.a3 = scale * (t * t - 4.0 * t + 10.0)
        self.a4 = scale * (-2.0 * t * t + 7.0 * t - 15.0)
        self.a5 = scale * (t * t - 3.0 * t + 6.0)

    def d1(self, beta):
        """r'(beta)."""
        if beta < self.c:
            return -self.k_r / (beta * beta)
        if beta < self.d:
            span = self.d - self.c
            s, ds = (self.d - beta) / span, -1.0 / span
            return ds * s * s * (3.0 * self.a3 + s * (4.0 * self.a4 + s * 5.0 * self.a5))
        return 0.0


class PaperLaw:
    """Sec. VI law (8): u_i = -k_i sum_{N_i}(q_i - q_j - c_ij) - sum_{M_i} 2 r'(beta_ij)(q_i - q_j);
    Sec. V: u = -2 k_a (q - q*) - sum_o 2 r'(beta_o)(q - q_o)."""

    def __init__(self, law, dt):
        self.law, self.gain, self.r0 = law.law, law.gain, law.robot_radius
        self.r = Repulsive(law.k_r, law.c, law.d)
        self.dt = dt

    def velocity(self, obs):
        """The command for this observation: the law's velocity, driven."""
        return drive(self.law_velocity(obs), obs, self.dt)

    def law_velocity(self, obs):
        """The paper's velocity u."""
        (x, y) = obs.position
        if self.law == "navigation":
            gx, gy = obs.goal
            ux, uy = -2.0 * self.gain * (x - gx), -2.0 * self.gain * (y - gy)
            for o in obs.obstacles():
                if o.is_sensed:
                    dx, dy = x - o.position[0], y - o.position[1]
                    f = 2.0 * self.r.d1(dx * dx + dy * dy - o.radius * o.radius)
                    ux, uy = ux - f * dx, uy - f * dy
            return ux, uy
        ax = ay = rx = ry = 0.0
        for e in obs.entries:
            if e.is_obstacle:
                continue
            dx, dy = x - e.position[0], y - e.position[1]
            if e.is_communication:
                ax, ay = ax + (dx - e.offset[0]), ay + (dy - e.offset[1])
            if e.is_sensed:
                f = 2.0 * self.r.d1(dx * dx + dy * dy - 4.0 * self.r0 * self.r0)
                rx, ry = rx + f * dx, ry + f * dy
        return -self.gain * ax - rx, -self.gain * ay - ry


if __name__ == "__main__":
    settings = Settings.from_env()
    if settings.law is None:
        sys.exit("formation.py: SWARM_LAW is not set (the supervisor sets it for every agent)")
    run(PaperLaw(settings.law, settings.dt))
