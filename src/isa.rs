//! Which vector instructions the per-frequency kernels are compiled for.
//!
//! The crate is built for the baseline of its target (on x86-64: SSE2). The hot kernels of
//! every sweep — the two-dof rail kernel, the exact span's per-frequency evaluation and the
//! receptance coupling of the vehicle — are also compiled with AVX2, and the AVX2 copy is run
//! when the processor has it (detected at run time, once). AVX2 only widens the registers the compiler packs the arithmetic into: each
//! operation is the same IEEE-754 operation on the same operands in the same order (Rust does
//! not fuse a product and a sum into an FMA unless asked), so the results are bit-identical
//! whichever copy runs. A property test checks that bit for bit (transfer matrices and pseudo
//! responses over random tracks, vehicles, wheel positions and frequencies, by
//! [`baseline_only`]); [`set_vector_extensions`] turns the AVX2 copies off for the
//! whole process (for benchmarks).

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// False after `set_vector_extensions(false)`.
static ALLOWED: AtomicBool = AtomicBool::new(true);

thread_local! {
    /// True inside [`baseline_only`] on this thread.
    static BASELINE: Cell<bool> = const { Cell::new(false) };
}

/// Allows (`true`, the default) or forbids the AVX2 copies of the per-frequency kernels for
/// the whole process. Results do not change either way (bit-identical); only the speed does.
pub fn set_vector_extensions(allowed: bool) {
    ALLOWED.store(allowed, Ordering::Relaxed);
}

/// Runs `f` with the baseline copies only on the calling thread (not on threads `f` starts):
/// what the comparison of the two copies needs, whatever other threads do meanwhile.
///
/// ```
/// use railvib::isa::{baseline_only, vector_extensions};
/// let outside = vector_extensions(); // true on a processor with AVX2
/// assert!(!baseline_only(vector_extensions));
/// assert_eq!(vector_extensions(), outside); // restored on return
/// ```
pub fn baseline_only<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            BASELINE.with(|b| b.set(self.0));
        }
    }
    let _restore = Restore(BASELINE.with(|b| b.replace(true)));
    f()
}

/// True when the AVX2 copies run on this thread: the processor has AVX2, and neither
/// [`set_vector_extensions`] nor [`baseline_only`] has forbidden them.
pub fn vector_extensions() -> bool {
    ALLOWED.load(Ordering::Relaxed) && !BASELINE.with(Cell::get) && has_avx2()
}

#[cfg(target_arch = "x86_64")]
#[inline]
fn has_avx2() -> bool {
    // std caches the detection: one atomic load and a bit test
    std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
#[inline]
fn has_avx2() -> bool {
    false
}

/// Runs `f`, in its AVX2 copy where [`vector_extensions`] says so. `f` and what it inlines are
/// compiled a second time with AVX2 enabled (what it calls out of line is not).
#[inline(always)]
pub(crate) fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        if vector_extensions() {
            // SAFETY: the processor has AVX2 (checked at run time just above).
            return unsafe { with_avx2(f) };
        }
    }
    f()
}
