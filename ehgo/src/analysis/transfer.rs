//! Transfer functions in `z⁻¹` with fixed-size coefficient arrays, and the polynomial
//! arithmetic the analysis needs.

use nalgebra::{SMatrix, SVector};
use num_traits::Float;

use super::{Column, MAX_STATES, MULTIPLICAND_SLOTS, Matrix, SLOTS};

/// A rational transfer function in `z⁻¹`:
/// `(n0 + n1 z⁻¹ + …)/(1 + d1 z⁻¹ + …)`, sampled at `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunction {
    pub(super) numerator: [f64; SLOTS],
    pub(super) denominator: [f64; SLOTS],
    pub(super) sample_period: f64,
    /// The state-space form it was built from, when there is one: the evaluations
    /// ([`response`](Self::response), [`dc_gain`](Self::dc_gain)) solve it instead of summing
    /// the expanded polynomials, whose sums cancel near `z = 1`.
    pub(super) realization: Option<Realization>,
}

/// `c(zI − A)⁻¹b + d` on the model's `MAX_STATES` slots (the unused ones are zero in `A`,
/// `b` and `c`, so they add an identity block to `zI − A` and nothing to the value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Realization {
    pub(super) a: Matrix,
    pub(super) b: Column,
    pub(super) c: Column,
    pub(super) d: f64,
}

/// Twice the state slots: `(zI − A)x = b` in complex `z` as a real system.
const TWICE: usize = 2 * MAX_STATES;

impl Realization {
    /// `(I − A)⁻¹v` by LU with partial pivoting; `None` when `I − A` is singular (a pole at
    /// `z = 1`).
    pub(super) fn solve_at_one(&self, v: &Column) -> Option<Column> {
        (Matrix::identity() - self.a).lu().solve(v)
    }

    /// `c(I − A)⁻¹b + d`; NaN for a pole at 1.
    pub(super) fn dc_gain(&self) -> f64 {
        self.solve_at_one(&self.b)
            .map_or(f64::NAN, |x| self.c.dot(&x) + self.d)
    }

    /// `c(zI − A)⁻¹b + d` at `z = e^{jθ}` as `(re, im)`: `x = u + jv` solves
    /// `[[cos θ·I − A, −sin θ·I], [sin θ·I, cos θ·I − A]]·[u; v] = [b; 0]`, by LU with partial
    /// pivoting; NaN for a pole at `z`.
    pub(super) fn response(&self, theta: f64) -> (f64, f64) {
        let (sin, cos) = (Float::sin(theta), Float::cos(theta));
        let mut system = SMatrix::<f64, TWICE, TWICE>::zeros();
        let mut rhs = SVector::<f64, TWICE>::zeros();
        for i in 0..MAX_STATES {
            for j in 0..MAX_STATES {
                system[(i, j)] = -self.a[(i, j)];
                system[(i + MAX_STATES, j + MAX_STATES)] = -self.a[(i, j)];
            }
            system[(i, i)] += cos;
            system[(i + MAX_STATES, i + MAX_STATES)] += cos;
            system[(i, i + MAX_STATES)] = -sin;
            system[(i + MAX_STATES, i)] = sin;
            rhs[i] = self.b[i];
        }
        system.lu().solve(&rhs).map_or((f64::NAN, f64::NAN), |x| {
            let (mut re, mut im) = (self.d, 0.0);
            for i in 0..MAX_STATES {
                re += self.c[i] * x[i];
                im += self.c[i] * x[i + MAX_STATES];
            }
            (re, im)
        })
    }
}

impl TransferFunction {
    /// The numerator coefficients `n_k` of `z⁻ᵏ` (trailing zeros included).
    #[must_use]
    pub fn numerator(&self) -> &[f64] {
        &self.numerator
    }

    /// The denominator coefficients `d_k` of `z⁻ᵏ`, `d_0 = 1` (trailing zeros included).
    #[must_use]
    pub fn denominator(&self) -> &[f64] {
        &self.denominator
    }

    /// The sampling period `h` \[s\].
    #[must_use]
    pub fn sample_period(&self) -> f64 {
        self.sample_period
    }

