//! `[impairments]`: every probability in [0, 1], every deviation finite and ≥ 0, the delay
//! bounded; a refusal names the field and its value.

use crate::config::error::{Checker, ConfigError};
use crate::config::model::world::{Impairments, DEFAULT_SEED, MAX_DELAY_TICKS};
use crate::config::schema::world::ImpairmentsSection;

/// The impairments `section` describes (`None` without the table: a perfect world).
pub(crate) fn impairments(
    ck: &Checker,
    section: Option<&ImpairmentsSection>,
) -> Result<Option<Impairments>, ConfigError> {
    let Some(s) = section else {
        return Ok(None);
    };
    let probability = |name: &str, value: Option<f64>| match value {
        None => Ok(0.0),
        Some(p) if (0.0..=1.0).contains(&p) => Ok(p),
        Some(p) => Err(ck.fail(
            format!("impairments.{name}"),
            p,
            "must be a probability in [0, 1]",
        )),
    };
    let deviation = |name: &str, value: Option<f64>| match value {
        None => Ok(0.0),
        Some(v) => ck.non_negative(&format!("impairments.{name}"), v),
    };
    let delay_ticks = s.delay_ticks.unwrap_or(0);
    if delay_ticks > MAX_DELAY_TICKS {
        return Err(ck.fail(
            "impairments.delay_ticks",
            delay_ticks,
            format!("must be at most {MAX_DELAY_TICKS} (the world keeps that many past states)"),
        ));
    }
    Ok(Some(Impairments {
        seed: s.seed.unwrap_or(DEFAULT_SEED),
        position_noise_std: deviation("position_noise_std", s.position_noise_std)?,
        position_noise_growth: deviation("position_noise_growth", s.position_noise_growth)?,
        dropout: probability("dropout", s.dropout)?,
        delay_ticks,
        command_loss: probability("command_loss", s.command_loss)?,
    }))
}
