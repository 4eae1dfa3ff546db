/* The layout of the types swarm-agent's DDS binding mirrors in Rust
 * (src/transport/dds/ffi.rs), as this machine's compiler lays them out, and the version of
 * the headers built against: unit tests hold the Rust definitions and the version the bench
 * rows name to these. */
#include <stddef.h>
#include "dds/dds.h"
#include "dds/version.h"
#include "swarm_dds.h"

const size_t swarm_dds_layout[] = {
  sizeof (swarm_dds_Message),
  offsetof (swarm_dds_Message, bytes),
  sizeof (dds_sample_info_t),
  offsetof (dds_sample_info_t, valid_data),
  sizeof (dds_publication_matched_status_t),
  sizeof (dds_subscription_matched_status_t),
};

const char swarm_dds_version[] = DDS_VERSION;