    /// The frequency response `H(e^{jωh})` as `(re, im)`, `ω` in rad/s.
    ///
    /// For a transfer function of a [`ChannelModel`](super::ChannelModel), solved on its state
    /// space, `c(e^{jωh}I − A)⁻¹b + d` (accurate to rounding at every frequency, also near
    /// `z = 1` where the poles are); otherwise from the polynomials.
    #[must_use]
    pub fn response(&self, omega: f64) -> (f64, f64) {
        let theta = omega * self.sample_period;
        if let Some(realization) = &self.realization {
            return realization.response(theta);
        }
        let n = polyval(&self.numerator, theta);
        let d = polyval(&self.denominator, theta);
        let dd = d.0 * d.0 + d.1 * d.1;
        ((n.0 * d.0 + n.1 * d.1) / dd, (n.1 * d.0 - n.0 * d.1) / dd)
    }

    /// `|H(e^{jωh})|`, `ω` in rad/s.
    #[must_use]
    pub fn magnitude(&self, omega: f64) -> f64 {
        let (re, im) = self.response(omega);
        Float::hypot(re, im)
    }

    /// `H(1)`, the gain to a constant: `c(I − A)⁻¹b + d` for a transfer function of a
    /// [`ChannelModel`](super::ChannelModel) (the polynomials' sums `Σn_k/Σd_k` cancel to
    /// `∏(1 − p_i)` when the poles `p_i` are near 1); otherwise from the polynomials.
    #[must_use]
    pub fn dc_gain(&self) -> f64 {
        if let Some(realization) = &self.realization {
            return realization.dc_gain();
        }
        self.numerator.iter().sum::<f64>() / self.denominator.iter().sum::<f64>()
    }

    /// The response to `input` (zero initial state) written into `output`, sample by
    /// sample: the difference equation of the transfer function, run exactly.
    pub fn filter(&self, input: &[f64], output: &mut [f64]) {
        for k in 0..output.len().min(input.len()) {
            let mut acc = 0.0;
            for j in 0..SLOTS.min(k + 1) {
                acc += self.numerator[j] * input[k - j];
                if j > 0 {
                    acc -= self.denominator[j] * output[k - j];
                }
            }
            output[k] = acc;
        }
    }

    /// The impulse response `g_0, g_1, …` written into `output`.
    pub fn impulse_response(&self, output: &mut [f64]) {
        let mut state = [0.0; SLOTS];
        for (k, out) in output.iter_mut().enumerate() {
            let impulse = if k == 0 { 1.0 } else { 0.0 };
            *out = step_filter(&self.numerator, &self.denominator, &mut state, impulse);
        }
    }
}

/// `Σ c_k e^{−jkθ}`.
pub(super) fn polyval(c: &[f64; SLOTS], theta: f64) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for (k, &ck) in c.iter().enumerate() {
        let angle = -(k as f64) * theta;
        re += ck * Float::cos(angle);
        im += ck * Float::sin(angle);
    }
    (re, im)
}

/// One step of a transposed direct-form-II filter (`state` holds the delayed sums).
fn step_filter(
    numerator: &[f64; SLOTS],
    denominator: &[f64; SLOTS],
    state: &mut [f64; SLOTS],
    input: f64,
) -> f64 {
    let out = numerator[0] * input + state[0];
    for j in 1..SLOTS {
        // The last slot is never written (the loop writes `j − 1`), so it stays at the zero
        // the caller starts it with: the last delayed sum has no successor.
        state[j - 1] = numerator[j] * input - denominator[j] * out + state[j];
    }
    out
}

/// `p(z⁻¹) = (1 − z⁻¹)·q(z⁻¹) + r`: returns `q` and the remainder `r = p(1)`.
pub(super) fn deflate_unit_root(p: &[f64; SLOTS]) -> ([f64; SLOTS], f64) {
    let degree = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    let mut q = [0.0; SLOTS];
    let mut running = 0.0;
    for k in 0..degree {
        running += p[k];
        q[k] = running;
    }
    (q, running + p[degree])
}

/// `a(z⁻¹)·b(z⁻¹)` where `b` has at most three coefficients and `a` degree at most
/// `SLOTS − 3`, so that the product fits: [`ChannelModel::tracking`] multiplies a numerator
/// (degree ≤ `MAX_STATES`) deflated by at least one unit root, so of degree ≤ `MAX_STATES − 1`
/// `= SLOTS − 4`. The last two coefficients of `a` are zero by that bound and are not read.
pub(super) fn multiply(a: &[f64; SLOTS], b: [f64; 3]) -> [f64; SLOTS] {
    let mut out = [0.0; SLOTS];
    for i in 0..MULTIPLICAND_SLOTS {
        for (j, &bj) in b.iter().enumerate() {
            out[i + j] += a[i] * bj;
        }
    }
    out
}
