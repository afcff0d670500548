//! The nominal inertia `M0` of an attitude channel, checked once and inverted in `f64`: the one
//! implementation behind [`InputGain::InverseOf`](crate::InputGain::InverseOf) here and the
//! saturated law's `NominalGain::Inertia` in `sat-control`.

use nalgebra::SMatrix;

use crate::Error;
use crate::discretization::finite;

/// Largest accepted condition number `‖M0‖∞·‖M0⁻¹‖∞`: beyond it the inverse has lost more
/// than 12 of `f64`'s 16 digits.
pub const MAX_CONDITION: f64 = 1e12;

/// A nominal inertia `M0` (row-major `[[f64; N]; N]`, in kg·m²): finite, symmetric (to
/// `1e-9` of its largest entry), positive definite and well conditioned, with its inverse.
///
/// ```
/// use ehgo::NominalInertia;
///
/// let m0 = NominalInertia::new(&[[0.02, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.04]])?;
/// assert!((m0.inverse()[(2, 2)] - 25.0).abs() < 1e-12);
/// // An inertia that would turn a push into a pull on one axis is refused.
/// assert!(NominalInertia::new(&[[0.02, 0.0], [0.0, -0.02]]).is_err());
/// # Ok::<(), ehgo::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalInertia<const N: usize> {
    matrix: SMatrix<f64, N, N>,
    inverse: SMatrix<f64, N, N>,
}

impl<const N: usize> NominalInertia<N> {
    /// Checks and inverts `rows`.
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("M0")` for a NaN or infinite entry; [`Error::Singular`]`("M0")`
    /// for a singular matrix or a condition number of [`MAX_CONDITION`] or more;
    /// [`Error::NotPositiveDefinite`]`("M0")` for a matrix that is not symmetric or not
    /// positive definite.
    pub fn new(rows: &[[f64; N]; N]) -> Result<Self, Error> {
        let mut matrix = SMatrix::<f64, N, N>::zeros();
        for (i, row) in rows.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if let Some(slot) = matrix.get_mut((i, j)) {
                    *slot = finite(v, "M0")?;
                }
            }
        }
        let inverse = well_conditioned_inverse(&matrix, "M0")?;
        if (matrix - matrix.transpose()).amax() > 1e-9 * matrix.amax()
            || matrix.cholesky().is_none()
        {
            return Err(Error::NotPositiveDefinite("M0"));
        }
        Ok(NominalInertia { matrix, inverse })
    }

    /// `M0`.
    #[must_use]
    pub fn matrix(&self) -> SMatrix<f64, N, N> {
        self.matrix
    }

    /// `M0⁻¹`.
    #[must_use]
    pub fn inverse(&self) -> SMatrix<f64, N, N> {
        self.inverse
    }
}

/// The inverse of `m`, refused (as [`Error::Singular`]`(name)`) when `m` is singular or its
/// condition number is not below [`MAX_CONDITION`].
pub(crate) fn well_conditioned_inverse<const N: usize>(
    m: &SMatrix<f64, N, N>,
    name: &'static str,
) -> Result<SMatrix<f64, N, N>, Error> {
    let inverse = m.try_inverse().ok_or(Error::Singular(name))?;
    // `column_sum` adds the columns: its entries are the row sums, whose largest is `‖·‖∞`.
    let condition = m.abs().column_sum().max() * inverse.abs().column_sum().max();
    if condition.is_finite() && condition < MAX_CONDITION {
        Ok(inverse)
    } else {
        Err(Error::Singular(name))
    }
}
