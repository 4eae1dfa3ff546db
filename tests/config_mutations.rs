//! The fuzz target's property on the stable toolchain, in every CI run: mutated shipped
//! configs (bytes replaced, inserted or deleted, lines dropped or repeated) give a scenario
//! or an error naming the file, never a panic (with, beside them, a two-host config whose
//! hosts have `tls` credentials, which no shipped config has). `cargo fuzz` (fuzz/, see docs/guides/configs.md) searches
//! far deeper; this keeps the property from regressing between fuzzing sessions.

use std::path::Path;

use proptest::prelude::*;
use swarm::config::model::Scenario;

fn shipped() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut texts: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap())
        .collect();
    texts.sort();
    let split = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-fig2-two-hosts.toml"),
    )
    .unwrap();
    let tls = |h: &str| {
        format!(
            "tls = {{ ca = \"certs/ca.pem\", cert = \"certs/{h}.pem\", key = \"certs/{h}.key\" }}"
        )
    };
    let tls_split = split
        .lines()
        .map(|l| match l {
            l if l.starts_with("insecure = true") && l.contains('#') => tls("a"),
            "insecure = true" => tls("b"),
            l => l.replace("tcp/", "quic/"),
        })
        .collect::<Vec<_>>()
        .join("\n");
    // Valid where [hosts] is (a build without the bridge refuses any [hosts]).
    if cfg!(feature = "zenoh") {
        Scenario::from_toml(Path::new("split-tls.toml"), &tls_split)
            .expect("the tls variant is valid");
    }
    texts.push(tls_split);
    texts
}

/// One edit of a config text.
#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    DropLine(usize),
    RepeatLine(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Bytes that matter to TOML and to numbers, plus anything.
    let byte = prop_oneof![
        Just(b'='),
        Just(b'['),
        Just(b']'),
        Just(b'"'),
        Just(b'-'),
        Just(b'.'),
        Just(b'0'),
        Just(b'9'),
        Just(b'e'),
        Just(b'\n'),
        any::<u8>(),
    ];
    prop_oneof![
        (any::<usize>(), byte.clone()).prop_map(|(at, b)| Edit::Replace(at, b)),
        (any::<usize>(), byte).prop_map(|(at, b)| Edit::Insert(at, b)),
        any::<usize>().prop_map(Edit::Delete),
        any::<usize>().prop_map(Edit::DropLine),
        any::<usize>().prop_map(Edit::RepeatLine),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for e in edits {
        let len = bytes.len().max(1);
        match *e {
            Edit::Replace(at, b) if !bytes.is_empty() => bytes[at % len] = b,
            Edit::Insert(at, b) => bytes.insert(at % (bytes.len() + 1), b),
            Edit::Delete(at) if !bytes.is_empty() => {
                bytes.remove(at % len);
            }
            Edit::DropLine(k) | Edit::RepeatLine(k) => {
                let mut lines: Vec<Vec<u8>> =
                    bytes.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let k = k % lines.len();
                if matches!(e, Edit::DropLine(_)) {
                    lines.remove(k);
                } else {
                    let line = lines[k].clone();
                    lines.insert(k, line);
                }
                bytes = lines.join(&b'\n');
            }
            _ => {}
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_configs_never_panic(
        which in any::<usize>(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let texts = shipped();
        let mutated = apply(&texts[which % texts.len()], &edits);
        let Ok(text) = String::from_utf8(mutated) else { return Ok(()); };
        match Scenario::from_toml(Path::new("mutated.toml"), &text) {
            Ok(scn) => {
                prop_assert!(!scn.robots.is_empty());
                prop_assert!(scn.dt.is_finite() && scn.dt > 0.0);
                prop_assert_eq!(scn.recovery.policies.len(), scn.robots.len());
            }
            Err(e) => prop_assert!(e.to_string().contains("mutated.toml"), "{}", e),
        }
    }
}
