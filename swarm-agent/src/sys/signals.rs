//! SIGINT/SIGTERM as a flag that costs one atomic load to look at.
//!
//! Two ways in. [`install`] is for processes that wait outside iceoryx2 (the socket
//! transport): the handler only raises the flag, and the waiting loops check it between
//! bounded waits. [`chain`] is for processes with an iceoryx2 node: the handler raises the
//! flag and then calls the handler that was there before (iceoryx2's, which records the
//! signal for its own waits), so iceoryx2's WaitSet and `Node::wait` still return on a
//! termination request. Looking at iceoryx2's record instead takes its global signal mutex:
//! at 1,024 agents, where every tick of an agent looked, that was about a tenth of the
//! agents' CPU time (BENCHMARKS.md, "Ideas tried", commit fff1d7f).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

/// Installs the handler for SIGINT and SIGTERM.
pub fn install() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGINT, &action, std::ptr::null_mut());
        libc::sigaction(libc::SIGTERM, &action, std::ptr::null_mut());
    }
}

/// Whether SIGINT or SIGTERM has arrived since [`install`] or [`chain`].
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// The actions [`chain`] replaced, called after the flag is raised.
struct Previous {
    interrupt: libc::sigaction,
    terminate: libc::sigaction,
}

// SAFETY: plain data (a handler address, a signal mask and flags), written once before the
// handler that reads it is installed and never changed afterwards.
unsafe impl Sync for Previous {}
// SAFETY: as above: the actions hold no pointer to memory of the thread that read them (the
// handler is a function address), so another thread may own them.
unsafe impl Send for Previous {}

static PREVIOUS: OnceLock<Previous> = OnceLock::new();

extern "C" fn on_signal_chained(
    signal: libc::c_int,
    info: *mut libc::siginfo_t,
    context: *mut libc::c_void,
) {
    STOP.store(true, Ordering::SeqCst);
    let Some(previous) = PREVIOUS.get() else {
        return;
    };
    let action = if signal == libc::SIGTERM {
        &previous.terminate
    } else {
        &previous.interrupt
    };
    let handler = action.sa_sigaction;
    if handler == libc::SIG_DFL || handler == libc::SIG_IGN {
        return;
    }
    // SAFETY: `handler` is the address the process installed for this signal, of the shape
    // its SA_SIGINFO flag says; a signal handler calling another handler for the same signal
    // with the arguments it got is what the kernel would have done.
    unsafe {
        if action.sa_flags & libc::SA_SIGINFO != 0 {
            let f: extern "C" fn(libc::c_int, *mut libc::siginfo_t, *mut libc::c_void) =
                std::mem::transmute(handler);
            f(signal, info, context);
        } else {
            let f: extern "C" fn(libc::c_int) = std::mem::transmute(handler);
            f(signal);
        }
    }
}

/// Puts the flag in front of the SIGINT and SIGTERM handlers installed now (iceoryx2's),
/// keeping their flags (SA_RESTART) and masks; once per process, later calls do nothing.
/// From then on [`stop_requested`] sees every termination request.
pub fn chain() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // SAFETY: sigaction with a null new action only reads the current one.
        let current = |signal| unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            libc::sigaction(signal, std::ptr::null(), &mut action);
            action
        };
        let previous = PREVIOUS.get_or_init(|| Previous {
            interrupt: current(libc::SIGINT),
            terminate: current(libc::SIGTERM),
        });
        for (signal, old) in [
            (libc::SIGINT, &previous.interrupt),
            (libc::SIGTERM, &previous.terminate),
        ] {
            let mut action = *old;
            action.sa_sigaction = on_signal_chained
                as extern "C" fn(libc::c_int, *mut libc::siginfo_t, *mut libc::c_void)
                as usize;
            action.sa_flags |= libc::SA_SIGINFO;
            // SAFETY: the handler stores to an atomic and calls the previous handler, both
            // async-signal-safe; `PREVIOUS` is set before it can run.
            unsafe {
                libc::sigaction(signal, &action, std::ptr::null_mut());
            }
        }
        CHAINED.store(true, Ordering::SeqCst);
    });
}

static CHAINED: AtomicBool = AtomicBool::new(false);

/// Whether [`chain`] has run: then [`stop_requested`] alone answers for this process.
pub fn chained() -> bool {
    CHAINED.load(Ordering::Relaxed)
}
