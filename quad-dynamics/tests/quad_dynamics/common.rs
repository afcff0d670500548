//! Shared test helpers: the f32/f64 macro and small utilities.

/// Runs the enclosed items (tests, proptest! blocks, helpers) once with `T = f32` and once with
/// `T = f64`. Inside, `IS_F32` tells which, `tol(f64_tol, f32_tol)` picks a tolerance and `c(x)`
/// converts an f64 literal to `T`; `f(x)` converts a `T` back to f64.
#[macro_export]
macro_rules! for_f32_f64 {
    ($($body:item)*) => {
        #[allow(dead_code, unused_imports)]
        mod f32_tests {
            use super::*;
            type T = f32;
            const IS_F32: bool = true;
            fn tol(_t64: f64, t32: f64) -> f64 { t32 }
            fn c(x: f64) -> T { nalgebra::convert::<f64, T>(x) }
            fn f(x: T) -> f64 { f64::from(x) }
            $($body)*
        }
        #[allow(dead_code, unused_imports)]
        mod f64_tests {
            use super::*;
            type T = f64;
            const IS_F32: bool = false;
            fn tol(t64: f64, _t32: f64) -> f64 { t64 }
            fn c(x: f64) -> T { x }
            fn f(x: T) -> f64 { x }
            $($body)*
        }
    };
}
