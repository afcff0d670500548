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
    (@module $module:ident, $scalar:ty, $is_f32:expr; $($body:item)*) => {
        #[allow(dead_code, unused_imports)]
        mod $module {
            use super::*;
            type T = $scalar;
            const IS_F32: bool = $is_f32;
            fn tol(f64_tol: f64, f32_tol: f64) -> f64 {
                if IS_F32 { f32_tol } else { f64_tol }
            }
            fn c(x: f64) -> T {
                $crate::to::<T>(x)
            }
            #[allow(clippy::useless_conversion)]
            fn f(x: T) -> f64 {
                f64::from(x)
            }
            $($body)*
        }
    };
    ($($body:item)*) => {
        $crate::for_f32_f64!(@module with_f32, f32, true; $($body)*);
        $crate::for_f32_f64!(@module with_f64, f64, false; $($body)*);
    };
}
