//! The world's end of the control loop over Unix datagram sockets: the baseline the benchmark
//! compares iceoryx2 with. Each message is one datagram (one copy into the kernel, one out).

use std::os::unix::ffi::OsStrExt;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use swarm::transport::link;
use swarm::transport::link::{Flow, OnCommand, WaitMode, WorldLink};
use swarm::transport::socket::Sender;
use swarm::wire::messages::{Neighbour, ObservationHeader};
use swarm::wire::uds::FromAgent;

use crate::message_inbox::{self, Inbox, SLICE};

/// The world's socket and its agents' addresses.
pub struct UdsLink {
    socket: UnixDatagram,
    /// Sends never block: an agent whose queue is full (it fell behind, or another process
    /// filled it) has its observation offered again while the world waits (`unsent`), rather
    /// than stalling the world (and, both blocked in sendto, deadlocking with an agent that
    /// waits to send its command).
    sender: UnixDatagram,
    /// Observations never delivered because an agent's queue stayed full until the world
    /// moved on to the next tick.
    dropped: u64,
    /// This tick's observations that an agent's full queue refused (robot index, datagram):
    /// sent again while the world waits for commands, so that a burst of datagrams into an
    /// agent's socket (a flood from another process, or an agent that fell behind for a
    /// moment) delays its observation instead of losing it.
    unsent: Vec<(usize, Vec<u8>)>,
    /// When `unsent` is next offered again ([`RESEND_EVERY`] apart).
    next_resend: Instant,
    /// Datagrams that did not decode (or named no robot of the run), dropped.
    pub refused: swarm::wire::refusals::Refusals,
    agents: Vec<PathBuf>,
    /// Agents whose socket refused the last observation (dead, or restarting); an agent
    /// is back when it says hello again.
    absent: Vec<bool>,
    mode: WaitMode,
    /// Timed waits end on a high-resolution timer (real time), not the socket's timeout.
    precise_waits: bool,
    send_buf: Vec<u8>,
    recv_buf: Vec<u8>,
}

/// Refusal reason of a hello or command for robot K that did not come from robot K's socket:
/// the world sends K's observations to `aK`, so only the process bound there answers them.
pub const NOT_ITS_SOCKET: &str = "datagram not from the robot's socket";

/// How often a refused observation is offered again while the world waits for commands.
const RESEND_EVERY: Duration = Duration::from_millis(1);

impl UdsLink {
    /// Binds the world's socket under the run's root, for `robots` agents.
    pub fn bind(root: &Path, robots: usize, mode: WaitMode) -> Result<Self> {
        std::fs::create_dir_all(swarm::wire::names::uds_dir(root))
            .with_context(|| format!("create {}", swarm::wire::names::uds_dir(root).display()))?;
        let path = swarm::wire::names::uds_world(root);
        let _ = std::fs::remove_file(&path);
        let socket =
            UnixDatagram::bind(&path).with_context(|| format!("bind {}", path.display()))?;
        if mode == WaitMode::Spin {
            socket.set_nonblocking(true)?;
        }
        let sender = UnixDatagram::unbound().context("sender socket")?;
        sender.set_nonblocking(true)?;
        Ok(Self {
            socket,
            sender,
            dropped: 0,
            unsent: Vec::new(),
            next_resend: Instant::now(),
            refused: Default::default(),
            agents: (0..robots)
                .map(|i| swarm::wire::names::uds_agent(root, i))
                .collect(),
            absent: vec![false; robots],
            mode,
            precise_waits: false,
            send_buf: Vec::new(),
            recv_buf: vec![0u8; 1 << 18],
        })
    }

    /// Ends timed waits on a high-resolution timer (`ppoll`) instead of the socket's receive
    /// timeout, which the kernel counts in jiffies: for real time, whose waits end at tick
    /// boundaries a millisecond or less apart. Lockstep keeps the blocking receive (one
    /// system call per datagram instead of two).
    pub fn with_precise_waits(mut self, precise: bool) -> Self {
        self.precise_waits = precise;
        self
    }

    /// Receives one well-formed datagram before `until`; `None` when the time is up. A
    /// datagram that does not decode, names no robot of the run, or names robot K but did
    /// not come from robot K's socket `aK` is counted in [`Self::refused`] and skipped.
    fn receive(&mut self, until: Instant) -> Result<Option<FromAgent>> {
        loop {
            let Some((n, sender)) = self.receive_bytes(until)? else {
                return Ok(None);
            };
            let robots = self.agents.len();
            match message_inbox::decode(&self.recv_buf[..n], robots, "datagram", &mut self.refused)
            {
                Some(FromAgent::Command(i, _) | FromAgent::Hello(i))
                    if sender.path() != self.agents[i].as_os_str().as_bytes() =>
                {
                    self.refused.record(NOT_ITS_SOCKET, || {
                        format!(
                            "datagram for robot index {i} from {:?}, not from {}",
                            String::from_utf8_lossy(sender.path()),
                            self.agents[i].display()
                        )
                    });
                }
                Some(message) => return Ok(Some(message)),
                None => {}
            }
        }
    }

