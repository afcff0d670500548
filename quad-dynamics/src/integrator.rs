//! The one fixed-step integrator of the crate: classical fourth-order Runge–Kutta over any
//! state that can form `x + h·k`. The rigid body and the Euler-angle model both step with it,
//! so a change to the scheme (or a fix) reaches both.

use nalgebra::{RealField, convert};

/// A state the integrator can advance: `x + h·k` for a derivative `k` of the same shape.
pub(crate) trait Integrable<T: RealField + Copy>: Copy {
    /// `self + h·k`.
    fn axpy(&self, h: T, k: &Self) -> Self;
}

/// One RK4 step of length `h` from `x` at time `t` for `ẋ = f(x, t)`; an error of `f` at any
/// of the four stages is returned as is and nothing is advanced.
///
/// The stages are combined as `x + (h/6)k1 + (h/3)k2 + (h/3)k3 + (h/6)k4`, summed left to
/// right (so that the result does not depend on the state type's own addition order).
pub(crate) fn rk4_step<T, S, E>(
    x: &S,
    t: T,
    h: T,
    mut f: impl FnMut(&S, T) -> Result<S, E>,
) -> Result<S, E>
where
    T: RealField + Copy,
    S: Integrable<T>,
{
    let half_h = h * convert::<f64, T>(0.5);
    let sixth_h = h * convert::<f64, T>(1.0 / 6.0);
    let third_h = sixth_h * convert::<f64, T>(2.0);
    let k1 = f(x, t)?;
    let k2 = f(&x.axpy(half_h, &k1), t + half_h)?;
    let k3 = f(&x.axpy(half_h, &k2), t + half_h)?;
    let k4 = f(&x.axpy(h, &k3), t + h)?;
    Ok(x.axpy(sixth_h, &k1)
        .axpy(third_h, &k2)
        .axpy(third_h, &k3)
        .axpy(sixth_h, &k4))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Oscillator {
        position: f64,
        velocity: f64,
    }

    impl Integrable<f64> for Oscillator {
        fn axpy(&self, h: f64, k: &Self) -> Self {
            Oscillator {
                position: self.position + h * k.position,
                velocity: self.velocity + h * k.velocity,
            }
        }
    }

    fn harmonic(x: &Oscillator, _t: f64) -> Result<Oscillator, ()> {
        Ok(Oscillator {
            position: x.velocity,
            velocity: -x.position,
        })
    }

    #[test]
    fn fourth_order_on_the_harmonic_oscillator() {
        // One period of x'' = −x from (1, 0) with N steps: the error falls 16× per halving.
        let error = |n: u32| {
            let h = core::f64::consts::TAU / f64::from(n);
            let mut x = Oscillator {
                position: 1.0,
                velocity: 0.0,
            };
            for k in 0..n {
                x = rk4_step(&x, f64::from(k) * h, h, harmonic).expect("no error");
            }
            ((x.position - 1.0).powi(2) + x.velocity.powi(2)).sqrt()
        };
        let ratio = error(50) / error(100);
        assert!((14.0..18.0).contains(&ratio), "{ratio}");
        assert!(error(100) < 1e-6);
    }

    #[test]
    fn time_reaches_each_stage_and_an_error_stops_the_step() {
        // ẋ = t: exact for a quadratic, x(h) = h²/2.
        let x = Oscillator {
            position: 0.0,
            velocity: 0.0,
        };
        let ramp = |_: &Oscillator, t: f64| -> Result<Oscillator, ()> {
            Ok(Oscillator {
                position: t,
                velocity: 0.0,
            })
        };
        let next = rk4_step(&x, 0.0, 0.5, ramp).expect("no error");
        assert!((next.position - 0.125).abs() < 1e-15);
        let mut calls = 0;
        let failing = |_: &Oscillator, _t: f64| -> Result<Oscillator, &'static str> {
            calls += 1;
            if calls == 2 { Err("stage 2") } else { Ok(x) }
        };
        assert_eq!(rk4_step(&x, 0.0, 0.1, failing), Err("stage 2"));
    }
}
