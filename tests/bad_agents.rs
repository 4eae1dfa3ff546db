//! A misbehaving agent, through the real binaries: what it sends is checked before the world
//! integrates it. Robot 2 sends NaN (rejected every tick: it holds still) or a million-fold
//! speed (saturated to the run's speed limit every tick); no state ever becomes non-finite.

mod common;

use common::{trajectory, ConfigCopy, Sandbox};

#[test]
fn bad_commands_are_never_integrated() {
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[("max_ticks = 100000", "max_ticks = 400\nspeed_limit = 0.004")],
    );
    for kind in ["nan", "fast"] {
        let mut sb = Sandbox::new(&format!("bad-{kind}"));
        let done = sb.run(&["run", cfg.arg(), "--bad-agent", &format!("2:{kind}")]);
        assert!(done.code == 0 || done.code == 1, "{kind}: {}", done.stderr);
        let report = sb.report();
        let ticks = report["ticks"].as_u64().unwrap();
        let rows = trajectory(&sb.out);
        assert!(
            rows.iter()
                .all(|r| [r.x, r.y, r.vx, r.vy].iter().all(|v| v.is_finite())),
            "{kind}: non-finite state"
        );
        assert!(
            rows.iter()
                .all(|r| (r.vx * r.vx + r.vy * r.vy).sqrt() <= 0.004 * (1.0 + 1e-12)),
            "{kind}: speed limit broken"
        );
        let robot2: Vec<_> = rows.iter().filter(|r| r.id == 2).collect();
        if kind == "nan" {
            assert_eq!(
                report["rejected_commands"].as_u64().unwrap(),
                ticks,
                "every robot-2 command is rejected"
            );
            // Which robot, how many and why: in the report's agents and summary, and in the
            // lines under the verdict.
            assert_eq!(report["agents"][1]["id"], 2);
            assert_eq!(report["agents"][1]["rejected_commands"], ticks);
            assert_eq!(report["agents"][0]["rejected_commands"], 0);
            let why = "commands rejected as not finite";
            let which = format!("robot 2 {ticks}");
            let summary = report["summary"].as_str().unwrap();
            assert!(
                summary.contains(why) && summary.contains(&which),
                "{summary}"
            );
            assert!(
                done.stdout.contains(why) && done.stdout.contains(&which),
                "{}",
                done.stdout
            );
            assert!(
                robot2
                    .iter()
                    .all(|r| r.x == robot2[0].x && r.y == robot2[0].y),
                "robot 2 must hold still"
            );
        } else {
            assert!(
                report["saturated_commands"].as_u64().unwrap() >= ticks,
                "robot 2 is saturated every tick"
            );
            assert_eq!(report["rejected_commands"], 0);
        }
        sb.assert_clean();
    }
}
