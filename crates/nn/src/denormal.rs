//! Flushing denormal floats to zero (x86_64 MXCSR FTZ and DAZ bits).
//!
//! Adam's second moments decay geometrically and become denormal for parameters whose
//! gradients stay zero (dead ReLUs); x86 handles denormals in microcode, which made a measured
//! Adam step 5× slower (see the `adam_denormal` benchmarks). Deep-learning frameworks flush them
//! (PyTorch: `torch.set_flush_denormal(True)`). MXCSR is per thread: the training loop holds
//! a [`FlushDenormals`] guard while it trains, which puts the thread's previous FTZ and DAZ
//! bits back when it is dropped (also on an early return or a panic), so a caller — a test, a
//! Python binding — finds its thread as it was.
//!
//! Results with flushing differ from results without it only where a value would be below
//! `f32::MIN_POSITIVE` (≈ 1.2e-38).

#[cfg(target_arch = "x86_64")]
const FTZ_DAZ: u32 = (1 << 15) | (1 << 6);

/// Sets (`on = true`) or clears flush-to-zero and denormals-are-zero for the calling thread.
/// Returns whether they were both set before. A no-op returning `false` on other
/// architectures.
pub fn set_flush_denormals(on: bool) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        let old = read_mxcsr();
        let new = if on { old | FTZ_DAZ } else { old & !FTZ_DAZ };
        write_mxcsr(new);
        old & FTZ_DAZ == FTZ_DAZ
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = on;
        false
    }
}

/// Turns on flush-to-zero and denormals-are-zero for the calling thread (see the module doc).
/// Returns whether the CPU supports it (x86_64).
pub fn flush_denormals() -> bool {
    set_flush_denormals(true);
    denormals_flushed()
}

/// Flush-to-zero and denormals-are-zero on for the calling thread while the guard lives;
/// dropping it restores the two bits exactly as they were (each on its own: a thread that
/// had only one of them set gets only that one back). Other MXCSR bits are left alone, both
/// ways. Not `Send`: MXCSR is per thread, so the guard must be dropped where it was made.
#[must_use = "dropping the guard at once restores the previous state"]
#[derive(Debug)]
pub struct FlushDenormals {
    /// The FTZ and DAZ bits of MXCSR before (always 0 off x86_64).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    previous: u32,
    /// MXCSR is per thread: keep the guard on the thread that made it.
    _not_send: std::marker::PhantomData<*const ()>,
}

impl FlushDenormals {
    /// Turns flushing on for the calling thread until the guard is dropped.
    pub fn new() -> FlushDenormals {
        #[cfg(target_arch = "x86_64")]
        let previous = read_mxcsr() & FTZ_DAZ;
        #[cfg(not(target_arch = "x86_64"))]
        let previous = 0;
        set_flush_denormals(true);
        FlushDenormals {
            previous,
            _not_send: std::marker::PhantomData,
        }
    }
}

impl Default for FlushDenormals {
    fn default() -> FlushDenormals {
        FlushDenormals::new()
    }
}

impl Drop for FlushDenormals {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        write_mxcsr(read_mxcsr() & !FTZ_DAZ | self.previous);
    }
}

/// Whether FTZ and DAZ are both set for the calling thread.
pub fn denormals_flushed() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        read_mxcsr() & FTZ_DAZ == FTZ_DAZ
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
fn read_mxcsr() -> u32 {
    let mut v: u32 = 0;
    // SAFETY: `stmxcsr` stores the 32-bit MXCSR register into the pointed-to u32, which is a
    // valid, aligned local. SSE is part of the x86_64 baseline. No other state is touched.
    unsafe {
        std::arch::asm!("stmxcsr [{}]", in(reg) &mut v, options(nostack, preserves_flags));
    }
    v
}

#[cfg(target_arch = "x86_64")]
fn write_mxcsr(v: u32) {
    // SAFETY: `ldmxcsr` loads MXCSR from a valid aligned u32. Every caller passes the current
    // MXCSR with only the FTZ (bit 15) and DAZ (bit 6) bits changed, both defined on every x86_64 CPU
    // with SSE2, so no reserved bit is set (which would fault). This changes the rounding of
    // denormal results only, for this thread only.
    unsafe {
        std::arch::asm!("ldmxcsr [{}]", in(reg) &v, options(nostack, preserves_flags, readonly));
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn the_guard_restores_each_bit_and_leaves_the_others() {
        const FTZ: u32 = 1 << 15;
        const DAZ: u32 = 1 << 6;
        std::thread::spawn(|| {
            let other = read_mxcsr() & !FTZ_DAZ;
            for previous in [0, FTZ, DAZ, FTZ | DAZ] {
                write_mxcsr(other | previous);
                {
                    let _guard = FlushDenormals::new();
                    assert!(denormals_flushed());
                    assert_eq!(read_mxcsr() & !FTZ_DAZ, other);
                }
                assert_eq!(
                    read_mxcsr(),
                    other | previous,
                    "previous bits {previous:#x}"
                );
            }
        })
        .join()
        .unwrap();
    }
}
