//! The benchmark runs end to end with tiny settings and writes well-formed outputs; the two
//! transports give byte-identical trajectories. Correctness only: no timing is asserted.

mod common;

use common::{config, ConfigCopy, Finished, Sandbox};

/// `supervisor bench <args> --out <the sandbox's directory>`, which must succeed; its
/// outcome and the rows of its bench.json.
fn bench(sb: &mut Sandbox, args: &str) -> (Finished, Vec<serde_json::Value>) {
    let out = sb.out.to_str().unwrap().to_string();
    let mut argv = vec!["bench"];
    argv.extend(args.split_whitespace());
    argv.extend(["--out", &out]);
    let done = sb.run(&argv);
    assert_eq!(
        done.code, 0,
        "stdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    let text = std::fs::read_to_string(sb.out.join("bench.json")).expect("bench.json");
    let rows: serde_json::Value = serde_json::from_str(&text).expect("bench.json is JSON");
    (done, rows.as_array().expect("an array of rows").clone())
}

#[test]
fn bench_writes_a_row_per_case_with_the_machine() {
    let mut sb = Sandbox::new("bench");
    // 200 Hz is within any machine's reach at these counts; 100 MHz is within none's, so
    // its real-time cases are skipped (a lockstep case cannot tick 25 million times a
    // second) and say so.
    let (done, all) = bench(
        &mut sb,
        "--agents 1,3 --ticks 40 --wait event --rate 200,100000000 --payload 4",
    );
    assert!(
        !all.iter().any(|r| r["rate_hz"] == 100_000_000.0),
        "an unreachable rate was run"
    );
    for (transport, n) in [
        ("iceoryx2-event", 1),
        ("iceoryx2-event", 3),
        ("uds-event", 1),
        ("uds-event", 3),
    ] {
        let skip =
            format!("skip {transport} real-time at 100000000 Hz with {n} agents: lockstep reached");
        assert!(done.stderr.contains(&skip), "{skip}\n{}", done.stderr);
    }
    let all = &all;
    let (floors, rows): (Vec<_>, Vec<_>) = all.iter().partition(|r| r["transport"] == "limit");
    assert_eq!(floors.len(), 2, "one floor row per agent count");
    for f in &floors {
        assert_eq!(f["ticks"], 40, "{f}");
        assert!(f["ticks_per_second"].as_f64().unwrap() > 0.0, "{f}");
        assert_eq!(f["floor_fraction"], 1.0, "{f}");
    }
    assert_eq!(
        rows.len(),
        10,
        "2 agent counts × 2 transports × (lockstep, 200 Hz real-time), plus 2 payload rows"
    );
    for r in rows
        .iter()
        .filter(|r| r["rate_hz"] == 0.0 && r["payload_entries"] == 0)
    {
        let fraction = r["floor_fraction"].as_f64().unwrap_or(-1.0);
        assert!(
            fraction > 0.0,
            "every lockstep row has its share of the floor: {r}"
        );
    }
    let payload: Vec<_> = rows.iter().filter(|r| r["payload_entries"] == 4).collect();
    assert_eq!(payload.len(), 2);
    assert!(payload
        .iter()
        .all(|r| r["payload_bytes"].as_u64().unwrap() == 56 + 4 * 48 && r["deadline_misses"] == 0));
    assert_eq!(rows.iter().filter(|r| r["rate_hz"] == 200.0).count(), 4);
    for r in &rows {
        assert_eq!(r["ticks"], 40, "{r}");
        assert_eq!(r["tick_us"]["samples"], 40);
        let fraction = r["miss_fraction"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&fraction), "{r}");
        if r["rate_hz"] == 0.0 {
            let agents = r["agents"].as_u64().unwrap();
            assert_eq!(r["deadline_misses"], 0, "{r}");
            assert_eq!(r["to_agent_us"]["samples"].as_u64().unwrap(), 40 * agents);
        } else {
            assert!(r["jitter_us"]["samples"] == 40, "{r}");
        }
        assert!(r["tick_us"]["p50"].as_f64().unwrap() > 0.0);
        assert!(r["tick_us"]["min"].as_f64().unwrap() <= r["tick_us"]["max"].as_f64().unwrap());
        assert!(
            r["world_max_rss_kb"].as_u64().unwrap() > 0
                && r["agent_max_rss_kb"].as_u64().unwrap() > 0
        );
        assert!(
            !r["machine"]["cpu"].as_str().unwrap().is_empty()
                && r["machine"]["cores"].as_u64().unwrap() >= 1
        );
    }
    let csv = std::fs::read_to_string(sb.out.join("bench.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 13, "a header and 12 rows");
    let columns = lines[0].split(',').count();
    assert!(
        lines[1..].iter().all(|l| l.split(',').count() == columns),
        "{csv}"
    );
    // Real-time rows say so in the CSV too, with what they measured.
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (rate, miss, jitter) = (col("rate_hz"), col("miss_fraction"), col("jitter_us_p50"));
    let realtime: Vec<Vec<&str>> = lines[1..]
        .iter()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[rate] == "200")
        .collect();
    let json_realtime = rows.iter().filter(|r| r["rate_hz"] == 200.0).count();
    assert!(
        json_realtime > 0 && realtime.len() == json_realtime,
        "{csv}"
    );
    for f in &realtime {
        let m: f64 = f[miss].parse().unwrap();
        let j: f64 = f[jitter].parse().unwrap();
        assert!((0.0..=1.0).contains(&m) && j >= 0.0, "{csv}");
    }
    for svg in ["tick-latency-vs-agents.svg", "tick-latency-cdf.svg"] {
        let text = std::fs::read_to_string(sb.out.join(svg)).unwrap();
        assert!(
            text.contains("<svg") && text.contains("iceoryx2-event") && text.contains("uds-event"),
            "{svg}"
        );
    }
    sb.assert_clean();
}

#[test]
fn both_transports_give_byte_identical_trajectories() {
    let path = config("paper-fig2-d-large.toml");
    let mut trajectories = Vec::new();
    for transport in ["iceoryx2", "uds"] {
        let mut sb = Sandbox::new(transport);
        let done = sb.run(&["run", path.to_str().unwrap(), "--transport", transport]);
        assert_eq!(done.code, 0, "{transport}: {}", done.stderr);
        sb.assert_clean();
        trajectories.push(std::fs::read(sb.out.join("trajectory.csv")).unwrap());
    }
    assert!(trajectories[0].len() > 1000);
    assert!(
        trajectories[0] == trajectories[1],
        "iceoryx2 and uds trajectories differ"
    );
}

/// `paper-fig2-d-large` for 300 ticks in real time at 200 Hz (5 ms period) with `extra`
/// options; such a run ends in timeout (exit 1).
fn fig2_at_200_hz(tag: &str, extra: &[&str]) -> Sandbox {
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[("max_ticks = 100000", "max_ticks = 300")],
    );
    let mut sb = Sandbox::new(tag);
    let mut args = vec!["run", cfg.arg(), "--rate", "200"];
    args.extend_from_slice(extra);
    let done = sb.run(&args);
    assert_eq!(
        done.code, 1,
        "a 300-tick run ends in timeout: {}",
        done.stderr
    );
    sb
}

