//! The firmware's number type and the maths functions `core` lacks.
//!
//! [`Real`] is `f32` on the flight controller (a bare-metal target, `target_os =
//! "none"`; `build.rs` sets `cfg(real_f32)`): a Cortex-M4F has a single-precision FPU,
//! and `f64` there is software (the `double` feature builds it so, as the baseline
//! docs/PERFORMANCE.md measures). On the host it is `f64`, so the simulator's flights are the
//! ones every test and figure was measured on; `onboard-sim/tests/pil.rs` bounds how
//! far the two builds drift apart on one sample sequence.
//!
//! Where `f64` stays on both, and why:
//! - absolute time ([`crate::clock::Micros`] is integer µs; [`crate::clock::Rate`]
//!   schedules in `f64`): `f32` has a 24-bit mantissa, one µs of resolution only for the
//!   first 16.7 s of a flight;
//! - parameter errors carry the offending value as `f64` (reporting only).
//!
//! The functions below are `libm`'s on both builds, so the firmware's own maths calls do
//! not lean on the platform's maths library (nalgebra's norms and products use `std` on
//! the host, `libm` on the MCU).

/// The firmware's floating-point type: `f32` on the MCU, `f64` on the host.
#[cfg(real_f32)]
pub type Real = f32;
/// The firmware's floating-point type: `f32` on the MCU, `f64` on the host.
#[cfg(not(real_f32))]
pub type Real = f64;

/// π in [`Real`].
#[cfg(real_f32)]
pub const PI: Real = core::f32::consts::PI;
/// π in [`Real`].
#[cfg(not(real_f32))]
pub const PI: Real = core::f64::consts::PI;

macro_rules! unary {
    ($($name:ident => $f64:ident, $f32:ident;)*) => {$(
        #[inline]
        pub fn $name(x: Real) -> Real {
            #[cfg(real_f32)]
            { libm::$f32(x) }
            #[cfg(not(real_f32))]
            { libm::$f64(x) }
        }
    )*};
}

unary! {
    sqrt => sqrt, sqrtf;
    sin => sin, sinf;
    cos => cos, cosf;
    tan => tan, tanf;
    asin => asin, asinf;
    acos => acos, acosf;
    atan => atan, atanf;
    exp => exp, expf;
    ln => log, logf;
    floor => floor, floorf;
    ceil => ceil, ceilf;
    round => round, roundf;
    trunc => trunc, truncf;
}

macro_rules! binary {
    ($($(#[$doc:meta])* $name:ident => $f64:ident, $f32:ident;)*) => {$(
        $(#[$doc])*
        #[inline]
        pub fn $name(a: Real, b: Real) -> Real {
            #[cfg(real_f32)]
            { libm::$f32(a, b) }
            #[cfg(not(real_f32))]
            { libm::$f64(a, b) }
        }
    )*};
}

binary! {
    /// `atan2(a, b)`: the angle of the point (b, a).
    atan2 => atan2, atan2f;
    /// `a` to the power `b`.
    powf => pow, powf;
    /// `sqrt(a² + b²)` without overflow.
    hypot => hypot, hypotf;
}

/// The remainder of `x / m` in `[0, m)` (`f64::rem_euclid`).
#[inline]
pub fn rem_euclid(x: Real, m: Real) -> Real {
    let r = x % m;
    if r < 0.0 { r + m.abs() } else { r }
}

/// A [`Real`] as `f64`: exact on both builds (a no-op on the host).
#[allow(clippy::useless_conversion)] // f64 → f64 on the host, f32 → f64 on the MCU
#[inline]
pub fn wide(v: Real) -> f64 {
    f64::from(v)
}

/// An `f64` (the protocol's physical values) as [`Real`]: rounds on the MCU.
#[allow(clippy::unnecessary_cast)] // f64 → f64 on the host
#[inline]
pub fn narrow(v: f64) -> Real {
    v as Real
}
