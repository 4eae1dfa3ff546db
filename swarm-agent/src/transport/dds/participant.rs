//! One process's Cyclone DDS entities: its domain and participant, reliable keep-all topics
//! of the swarm's message type, and their writers and readers (a reader with a waitset that
//! wakes when samples arrive), over the hand-written binding in `ffi`.

use std::ffi::{CStr, CString};
use std::time::{Duration, Instant};

use super::{domain_id, ffi, Setting, SLICE};

/// What a failed call returned, in Cyclone's words.
fn failed(what: &str, ret: i32) -> String {
    // SAFETY: dds_strretcode returns a pointer to a static, NUL-terminated string for any
    // value.
    let text = unsafe { CStr::from_ptr(ffi::dds_strretcode(ret)) };
    format!("{what}: {} ({ret})", text.to_string_lossy())
}

/// An entity handle, or the error a negative one stands for.
fn entity(what: &str, ret: ffi::Entity) -> Result<ffi::Entity, String> {
    if ret < 0 {
        Err(failed(what, ret))
    } else {
        Ok(ret)
    }
}

/// One process's DDS domain and participant, and the topics, readers and writers made in
/// it (all deleted with it).
pub struct Participant {
    domain: ffi::Entity,
    participant: ffi::Entity,
}

impl Participant {
    /// Creates the run's domain (named by `prefix`) with `setting`'s configuration, and a
    /// participant in it.
    pub fn open(prefix: &str, setting: Setting) -> Result<Self, String> {
        let id = domain_id(prefix);
        let config = CString::new(setting.config()).expect("no NUL in the configuration");
        // SAFETY: `config` is a NUL-terminated string that outlives the call.
        let domain = entity("create the DDS domain", unsafe {
            ffi::dds_create_domain(id, config.as_ptr())
        })?;
        // SAFETY: no QoS and no listener (null pointers are the documented defaults).
        let participant =
            unsafe { ffi::dds_create_participant(id, std::ptr::null(), std::ptr::null()) };
        let participant = match entity("create the DDS participant", participant) {
            Ok(p) => p,
            Err(e) => {
                // SAFETY: `domain` is the handle just created, deleted once.
                unsafe { ffi::dds_delete(domain) };
                return Err(e);
            }
        };
        Ok(Self {
            domain,
            participant,
        })
    }

    /// The topic `name` of the swarm's message type, reliable with keep-all history.
    fn topic(&self, name: &str) -> Result<ffi::Entity, String> {
        let cname = CString::new(name).expect("topic names have no NUL");
        let qos = Qos::reliable_keep_all();
        // SAFETY: the descriptor is idlc's static; `cname` and `qos` outlive the call.
        entity(&format!("create the DDS topic {name}"), unsafe {
            ffi::dds_create_topic(
                self.participant,
                &ffi::swarm_dds_Message_desc,
                cname.as_ptr(),
                qos.0,
                std::ptr::null(),
            )
        })
    }

    /// A reliable, keep-all writer on topic `name`.
    pub fn writer(&self, name: &str) -> Result<Writer, String> {
        let topic = self.topic(name)?;
        let qos = Qos::reliable_keep_all();
        // SAFETY: both entities are this participant's; `qos` outlives the call.
        let writer = entity(&format!("create a DDS writer on {name}"), unsafe {
            ffi::dds_create_writer(self.participant, topic, qos.0, std::ptr::null())
        })?;
        Ok(Writer { writer })
    }

