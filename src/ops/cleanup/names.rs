//! How swarm namespaces are named: prefixes, roots, derivations, and grouping the files of
//! `/dev/shm` by the exact prefix they carry.

use std::collections::BTreeMap;

pub(crate) use crate::transport::namespace::SHM_DIR;

/// How a prefix (and root directory name) of a swarm namespace starts: runs, then tests.
pub(crate) const NAMESPACE_STARTS: [&str; 2] = ["sw_", "swt_"];

/// Length of the hex hash iceoryx2 puts right after the prefix in every `/dev/shm` file name.
const HASH_LEN: usize = 40;

/// The exact iceoryx2 prefix of `/dev/shm` file `name` if it belongs to a swarm namespace:
/// the part before the first `<40 hex digits>_` that follows a `_`.
///
/// `sw_1a2b_9204…(40)_node.0_10_0.global_mgmt` → `sw_1a2b_`;
/// `sw_1a2b_r3_0354…(40)_17.data` → `sw_1a2b_r3_` (a sweep replay, not its base).
pub(crate) fn shm_prefix(name: &str) -> Option<&str> {
    let bytes = name.as_bytes();
    let is_hash = |s: &[u8]| {
        s.iter()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(b))
    };
    (1..bytes.len())
        .filter(|&p| bytes[p - 1] == b'_')
        .find(|&p| {
            bytes.len() > p + HASH_LEN
                && is_hash(&bytes[p..p + HASH_LEN])
                && bytes[p + HASH_LEN] == b'_'
        })
        .map(|p| &name[..p])
        .filter(|prefix| is_swarm_prefix(prefix))
}

