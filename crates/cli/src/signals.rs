//! Ctrl-C and a scheduler's SIGTERM: the first asks the running training to checkpoint at its
//! next episode end and stop; a second one exits at once, saying which checkpoint is kept.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};

static STOP: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<()> = OnceLock::new();
/// What is being stopped, for the message of a second signal.
static STOPPING: Mutex<Option<Stopping>> = Mutex::new(None);
/// The env step of the run's last checkpoint on disk; `NONE` before the first.
static CHECKPOINT: AtomicU64 = AtomicU64::new(NONE);
const NONE: u64 = u64::MAX;

/// What a signal stops: one run (`srdqn train`) or many (`sweep`, `reproduce`).
#[derive(Clone, Debug)]
pub enum Stopping {
    /// The run in this folder.
    Run(PathBuf),
    /// Runs of a sweep, each with its own checkpoints; rerunning the command continues them.
    Runs,
}

/// The flag set by SIGINT or SIGTERM, with the handler installed on first use; `what` is
/// what a second signal stops at once.
pub fn stop_flag(what: Stopping) -> &'static AtomicBool {
    *STOPPING.lock().unwrap_or_else(|e| e.into_inner()) = Some(what);
    INSTALLED.get_or_init(|| {
        // If no handler can be installed the signals keep their default action (exit).
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                let what = STOPPING.lock().map(|w| w.clone()).unwrap_or(None);
                let step = CHECKPOINT.load(Ordering::SeqCst);
                eprintln!(
                    "\n{}",
                    second_signal(what.as_ref(), (step != NONE).then_some(step))
                );
                std::process::exit(130);
            }
            eprintln!(
                "\nstopping: writing a checkpoint at the next episode end (again to quit at once)"
            );
        });
    });
    &STOP
}

/// The run's folder holds a checkpoint at `step` (the one a resume continues from).
pub fn checkpointed(step: u64) {
    CHECKPOINT.store(step, Ordering::SeqCst);
}

/// What a second signal says as it exits: nothing written since the last checkpoint is kept,
/// the checkpoint itself is.
fn second_signal(what: Option<&Stopping>, checkpoint: Option<u64>) -> String {
    match (what, checkpoint) {
        (Some(Stopping::Run(dir)), Some(step)) => format!(
            "stopping now; the last checkpoint, at step {step}, is kept: `srdqn train --resume \
             --out {}` continues from it",
            dir.display()
        ),
        (Some(Stopping::Run(_)), None) => {
            "stopping now; no checkpoint was written yet, so the run starts over".into()
        }
        (Some(Stopping::Runs) | None, _) => {
            "stopping now; each run's last checkpoint is kept: the same command continues \
             from them"
                .into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Stopping, second_signal};
    use std::path::PathBuf;

    #[test]
    fn a_second_signal_names_the_checkpoint_that_is_kept() {
        let run = Stopping::Run(PathBuf::from("runs/x"));
        assert_eq!(
            second_signal(Some(&run), Some(12_000)),
            "stopping now; the last checkpoint, at step 12000, is kept: `srdqn train --resume \
             --out runs/x` continues from it"
        );
        assert_eq!(
            second_signal(Some(&run), None),
            "stopping now; no checkpoint was written yet, so the run starts over"
        );
        assert!(second_signal(Some(&Stopping::Runs), Some(5)).contains("same command"));
        assert!(!second_signal(Some(&run), Some(1)).contains("without a checkpoint"));
    }
}
