//! How the world's iceoryx2 link writes observations: into a sample loaned in advance on
//! the futex path, else into one loaned at the observation's own length.
//!
//! On the futex path the next tick's samples are loaned as soon as a tick's observations
//! are out, while the agents compute and the world would wait idle; the publishing phase,
//! when every agent waits for the world, then only writes and sends. Such a sample has room
//! for the run's longest observation, and its header's `entries` says how many are this
//! tick's (PROTOCOL.md §3). The event path keeps samples of the exact length, which is what
//! the Python module reads.

use std::mem::MaybeUninit;

use anyhow::{Context, Result};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use iceoryx2::sample_mut_uninit::SampleMutUninit;
use swarm::wire::messages::{Neighbour, ObservationHeader};

/// An agent's observation publisher.
pub(crate) type ObservationPublisher = Publisher<ipc::Service, [Neighbour], ObservationHeader>;

/// An observation sample loaned before the world knows its entries.
type Loaned = SampleMutUninit<ipc::Service, [MaybeUninit<Neighbour>], ObservationHeader>;

/// Every agent's sample for the next tick (futex path).
pub(crate) struct Loans {
    samples: Vec<Option<Loaned>>,
    max_entries: usize,
}

impl Loans {
    /// No loans yet, for `robots` agents whose samples hold up to `max_entries` entries.
    pub(crate) fn new(robots: usize, max_entries: usize) -> Self {
        Self {
            samples: (0..robots).map(|_| None).collect(),
            max_entries,
        }
    }

    /// Loans every agent's next sample. One that cannot be loaned now (its pool is in use)
    /// is loaned again when its observation is sent.
    pub(crate) fn refill<'p>(
        &mut self,
        publishers: impl Iterator<Item = &'p ObservationPublisher>,
    ) {
        for (slot, publisher) in self.samples.iter_mut().zip(publishers) {
            if slot.is_none() {
                *slot = publisher.loan_slice_uninit(self.max_entries).ok();
            }
        }
    }

    /// Sends robot `i`'s observation through `publisher`, in its loaned sample if it has one.
    pub(crate) fn send(
        &mut self,
        i: usize,
        publisher: &ObservationPublisher,
        header: ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()> {
        let Some(mut sample) = self.samples[i].take() else {
            return send_exact(publisher, header, entries);
        };
        *sample.user_header_mut() = header;
        for (slot, entry) in sample.payload_mut().iter_mut().zip(entries) {
            slot.write(*entry);
        }
        // SAFETY: every byte of the sample is initialized memory: its data segment is
        // shared memory, zero-filled when created and since written only with whole
        // `Neighbour`s by this publisher, and `Neighbour` is plain old data
        // (`bytemuck::Pod`), valid for any bytes. The entries past `entries.len()` are left
        // from earlier observations of the same robot (each robot's publisher has a segment
        // of its own), so they tell its agent nothing it was not sent before.
        let sample = unsafe { sample.assume_init() };
        sample.send().context("send observation")?;
        Ok(())
    }
}

/// Sends an observation in a sample of its own length (the event path, or a failed loan).
pub(crate) fn send_exact(
    publisher: &ObservationPublisher,
    header: ObservationHeader,
    entries: &[Neighbour],
) -> Result<()> {
    let mut sample = publisher
        .loan_slice_uninit(entries.len())
        .context("loan observation")?;
    *sample.user_header_mut() = header;
    let sample = sample.write_from_fn(|k| entries[k]);
    sample.send().context("send observation")?;
    Ok(())
}
