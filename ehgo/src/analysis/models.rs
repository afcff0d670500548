//! Channel models built from parts: the cascaded EHGO's from its stage coefficients, and any
//! model behind a first-order low-pass of its inputs (the filtered cascaded EHGO's).

use super::{ChannelModel, Column, MAX_STATES, Matrix};
use crate::Error;

impl ChannelModel {
    /// The same observer fed through a first-order low-pass `γ/(1 − (1−γ)z⁻¹)` on both the
    /// measurement and the known input: two more states, `w_f,k−1` and `ν_f,k−1`.
    pub(crate) fn behind_low_pass(&self, gamma: f64) -> Result<ChannelModel, Error> {
        let n = self.states;
        let (wf, nf) = (n, n + 1);
        let p = 1.0 - gamma;
        let mut out = *self;
        if n + 2 > MAX_STATES {
            return Err(Error::TooManyStates {
                states: n + 2,
                max: MAX_STATES,
            });
        }
        out.states = n + 2;
        for i in 0..n {
            out.a[(i, wf)] = self.b_y[i] * p;
            out.a[(i, nf)] = self.b_nu[i] * p;
            out.b_y[i] = self.b_y[i] * gamma;
            out.b_nu[i] = self.b_nu[i] * gamma;
        }
        out.a[(wf, wf)] = p;
        out.a[(nf, nf)] = p;
        out.b_y[wf] = gamma;
        out.b_nu[nf] = gamma;
        for q in 0..2 {
            out.c[q][wf] = self.d_y[q] * p;
            out.d_y[q] = self.d_y[q] * gamma;
        }
        Ok(out)
    }
}

/// The cascaded EHGO's channel from its stage coefficients.
pub(crate) fn cascaded_model(beta1: f64, beta2: f64, h: f64) -> ChannelModel {
    let (g1, g2) = (beta1 / h, beta2 / h);
    ChannelModel::from_rows(
        [[1.0 - beta1, 0.0], [-beta2 * g1, 1.0 - beta2]],
        [beta1, beta2 * g1],
        [0.0, h],
        [[-g1, 0.0], [-g2 * g1, -g2]],
        [g1, g2 * g1],
        h,
    )
}

impl ChannelModel {
    /// A `K`-state model written as its matrices: `a` by rows, the input columns `b_y` and
    /// `b_ν`, the output rows `c` for `x̂2` and `x̂3`, their feedthrough `d_y`.
    pub(crate) fn from_rows<const K: usize>(
        a: [[f64; K]; K],
        b_y: [f64; K],
        b_nu: [f64; K],
        c: [[f64; K]; 2],
        d_y: [f64; 2],
        sample_period: f64,
    ) -> Self {
        const { assert!(K <= MAX_STATES) };
        let mut model = ChannelModel {
            states: K,
            a: Matrix::zeros(),
            b_y: Column::zeros(),
            b_nu: Column::zeros(),
            c: [Column::zeros(); 2],
            d_y,
            sample_period,
        };
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                model.a[(i, j)] = v;
            }
            model.b_y[i] = b_y[i];
            model.b_nu[i] = b_nu[i];
            model.c[0][i] = c[0][i];
            model.c[1][i] = c[1][i];
        }
        model
    }
}
