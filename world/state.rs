//! The world's state stream to the supervisor (always iceoryx2, whatever the control loop's
//! transport): created last, so that it existing tells the supervisor the world is ready.

use std::cell::RefCell;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use iceoryx2::port::{notifier::Notifier, publisher::Publisher, BackpressureAction};
use iceoryx2::prelude::*;
use swarm::run::impair::ImpairmentCounts;
use swarm::run::stepper::Stepper;
use swarm::transport::services::{EventService, StateService};
use swarm::wire::messages::{RobotState, StateHeader};

/// Ticks per wake of the state's readers.
const STATE_BATCH: u64 = 16;

/// The state publisher and its wake event.
pub struct StatePorts {
    publisher: Publisher<ipc::Service, [RobotState], StateHeader>,
    wake: Notifier<ipc::Service>,
    service: StateService,
    _wake_service: EventService,
    /// What the impairments had done after each published tick (impaired runs only).
    impaired: RefCell<Vec<(u64, ImpairmentCounts)>>,
}

impl StatePorts {
    /// Creates the state service (the world's last) for `robots` robots.
    pub fn create(node: &Node<ipc::Service>, robots: usize) -> Result<Self> {
        let (service, wake_service) = swarm::transport::services::create_state(node)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(robots.max(1))
            .backpressure_strategy(swarm::transport::services::state_backpressure())
            // A reader that stopped reading (a supervisor shutting down) must not hold the
            // world in a send for ever: once asked to stop, the world drops the rest.
            .set_backpressure_handler(|_: &_| {
                if swarm::transport::iox::stop_requested() {
                    BackpressureAction::DiscardData
                } else {
                    BackpressureAction::Retry
                }
            })
            .create()
            .context("state publisher")?;
        let wake = wake_service
            .notifier_builder()
            .create()
            .context("state wake notifier")?;
        Ok(Self {
            publisher,
            wake,
            service,
            _wake_service: wake_service,
            impaired: RefCell::new(Vec::new()),
        })
    }

    /// Waits until a reader (the supervisor) holds the state; false if asked to stop first.
    pub fn wait_for_reader(&self, node: &Node<ipc::Service>, timeout: Duration) -> Result<bool> {
        let start = Instant::now();
        while self.service.dynamic_config().number_of_subscribers() == 0 {
            if start.elapsed() > timeout {
                bail!("no reader of the state within {timeout:?}");
            }
            if node.wait(Duration::from_millis(1)).is_err() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Publishes tick `tick`'s record with the stepper's counters, and wakes the readers.
    pub fn publish(
        &self,
        stepper: &Stepper,
        tick: u64,
        dt: f64,
        record: &[RobotState],
    ) -> Result<()> {
        let header = StateHeader {
            tick,
            time: tick as f64 * dt,
            deadline_misses: stepper.deadline_misses(),
            saturated: stepper.saturated(),
            rejected: stepper.rejected(),
        };
        if let Some(counts) = stepper.impairment_counts() {
            self.impaired.borrow_mut().push((tick, counts));
        }
        let mut sample = self
            .publisher
            .loan_slice_uninit(record.len())
            .context("loan state")?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_fn(|k| record[k]);
        sample.send().context("send state")?;
        // Readers take states in batches: one wake per STATE_BATCH ticks (they also look
        // every few milliseconds on their own), not a system call and a context switch per
        // tick.
        if tick % STATE_BATCH == STATE_BATCH - 1 {
            self.wake.notify().context("wake state readers")?;
        }
        Ok(())
    }

    /// Writes what the impairments had done after each published tick to `path` (CSV,
    /// [`ImpairmentCounts::CSV_HEADER`]), for the report to read at its last judged tick;
    /// nothing for a run without impairments.
    pub fn write_impairments(&self, path: &Path) -> Result<()> {
        let rows = self.impaired.borrow();
        if rows.is_empty() {
            return Ok(());
        }
        let mut text = String::with_capacity(32 * (rows.len() + 1));
        text.push_str(ImpairmentCounts::CSV_HEADER);
        text.push('\n');
        for (tick, counts) in rows.iter() {
            text.push_str(&counts.csv_row(*tick));
            text.push('\n');
        }
        std::fs::write(path, text).with_context(|| format!("write {}", path.display()))
    }
}
