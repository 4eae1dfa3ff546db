//! Sweeps through the real supervisor: the measured fraction moves the right way with the
//! gain, traps are found where the bound holds, and replays through the processes agree.

mod common;

use common::{config, Sandbox};

fn sweep(name: &str, args: &[&str]) -> (Sandbox, serde_json::Value) {
    let mut sb = Sandbox::new(&format!("sweep-{}", name.trim_end_matches(".toml")));
    let path = config(name);
    let mut all = vec!["sweep", path.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = sb.out.to_str().unwrap().to_string();
    all.extend_from_slice(&["--out", &out]);
    let done = sb.run(&all);
    assert_eq!(
        done.code, 0,
        "stdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    let text = std::fs::read_to_string(sb.out.join("sweep.json")).expect("sweep.json");
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    for file in ["sweep.csv", "fraction.svg"] {
        let bytes = std::fs::read(sb.out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(bytes.len() > 100, "{file} is empty");
    }
    (sb, report)
}

#[test]
fn fig1_trapped_fraction_falls_as_the_gain_rises() {
    let (_sb, report) = sweep(
        "paper-fig1-trapped.toml",
        &["--starts", "300", "--gains", "0.02:0.2:3", "--seed", "5"],
    );
    let gains = report["gains"].as_array().unwrap();
    let trapped: Vec<u64> = gains
        .iter()
        .map(|g| g["trapped"].as_u64().unwrap())
        .collect();
    assert_eq!(gains.len(), 3);
    assert!(
        trapped[0] > trapped[2],
        "trapped counts by gain: {trapped:?}"
    );
    assert!(trapped[0] > 0, "k_a = 0.02 must trap some starts");
    assert!(gains.iter().all(|g| g["runs"] == 300));
}

#[test]
fn trapped_despite_bound_sweep_finds_traps_where_the_bound_holds() {
    let (sb, report) = sweep(
        "trapped-despite-bound.toml",
        &[
            "--starts",
            "300",
            "--gains",
            "0.5:0.5:1",
            "--processes",
            "2",
        ],
    );
    assert_eq!(report["bound"]["holds"], true);
    let g = &report["gains"][0];
    assert!(g["trapped"].as_u64().unwrap() > 0, "{g}");
    assert!(g["fraction"].as_f64().unwrap() < 1.0);
    let minima: Vec<&serde_json::Value> = report["critical_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["kind"] == "spurious_minimum")
        .collect();
    assert!(!minima.is_empty());
    assert!(minima
        .iter()
        .all(|p| p["basin_fraction"].as_f64().unwrap() > 0.0));
    let statement = report["statement"].as_str().unwrap();
    assert!(
        statement.contains("does not guarantee convergence"),
        "{statement}"
    );
    assert_eq!(report["replay"]["agree"], 2, "{}", report["replay"]);
    assert!(std::fs::metadata(sb.out.join("basins.svg")).unwrap().len() > 1000);
    sb.assert_clean();
}

#[test]
fn check_names_the_spurious_minima_where_the_bound_holds() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .args([
            "check",
            config("trapped-despite-bound.toml").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains("bound (6): m1 = 0.016839 at β = 1.650"),
        "{text}"
    );
    assert!(text.contains("(holds; margin 9.90×)"), "{text}");
    assert!(
        text.contains("smallest Δφ over W") && text.contains("— positive"),
        "{text}"
    );
    let rows = text
        .lines()
        .filter(|l| l.trim_start().starts_with("spurious minimum"))
        .count();
    assert_eq!(rows, 2, "{text}");
    assert!(
        text.contains("1.013286") && text.contains("-0.227240"),
        "{text}"
    );
    assert!(text.contains("so convergence is not guaranteed"), "{text}");
}
