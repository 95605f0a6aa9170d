//! Ctrl-C and a scheduler's SIGTERM: the first asks the running training to checkpoint at its
//! next episode end and stop; a second one exits at once.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<()> = OnceLock::new();

/// The flag set by SIGINT or SIGTERM, with the handler installed on first use.
pub fn stop_flag() -> &'static AtomicBool {
    INSTALLED.get_or_init(|| {
        // If no handler can be installed the signals keep their default action (exit).
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                eprintln!("\nstopping now, without a checkpoint");
                std::process::exit(130);
            }
            eprintln!(
                "\nstopping: writing a checkpoint at the next episode end (again to quit at once)"
            );
        });
    });
    &STOP
}
