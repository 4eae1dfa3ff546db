//! Malformed bytes sent into a running Unix-socket run, and the check that an agent
//! survives them: the run converges to the undisturbed trajectory and its log names what it
//! refused.

use std::path::Path;
use std::time::Duration;

use super::Sandbox;

/// Sends agent `index` of the Unix-socket run under `root` `count` malformed observation
/// datagrams (too short, a partial entry, a header counting entries it does not hold) once
/// its socket exists and the run is going; returns how many were sent.
pub fn garbage_to_agent(root: &Path, index: usize, count: usize) -> usize {
    use swarm::wire::messages::{Neighbour, ObservationHeader};
    let socket = root.join("uds").join(format!("a{index}"));
    let until = std::time::Instant::now() + Duration::from_secs(60);
    while !socket.exists() {
        assert!(
            std::time::Instant::now() < until,
            "{} never appeared",
            socket.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500)); // the run is going
    let header = std::mem::size_of::<ObservationHeader>();
    let entry = std::mem::size_of::<Neighbour>();
    let rogue = std::os::unix::net::UnixDatagram::unbound().unwrap();
    for k in 0..count {
        let bytes = match k % 3 {
            0 => vec![0xab; header - 1],
            1 => vec![0u8; header + entry / 2],
            _ => {
                let mut b = vec![0u8; header + entry];
                b[..header].fill(0xff); // every field, the entry count included, all ones
                b
            }
        };
        rogue.send_to(&bytes, &socket).expect("send garbage");
    }
    count
}

/// Every agent log of the run in `out`, concatenated.
pub fn logs_text(out: &Path) -> String {
    let mut text = String::new();
    for entry in std::fs::read_dir(out.join("logs")).unwrap().flatten() {
        if entry.file_name().to_string_lossy().starts_with("agent-") {
            text += &std::fs::read_to_string(entry.path()).unwrap_or_default();
        }
    }
    text
}

/// Runs `config` over Unix sockets, paced, floods agent 0 with malformed observations while
/// it goes (thousands, from a blocking socket: its queue of ten datagrams stays full for
/// several ticks, so the world's own observations meet a full queue), and checks that the run converged to `reference`'s trajectory and that an agent's
/// log says `logged`.
pub fn agent_survives_garbage(tag: &str, config: &Path, reference: &Sandbox, logged: &str) {
    let mut sb = Sandbox::new(tag);
    spawn_paced_uds(&mut sb, config);
    garbage_to_agent(&sb.root, 0, 3000);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let logs = logs_text(&sb.out);
    assert!(
        logs.contains(logged),
        "no agent logged the garbage:\n{logs}"
    );
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert!(a == b, "the garbage changed the trajectory");
    sb.assert_clean();
}

/// Starts `supervisor run CONFIG --transport uds --pace 2` in `sb`: a run slow enough that
/// a test can send it bytes while it goes.
pub fn spawn_paced_uds(sb: &mut Sandbox, config: &Path) {
    sb.spawn(&[
        "run",
        config.to_str().unwrap(),
        "--transport",
        "uds",
        "--pace",
        "2",
    ]);
}
