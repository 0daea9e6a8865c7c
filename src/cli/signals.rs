//! Stopping signals: Ctrl-C (SIGINT), SIGTERM and SIGHUP ask the running
//! command to stop cleanly; a second one cleans up and exits at once.

static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The exit code of the first stopping signal received: 130 (Ctrl-C,
/// SIGINT), 143 (SIGTERM) or 129 (SIGHUP), the shells' `128 + signal`; 0
/// until one arrives.
static STOP_EXIT_CODE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// How many stopping signals arrived (counted in the signal handler).
#[cfg(unix)]
static STOP_SIGNALS: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Installs the handlers of Ctrl-C (SIGINT) and, on Unix, of SIGTERM and
/// SIGHUP (a scheduler's time limit or preemption, `timeout`, `docker stop`,
/// a closed terminal), all handled alike: the first signal asks the running
/// command to stop at the next batch boundary (its temporary files are
/// removed and no output is committed); a second one removes the temporary
/// files and staging folders still open and exits at once. The exit code is
/// `128 + signal` of the first one: 130, 143 or 129.
pub fn install_interrupt_handler() {
    affmetrics::stats::set_cancel_flag(&INTERRUPTED);
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        use std::sync::atomic::Ordering::SeqCst;
        // A signal the parent made us ignore stays ignored (`nohup` for
        // SIGHUP, `cmd &` in a script for SIGINT).
        let handled: Vec<i32> = [SIGINT, SIGTERM, SIGHUP]
            .into_iter()
            .filter(|&s| !is_ignored(s))
            .collect();
        for &signal in &handled {
            // 130, 143, 129: the three signal numbers are below 128.
            let code = 128 + signal as u8;
            // SAFETY: the action only touches atomics, which is
            // async-signal-safe. It records which signal came first, in the
            // order they arrived (the thread below may see them later, or
            // coalesced).
            let _ = unsafe {
                signal_hook::low_level::register(signal, move || {
                    let _ = STOP_EXIT_CODE.compare_exchange(0, code, SeqCst, SeqCst);
                    let _ = STOP_SIGNALS.fetch_update(SeqCst, SeqCst, |n| n.checked_add(1));
                })
            };
        }
        if let Ok(mut signals) = signal_hook::iterator::Signals::new(&handled) {
            let _ = std::thread::Builder::new()
                .name("affmetrics-signals".into())
                .spawn(move || {
                    for _ in signals.forever() {
                        if STOP_SIGNALS.load(SeqCst) >= 2 {
                            stop_now();
                        }
                        INTERRUPTED.store(true, SeqCst);
                    }
                });
        }
    }
    #[cfg(not(unix))]
    let _ = ctrlc::set_handler(|| {
        use std::sync::atomic::Ordering::SeqCst;
        if STOP_EXIT_CODE
            .compare_exchange(0, 130, SeqCst, SeqCst)
            .is_err()
        {
            stop_now();
        }
        INTERRUPTED.store(true, SeqCst);
    });
}

/// Whether `signal` is ignored (its disposition inherited as `SIG_IGN`).
#[cfg(unix)]
fn is_ignored(signal: i32) -> bool {
    // SAFETY: sigaction with no new action only reads the current one into
    // `old`, a zeroed plain C struct.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(signal, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}

/// The second stopping signal: removes the temporary files and staging
/// folders still open and exits with the first signal's code.
fn stop_now() -> ! {
    affmetrics::io::remove_temporaries();
    std::process::exit(i32::from(interrupt_exit_code()));
}

/// The exit code of an interrupted run: that of the signal that stopped it.
pub(super) fn interrupt_exit_code() -> u8 {
    match STOP_EXIT_CODE.load(std::sync::atomic::Ordering::SeqCst) {
        0 => 130,
        code => code,
    }
}

/// `Err(Interrupted)` once Ctrl-C, SIGTERM or SIGHUP arrived.
pub fn check_interrupt() -> Result<(), affmetrics::Error> {
    if INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst) {
        Err(affmetrics::Error::Interrupted)
    } else {
        Ok(())
    }
}
