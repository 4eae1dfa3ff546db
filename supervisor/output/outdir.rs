//! Default run directories: `runs/<config>-<mode>-<UTC time>`, sortable, and each claimed by
//! creating it, so two commands started in the same second never share one.

use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

/// `runs/<name>-<mode>-<YYYYmmdd-HHMMSS>` in UTC, with a counter if it exists already;
/// created by this call (see [`default_dir`]).
pub fn default_for(name: &str, mode: &str) -> PathBuf {
    default_dir(&format!("{name}-{mode}"))
}

/// `runs/<stem>-<YYYYmmdd-HHMMSS>` in UTC, with a counter if it exists already. The
/// directory is created here, by a `mkdir` that fails if it exists, so that a command started
/// at the same second takes the next name instead of this one; if it cannot be created, the
/// name is returned all the same and the command's own creation of it says why.
pub fn default_dir(stem: &str) -> PathBuf {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let stamp = utc_stamp(secs);
    let runs = PathBuf::from("runs");
    let _ = std::fs::create_dir_all(&runs);
    let base = runs.join(format!("{stem}-{stamp}"));
    let mut candidate = base.clone();
    let mut k = 1;
    loop {
        match std::fs::create_dir(&candidate) {
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                candidate = PathBuf::from(format!("{}-{k}", base.display()));
                k += 1;
            }
            _ => return candidate,
        }
    }
}

/// `YYYYmmdd-HHMMSS` for seconds since the Unix epoch (proleptic Gregorian, UTC).
fn utc_stamp(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn stamps_known_dates() {
        assert_eq!(super::utc_stamp(0), "19700101-000000");
        assert_eq!(super::utc_stamp(1_797_170_000), "20261213-135320");
        assert_eq!(super::utc_stamp(951_782_400), "20000229-000000");
    }
}
