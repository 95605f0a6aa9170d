//! The advisor's sampled clock: an unbiased estimate of the time spent advising, at a small
//! fraction of the cost of reading the clock at every step.

use std::time::Instant;

/// One advised step in this many is timed.
const TIME_EVERY: u64 = 64;

/// The clock costs tens of nanoseconds, a large part of a memoised step: time one step in
/// `TIME_EVERY` and count it `TIME_EVERY` times. A timed interval also holds part of the two
/// clock reads (~40 ns in training, where the clock's data are out of cache), so another step
/// in `TIME_EVERY` times an empty interval at the same place of the loop, and that is
/// subtracted: an unbiased estimate of the total.
#[derive(Clone, Debug, Default)]
pub(crate) struct SampledClock {
    /// Steps started so far.
    calls: u64,
    /// The estimate not yet handed out by [`SampledClock::take`] (may be negative).
    nanos: i64,
}

impl SampledClock {
    /// A step starts: `Some` when this one is timed (pass it to [`SampledClock::stop`]).
    #[inline]
    pub(crate) fn start(&mut self) -> Option<Instant> {
        self.calls = self.calls.wrapping_add(1);
        if self.calls % TIME_EVERY == TIME_EVERY / 2 {
            let empty = Instant::now().elapsed().as_nanos() as i64;
            self.nanos -= empty * TIME_EVERY as i64;
        }
        self.calls.is_multiple_of(TIME_EVERY).then(Instant::now)
    }

    /// The step that [`SampledClock::start`] began ends.
    #[inline]
    pub(crate) fn stop(&mut self, started: Option<Instant>) {
        if let Some(started) = started {
            self.nanos += started.elapsed().as_nanos() as i64 * TIME_EVERY as i64;
        }
    }

    /// The estimate since the last call, in nanoseconds. A negative balance (more clock
    /// subtracted than timed so far) is carried over.
    pub(crate) fn take(&mut self) -> u64 {
        let nanos = self.nanos.max(0);
        self.nanos -= nanos;
        nanos as u64
    }
}
