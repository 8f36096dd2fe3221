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

/// Defines a method and its twins compiled for AVX2 (and optionally AVX-512F): the method runs
/// the AVX-512F twin where its guard holds and the CPU has AVX-512F ([`has_avx512f`]), else the
/// AVX2 twin where `guard` holds and the CPU has AVX2 ([`has_avx2`]), else the same `body` as
/// baseline code, so that a kernel is written once and still runs its vector code on this
/// machine while the binary stays portable. No fused multiply-add is enabled, so every variant
/// gives the same bits. The body is usually one call of an `#[inline(always)]` method, whose code
/// is then compiled into each variant. This is the one place that chooses an instruction set at
/// run time (SIMD intrinsics stay in leaf functions with their scalar twin beside them, as
/// `trig::sin_cos4`).
///
/// ```ignore
/// avx_dispatch! {
///     /// Doc of the method.
///     #[inline]
///     pub fn angles(&self, q: &[[f64; W]; N]) -> Angles<N, W>
///     where W > 1, avx2 = angles_avx2
///     { self.angles_body(q) }
/// }
/// avx_dispatch! {
///     fn rk4[const N: usize](&mut self, h: f64) -> bool
///     where true, avx2 = rk4_avx2, avx512f(W == 8) = rk4_avx512
///     { self.rk4_body(h) }
/// }
/// ```
///
/// Generic parameters of the method go in brackets after its name: `fn f[const W: usize](..)`.
#[macro_export]
#[doc(hidden)]
macro_rules! avx_dispatch {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident $([$($gen:tt)*])? (&mut $self_:ident $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty
        where $guard:expr, avx2 = $avx2:ident $(, avx512f($guard512:expr) = $avx512:ident)?
        $body:block
    ) => {
        $crate::avx_dispatch!(@emit [$(#[$meta])*] $vis $name [$($($gen)*)?]
            (&mut $self_ $(, $arg: $ty)*) $self_ ($($arg),*) $ret, $guard, $avx2,
            [$($guard512, $avx512)?] $body);
    };
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident $([$($gen:tt)*])? (&$self_:ident $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty
        where $guard:expr, avx2 = $avx2:ident $(, avx512f($guard512:expr) = $avx512:ident)?
        $body:block
    ) => {
        $crate::avx_dispatch!(@emit [$(#[$meta])*] $vis $name [$($($gen)*)?]
            (&$self_ $(, $arg: $ty)*) $self_ ($($arg),*) $ret, $guard, $avx2,
            [$($guard512, $avx512)?] $body);
    };
    (@emit $meta:tt $vis:vis $name:ident $gen:tt $params:tt $self_:ident $call:tt $ret:ty,
        $guard:expr, $avx2:ident, [$($guard512:expr, $avx512:ident)?] $body:block
    ) => {
        $crate::avx_dispatch!(@fn $meta $vis $name $gen $params $ret {
            $(
                #[cfg(target_arch = "x86_64")]
                if $guard512 && $crate::simd::has_avx512f() {
                    // SAFETY: the CPU supports AVX-512F, checked just above.
                    return unsafe { $self_.$avx512 $call };
                }
            )?
            #[cfg(target_arch = "x86_64")]
            if $guard && $crate::simd::has_avx2() {
                // SAFETY: the CPU supports AVX2, checked just above.
                return unsafe { $self_.$avx2 $call };
            }
            $body
        });
        $crate::avx_dispatch!(@fn [
            #[doc = concat!("`", stringify!($name), "` compiled for AVX2 (see `avx_dispatch!`).")]
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
        ] pub(crate) $avx2 $gen $params $ret $body);
        $(
            $crate::avx_dispatch!(@fn [
                #[doc = concat!("`", stringify!($name), "` compiled for AVX-512F (see `avx_dispatch!`).")]
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx512f")]
            ] pub(crate) $avx512 $gen $params $ret $body);
        )?
    };
    (@fn [$($attr:tt)*] $vis:vis $name:ident [$($gen:tt)*] $params:tt $ret:ty $body:block) => {
        $($attr)*
        $vis fn $name <$($gen)*> $params -> $ret $body
    };
}
pub(crate) use avx_dispatch;
