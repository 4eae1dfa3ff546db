//! The machine a benchmark ran on, recorded in every row: figures without their machine
//! cannot be compared.

use serde::Serialize;

/// The machine, recorded in every row.
#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    /// CPU model name.
    pub(crate) cpu: String,
    /// Cores available to us.
    pub(crate) cores: usize,
    /// Kernel release.
    pub(crate) kernel: String,
    /// Build profile of the binaries.
    pub(crate) profile: &'static str,
}

impl Machine {
    /// Reads the CPU model, the cores available and the kernel release.
    pub(crate) fn read() -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| s.trim().to_string())
            .unwrap_or_default();
        Self {
            cpu,
            cores: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            kernel,
            profile: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            },
        }
    }
}
