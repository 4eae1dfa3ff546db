//! `supervisor bench`: the control loop through real processes, measured per transport,
//! wake path and agent count, and the files and tables that report it.

pub mod floor;
pub mod hosts;
pub mod machine;
pub mod medians;
pub mod output;
pub mod overload;
pub mod payload;
pub mod plan;
pub mod python;
pub mod record;
pub mod stop;
pub mod workload;
