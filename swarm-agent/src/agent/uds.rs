//! The agent's end of the control loop over Unix datagram sockets (the benchmark's baseline).

use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::agent::error::AgentError;
use crate::agent::message_reply::Replier;
use crate::transport::link::{self, AgentLink, WaitMode};
use crate::wire::messages::{Command, Neighbour, ObservationHeader};

type Result<T> = std::result::Result<T, AgentError>;

/// The agent's socket and the world's address.
pub(crate) struct UdsAgent {
    socket: UnixDatagram,
    world: PathBuf,
    index: u32,
    robot: u32,
    mode: WaitMode,
}

impl UdsAgent {
    /// Binds robot `robot`'s socket (at `index`) and says hello to the world.
    pub(crate) fn open(root: &Path, robot: u32, index: usize, mode: WaitMode) -> Result<Self> {
        crate::sys::signals::install();
        let socket_error = |what: String| {
            move |source| AgentError::Socket {
                robot,
                what,
                source,
            }
        };
        let path = crate::wire::names::uds_agent(root, index);
        let _ = std::fs::remove_file(&path);
        let socket =
            UnixDatagram::bind(&path).map_err(socket_error(format!("bind {}", path.display())))?;
        match mode {
            WaitMode::Spin => socket.set_nonblocking(true),
            // Bounded waits, so that SIGTERM is seen promptly.
            WaitMode::Event | WaitMode::Adaptive => {
                socket.set_read_timeout(Some(Duration::from_millis(50)))
            }
        }
        .map_err(socket_error(format!("set up {}", path.display())))?;
        let world = crate::wire::names::uds_world(root);
        socket
            .send_to(&crate::wire::uds::encode_hello(index as u32), &world)
            .map_err(socket_error(format!("hello to {}", world.display())))?;
        Ok(Self {
            socket,
            world,
            index: index as u32,
            robot,
            mode,
        })
    }
}

impl AgentLink for UdsAgent {
    type Error = AgentError;

    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let robot = self.robot;
        let mut buf = vec![0u8; crate::wire::uds::MAX_OBSERVATION_DATAGRAM];
        let mut replier = Replier::new(robot, self.index, "datagram");
        while !crate::sys::signals::stop_requested() {
            let received = match self.mode {
                WaitMode::Adaptive => spin_recv(&self.socket, &mut buf),
                _ => self.socket.recv(&mut buf),
            };
            match received {
                Ok(n) => {
                    let Some(out) = replier.reply(&buf[..n], respond)? else {
                        continue;
                    };
                    match send_retrying(&self.socket, out, &self.world) {
                        Ok(()) => {}
                        // The world answered an observation, so it was there: a socket no
                        // one holds any more (or one removed) is the world's end, which the
                        // supervisor judges; for the agent it is a normal end.
                        Err(e) if world_gone(&e) => {
                            tracing::info!(robot, cause = %e, "the world has gone; stopping");
                            return Ok(());
                        }
                        Err(source) => {
                            return Err(AgentError::Socket {
                                robot,
                                what: "send command".into(),
                                source,
                            })
                        }
                    }
                }
                Err(e) if crate::transport::socket::is_idle(&e) => {
                    if self.mode == WaitMode::Spin {
                        std::hint::spin_loop();
                    }
                }
                Err(source) => {
                    return Err(AgentError::Socket {
                        robot,
                        what: "receive observation".into(),
                        source,
                    })
                }
            }
        }
        Ok(())
    }
}

/// Sends `bytes` to `to`, again when a signal interrupted the send (`EINTR`) unless the
/// signal asked the agent to stop: the supervisor's SIGTERM at a run's end can land in the
/// middle of the last send, which is then a normal end too.
fn send_retrying(socket: &UnixDatagram, bytes: &[u8], to: &Path) -> std::io::Result<()> {
    loop {
        match socket.send_to(bytes, to) {
            Ok(_) => return Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {
                if crate::sys::signals::stop_requested() {
                    return Ok(());
                }
            }
            Err(e) => return Err(e),
        }
    }
}

/// Whether a failed send says that nothing listens at the world's address any more: the
/// world closed its socket (`ECONNREFUSED`) or its directory was removed (`ENOENT`).
fn world_gone(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::ConnectionRefused | std::io::ErrorKind::NotFound
    )
}

/// Polls for up to the spin budget, then blocks (with the socket's read timeout).
fn spin_recv(socket: &UnixDatagram, buf: &mut [u8]) -> std::io::Result<usize> {
    let until = std::time::Instant::now() + link::SPIN_BUDGET;
    while std::time::Instant::now() < until {
        if let Some(n) = crate::transport::socket::try_recv(socket, buf)? {
            return Ok(n);
        }
        std::hint::spin_loop();
    }
    socket.recv(buf)
}
