//! Bytes from another process that did not decode: counted by reason and dropped, never the
//! end of a process or a run. The world keeps one tally per run and writes it where the
//! supervisor puts it into the report (`refused_input`).

use std::collections::BTreeMap;

/// How many inputs were refused, and why.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Refusals {
    /// All refused inputs.
    pub total: u64,
    /// Refused inputs per reason (a short fixed phrase per kind of defect).
    pub reasons: BTreeMap<String, u64>,
    /// The first refusal in full (sizes, tags), for a person to look at.
    pub first: Option<String>,
}

impl Refusals {
    /// Counts one refused input: its kind `reason` and its full description `detail`.
    pub fn record(&mut self, reason: &str, detail: impl FnOnce() -> String) {
        self.total += 1;
        *self.reasons.entry(reason.to_string()).or_default() += 1;
        if self.first.is_none() {
            self.first = Some(detail());
        }
    }
}
