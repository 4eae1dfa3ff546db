//! `supervisor certs CONFIG`: makes the TLS files a split config names — a new CA, and for
//! every host a certificate signed by it (its endpoint's address as subject alternative
//! name, for both server and client authentication) and its private key (mode 0600) — at
//! the paths of each host's `tls` entry. The CA's own key is not written: nothing can sign
//! another certificate for this CA afterwards (run the command again, for every host, to
//! change the set). docs/guides/across-machines.md, "Secure links", gives the same with openssl.

use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use swarm::config::model::placement::{Host, Security};
use swarm::config::model::Scenario;

/// What `certs` writes for one run.
pub struct CertsOptions {
    /// Days the certificates are valid from now.
    pub days: u32,
    /// Replace files that exist.
    pub force: bool,
}

/// Writes the CA and every host's certificate and key; returns the files written.
pub fn make(scn: &Scenario, opts: &CertsOptions) -> Result<Vec<PathBuf>> {
    let placement = scn.hosts.as_ref().ok_or_else(|| {
        anyhow!(
            "{} has no [hosts]: a run on one machine has no links to secure",
            scn.name
        )
    })?;
    let hosts: Vec<(&Host, &swarm::config::model::placement::TlsFiles)> = placement
        .hosts
        .iter()
        .filter_map(|h| match &h.security {
            Security::Tls(files) => Some((h, files)),
            Security::Insecure => None,
        })
        .collect();
    if hosts.is_empty() {
        bail!("the hosts of {} are `insecure = true`: give each a `tls = {{ ca, cert, key }}` entry first", scn.name);
    }
    let mut targets: Vec<&Path> = Vec::new();
    for (_, f) in &hosts {
        for p in [&f.ca, &f.cert, &f.key] {
            if !targets.contains(&p.as_path()) {
                targets.push(p);
            }
        }
    }
    if !opts.force {
        if let Some(there) = targets.iter().find(|p| p.exists()) {
            bail!(
                "{} exists: nothing written (--force replaces the files)",
                there.display()
            );
        }
    }
    let now = time::OffsetDateTime::now_utc();
    let validity = |params: &mut CertificateParams| {
        params.not_before = now - time::Duration::minutes(5);
        params.not_after = now + time::Duration::days(i64::from(opts.days));
    };
    let mut ca = CertificateParams::new(Vec::new())?;
    ca.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    // A name of its own (the time), so that a certificate of another CA made from the
    // same config is refused as of an unknown issuer, not as a forgery of this one.
    ca.distinguished_name.push(
        DnType::CommonName,
        format!("swarm CA of {} {}", scn.name, now.unix_timestamp_nanos()),
    );
    ca.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    validity(&mut ca);
    let ca_key = KeyPair::generate()?;
    let ca_pem = ca.self_signed(&ca_key)?.pem();
    let issuer = Issuer::new(ca, ca_key);
    let mut written = Vec::new();
    for (host, files) in hosts {
        let address = endpoint_address(&host.endpoint)?;
        let mut params = CertificateParams::new(vec![address.to_string()])
            .with_context(|| format!("host {}: subject alternative name {address:?}", host.name))?;
        params
            .distinguished_name
            .push(DnType::CommonName, format!("swarm host {}", host.name));
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        params.use_authority_key_identifier_extension = true;
        validity(&mut params);
        let key = KeyPair::generate()?;
        let cert = params.signed_by(&key, &issuer)?;
        if !written.contains(&files.ca) {
            write(&files.ca, ca_pem.as_bytes(), 0o644)?;
            written.push(files.ca.clone());
        }
        write(&files.cert, cert.pem().as_bytes(), 0o644)?;
        write(&files.key, key.serialize_pem().as_bytes(), 0o600)?;
        written.extend([files.cert.clone(), files.key.clone()]);
    }
    Ok(written)
}

/// The address of a `quic/<address>:<port>` endpoint (an IPv6 address without its brackets).
fn endpoint_address(endpoint: &str) -> Result<&str> {
    let addr = endpoint
        .split_once('/')
        .and_then(|(_, a)| a.rsplit_once(':'))
        .map(|(host, _)| host)
        .ok_or_else(|| anyhow!("endpoint {endpoint:?} has no address"))?;
    Ok(addr
        .strip_prefix('[')
        .and_then(|a| a.strip_suffix(']'))
        .unwrap_or(addr))
}

/// Writes `bytes` to `path` with `mode`, making its directory (owner-only) if need be.
fn write(path: &Path, bytes: &[u8], mode: u32) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(dir)
            .with_context(|| format!("create {}", dir.display()))?;
    }
    // A file replaced with --force loses its old mode too.
    let _ = std::fs::remove_file(path);
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(mode)
        .open(path)
        .with_context(|| format!("create {}", path.display()))?;
    file.write_all(bytes)
        .with_context(|| format!("write {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::endpoint_address;

    #[test]
    fn the_address_of_an_endpoint() {
        assert_eq!(endpoint_address("quic/10.0.0.2:7447").unwrap(), "10.0.0.2");
        assert_eq!(
            endpoint_address("quic/robot-b.lan:7447").unwrap(),
            "robot-b.lan"
        );
        assert_eq!(endpoint_address("quic/[::1]:7447").unwrap(), "::1");
    }
}
