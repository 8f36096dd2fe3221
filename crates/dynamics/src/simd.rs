//! Which vector instructions this CPU has, detected once at run time, so that the kernels can
//! run code compiled for them while the binary stays portable (built for baseline x86-64).

/// Whether this x86-64 CPU supports AVX2 (cached by the standard library after the first call).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// Whether this x86-64 CPU supports AVX-512F (cached as [`has_avx2`]).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx512f() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
}

/// Defines a method and its twin compiled for AVX2: the method runs the twin where `guard`
/// holds and the CPU has AVX2 ([`has_avx2`]), else the same `body` as baseline code, so that a
/// kernel is written once and still runs its vector code on this machine while the binary
/// stays portable. The body is usually one call of an `#[inline(always)]` method, whose code is
/// then compiled into both.
///
/// ```ignore
/// avx2_dispatch! {
///     /// Doc of the method.
///     #[inline]
///     pub fn angles(&self, q: &[[f64; W]; N]) -> Angles<N, W>
///     where W > 1, avx2 = angles_avx2
///     { self.angles_body(q) }
/// }
/// ```
///
/// Generic parameters of the method go in brackets after its name: `fn f[const W: usize](..)`.
macro_rules! avx2_dispatch {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident $([$($gen:tt)*])? (&$self_:ident $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty
        where $guard:expr, avx2 = $avx2:ident
        $body:block
    ) => {
        $(#[$meta])*
        $vis fn $name $(<$($gen)*>)? (&$self_ $(, $arg: $ty)*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            if $guard && $crate::simd::has_avx2() {
                // SAFETY: the CPU supports AVX2, checked just above.
                return unsafe { $self_.$avx2($($arg),*) };
            }
            $body
        }

        #[doc = concat!("`", stringify!($name), "` compiled for AVX2 (see `avx2_dispatch!`).")]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        pub(crate) fn $avx2 $(<$($gen)*>)? (&$self_ $(, $arg: $ty)*) -> $ret $body
    };
}
pub(crate) use avx2_dispatch;