/// How far robot 1 is from where it started, at the end of the run.
fn robot_1_travel(sb: &Sandbox) -> f64 {
    let rows = common::trajectory(&sb.out);
    let first = rows.iter().find(|r| r.id == 1).unwrap();
    let last = rows.iter().rev().find(|r| r.id == 1).unwrap();
    ((first.x - last.x).powi(2) + (first.y - last.y).powi(2)).sqrt()
}

#[test]
fn real_time_mode_counts_a_slow_agents_commands_as_stale() {
    // Robot 1 answers 20 ms late at a 200 Hz tick (5 ms period): its commands are stale and
    // it holds still; the other robots keep moving.
    let sb = fig2_at_200_hz("realtime", &["--agent-delay", "1:20000"]);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "timeout");
    // The real-time world stops on the supervisor's SIGTERM like the lockstep one.
    assert_eq!(report["world_exit"], "exit status: 0");
    let agents = report["agents"].as_array().unwrap();
    let misses: Vec<u64> = agents
        .iter()
        .map(|a| a["deadline_misses"].as_u64().unwrap())
        .collect();
    assert!(
        misses[0] > 270,
        "robot 1 must be stale nearly every tick: {misses:?}"
    );
    assert!(
        misses[1..].iter().all(|&m| m < 150),
        "the others answer in time: {misses:?}"
    );
    assert!(robot_1_travel(&sb) < 1e-3, "stale robot 1 moved");
    sb.assert_clean();
}

