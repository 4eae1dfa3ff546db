//! The benchmark's generated configs: a formation ring that never converges within the
//! case's ticks (every tick carries real work), and one robot sensing `k` obstacles for the
//! payload sweep.

/// A config with `n` robots that never converges within `ticks`: a ring formation (or, for
/// one robot, a navigation to a goal far away), so every tick carries real work. Agents
/// may take two minutes to connect (not measured): 64 Cyclone DDS processes on a loaded
/// 2-core machine took over the default 30 s.
pub(crate) fn workload(n: usize, ticks: u64) -> String {
    let head = format!(
        "version = 1\ndescription = \"bench workload, {n} robots\"\n[run]\ndt = 0.001\nmax_ticks = {ticks}\nconnect_timeout_s = 120\n[repulsive]\nk_r = 1e-6\nd = 0.01\n[convergence]\ntolerance = 1e-300\nspeed_tolerance = 1e-300\nhold_time = 1.0\n"
    );
    if n == 1 {
        return head + "[navigation]\nk_a = 0.001\nstart = [0.0, 0.0]\ngoal = [1000.0, 0.0]\n";
    }
    let mut s = head + "[formation]\nrobot_radius = 0.01\ngain = 1.0\n";
    let radius = n as f64 * 0.2;
    let at = |k: usize, r: f64, phase: f64| {
        let a = std::f64::consts::TAU * k as f64 / n as f64 + phase;
        [r * a.cos(), r * a.sin()]
    };
    for k in 0..n {
        let p = at(k, radius, 0.0);
        s += &format!(
            "[[formation.robots]]\nid = {}\nstart = [{:?}, {:?}]\n",
            k + 1,
            p[0],
            p[1]
        );
    }
    for k in 0..n {
        let j = (k + 1) % n;
        if n == 2 && k == 1 {
            break;
        }
        let (a, b) = (at(k, radius * 0.5, 0.3), at(j, radius * 0.5, 0.3));
        s += &format!(
            "[[formation.edges]]\nrobots = [{}, {}]\noffset = [{:?}, {:?}]\n",
            k + 1,
            j + 1,
            a[0] - b[0],
            a[1] - b[1]
        );
    }
    s
}

/// One robot whose every observation carries `k` obstacles: all within the sensing
/// threshold, none near enough to matter, so each tick moves `k` entries each way.
pub(crate) fn payload_workload(k: usize, ticks: u64) -> String {
    let mut s = format!(
        "version = 1\ndescription = \"bench payload, {k} entries\"\n[run]\ndt = 0.001\nmax_ticks = {ticks}\nconnect_timeout_s = 120\n[repulsive]\nk_r = 1e-9\nd = 1e6\n[convergence]\ntolerance = 1e-300\nspeed_tolerance = 1e-300\nhold_time = 1.0\n[navigation]\nk_a = 0.001\nstart = [-10.0, -10.0]\ngoal = [-1000.0, -10.0]\n"
    );
    let side = (k as f64).sqrt().ceil() as usize;
    for j in 0..k {
        s += &format!(
            "[[obstacles]]\ncenter = [{}.0, {}.0]\nradius = 0.1\n",
            j % side,
            j / side
        );
    }
    s
}
