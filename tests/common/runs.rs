//! Runs made to be acted on while they go: configs that converge late or never, and waiting
//! until a run is in lockstep.

use std::time::{Duration, Instant};

use super::{config, ConfigCopy, Sandbox};

/// Shipped config `name` with `convergence.hold_time` and `run.max_ticks` replaced: a larger
/// hold time makes a run that converges take longer (it converges all the same).
pub fn held(name: &str, hold_time: f64, max_ticks: i64) -> ConfigCopy {
    let text = std::fs::read_to_string(config(name)).expect("shipped config");
    let mut value: toml::Value = toml::from_str(&text).expect("shipped config is TOML");
    value["convergence"]["hold_time"] = toml::Value::Float(hold_time);
    value["run"]["max_ticks"] = toml::Value::Integer(max_ticks);
    ConfigCopy::write(name, &toml::to_string(&value).unwrap())
}

/// A formation that never ends on its own (it is killed).
pub fn endless() -> ConfigCopy {
    held("paper-fig2-d-large.toml", 1e6, 100_000_000)
}

/// `paper-fig2-d-large` held 60 s (simulated) at its target: converges after about 13 000
/// ticks, a few seconds, long enough to act on it while it runs.
pub fn slow_converging() -> ConfigCopy {
    held("paper-fig2-d-large.toml", 60.0, 100_000)
}

/// Waits until the run is in lockstep: its trajectory has grown past `bytes`.
pub fn wait_until_ticking(sb: &mut Sandbox, bytes: u64) {
    let start = Instant::now();
    let csv = sb.out.join("trajectory.csv");
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < bytes {
        assert!(
            sb.child().running(),
            "the run ended before it was under way"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not start ticking"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}