    /// Receives one datagram's bytes before `until` into `recv_buf`, with its sender; `None`
    /// when the time is up.
    fn receive_bytes(&mut self, until: Instant) -> Result<Option<(usize, Sender)>> {
        use swarm::transport::socket::{recv_from, try_recv_from};
        // Whatever has arrived is taken first, even when the time is already up.
        if let Some(got) = try_recv_from(&self.socket, &mut self.recv_buf)? {
            return Ok(Some(got));
        }
        if self.mode == WaitMode::Adaptive {
            let spin_until = (Instant::now() + link::SPIN_BUDGET).min(until);
            while Instant::now() < spin_until {
                if let Some(got) = try_recv_from(&self.socket, &mut self.recv_buf)? {
                    return Ok(Some(got));
                }
                std::hint::spin_loop();
            }
        }
        loop {
            let now = Instant::now();
            if now >= until {
                return Ok(None);
            }
            if self.mode == WaitMode::Event && self.precise_waits {
                let timeout = (until - now).min(SLICE);
                if swarm::transport::socket::wait_readable(&self.socket, timeout)? {
                    if let Some(got) = try_recv_from(&self.socket, &mut self.recv_buf)? {
                        return Ok(Some(got));
                    }
                }
                continue;
            }
            if self.mode == WaitMode::Event {
                self.socket
                    .set_read_timeout(Some((until - now).min(SLICE)))?;
            }
            match recv_from(&self.socket, &mut self.recv_buf, 0) {
                Ok(got) => return Ok(Some(got)),
                Err(e) if swarm::transport::socket::is_idle(&e) => {
                    if self.mode != WaitMode::Spin {
                        return Ok(None);
                    }
                    std::hint::spin_loop();
                }
                Err(e) => return Err(e).context("receive from agents"),
            }
        }
    }

    /// What a failed send of an observation to agent `i` means: nobody listens on its
    /// socket (it died; not waited for until its successor says hello), or a real error.
    fn refused_send(&mut self, i: usize, e: std::io::Error) -> Result<()> {
        if matches!(
            e.kind(),
            std::io::ErrorKind::ConnectionRefused | std::io::ErrorKind::NotFound
        ) {
            self.absent[i] = true;
            return Ok(());
        }
        Err(e).with_context(|| format!("send observation to {}", self.agents[i].display()))
    }

    /// Offers every refused observation of this tick again; keeps those still refused.
    fn resend(&mut self) -> Result<()> {
        let mut k = 0;
        while k < self.unsent.len() {
            let (i, ref bytes) = self.unsent[k];
            match self.sender.send_to(bytes, &self.agents[i]) {
                Ok(_) => {
                    self.unsent.swap_remove(k);
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => k += 1,
                Err(e) => {
                    self.unsent.swap_remove(k);
                    self.refused_send(i, e)?;
                }
            }
        }
        Ok(())
    }
}

impl WorldLink for UdsLink {
    type Error = anyhow::Error;

    fn wait_for_agents(&mut self, timeout: Duration, stop: &dyn Fn() -> bool) -> Result<bool> {
        let robots = self.agents.len();
        message_inbox::wait_for_hellos(self, robots, timeout, stop, "")
    }

    fn present(&self, i: usize) -> bool {
        !self.absent[i]
    }

    fn refused(&self) -> Option<&swarm::wire::refusals::Refusals> {
        Some(&self.refused)
    }

    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()> {
        swarm::wire::uds::encode_observation(&mut self.send_buf, header, entries);
        match self.sender.send_to(&self.send_buf, &self.agents[i]) {
            Ok(_) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                self.unsent.push((i, self.send_buf.clone()));
                Ok(())
            }
            Err(e) => self.refused_send(i, e),
        }
    }

    fn expect(&mut self, tick: u64, _expected: usize) {
        if !self.unsent.is_empty() {
            let before = self.dropped;
            self.dropped += self.unsent.len() as u64;
            // At 1, 2, 4, 8… in all: an agent stopped for good would otherwise log every tick.
            if before == 0 || self.dropped.ilog2() > before.ilog2() {
                tracing::warn!(
                    tick,
                    robots = ?self.unsent.iter().map(|(i, _)| i).collect::<Vec<_>>(),
                    total = self.dropped,
                    "observations not delivered: the agents' socket queues stayed full all tick"
                );
            }
            self.unsent.clear();
        }
    }

    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut OnCommand<'_>,
    ) -> Result<Flow> {
        message_inbox::receive_commands(self, until, stop, on_command)
    }
}

impl Inbox for UdsLink {
    fn next_message(&mut self, until: Instant) -> Result<Option<FromAgent>> {
        let mut until = until;
        if !self.unsent.is_empty() {
            // Once per RESEND_EVERY, not once per datagram received: with every agent's
            // queue full (real time under overload) that was one send attempt per refused
            // observation per command taken, N² a tick, and 1,024 agents at 1 kHz ticked
            // twice a second.
            if resend_due(&mut self.next_resend, Instant::now()) {
                self.resend()?;
            }
            if !self.unsent.is_empty() {
                until = until.min(self.next_resend);
            }
        }
        self.receive(until)
    }

    /// An agent that says hello is back (its predecessor's socket refused observations).
    fn hello(&mut self, i: usize) {
        self.absent[i] = false;
    }
}

/// Whether refused observations are to be offered again at `now`; if so, the next offer is
/// due [`RESEND_EVERY`] later.
fn resend_due(next: &mut Instant, now: Instant) -> bool {
    if now < *next {
        return false;
    }
    *next = now + RESEND_EVERY;
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refused_observations_are_offered_again_once_a_millisecond_however_many_datagrams_come() {
        let start = Instant::now();
        let mut next = start;
        assert!(resend_due(&mut next, start), "the first offer is at once");
        // Every command taken within the next millisecond finds no offer due.
        for us in [0, 1, 10, 500, 999] {
            assert!(
                !resend_due(&mut next, start + Duration::from_micros(us)),
                "{us} µs"
            );
        }
        assert!(resend_due(&mut next, start + RESEND_EVERY));
        assert!(!resend_due(
            &mut next,
            start + RESEND_EVERY + Duration::from_micros(1)
        ));
        // After a long wait the next offer is a period after that one, not a catch-up burst.
        let late = start + Duration::from_millis(50);
        assert!(resend_due(&mut next, late));
        assert!(!resend_due(&mut next, late + Duration::from_micros(999)));
    }
}
