//! The loops over the magnets compiled for AVX where the processor has it.

/// `f()`, compiled for AVX when the processor has it: four `f64` to a
/// vector register where the baseline x86-64 build has two. For that, `f`
/// and what it calls must inline into this function: mark the closure and
/// its callees `#[inline(always)]`. The same IEEE operations either way,
/// so the same bits.
#[inline(always)]
pub(crate) fn with_avx<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX, checked just above.
        return unsafe { avx(f) };
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn avx<R>(f: impl FnOnce() -> R) -> R {
    f()
}