    /// A reliable, keep-all reader on topic `name`, with a waitset that wakes when it holds
    /// samples.
    pub fn reader(&self, name: &str) -> Result<Reader, String> {
        let topic = self.topic(name)?;
        let qos = Qos::reliable_keep_all();
        // SAFETY: both entities are this participant's; `qos` outlives the call.
        let reader = entity(&format!("create a DDS reader on {name}"), unsafe {
            ffi::dds_create_reader(self.participant, topic, qos.0, std::ptr::null())
        })?;
        // SAFETY: plain entity calls on handles of this participant.
        let waitset = entity("create a DDS waitset", unsafe {
            ffi::dds_create_waitset(self.participant)
        })?;
        // SAFETY: as above.
        let condition = entity("create a DDS read condition", unsafe {
            ffi::dds_create_readcondition(reader, ffi::ANY_STATE)
        })?;
        // SAFETY: as above.
        let ret = unsafe { ffi::dds_waitset_attach(waitset, condition, 0) };
        if ret < 0 {
            return Err(failed("attach the read condition", ret));
        }
        Ok(Reader { reader, waitset })
    }
}

impl Drop for Participant {
    fn drop(&mut self) {
        // SAFETY: the handles were created by `open` and are deleted once; deleting them
        // deletes every entity made in them.
        unsafe {
            ffi::dds_delete(self.participant);
            ffi::dds_delete(self.domain);
        }
    }
}

/// A QoS object, deleted when dropped.
struct Qos(*mut ffi::Qos);

impl Qos {
    /// Reliable (a writer blocks for up to 10 s when a reader's window is full) with
    /// keep-all history: no message of lockstep is ever dropped or overwritten.
    fn reliable_keep_all() -> Self {
        // SAFETY: dds_create_qos returns a fresh object that this value owns.
        let qos = unsafe { ffi::dds_create_qos() };
        // SAFETY: `qos` is a valid QoS object.
        unsafe {
            ffi::dds_qset_reliability(qos, ffi::RELIABLE, 10_000_000_000);
            ffi::dds_qset_history(qos, ffi::KEEP_ALL, 1);
        }
        Self(qos)
    }
}

impl Drop for Qos {
    fn drop(&mut self) {
        // SAFETY: created by dds_create_qos, deleted once.
        unsafe { ffi::dds_delete_qos(self.0) }
    }
}

/// A writer of the swarm's message type (deleted with its participant).
pub struct Writer {
    writer: ffi::Entity,
}

impl Writer {
    /// Writes `bytes` as robot index `robot`'s message.
    pub fn write(&self, robot: u32, bytes: &[u8]) -> Result<(), String> {
        let message = ffi::Message {
            robot,
            bytes: ffi::OctetSeq {
                maximum: bytes.len() as u32,
                length: bytes.len() as u32,
                buffer: bytes.as_ptr().cast_mut(),
                release: false,
            },
        };
        // SAFETY: `message` has the generated C layout (checked by ffi's test) and points
        // at `bytes`, which outlives the call; dds_write serialises it and does not keep or
        // free the buffer (`release` is false) nor write to it.
        let ret = unsafe { ffi::dds_write(self.writer, (&raw const message).cast()) };
        if ret < 0 {
            return Err(failed("DDS write", ret));
        }
        Ok(())
    }

    /// How many readers this writer is matched with now.
    pub fn matched(&self) -> u32 {
        // SAFETY: `status` points at a MatchedStatus (the C layout) that outlives the call.
        matched_now(|status| unsafe {
            ffi::dds_get_publication_matched_status(self.writer, status)
        })
    }
}

/// A reader of the swarm's message type and its waitset (deleted with its participant).
pub struct Reader {
    reader: ffi::Entity,
    waitset: ffi::Entity,
}

impl Reader {
    /// Takes the next message that arrives before `until` into `out` and gives its robot
    /// index; `None` when the time is up (or a wait of [`SLICE`] passed: callers loop).
    pub fn take(&mut self, until: Instant, out: &mut Vec<u8>) -> Result<Option<u32>, String> {
        loop {
            if let Some(robot) = self.take_now(out)? {
                return Ok(Some(robot));
            }
            let now = Instant::now();
            if now >= until {
                return Ok(None);
            }
            let wait = (until - now).min(SLICE).as_nanos() as i64;
            // SAFETY: no attachment array (null, 0): only the count is returned.
            let ret = unsafe { ffi::dds_waitset_wait(self.waitset, std::ptr::null_mut(), 0, wait) };
            if ret < 0 {
                return Err(failed("DDS waitset wait", ret));
            }
        }
    }