#[test]
fn real_time_mode_applies_a_late_answer_that_is_young_enough() {
    // Robot 1 answers 6 ms late at 200 Hz (5 ms period): each answer arrives during a later
    // tick than its own, but within the 40 ms maximum age, so the world must apply it.
    // (On the futex path such an answer is on the robot's command board when the world
    // looks for the next tick's; dropping it because its tick is not the current one
    // made robot 1 hold still every tick.)
    let sb = fig2_at_200_hz(
        "realtime-late",
        &["--agent-delay", "1:6000", "--max-age-us", "40000"],
    );
    let report = sb.report();
    let late = report["agents"][0]["deadline_misses"].as_u64().unwrap();
    assert!(
        late < 100,
        "robot 1's late answers must be applied, {late} of 300 ticks held still"
    );
    assert!(robot_1_travel(&sb) > 1e-3, "robot 1 held still");
    sb.assert_clean();
}

#[test]
fn bench_adds_python_rows_beside_the_built_in_agent() {
    let python = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python");
    if !python.join(".venv/bin/python").exists() {
        let why = "python/.venv is missing (see the Python set-up in docs/guides/controllers.md)";
        common::skip::skip(common::skip::Need::Python, why);
        return;
    }
    let mut sb = Sandbox::new("bench-python");
    let out = sb.out.to_str().unwrap().to_string();
    let done = sb.run(&[
        "bench",
        "--agents",
        "1",
        "--ticks",
        "30",
        "--transport",
        "iceoryx2",
        "--wait",
        "event",
        "--no-realtime",
        "--no-payload",
        "--agent",
        "built-in,python",
        "--python-dir",
        python.to_str().unwrap(),
        "--out",
        &out,
    ]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("bench.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    for n in [1, 16] {
        for agent in ["built-in", "python"] {
            let row = rows
                .iter()
                .find(|r| {
                    r["agent"] == agent && r["agents"] == n && r["transport"] == "iceoryx2-events"
                })
                .unwrap_or_else(|| panic!("no {agent} row at {n} agents"));
            assert_eq!(row["ticks"], 30, "{row}");
            assert_eq!(row["deadline_misses"], 0, "{row}");
        }
    }
    sb.assert_clean();
}

#[test]
fn bench_repeat_runs_rounds_with_their_own_floor_and_prints_medians() {
    let mut sb = Sandbox::new("bench-repeat");
    let (done, rows) = bench(
        &mut sb,
        "--repeat 2 --agents 2 --ticks 20 --wait event --no-realtime --no-payload --transport limit,iceoryx2",
    );
    let rows = &rows;
    let of = |transport: &str, round: u64| {
        rows.iter()
            .find(|r| r["transport"] == transport && r["repeat"] == round && r["recorded"] == false)
            .unwrap_or_else(|| panic!("no {transport} row of round {round}: {rows:?}"))
    };
    let mut rates = Vec::new();
    for round in 0..2 {
        let (floor, shm) = (of("limit", round), of("iceoryx2", round));
        let (f, s) = (
            floor["ticks_per_second"].as_f64().unwrap(),
            shm["ticks_per_second"].as_f64().unwrap(),
        );
        let fraction = shm["floor_fraction"].as_f64().unwrap();
        assert!(
            (fraction - s / f).abs() <= 1e-9 * (s / f),
            "round {round}: the fraction is of its own round's floor: {fraction} vs {s}/{f}"
        );
        assert!(
            sb.out.join(format!("round{}/cases", round + 1)).is_dir(),
            "each round's cases in a directory of their own"
        );
        rates.push(s);
    }
    assert_eq!(rows.len(), 4, "two rounds of a floor and an iceoryx2 row");
    assert!(
        sb.out.join("configs/ring-2.toml").is_file(),
        "the rounds' configs where the cases after them (the recording's cost) read them"
    );
    let median = format!(
        "{:.0} ticks/s [{:.0}, {:.0}]",
        (rates[0] + rates[1]) / 2.0,
        rates[0],
        rates[1]
    );
    assert!(
        done.stdout.contains("medians over 2 rounds") && done.stdout.contains(&median),
        "expected {median:?} in:\n{}",
        done.stdout
    );
    let csv = std::fs::read_to_string(sb.out.join("bench.csv")).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .ends_with(",world_priority,repeat,peer,peer_version,setting"));
    sb.assert_clean();
}
