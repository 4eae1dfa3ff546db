//! `[agent]` and the robots' `agent = [...]`: every user program is found (a path relative to
//! the config file, or a name on `PATH`) and startable (`program.rs`: executable, its `#!`
//! interpreter there) when the config is loaded, so that `supervisor check` refuses a run
//! whose agents could never start. A missing interpreter of the repository's Python venv is
//! refused apart ([`ConfigError::NotSetUp`]): the set-up is missing, not the config wrong.

use std::path::{Path, PathBuf};

use crate::config::error::{Checker, ConfigError};
use crate::config::model::agent::{AgentProgram, UserCommand, PYTHON_VENV, TRANSPORT_NAMES};
use crate::config::schema::agent::AgentSection;
use crate::config::validate::program;

/// The transports a config's user programs speak (`None`: any), checked by name.
pub(crate) fn transports(
    ck: &Checker,
    section: Option<&AgentSection>,
) -> Result<Option<Vec<String>>, ConfigError> {
    let Some(list) = section.and_then(|s| s.transports.as_ref()) else {
        return Ok(None);
    };
    if list.is_empty() {
        return Err(ck.fail("agent.transports", list, "name at least one transport"));
    }
    for (k, name) in list.iter().enumerate() {
        if !TRANSPORT_NAMES.contains(&name.as_str()) {
            return Err(ck.fail(
                format!("agent.transports[{k}]"),
                name,
                format!("not a transport; the transports are {TRANSPORT_NAMES:?}"),
            ));
        }
    }
    Ok(Some(list.clone()))
}

/// The cap of each agent's log: `[agent] log_cap_bytes`, at least 1, else the default.
pub(crate) fn log_cap(ck: &Checker, section: Option<&AgentSection>) -> Result<u64, ConfigError> {
    match section.and_then(|s| s.log_cap_bytes) {
        None => Ok(crate::config::schema::agent::DEFAULT_LOG_CAP),
        Some(0) => Err(ck.fail(
            "agent.log_cap_bytes",
            0,
            "a log keeps at least 1 byte (the default is 4194304: 4 MiB)",
        )),
        Some(cap) => Ok(cap),
    }
}

/// Robot `robot`'s agent: its own `agent = [...]` (field `field`) if it has one, else
/// `[agent] command`, else the built-in agent.
pub(crate) fn program(
    ck: &Checker,
    section: Option<&AgentSection>,
    own: Option<&Vec<String>>,
    field: &str,
    robot: u32,
) -> Result<AgentProgram, ConfigError> {
    let (field, argv) = match (own, section.and_then(|s| s.command.as_ref())) {
        (Some(argv), _) => (field.to_string(), argv),
        (None, Some(argv)) => ("agent.command".to_string(), argv),
        (None, None) => return Ok(AgentProgram::BuiltIn),
    };
    let Some((written, args)) = argv.split_first() else {
        return Err(ck.fail(
            field,
            argv,
            format!("robot {robot}: give the program and its arguments"),
        ));
    };
    let dir = config_dir(ck.file);
    if !ck.find_programs {
        return Ok(AgentProgram::Command(UserCommand {
            written: written.clone(),
            program: PathBuf::from(written),
            args: args.to_vec(),
            dir,
        }));
    }
    let venv = dir.join(written);
    if written.contains('/') && venv.ends_with(PYTHON_VENV) && !venv.exists() {
        return Err(ConfigError::NotSetUp {
            file: ck.file.to_path_buf(),
            field,
            value: written.clone(),
            program: venv,
        });
    }
    let program = program::find(written, &dir)
        .map_err(|why| ck.fail(&field, written, format!("robot {robot}: {why}")))?;
    Ok(AgentProgram::Command(UserCommand {
        written: written.clone(),
        program,
        args: args.to_vec(),
        dir,
    }))
}

/// The directory of the config file, absolute (user programs run there).
fn config_dir(file: &Path) -> PathBuf {
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.unwrap_or(Path::new("."));
    std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf())
}
/// A robot's parameters: `[agent] params` with its own `params` (field `field`) over them,
/// key by key. Every value must be one an agent can be handed (no TOML dates and times).
pub(crate) fn params(
    ck: &Checker,
    section: Option<&AgentSection>,
    own: Option<&toml::Table>,
    field: &str,
) -> Result<toml::Table, ConfigError> {
    let mut merged = toml::Table::new();
    for (table, name) in [
        (section.and_then(|s| s.params.as_ref()), "agent.params"),
        (own, field),
    ] {
        for (key, value) in table.into_iter().flatten() {
            if let Some(bad) = dated(value) {
                return Err(ck.fail(
                    format!("{name}.{key}"),
                    bad.to_string(),
                    "a parameter is a number, string, boolean, array or table, not a date or time",
                ));
            }
            merged.insert(key.clone(), value.clone());
        }
    }
    Ok(merged)
}

/// The first date or time in `value`, if any.
fn dated(value: &toml::Value) -> Option<&toml::value::Datetime> {
    match value {
        toml::Value::Datetime(d) => Some(d),
        toml::Value::Array(items) => items.iter().find_map(dated),
        toml::Value::Table(t) => t.values().find_map(dated),
        _ => None,
    }
}
