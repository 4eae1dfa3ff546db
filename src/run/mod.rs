//! What a run does: step the world ([`stepper`], with its [`impair`]ments and
//! [`motion_entries`]; also in one
//! process: [`sim`]), judge it
//! ([`verdict`]), record and report it ([`recorder`], [`report`] with [`float_text`], [`motion_report`],
//! [`trajectory_csv`], [`html_report`],
//! [`recovery_log`], [`mcap`], [`live`]), decide restarts ([`restart`]), give each agent its
//! command line ([`agent_args`]), and judge a finished run against its config's `[expect]`
//! ([`expect`]).

pub mod agent_args;
pub mod expect;
pub mod float_text;
pub mod html_report;
pub mod impair;
pub mod live;
pub mod mcap;
pub mod motion_entries;
pub mod motion_report;
pub mod recorder;
pub mod recovery_log;
pub mod report;
pub mod restart;
pub(crate) mod separation;
pub mod sim;
pub mod stepper;
pub(crate) mod summary;
pub(crate) mod task_measure;
pub mod trajectory_csv;
pub mod verdict;
