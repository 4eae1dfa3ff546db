//! The few calls of Cyclone DDS's C API (libddsc 0.10, `dds/dds.h`) the peer transport
//! makes, declared by hand, and the types they pass. The topic type's layout and those of
//! the status and sample-info structs are checked against the C compiler's
//! (`dds/layout.c`) by a unit test.

use std::ffi::{c_char, c_void};

/// An entity handle (participant, topic, reader, writer, waitset, condition); negative
/// values are `dds_return_t` error codes.
pub type Entity = i32;

/// `DDS_RELIABILITY_RELIABLE`.
pub const RELIABLE: u32 = 1;
/// `DDS_HISTORY_KEEP_ALL`.
pub const KEEP_ALL: u32 = 1;
/// `DDS_ANY_STATE`: a read condition that triggers on any sample.
pub const ANY_STATE: u32 = 1 | 2 | 4 | 8 | 16 | 32 | 64;

/// `dds_sequence_octet` as idlc generates it.
#[repr(C)]
pub struct OctetSeq {
    pub maximum: u32,
    pub length: u32,
    pub buffer: *mut u8,
    pub release: bool,
}

/// `swarm_dds_Message` (dds/swarm_dds.idl).
#[repr(C)]
pub struct Message {
    pub robot: u32,
    pub bytes: OctetSeq,
}

/// `dds_sample_info_t`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct SampleInfo {
    pub sample_state: u32,
    pub view_state: u32,
    pub instance_state: u32,
    pub valid_data: bool,
    pub source_timestamp: i64,
    pub instance_handle: u64,
    pub publication_handle: u64,
    pub disposed_generation_count: u32,
    pub no_writers_generation_count: u32,
    pub sample_rank: u32,
    pub generation_rank: u32,
    pub absolute_generation_rank: u32,
}

/// `dds_publication_matched_status_t` and `dds_subscription_matched_status_t` (the same
/// fields).
#[repr(C)]
#[derive(Default)]
pub struct MatchedStatus {
    pub total_count: u32,
    pub total_count_change: i32,
    pub current_count: u32,
    pub current_count_change: i32,
    pub last_handle: u64,
}

/// `dds_qos_t`, only ever behind a pointer.
#[repr(C)]
pub struct Qos {
    _opaque: [u8; 0],
}

/// `dds_topic_descriptor_t`, only ever behind a pointer.
#[repr(C)]
pub struct TopicDescriptor {
    _opaque: [u8; 0],
}

#[link(name = "ddsc")]
extern "C" {
    pub fn dds_create_domain(domain: u32, config: *const c_char) -> Entity;
    pub fn dds_create_participant(domain: u32, qos: *const Qos, listener: *const c_void) -> Entity;
    pub fn dds_create_topic(
        participant: Entity,
        descriptor: *const TopicDescriptor,
        name: *const c_char,
        qos: *const Qos,
        listener: *const c_void,
    ) -> Entity;
    pub fn dds_create_qos() -> *mut Qos;
    pub fn dds_delete_qos(qos: *mut Qos);
    pub fn dds_qset_reliability(qos: *mut Qos, kind: u32, max_blocking_time: i64);
    pub fn dds_qset_history(qos: *mut Qos, kind: u32, depth: i32);
    pub fn dds_create_writer(
        participant: Entity,
        topic: Entity,
        qos: *const Qos,
        listener: *const c_void,
    ) -> Entity;
    pub fn dds_create_reader(
        participant: Entity,
        topic: Entity,
        qos: *const Qos,
        listener: *const c_void,
    ) -> Entity;
    pub fn dds_write(writer: Entity, data: *const c_void) -> i32;
    pub fn dds_take(
        reader: Entity,
        buf: *mut *mut c_void,
        si: *mut SampleInfo,
        bufsz: usize,
        maxs: u32,
    ) -> i32;
    pub fn dds_return_loan(reader: Entity, buf: *mut *mut c_void, bufsz: i32) -> i32;
    pub fn dds_create_waitset(participant: Entity) -> Entity;
    pub fn dds_create_readcondition(reader: Entity, mask: u32) -> Entity;
    pub fn dds_waitset_attach(waitset: Entity, entity: Entity, x: isize) -> i32;
    pub fn dds_waitset_wait(waitset: Entity, xs: *mut isize, nxs: usize, reltimeout: i64) -> i32;
    pub fn dds_get_publication_matched_status(writer: Entity, status: *mut MatchedStatus) -> i32;
    pub fn dds_get_subscription_matched_status(reader: Entity, status: *mut MatchedStatus) -> i32;
    pub fn dds_delete(entity: Entity) -> i32;
    pub fn dds_strretcode(ret: i32) -> *const c_char;
}

extern "C" {
    /// The topic descriptor idlc generated for `swarm_dds::Message`.
    pub static swarm_dds_Message_desc: TopicDescriptor;
}

#[cfg(test)]
mod tests {
    use super::*;

    extern "C" {
        /// Sizes and offsets as `dds/layout.c` lists them.
        static swarm_dds_layout: [usize; 6];
        /// `DDS_VERSION` of the headers built against, NUL-terminated (its first byte
        /// declared: the C array's length is the string's).
        static swarm_dds_version: std::ffi::c_char;
    }

    /// The version the bench's rows name is the one this build's headers declare.
    #[test]
    fn the_named_cyclone_version_is_the_one_built_against() {
        // SAFETY: the first byte of a constant NUL-terminated array defined in
        // dds/layout.c, never written; CStr reads up to its NUL, within the array.
        let built = unsafe { std::ffi::CStr::from_ptr(&raw const swarm_dds_version) };
        assert_eq!(built.to_str().unwrap(), super::super::CYCLONEDDS_VERSION);
    }

    /// The Rust mirrors of the C types have the C compiler's sizes and offsets.
    #[test]
    fn the_mirrored_types_have_the_c_layout() {
        // SAFETY: a constant array defined in dds/layout.c, never written.
        let c = unsafe { swarm_dds_layout };
        assert_eq!(c[0], std::mem::size_of::<Message>());
        assert_eq!(c[1], std::mem::offset_of!(Message, bytes));
        assert_eq!(c[2], std::mem::size_of::<SampleInfo>());
        assert_eq!(c[3], std::mem::offset_of!(SampleInfo, valid_data));
        assert_eq!(c[4], std::mem::size_of::<MatchedStatus>());
        assert_eq!(c[5], std::mem::size_of::<MatchedStatus>());
    }
}
