//! The stop flag in front of iceoryx2's signal handlers (`swarm::ops::signals::chain`, put
//! there by `swarm::transport::iox::node`): a SIGTERM sets the flag that the agents and the
//! world look at on every tick, and still reaches iceoryx2, whose waits must keep returning
//! on a termination request. Its own test binary: the signal is raised in this process.

use std::time::Duration;

use swarm::transport::namespace::Namespace;

/// Removes the test's namespace however the test ends.
struct Cleanup(Namespace);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = swarm::transport::iox::remove_namespace(&self.0);
    }
}

#[test]
fn a_sigterm_after_the_node_sets_the_flag_and_still_reaches_iceoryx2() {
    let ns = Namespace {
        prefix: format!("swt_stop{}_", std::process::id()),
        root: swarm::transport::namespace::runtime_dir()
            .join(format!("swt_stop{}", std::process::id())),
    };
    let cleanup = Cleanup(ns.clone());
    let node = swarm::transport::iox::node(&ns, "stop-flag").expect("node");
    assert!(
        swarm::ops::signals::chained(),
        "node() puts the flag in front"
    );
    assert!(!swarm::transport::iox::stop_requested());
    assert!(node.wait(Duration::ZERO).is_ok(), "no request yet");

    // SAFETY: raise only runs the handlers installed above; none of them ends the process.
    assert_eq!(unsafe { libc::raise(libc::SIGTERM) }, 0);

    assert!(swarm::ops::signals::stop_requested(), "the flag is set");
    assert!(swarm::transport::iox::stop_requested());
    assert!(
        node.wait(Duration::ZERO).is_err(),
        "iceoryx2's handler ran too: its waits return on the request"
    );
    assert!(
        swarm::transport::iox::stop_requested(),
        "the request stays seen after iceoryx2 handed its record out"
    );
    drop(node);
    drop(cleanup);
    assert!(ns.shm_files().is_empty(), "{:?}", ns.shm_files());
    assert!(!ns.root.exists());
}
