//! Flushing denormal floats to zero (x86_64 MXCSR FTZ and DAZ bits).
//!
//! Adam's second moments decay geometrically and become denormal for parameters whose
//! gradients stay zero (dead ReLUs); x86 handles denormals in microcode, which made a measured
//! Adam step 5× slower (see the `adam_denormal` benchmarks). Deep-learning frameworks flush them
//! (PyTorch: `torch.set_flush_denormal(True)`). MXCSR is per thread: the training loop calls
//! [`flush_denormals`] once at the start of every thread that trains.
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
    // SAFETY: `ldmxcsr` loads MXCSR from a valid aligned u32. `v` is the current MXCSR with
    // only the FTZ (bit 15) and DAZ (bit 6) bits changed, both defined on every x86_64 CPU
    // with SSE2, so no reserved bit is set (which would fault). This changes the rounding of
    // denormal results only, for this thread only.
    unsafe {
        std::arch::asm!("ldmxcsr [{}]", in(reg) &v, options(nostack, preserves_flags, readonly));
    }
}
