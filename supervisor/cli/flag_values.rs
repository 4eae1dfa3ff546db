//! The values of `supervisor run`'s test flags, parsed as clap hands them over: each error
//! says what was expected, with an example.

use std::time::Duration;

/// Parses `ID:KIND` for `--bad-agent`.
pub fn parse_bad_agent(text: &str) -> Result<(u32, String), String> {
    let (id, kind) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?}: expected ID:KIND, e.g. 2:nan"))?;
    if !matches!(kind, "nan" | "inf" | "fast") {
        return Err(format!("{kind:?}: the kinds are nan, inf and fast"));
    }
    Ok((
        id.parse().map_err(|e| format!("robot id {id:?}: {e}"))?,
        kind.to_string(),
    ))
}

/// Parses a number of seconds above 0 (`--world-stall-warn`, `--world-stall-limit`).
pub fn parse_seconds(text: &str) -> Result<Duration, String> {
    text.parse::<f64>()
        .ok()
        .filter(|s| *s > 0.0)
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| format!("{text:?} is not a number of seconds above 0"))
}

/// Parses a number of seconds of at least 0, such as `--live-linger 0`.
pub fn parse_linger(text: &str) -> Result<Duration, String> {
    text.parse::<f64>()
        .ok()
        .filter(|s| *s >= 0.0)
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| format!("{text:?} is not a number of seconds of at least 0"))
}

/// Parses `ID:US` for `--agent-delay`.
pub fn parse_delay(text: &str) -> Result<(u32, u64), String> {
    let (id, us) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?}: expected ID:US, e.g. 1:20000"))?;
    Ok((
        id.parse().map_err(|e| format!("robot id {id:?}: {e}"))?,
        us.parse().map_err(|e| format!("delay {us:?}: {e}"))?,
    ))
}
