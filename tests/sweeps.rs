//! Sweeps through the real supervisor: the measured fraction moves the right way with the
//! gain, traps are found where the bound holds, and replays through the processes agree.

mod common;

use common::{config, ConfigCopy, Sandbox};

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

/// A ring of `n` robots of radius 0.01 on a circle of radius 0.2·n, each linked to the next,
/// whose targets are a ring half as wide and turned by 0.3 rad (tools/soak.py's ring).
fn ring(n: usize) -> String {
    let mut text = String::from(
        "version = 1\n[run]\ndt = 0.001\nmax_ticks = 1000\n[repulsive]\nk_r = 1e-6\nd = 0.01\n\
         [convergence]\ntolerance = 1e-4\nspeed_tolerance = 1e-4\nhold_time = 0.5\n\
         [formation]\nrobot_radius = 0.01\ngain = 1.0\n",
    );
    let r = 0.2 * n as f64;
    let at = |k: usize, radius: f64, phase: f64| {
        let a = std::f64::consts::TAU * k as f64 / n as f64 + phase;
        (radius * a.cos(), radius * a.sin())
    };
    for k in 0..n {
        let (x, y) = at(k, r, 0.0);
        text += &format!(
            "[[formation.robots]]\nid = {}\nstart = [{x:?}, {y:?}]\n",
            k + 1
        );
    }
    for k in 0..n {
        let j = (k + 1) % n;
        let ((ax, ay), (bx, by)) = (at(k, r / 2.0, 0.3), at(j, r / 2.0, 0.3));
        text += &format!(
            "[[formation.edges]]\nrobots = [{}, {}]\noffset = [{:?}, {:?}]\n",
            k + 1,
            j + 1,
            ax - bx,
            ay - by
        );
    }
    text
}

#[test]
fn check_reports_a_formation_whose_w_gives_too_few_starts() {
    // Uniform draws in the box around starts and targets land in W (no overlap, φ̃ below the
    // start's) about once in 10⁷ for this ring: 2 of the 2000 the trace search wants.
    let cfg = ConfigCopy::write("ring8.toml", &ring(8));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .args(["check", cfg.arg()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{text}{err}");
    assert!(!err.contains("error"), "{err}");
    assert!(
        text.contains("ring8: formation, 8 robots, 8 edges"),
        "{text}"
    );
    assert!(text.contains("bound (11): m2 = "), "{text}");
    assert!(
        text.contains("  trace (10) over W: not analysed: not enough valid starts (found 2 of 2000 in 20000000 draws)"),
        "{text}"
    );
    assert!(
        text.contains(
            "the trace over W was not searched: not enough valid starts (found 2 of 2000)"
        ),
        "{text}"
    );
}

#[test]
fn an_impairment_sweep_measures_each_value_over_its_seeds() {
    let args = ["--impairment", "dropout=0:0.6:3", "--starts", "3"];
    let (a, report) = sweep("paper-fig2-d-large.toml", &args);
    assert_eq!(report["impairment"], "dropout");
    let values = report["values"].as_array().unwrap();
    assert_eq!(values.len(), 3);
    assert!(values.iter().all(|v| v["runs"] == 3), "{values:?}");
    // Without dropout every seed is the shipped run, which converges.
    assert_eq!(values[0]["gain"], 0.0);
    assert_eq!(values[0]["fraction"], 1.0);
    assert!(values[0]["max_final_error"].as_f64().unwrap() < 1e-4);
    // The seeds draw different dropouts: the runs at 0.6 are not all alike.
    let csv = std::fs::read_to_string(a.out.join("sweep.csv")).unwrap();
    let at_most: Vec<&str> = csv.lines().filter(|l| l.starts_with("0.6,")).collect();
    assert_eq!(at_most.len(), 3);
    assert!(
        at_most[0] != at_most[1] || at_most[1] != at_most[2],
        "{at_most:?}"
    );
    // And the study is reproducible to the byte.
    let (b, _) = sweep("paper-fig2-d-large.toml", &args);
    assert_eq!(
        csv,
        std::fs::read_to_string(b.out.join("sweep.csv")).unwrap()
    );
}
