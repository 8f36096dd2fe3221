//! Which vector instructions this CPU has, detected once at run time, so that the kernels can
//! run code compiled for them while the binary stays portable (built for baseline x86-64).

/// Whether this x86-64 CPU supports AVX2 (cached by the standard library after the first call).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
