//! How the links of a split run are secured: every host's `tls` credentials (or its explicit
//! `insecure = true`), checked against its endpoint and the other hosts; and, on the machine
//! that uses them, that its files are there, readable and PEM ([`credentials`]).

use std::os::unix::fs::PermissionsExt;
use std::path::Path;

use crate::config::bounded_read;
use crate::config::error::{Checker, ConfigError};
use crate::config::model::placement::{Host, Security, TlsFiles};
use crate::config::schema::hosts::HostSection;

/// The security of host `name`, its files resolved against `dir` (the config's directory).
pub(crate) fn security(
    ck: &Checker<'_>,
    name: &str,
    h: &HostSection,
    dir: &Path,
) -> Result<Security, ConfigError> {
    let field = |f: &str| format!("hosts.{name}.{f}");
    let tls_endpoint = h.endpoint.starts_with("quic/");
    match (&h.tls, h.insecure) {
        (Some(_), true) => Err(ck.fail_shown(
            field("insecure"),
            "true",
            "a host has either `tls` credentials or `insecure = true`, not both",
        )),
        (None, false) => Err(ck.fail_shown(
            format!("hosts.{name}"),
            format!("endpoint {:?} without credentials", h.endpoint),
            "a split run's links need `tls = { ca = \"…\", cert = \"…\", key = \"…\" }` (docs/guides/across-machines.md: \"Secure links\"), or `insecure = true` said explicitly for loopback or a trusted network",
        )),
        (None, true) if tls_endpoint => Err(ck.fail(
            field("endpoint"),
            &h.endpoint,
            "a quic/ endpoint needs this host's `tls` credentials, not `insecure = true`",
        )),
        (None, true) => Ok(Security::Insecure),
        (Some(_), false) if !tls_endpoint => Err(ck.fail(
            field("endpoint"),
            &h.endpoint,
            "with `tls` credentials the endpoint is quic/<address>:<port> (QUIC: TLS 1.3 over UDP)",
        )),
        (Some(tls), false) => {
            let path = |f: &str, p: &str| {
                if p.trim().is_empty() {
                    Err(ck.fail(field(&format!("tls.{f}")), p, "must name a PEM file"))
                } else {
                    Ok(dir.join(p))
                }
            };
            Ok(Security::Tls(TlsFiles {
                ca: path("ca", &tls.ca)?,
                cert: path("cert", &tls.cert)?,
                key: path("key", &tls.key)?,
            }))
        }
    }
}

/// Every host secured the same way: TLS for all, or `insecure = true` for all (a bridge's
/// Zenoh session has one security for all its links).
pub(crate) fn same_everywhere(ck: &Checker<'_>, hosts: &[Host]) -> Result<(), ConfigError> {
    let tls = |h: &Host| matches!(h.security, Security::Tls(_));
    let (Some(first), Some(other)) = (
        hosts.first(),
        hosts.iter().find(|h| tls(h) != tls(&hosts[0])),
    ) else {
        return Ok(());
    };
    let says = |h: &Host| {
        if tls(h) {
            format!("{} has tls", h.name)
        } else {
            format!("{} is insecure", h.name)
        }
    };
    Err(ck.fail_shown(
        "hosts",
        format!("{}, {}", says(first), says(other)),
        "every host of a run is secured the same way: all with `tls`, or all `insecure = true`",
    ))
}

/// On the machine of host `host`: its TLS files exist, are regular files of at most
/// [`bounded_read::CONFIG_CAP`] bytes of readable PEM, and its key is
/// readable by its owner only. `file` is the config (named in the refusal). Nothing to check
/// for an insecure host.
pub fn credentials(file: &Path, host: &Host) -> Result<(), ConfigError> {
    let Security::Tls(tls) = &host.security else {
        return Ok(());
    };
    let ck = Checker {
        file,
        find_programs: true,
    };
    let field = |f: &str| format!("hosts.{}.tls.{f}", host.name);
    let read = |f: &str, path: &Path, marker: &str, what: &str| {
        let shown = format!("{:?}", path.display().to_string());
        let text = bounded_read::read_text(path, bounded_read::CONFIG_CAP)
            .map_err(|e| ck.fail_shown(field(f), &shown, format!("cannot read: {e}")))?;
        if !text.contains(marker) {
            return Err(ck.fail_shown(
                field(f),
                &shown,
                format!("is not {what} (no `{marker}` line): docs/guides/across-machines.md, \"Secure links\", makes them"),
            ));
        }
        Ok(())
    };
    read(
        "ca",
        &tls.ca,
        "-----BEGIN CERTIFICATE-----",
        "a PEM certificate",
    )?;
    read(
        "cert",
        &tls.cert,
        "-----BEGIN CERTIFICATE-----",
        "a PEM certificate",
    )?;
    read("key", &tls.key, "PRIVATE KEY-----", "a PEM private key")?;
    let mode = std::fs::metadata(&tls.key)
        .map(|m| m.permissions().mode() & 0o777)
        .unwrap_or(0);
    if mode & 0o077 != 0 {
        return Err(ck.fail_shown(
            field("key"),
            format!("{:?}", tls.key.display().to_string()),
            format!(
                "other users can read or write this private key (mode {mode:04o}): `chmod 600` it"
            ),
        ));
    }
    Ok(())
}
