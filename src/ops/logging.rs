//! Logging set-up shared by the three binaries: `tracing` to stderr, filtered by `RUST_LOG`,
//! colour only on a terminal (children log to files), iceoryx2 reduced to its errors.

use std::io::IsTerminal;

/// Installs the printing subscriber and `extra` beside it (a layer with its own filter,
/// which sees events whatever `RUST_LOG` prints); `default_filter` as in [`init`].
pub fn init_with(
    default_filter: &str,
    extra: Box<dyn tracing_subscriber::Layer<tracing_subscriber::Registry> + Send + Sync>,
) {
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    use tracing_subscriber::Layer;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| default_filter.into());
    let printed = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .with_filter(filter);
    tracing_subscriber::registry()
        .with(extra)
        .with(printed)
        .init();
    crate::transport::iox::quiet_iceoryx2_log();
}

/// Installs the subscriber; `default_filter` applies when `RUST_LOG` is not set.
pub fn init(default_filter: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| default_filter.into());
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    crate::transport::iox::quiet_iceoryx2_log();
}
