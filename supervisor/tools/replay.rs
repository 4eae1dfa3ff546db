//! `supervisor replay RUN.mcap`: a run rebuilt from its recording. The states go through
//! the same recorder and judge as in the run, so `trajectory.csv` comes out byte-identical,
//! `trajectory.svg`, `report.json` and `report.html` are drawn again, and the verdict is judged again from
//! the states and compared with the one the run recorded. A recording cut short (a killed
//! run) is rebuilt up to its last complete chunk; without a verdict in those states, the
//! replay's verdict is `incomplete` (exit 3, as for a run that ended before its verdict).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use swarm::config::model::Scenario;
use swarm::run::mcap::{read_recording, Recording, ReplayError};
use swarm::run::recorder::{Recorder, RunFacts};
use swarm::run::report::Report;
use swarm::run::verdict::Outcome;
use swarm::wire::messages::{STATUS_REJECTED, STATUS_SATURATED};

use crate::cli::ReplayArgs;

/// What a replay found.
pub struct Replayed {
    /// The rebuilt report (verdict judged again, where the states decide it).
    pub report: Report,
    /// The verdict the run recorded.
    pub recorded: Option<Outcome>,
    /// Whether the verdict came from the states (else: the recorded one, for a run that
    /// ended for a reason the states do not show, such as a dead process).
    pub judged: bool,
    /// Why the recording ends early, if it does (what the MCAP reader said).
    pub cut_short: Option<String>,
}

/// The command: reads the recording (before anything is written), takes the output
/// directory, rebuilds the run into it and says how its verdict was reached.
pub fn command(args: ReplayArgs) -> ExitCode {
    let rec = match read_recording(&args.recording) {
        Ok(rec) => rec,
        // A recording that is no file to read (missing, a FIFO, a device, too large) is bad
        // input; one that reads but does not decode is a failure.
        Err(e @ ReplayError::Read { .. }) => {
            eprintln!("error: {:#}", anyhow::Error::from(e));
            return ExitCode::from(2);
        }
        Err(e) => return crate::output::failure(e.into()),
    };
    let out = args.out.unwrap_or_else(|| default_out(&args.recording));
    let _out = match crate::output::take_out(&out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let done = match replay(&args.recording, rec, &out) {
        Ok(done) => done,
        Err(e) => return crate::output::failure(e),
    };
    // Every file is written: from here on the command only prints.
    crate::output::end_quietly_on_closed_stdout();
    let ticks = done.report.ticks;
    let again = done.report.outcome.name();
    let cut = done
        .cut_short
        .as_ref()
        .map(|why| format!(" of a recording cut short ({why})"))
        .unwrap_or_default();
    match (&done.recorded, done.judged) {
        (Some(recorded), true) if recorded.name() != again => {
            eprintln!(
                "error: the run recorded verdict {}, its states give {again}",
                recorded.name()
            );
            return ExitCode::from(3);
        }
        (Some(recorded), true) => println!(
            "replayed {ticks} ticks: verdict {again}, judged again from the states (the run recorded {})",
            recorded.name()
        ),
        (Some(_), false) => println!(
            "replayed {ticks} ticks: verdict {again} as recorded (the states alone do not decide it: the run ended for another reason)"
        ),
        (None, true) => println!(
            "replayed {ticks} ticks{cut}: verdict {again}, judged from the states (the recording has no verdict)"
        ),
        (None, false) => println!(
            "replayed {ticks} ticks{cut}: verdict {again}: the {ticks} ticks recovered end before a verdict"
        ),
    }
    crate::output::finished(Ok(done.report), &out)
}

/// Rebuilds `rec`, read from `recording`, into `out`.
pub fn replay(recording: &Path, rec: Recording, out: &Path) -> Result<Replayed> {
    let config = out.join(format!("{}.toml", rec.name));
    std::fs::write(&config, &rec.config_text)
        .with_context(|| format!("write {}", config.display()))?;
    let scn = Scenario::from_recording(&config, &rec.config_text)?;
    let mut recorder = Recorder::create(&scn, &config, out)?;
    let (mut saturated, mut rejected) = (0, 0);
    let mut judged = None;
    for (tick, robots) in &rec.states {
        saturated += robots
            .iter()
            .filter(|r| r.status == STATUS_SATURATED)
            .count() as u64;
        rejected += robots
            .iter()
            .filter(|r| r.status == STATUS_REJECTED)
            .count() as u64;
        if let Some(outcome) = recorder.tick(*tick, robots)? {
            judged = Some(outcome);
            break;
        }
    }
    let outcome = match (judged.clone(), &rec.outcome, &rec.cut_short) {
        (Some(outcome), _, _) => outcome,
        (None, Some(recorded), _) => recorded.clone(),
        (None, None, Some(why)) => Outcome::Incomplete {
            reason: incomplete_reason(recording, &rec, why),
        },
        (None, None, None) => bail!(
            "{}: the states give no verdict and the recording has none",
            recording.display()
        ),
    };
    let facts = RunFacts {
        mode: "replay",
        saturated,
        rejected,
        restarts: vec![0; scn.robots.len()],
        ..RunFacts::default()
    };
    let report = recorder.finish(outcome, facts)?;
    Ok(Replayed {
        report,
        recorded: rec.outcome,
        judged: judged.is_some(),
        cut_short: rec.cut_short,
    })
}

/// What the report of a replay of a recording cut short says of it.
fn incomplete_reason(recording: &Path, rec: &Recording, why: &str) -> String {
    let held = match rec.states.last() {
        Some((last, _)) => format!("its complete chunks hold ticks 0 to {last}"),
        None => "its complete chunks hold no tick".to_string(),
    };
    format!("{} was cut short ({why}); {held}", recording.display())
}

/// Where a replay of `recording` goes by default: `replay/` beside it.
pub fn default_out(recording: &Path) -> PathBuf {
    recording.parent().unwrap_or(Path::new(".")).join("replay")
}
