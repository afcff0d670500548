//! The f32/f64 test macro.

/// Runs test code for `f32` and for `f64`, in two forms:
///
/// - `for_f32_f64!(name, body)`: tests `name::f32` and `name::f64` calling the generic
///   `body::<f32>()` and `body::<f64>()`;
/// - `for_f32_f64! { items }`: the items (tests, `proptest!` blocks, helpers) twice, in modules
///   `with_f32` and `with_f64`, each with `use super::*`, `type T` the scalar, `IS_F32`, and
///   `tol(f64_tol, f32_tol)`, `c(x)` (an `f64` in `T`) and `f(x)` (a `T` in `f64`).
#[macro_export]
macro_rules! for_f32_f64 {
    ($name:ident, $body:ident) => {
        mod $name {
            #[test]
            fn f32() {
                super::$body::<f32>();
            }
            #[test]
            fn f64() {
                super::$body::<f64>();
            }
        }
    };
    ($($body:item)*) => {
        #[allow(dead_code, unused_imports)]
        mod with_f32 {
            use super::*;
            type T = f32;
            const IS_F32: bool = true;
            fn tol(_f64_tol: f64, f32_tol: f64) -> f64 {
                f32_tol
            }
            fn c(x: f64) -> T {
                $crate::to::<T>(x)
            }
            fn f(x: T) -> f64 {
                f64::from(x)
            }
            $($body)*
        }
        #[allow(dead_code, unused_imports)]
        mod with_f64 {
            use super::*;
            type T = f64;
            const IS_F32: bool = false;
            fn tol(f64_tol: f64, _f32_tol: f64) -> f64 {
                f64_tol
            }
            fn c(x: f64) -> T {
                x
            }
            fn f(x: T) -> f64 {
                x
            }
            $($body)*
        }
    };
}
