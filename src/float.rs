//! The float functions of `std` for a `#![no_std]` build, from `libm`.
//!
//! Imported only without `std` (`#[cfg(not(feature = "std"))] use crate::float::FloatFuncs;`,
//! and [`Sqrt`] likewise):
//! the methods have the names of the inherent `f64`/`f32` methods, so `x.sqrt()` reads the same
//! in both builds and the std build keeps calling std's own (vectorisable) functions.

/// `sqrt` under its `std` name, computed by `libm`. Apart from [`FloatFuncs`] because modules
/// with the lane trait `step::lane::Real` in scope take `sqrt` from that (two traits with a
/// `sqrt` for `f64` would make `x.sqrt()` ambiguous there).
pub(crate) trait Sqrt {
    fn sqrt(self) -> Self;
}

/// The other `std` float methods the crate calls, under their `std` names, computed by `libm`.
pub(crate) trait FloatFuncs: Sized {
    fn cbrt(self) -> Self;
    fn hypot(self, other: Self) -> Self;
    fn exp(self) -> Self;
    fn exp2(self) -> Self;
    fn ln(self) -> Self;
    fn ln_1p(self) -> Self;
    fn log2(self) -> Self;
    fn powf(self, n: Self) -> Self;
    /// libm has no `powi`: this is `pow` with the exponent as a float (std's multiplies
    /// repeatedly, so the two builds may differ in the last bits).
    fn powi(self, n: i32) -> Self;
    fn cos(self) -> Self;
    fn sin(self) -> Self;
    fn sin_cos(self) -> (Self, Self);
    fn acos(self) -> Self;
    fn atan2(self, other: Self) -> Self;
    fn floor(self) -> Self;
    fn ceil(self) -> Self;
    fn round(self) -> Self;
    fn fract(self) -> Self;
    fn mul_add(self, a: Self, b: Self) -> Self;
}

/// Implements [`FloatFuncs`] for `$t` with the libm functions of that width.
macro_rules! float_funcs {
    ($t:ty, $sqrt:ident, $cbrt:ident, $hypot:ident, $exp:ident, $exp2:ident, $log:ident, $log1p:ident,
     $log2:ident, $pow:ident, $cos:ident, $sin:ident, $sincos:ident, $acos:ident, $atan2:ident,
     $floor:ident, $ceil:ident, $round:ident, $trunc:ident, $fma:ident) => {
        impl Sqrt for $t {
            #[inline]
            fn sqrt(self) -> $t {
                libm::$sqrt(self)
            }
        }

        impl FloatFuncs for $t {
            #[inline]
            fn cbrt(self) -> $t {
                libm::$cbrt(self)
            }
            #[inline]
            fn hypot(self, other: $t) -> $t {
                libm::$hypot(self, other)
            }
            #[inline]
            fn exp(self) -> $t {
                libm::$exp(self)
            }
            #[inline]
            fn exp2(self) -> $t {
                libm::$exp2(self)
            }
            #[inline]
            fn ln(self) -> $t {
                libm::$log(self)
            }
            #[inline]
            fn ln_1p(self) -> $t {
                libm::$log1p(self)
            }
            #[inline]
            fn log2(self) -> $t {
                libm::$log2(self)
            }
            #[inline]
            fn powf(self, n: $t) -> $t {
                libm::$pow(self, n)
            }
            #[inline]
            fn powi(self, n: i32) -> $t {
                libm::$pow(self, n as $t)
            }
            #[inline]
            fn cos(self) -> $t {
                libm::$cos(self)
            }
            #[inline]
            fn sin(self) -> $t {
                libm::$sin(self)
            }
            #[inline]
            fn sin_cos(self) -> ($t, $t) {
                libm::$sincos(self)
            }
            #[inline]
            fn acos(self) -> $t {
                libm::$acos(self)
            }
            #[inline]
            fn atan2(self, other: $t) -> $t {
                libm::$atan2(self, other)
            }
            #[inline]
            fn floor(self) -> $t {
                libm::$floor(self)
            }
            #[inline]
            fn ceil(self) -> $t {
                libm::$ceil(self)
            }
            #[inline]
            fn round(self) -> $t {
                libm::$round(self)
            }
            #[inline]
            fn fract(self) -> $t {
                self - libm::$trunc(self)
            }
            #[inline]
            fn mul_add(self, a: $t, b: $t) -> $t {
                libm::$fma(self, a, b)
            }
        }
    };
}

float_funcs!(
    f64, sqrt, cbrt, hypot, exp, exp2, log, log1p, log2, pow, cos, sin, sincos, acos, atan2, floor,
    ceil, round, trunc, fma
);
float_funcs!(
    f32, sqrtf, cbrtf, hypotf, expf, exp2f, logf, log1pf, log2f, powf, cosf, sinf, sincosf, acosf,
    atan2f, floorf, ceilf, roundf, truncf, fmaf
);
