//! `[impairments]` through the real processes: one seed gives one trajectory to the byte,
//! another seed another; the world process and the in-process simulation impair alike; and
//! what each agent recorded receiving (`--record-observations`) is the impaired observation.

mod common;

use common::{trajectory, ConfigCopy, Row, Sandbox};

/// paper-fig2-d-large cut to 1500 ticks (under noise its robots never hold still long
/// enough to converge) with `impairments` as its `[impairments]` table.
fn impaired(impairments: &str) -> ConfigCopy {
    let text = std::fs::read_to_string(common::config("paper-fig2-d-large.toml")).unwrap();
    let text = common::edit(&text, "max_ticks = 100000", "max_ticks = 1500");
    ConfigCopy::write(
        "paper-fig2-d-large.toml",
        &format!("{text}\n[impairments]\n{impairments}\n"),
    )
}

const ALL: &str = "position_noise_std = 1e-4\nposition_noise_growth = 1e-3\ndropout = 0.1\n\
                   delay_ticks = 2\ncommand_loss = 0.1";

fn run(config: &ConfigCopy, extra: &[&str]) -> Sandbox {
    common::run_to_verdict("impairments", config.path(), extra)
}

fn csv(sb: &Sandbox) -> Vec<u8> {
    common::trajectory_bytes(sb)
}

#[test]
fn one_seed_gives_one_trajectory_and_another_seed_another() {
    let seven = impaired(&format!("seed = 7\n{ALL}"));
    let (a, b) = (run(&seven, &[]), run(&seven, &[]));
    assert!(csv(&a).len() > 1000);
    assert!(csv(&a) == csv(&b), "two runs with seed 7 differ");
    let counts = &a.report()["impairments"];
    assert_eq!(counts, &b.report()["impairments"]);
    for what in ["dropped_entries", "delayed_observations", "lost_commands"] {
        assert!(counts[what].as_u64().unwrap() > 0, "{what}: {counts}");
    }
    assert!(a.report()["summary"]
        .as_str()
        .unwrap()
        .contains("commands lost"));
    let eight = run(&impaired(&format!("seed = 8\n{ALL}")), &[]);
    assert!(
        csv(&a) != csv(&eight),
        "seeds 7 and 8 give the same trajectory"
    );
}

#[test]
fn processes_and_in_process_simulation_impair_alike() {
    let config = impaired(ALL);
    let processes = run(&config, &[]);
    let mut sim = Sandbox::new("impairments-sim");
    let done = sim.run(&["simulate", config.arg()]);
    assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
    assert!(csv(&processes) == csv(&sim), "run and simulate differ");
    assert_eq!(
        processes.report()["impairments"],
        sim.report()["impairments"]
    );
}

/// Each agent's recorded observations: (tick, own x, own y, entries).
fn seen(sb: &Sandbox, id: u32) -> Vec<(u64, f64, f64, usize)> {
    let path = sb.out.join("observations").join(format!("agent-{id}.csv"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut out: Vec<(u64, f64, f64, usize)> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let tick = f[0].parse().unwrap();
        if f[1].parse::<u32>().unwrap() == id && f[2] == "0" {
            out.push((tick, f[3].parse().unwrap(), f[4].parse().unwrap(), 0));
        } else if let Some(last) = out.last_mut().filter(|l| l.0 == tick) {
            last.3 += 1;
        }
    }
    out
}

fn own_row(rows: &[Row], tick: u64, id: u32) -> Row {
    *rows.iter().find(|r| r.tick == tick && r.id == id).unwrap()
}

#[test]
fn a_delayed_observation_shows_the_world_of_k_ticks_ago() {
    let sb = run(&impaired("delay_ticks = 3"), &["--record-observations"]);
    let rows = trajectory(&sb.out);
    let seen = seen(&sb, 1);
    assert!(seen.len() > 100);
    let ticks = (rows.len() / 4) as u64;
    for &(tick, x, y, _) in seen.iter().filter(|s| s.0 < ticks) {
        let then = own_row(&rows, tick.saturating_sub(3), 1);
        assert_eq!((x, y), (then.x, then.y), "tick {tick}");
    }
    assert_eq!(
        sb.report()["impairments"]["delayed_observations"],
        4 * (sb.report()["ticks"].as_u64().unwrap() - 1)
    );
}

#[test]
fn noisy_and_thinned_observations_are_what_the_agents_received() {
    let sb = run(
        &impaired("position_noise_std = 1e-4\ndropout = 0.25"),
        &["--record-observations"],
    );
    let rows = trajectory(&sb.out);
    let seen = seen(&sb, 1);
    let ticks = (rows.len() / 4) as u64;
    let judged: Vec<_> = seen.iter().filter(|s| s.0 < ticks).collect();
    let squares: f64 = judged
        .iter()
        .map(|&&(tick, x, y, _)| {
            let now = own_row(&rows, tick, 1);
            (x - now.x).powi(2) + (y - now.y).powi(2)
        })
        .sum();
    // Two coordinates of deviation 1e-4 each: the mean squared error is 2e-8.
    let mean = squares / judged.len() as f64;
    assert!(
        (1.5e-8..2.5e-8).contains(&mean),
        "mean squared noise {mean:e}"
    );
    // Robot 1 has two communication neighbours (and rarely senses robot 3 besides); a
    // quarter of them are dropped.
    let entries: usize = judged.iter().map(|s| s.3).sum();
    let share = entries as f64 / (2 * judged.len()) as f64;
    assert!((0.65..0.85).contains(&share), "{share} of the entries kept");
    let dropped = sb.report()["impairments"]["dropped_entries"]
        .as_u64()
        .unwrap();
    assert!(dropped > 0);
}
