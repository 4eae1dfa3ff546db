//! Zenoh's shared memory for the `zenoh-pubsub-shm` peer row (the `zenoh-shm` feature):
//! each process owns one Zenoh SHM provider (a POSIX shared-memory segment of its own), and
//! every message it puts is written into a buffer allocated there (`ZShmMut`), so that a
//! subscriber on the same machine maps the segment and reads the message where it was
//! written. Zenoh's implicit optimisation would not apply to the swarm's messages: it copies
//! only payloads of 3,072 bytes and more into shared memory, and an observation is 208 bytes.

use zenoh::shm::{BlockOn, GarbageCollect, PosixShmProviderBackend, ShmProvider};
use zenoh::Wait;

/// One process's Zenoh SHM provider.
pub struct ShmPool(ShmProvider<PosixShmProviderBackend>);

impl ShmPool {
    /// A provider over a new segment of `bytes` bytes.
    pub fn new(bytes: usize) -> Result<Self, String> {
        zenoh::shm::ShmProviderBuilder::default_backend(bytes)
            .wait()
            .map(Self)
            .map_err(|e| format!("create a zenoh shared-memory segment of {bytes} bytes: {e}"))
    }

    /// Puts `bytes` on `publisher`'s key from a buffer of this provider. When the segment is
    /// full, the allocation collects the buffers every subscriber has released and waits
    /// for one rather than failing (lockstep releases them within a tick).
    pub fn put(
        &self,
        publisher: &zenoh::pubsub::Publisher<'static>,
        bytes: &[u8],
    ) -> Result<(), String> {
        let mut buffer = self
            .0
            .alloc(bytes.len())
            .with_policy::<BlockOn<GarbageCollect>>()
            .wait()
            .map_err(|e| {
                format!(
                    "allocate {} bytes of zenoh shared memory: {e:?}",
                    bytes.len()
                )
            })?;
        buffer.copy_from_slice(bytes);
        publisher
            .put(buffer)
            .wait()
            .map_err(|e| format!("zenoh put on {}: {e}", publisher.key_expr()))
    }
}

/// Removes every Zenoh shared-memory segment (`/dev/shm/<id>.zenoh`) that no process holds
/// any more. Each provider's segment outlives its process: Zenoh's own clean-up at exit skips
/// a segment whose lock another exiting process of the run still holds, so a run of N
/// processes left about 2N files (1.3 MB each for a provider's pool). The supervisor calls
/// this once every process of a `zenoh-pubsub-shm` run is reaped; a segment some other
/// Zenoh process still uses is left alone (Zenoh tells by the segment's lock).
pub fn remove_orphaned_segments() {
    zenoh::shm::cleanup_orphaned_shm_segments();
}
