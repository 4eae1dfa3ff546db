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
    /// Refused inputs per robot id, for those that came from (or named) one robot's agent:
    /// which agent misbehaved, not only that something did.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub robots: BTreeMap<u32, u64>,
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

    /// Counts one refused input from robot `id`'s agent, as [`Refusals::record`] does, and
    /// against that robot.
    pub fn record_for(&mut self, id: u32, reason: &str, detail: impl FnOnce() -> String) {
        self.record(reason, detail);
        *self.robots.entry(id).or_default() += 1;
    }

    /// Adds `other`'s counts to these; the first refusal stays this tally's if it has one.
    pub fn merge(&mut self, other: &Refusals) {
        self.total += other.total;
        for (reason, n) in &other.reasons {
            *self.reasons.entry(reason.clone()).or_default() += n;
        }
        for (id, n) in &other.robots {
            *self.robots.entry(*id).or_default() += n;
        }
        if self.first.is_none() {
            self.first.clone_from(&other.first);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Refusals;

    #[test]
    fn merging_adds_counts_per_reason_and_robot_and_keeps_the_first() {
        let mut a = Refusals::default();
        a.record("short", || "3 bytes".into());
        let mut b = Refusals::default();
        b.record_for(4, "future tick", || "robot 4: tick 9 in tick 2".into());
        b.record_for(4, "future tick", || "again".into());
        b.record("short", || "1 byte".into());
        a.merge(&b);
        assert_eq!(a.total, 4);
        assert_eq!(a.reasons["short"], 2);
        assert_eq!(a.reasons["future tick"], 2);
        assert_eq!(a.robots[&4], 2);
        assert_eq!(a.first.as_deref(), Some("3 bytes"));
        let mut empty = Refusals::default();
        empty.merge(&b);
        assert_eq!(empty.first.as_deref(), Some("robot 4: tick 9 in tick 2"));
    }
}
