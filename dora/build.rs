//! Sets `cfg(swarm_dora)` for this package's binaries: world/main.rs and agent/main.rs then
//! take the dora links of `swarm_dora` (the runtime's own build of them does not).

fn main() {
    println!("cargo::rustc-check-cfg=cfg(swarm_dora)");
    println!("cargo::rustc-cfg=swarm_dora");
}
