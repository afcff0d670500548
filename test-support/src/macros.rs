//! The f32/f64 test macro.

/// Runs test code for `f32` and for `f64`, in two forms:
///
/// - `for_f32_f64!(name)`: tests `name::f32` and `name::f64` calling the generic
///   `name::<f32>()` and `name::<f64>()` (a module and a function may share a name);
/// - `for_f32_f64!(name, body)`: the same tests calling `body::<f32>()` and `body::<f64>()`;
/// - `for_f32_f64! { items }`: the items (tests, `proptest!` blocks, helpers) twice, in modules
///   `with_f32` and `with_f64`, each with `use super::*`, `type T` the scalar, `IS_F32`, and
///   `tol(f64_tol, f32_tol)`, `c(x)` (an `f64` in `T`) and `f(x)` (a `T` in `f64`).
#[macro_export]
macro_rules! for_f32_f64 {
    ($name:ident) => {
        $crate::for_f32_f64!($name, $name);
    };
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

/// A hostile-input campaign `body::<T>(inputs, seed)` as three tests: `name::f32` and
/// `name::f64` with `quick` inputs (sized by [`by_profile`](crate::by_profile), resolved in
/// the caller's module) and the first two seeds, and `name::full`, ignored (its message is
/// `run`, the command that runs it), with [`FULL_CAMPAIGN`](crate::FULL_CAMPAIGN) inputs per
/// scalar and the last two seeds.
///
/// ```
/// fn campaign<T: test_support::Scalar>(inputs: usize, seed: u64) {
///     let mut rng = test_support::SplitMix64::new(seed);
///     for _ in 0..inputs {
///         let x: T = test_support::to(test_support::hostile(&mut rng, 1.0, 1e30));
///         assert!(!(x.abs() < T::zero()));
///     }
/// }
/// test_support::hostile_campaign!(doc_campaign, campaign, quick: 10, seeds: [1, 2, 3, 4],
///     run: "cargo test -- --ignored doc_campaign");
/// # fn main() {}
/// ```
#[macro_export]
macro_rules! hostile_campaign {
    (
        $name:ident, $body:ident, quick: $quick:expr,
        seeds: [$f32_seed:expr, $f64_seed:expr, $full_f32_seed:expr, $full_f64_seed:expr],
        run: $run:literal
    ) => {
        mod $name {
            #[allow(unused_imports)]
            use super::*;

            #[test]
            pub fn f32() {
                super::$body::<f32>($quick, $f32_seed);
            }

            #[test]
            pub fn f64() {
                super::$body::<f64>($quick, $f64_seed);
            }

            #[test]
            #[ignore = $run]
            pub fn full() {
                super::$body::<f32>($crate::FULL_CAMPAIGN, $full_f32_seed);
                super::$body::<f64>($crate::FULL_CAMPAIGN, $full_f64_seed);
            }
        }
    };
}
