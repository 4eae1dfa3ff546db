//! `--live` for `run` and `simulate`: the live view started beside the recording, and closed
//! after the report is written: it waits for its clients to leave (at most the linger), then
//! closes their connections with status 1000 and the verdict as the reason.

use std::sync::Arc;

use anyhow::Result;
use swarm::run::live::{LiveOptions, LiveServer};
use swarm::run::recorder::Recorder;
use swarm::run::verdict::Outcome;

/// Starts the live view of `opts` and feeds it what `recorder` records.
pub fn start(opts: &LiveOptions, recorder: Recorder) -> Result<(Recorder, Arc<LiveServer>)> {
    let server = Arc::new(LiveServer::start(&opts.addr)?);
    println!(
        "live view: ws://{} (foxglove.websocket.v1; in Foxglove: Open connection → Foxglove WebSocket)",
        server.local_addr()
    );
    Ok((recorder.with_live(server.clone()), server))
}

/// Ends the live view `server` (if the recorder has let go of it) after a run that ended
/// with `outcome`, waiting at most `opts.linger` for its clients to leave.
pub fn close(server: Option<Arc<LiveServer>>, opts: &LiveOptions, outcome: &Outcome) {
    let Some(server) = server.and_then(|live| Arc::try_unwrap(live).ok()) else {
        return;
    };
    let clients = server.clients();
    if clients > 0 && !opts.linger.is_zero() {
        eprintln!(
            "live view: the run is over; waiting for {clients} client(s) to leave, at most {} s (--live-linger)",
            opts.linger.as_secs_f64()
        );
    }
    let reason = format!("run finished: verdict {}", outcome.name());
    let stats = server.close(&reason, opts.linger);
    eprintln!(
        "live view: {} client(s), {} messages sent, {} dropped for slow clients",
        stats.clients, stats.sent, stats.dropped
    );
}

/// The live view asked for by `--live [ADDR]` and `--live-linger SECONDS`, if any.
pub fn options(addr: Option<String>, linger: Option<std::time::Duration>) -> Option<LiveOptions> {
    addr.map(|addr| LiveOptions {
        addr,
        linger: linger.unwrap_or(swarm::run::live::DEFAULT_LINGER),
    })
}
