//! The loops over the magnets compiled for AVX-512 or AVX where the
//! processor has it.

/// `f()`, compiled for AVX-512 or AVX when the processor has it: eight or
/// four `f64` to a vector register where the baseline x86-64 build has
/// two. For that, `f` and what it calls must inline into this function:
/// mark the closure and its callees `#[inline(always)]`. The same IEEE
/// operations either way (no fused multiply-adds), so the same bits.
#[inline(always)]
pub(crate) fn with_avx<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the processor has AVX-512F, checked just above.
        return unsafe { avx512(f) };
    }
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

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}