/// Whether `prefix` has the shape of a swarm namespace prefix: `sw_` or `swt_`, a non-empty
/// id of letters, digits and `_`, and a trailing `_`.
fn is_swarm_prefix(prefix: &str) -> bool {
    NAMESPACE_STARTS.iter().any(|start| {
        prefix.strip_prefix(start).is_some_and(|rest| {
            rest.len() > 1
                && rest.ends_with('_')
                && !rest.starts_with('_')
                && rest.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
    })
}

/// Whether `tail` names a derived namespace: one lowercase letter and a decimal number
/// (`r3` for a sweep's replay 3, `b0` for a bench's case 0).
fn is_derivation(tail: &str) -> bool {
    let mut chars = tail.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && !chars.as_str().is_empty()
        && chars.as_str().bytes().all(|b| b.is_ascii_digit())
}

/// The root directory name that goes with `prefix`: `sw_<id>_` → `sw_<id>`, and a derived
/// `sw_<id>_r<k>_` → `sw_<id>-r<k>` (the inverse of [`prefix_for_root_name`]).
pub(crate) fn root_name_for(prefix: &str) -> Option<String> {
    if !is_swarm_prefix(prefix) {
        return None;
    }
    let stem = &prefix[..prefix.len() - 1];
    if let Some((base, tail)) = stem.rsplit_once('_') {
        if is_derivation(tail) && is_swarm_prefix(&format!("{base}_")) {
            return Some(format!("{base}-{tail}"));
        }
    }
    Some(stem.to_string())
}

/// The prefix that goes with root directory name `name`: `sw_<id>` → `sw_<id>_`, and
/// `sw_<id>-r<k>` → `sw_<id>_r<k>_` (the inverse of [`root_name_for`]); `None` for a name
/// that is not a swarm root.
pub(crate) fn prefix_for_root_name(name: &str) -> Option<String> {
    let prefix = match name.rsplit_once('-') {
        Some((base, tail)) if is_derivation(tail) => format!("{base}_{tail}_"),
        _ => format!("{name}_"),
    };
    (is_swarm_prefix(&prefix) && root_name_for(&prefix).as_deref() == Some(name)).then_some(prefix)
}

/// Whether a process given `--iox-prefix base` is part of namespace `prefix`: the same
/// namespace, or one a sweep or bench derives from it (`<base><x><k>_`).
pub(crate) fn prefix_covered_by(base: &str, prefix: &str) -> bool {
    base == prefix
        || prefix
            .strip_prefix(base)
            .and_then(|rest| rest.strip_suffix('_'))
            .is_some_and(is_derivation)
}

/// The pids a supervisor that made run namespace `prefix` with
/// [`Namespace::unique`](crate::transport::namespace::Namespace::unique) may have had: its id
/// is the pid in hex followed by the time in hex, so every proper leading part of the id is a
/// candidate. Empty for test namespaces (`swt_`, made by the test process).
pub(crate) fn supervisor_pid_candidates(prefix: &str) -> Vec<u32> {
    let Some(rest) = prefix.strip_prefix("sw_") else {
        return Vec::new();
    };
    let id = rest.split('_').next().unwrap_or_default();
    if !id.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Vec::new();
    }
    (1..id.len())
        .filter_map(|n| u32::from_str_radix(&id[..n], 16).ok())
        .filter(|&pid| pid > 1)
        .collect()
}

/// Groups `/dev/shm` file names by their exact namespace prefix ([`shm_prefix`]). Names
/// that start like a swarm namespace but have no iceoryx2 hash are returned apart, untouched.
pub(crate) fn group_shm_names<I>(names: I) -> (BTreeMap<String, Vec<String>>, Vec<String>)
where
    I: IntoIterator<Item = String>,
{
    let mut groups: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut strangers = Vec::new();
    for name in names {
        if !NAMESPACE_STARTS.iter().any(|s| name.starts_with(s)) {
            continue;
        }
        match shm_prefix(&name) {
            Some(prefix) => groups.entry(prefix.to_string()).or_default().push(name),
            None => strangers.push(name),
        }
    }
    for names in groups.values_mut() {
        names.sort();
    }
    strangers.sort();
    (groups, strangers)
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: &str = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5";
    #[test]
    fn prefix_is_cut_before_the_iceoryx2_hash() {
        let f = |p: &str, rest: &str| format!("{p}{H}_{rest}");
        assert_eq!(
            shm_prefix(&f("sw_1a2b3c_", "node.0_10_0.global_mgmt")),
            Some("sw_1a2b3c_")
        );
        assert_eq!(
            shm_prefix(&f("sw_1a2b3c_r3_", "17.data")),
            Some("sw_1a2b3c_r3_")
        );
        assert_eq!(
            shm_prefix(&f("swt_4d2_7_", "1_2.connection")),
            Some("swt_4d2_7_")
        );
        assert_eq!(
            shm_prefix(&f("swt_4d2_7_r12_", "5.dynamic")),
            Some("swt_4d2_7_r12_")
        );
        assert_eq!(shm_prefix(&f("swt_4d27_", "5.dynamic")), Some("swt_4d27_"));
        // Not ours, or no hash.
        assert_eq!(shm_prefix(&f("iox2_", "5.dynamic")), None);
        assert_eq!(shm_prefix("sw_1a2b3c_node.0_10_0.global_mgmt"), None);
        assert_eq!(shm_prefix(&format!("sw_{H}_x")), None);
    }

    #[test]
    fn grouping_keeps_sweep_replays_and_test_runs_apart() {
        let names = [
            format!("sw_ab_{H}_1.data"),
            format!("sw_ab_r1_{H}_1.data"),
            format!("sw_ab_r10_{H}_1.data"),
            format!("swt_ab_1_{H}_1.data"),
            format!("swt_ab_10_{H}_1.data"),
            format!("swt_ab_10_{H}_2.data"),
            "sw_stray".to_string(),
            "iox2_other".to_string(),
        ];
        let (groups, strangers) = group_shm_names(names.iter().cloned());
        let keys: Vec<&str> = groups.keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "sw_ab_",
                "sw_ab_r10_",
                "sw_ab_r1_",
                "swt_ab_10_",
                "swt_ab_1_"
            ]
        );
        assert_eq!(groups["swt_ab_10_"].len(), 2);
        assert_eq!(strangers, ["sw_stray"]);
    }

    #[test]
    fn roots_and_prefixes_map_both_ways() {
        for (prefix, root) in [
            ("sw_1a2b_", "sw_1a2b"),
            ("sw_1a2b_r3_", "sw_1a2b-r3"),
            ("sw_1a2b_b12_", "sw_1a2b-b12"),
            ("swt_4d2_7_b0_", "swt_4d2_7-b0"),
            ("swt_4d2_7_", "swt_4d2_7"),
            ("swt_4d2_7_r0_", "swt_4d2_7-r0"),
            ("swt_4d27_", "swt_4d27"),
        ] {
            assert_eq!(root_name_for(prefix).as_deref(), Some(root), "{prefix}");
            assert_eq!(
                prefix_for_root_name(root).as_deref(),
                Some(prefix),
                "{root}"
            );
        }
        for not_root in ["sw_", "sw_-r3", "swarm-test-x", "sw_a b", "sw__x"] {
            assert_eq!(prefix_for_root_name(not_root), None, "{not_root}");
        }
    }

    #[test]
    fn a_sweep_base_covers_its_replays_only() {
        assert!(prefix_covered_by("sw_ab_", "sw_ab_"));
        assert!(prefix_covered_by("sw_ab_", "sw_ab_r4_"));
        assert!(!prefix_covered_by("sw_ab_", "sw_abc_"));
        assert!(!prefix_covered_by("sw_ab_r1_", "sw_ab_r10_"));
        assert!(!prefix_covered_by("swt_1_", "swt_1_2_"));
        assert!(prefix_covered_by("swt_1_2_", "swt_1_2_b0_"));
        assert!(!prefix_covered_by("swt_1_2_", "swt_1_2_b_"));
    }

    #[test]
    fn supervisor_pids_are_the_leading_parts_of_the_id() {
        assert_eq!(supervisor_pid_candidates("sw_4f2a_"), [0x4, 0x4f, 0x4f2]);
        assert_eq!(supervisor_pid_candidates("sw_4f2a_r2_"), [0x4, 0x4f, 0x4f2]);
        assert!(supervisor_pid_candidates("swt_4f2a_1_").is_empty());
    }
}
