//! With the `dds` feature: the Cyclone DDS peer transport's topic type. `idlc` (Debian's
//! `cyclonedds-tools`) turns `dds/swarm_dds.idl` into C (its topic descriptor: the type's
//! serialisation ops and key list), which is compiled with `dds/layout.c` and linked with
//! the system's libddsc (`cyclonedds-dev`). Without the feature it does nothing.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_DDS").is_none() {
        return;
    }
    dds::build();
}

#[cfg(feature = "dds")]
mod dds {
    use std::path::PathBuf;
    use std::process::Command;

    /// Where Debian's packages put the headers (`dds/dds.h`).
    const INCLUDE: &str = "/usr/include";

    pub fn build() {
        for input in ["dds/swarm_dds.idl", "dds/layout.c"] {
            println!("cargo:rerun-if-changed={input}");
        }
        println!("cargo:rerun-if-env-changed=SWARM_IDLC");
        let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
        let idlc = std::env::var("SWARM_IDLC").unwrap_or_else(|_| "idlc".into());
        let status = Command::new(&idlc)
            .arg("-o")
            .arg(&out)
            .arg("dds/swarm_dds.idl")
            .status()
            .unwrap_or_else(|e| {
                panic!("the `dds` feature runs `{idlc}` (Cyclone DDS's IDL compiler, Debian package cyclonedds-tools: `sudo apt-get install cyclonedds-dev cyclonedds-tools`): {e}")
            });
        assert!(status.success(), "{idlc} dds/swarm_dds.idl: {status}");
        cc::Build::new()
            .file(out.join("swarm_dds.c"))
            .file("dds/layout.c")
            .include(&out)
            .include(INCLUDE)
            .warnings(false)
            .compile("swarm_dds");
        println!("cargo:rustc-link-lib=ddsc");
    }
}

#[cfg(not(feature = "dds"))]
mod dds {
    pub fn build() {}
}