    /// Takes one message if one is there.
    fn take_now(&mut self, out: &mut Vec<u8>) -> Result<Option<u32>, String> {
        loop {
            let mut buf: [*mut std::ffi::c_void; 1] = [std::ptr::null_mut()];
            let mut info = std::mem::MaybeUninit::<ffi::SampleInfo>::uninit();
            // SAFETY: a null first buffer entry asks Cyclone to loan the sample; `info` has
            // room for the one sample info of `maxs` = 1.
            let n =
                unsafe { ffi::dds_take(self.reader, buf.as_mut_ptr(), info.as_mut_ptr(), 1, 1) };
            if n < 0 {
                return Err(failed("DDS take", n));
            }
            if n == 0 {
                return Ok(None);
            }
            // SAFETY: dds_take filled the one info it returned.
            let valid = unsafe { info.assume_init() }.valid_data;
            let robot = if valid {
                // SAFETY: a valid sample is a `swarm_dds_Message` loaned by Cyclone until
                // dds_return_loan; its sequence holds `length` bytes at `buffer`.
                let message = unsafe { &*(buf[0] as *const ffi::Message) };
                out.clear();
                if message.bytes.length > 0 {
                    // SAFETY: as above.
                    out.extend_from_slice(unsafe {
                        std::slice::from_raw_parts(
                            message.bytes.buffer,
                            message.bytes.length as usize,
                        )
                    });
                }
                Some(message.robot)
            } else {
                None
            };
            // SAFETY: returns the loan dds_take made of `n` = 1 sample.
            unsafe { ffi::dds_return_loan(self.reader, buf.as_mut_ptr(), n) };
            if robot.is_some() {
                return Ok(robot);
            }
            // An invalid sample (an instance's writer went away): take the next.
        }
    }

    /// How many writers this reader is matched with now.
    pub fn matched(&self) -> u32 {
        // SAFETY: `status` points at a MatchedStatus (the C layout) that outlives the call.
        matched_now(|status| unsafe {
            ffi::dds_get_subscription_matched_status(self.reader, status)
        })
    }
}

/// The current count of the matched status that `get` fills in (0 when the call fails).
fn matched_now(get: impl FnOnce(*mut ffi::MatchedStatus) -> i32) -> u32 {
    let mut status = ffi::MatchedStatus::default();
    if get(&mut status) < 0 {
        0
    } else {
        status.current_count
    }
}

/// Waits until `count()` reaches `at_least`, for at most `patience`; false when the time ran
/// out or `stop()` said to stop first.
pub fn await_matched(
    count: &dyn Fn() -> u32,
    at_least: u32,
    patience: Duration,
    stop: &dyn Fn() -> bool,
) -> bool {
    let deadline = Instant::now() + patience;
    while count() < at_least {
        if stop() || Instant::now() >= deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    true
}

#[cfg(test)]
mod tests {
    use super::super::observation_topic;
    use super::*;

    /// A message written on a topic comes back whole, with its key, from a reader of it.
    #[test]
    fn a_message_comes_back_whole_with_its_key() {
        let prefix = format!("ut{}_", std::process::id());
        let topic = observation_topic(&prefix, 0);
        let world = Participant::open(&prefix, Setting::LowLatency).unwrap();
        let writer = world.writer(&topic).unwrap();
        let mut reader = world.reader(&topic).unwrap();
        let stop = || false;
        assert!(await_matched(
            &|| writer.matched(),
            1,
            Duration::from_secs(10),
            &stop
        ));
        writer.write(7, b"hello").unwrap();
        let mut out = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(10);
        let robot = loop {
            if let Some(robot) = reader.take(deadline, &mut out).unwrap() {
                break robot;
            }
            assert!(Instant::now() < deadline, "nothing arrived");
        };
        assert_eq!((robot, out.as_slice()), (7, &b"hello"[..]));
    }
}
