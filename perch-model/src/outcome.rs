//! How a closure of the strips ended: on the perch, or on air (a missed perch), and why.

use nalgebra::{RealField, Unit, Vector3};

use crate::checks::conv;
use crate::geometry::RelativeKinematics;
use crate::laws::radial;

/// Why closing strips missed the perch (the first condition that failed, in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum MissReason {
    /// The gap between the mount point and the perch surface exceeded the capture reach when
    /// the strips arrived at the perch's d₀/d.
    OutOfReach,
    /// The perch was not on the strips' side (body +z) of the mount point.
    WrongSide,
    /// The strips' hinge axis was not aligned with the perch axis (beyond the misalignment
    /// limit).
    Misaligned,
    /// The perch is no thicker than the strips' natural coil diameter d₀: there is nothing to
    /// pinch, the strips coil to s = 1.
    TooThin,
}

/// How the last closure (since `trigger()`) ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum CaptureOutcome<T: RealField + Copy> {
    /// The strips wrapped the perch (`Gripped`).
    Captured {
        /// Gap between the mount point and the perch surface when the strips arrived \[m\]
        /// (negative: pressed into the surface). Within the reach by construction.
        gap: T,
    },
    /// The strips closed on air (`FreeClosed`): a missed perch.
    Missed {
        /// Gap between the mount point and the perch surface when the strips passed the
        /// perch's d₀/d (for [`MissReason::TooThin`]: when they coiled fully) \[m\].
        gap: T,
        /// Why.
        reason: MissReason,
    },
}

impl<T: RealField + Copy> CaptureOutcome<T> {
    /// The gap between the mount point and the perch surface when the strips arrived \[m\].
    pub fn gap(&self) -> T {
        match *self {
            CaptureOutcome::Captured { gap } | CaptureOutcome::Missed { gap, .. } => gap,
        }
    }

    /// Whether the strips closed on air.
    pub fn is_miss(&self) -> bool {
        matches!(self, CaptureOutcome::Missed { .. })
    }
}

/// The gap between the mount point and the perch surface \[m\] for `kin`.
pub(crate) fn gap<T: RealField + Copy>(kin: &RelativeKinematics<T>) -> T {
    let half: T = conv(0.5);
    radial(&kin.position, &kin.perch.axis()).norm() - half * kin.perch.diameter()
}

/// Why [`wraps`](crate::laws::wraps) refuses `kin` (`None`: it wraps); the same three tests.
pub(crate) fn miss_reason<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    hinge: &Unit<Vector3<T>>,
    reach: T,
    cos_misalignment: T,
) -> Option<MissReason> {
    let axis = kin.perch.axis();
    let r = radial(&kin.position, &axis);
    let up = kin.attitude * Vector3::z();
    let hinge = kin.attitude * *hinge;
    if !(gap(kin) <= reach) {
        Some(MissReason::OutOfReach)
    } else if !(r.dot(&up) < T::zero()) {
        Some(MissReason::WrongSide)
    } else if !(hinge.dot(&axis).abs() >= cos_misalignment) {
        Some(MissReason::Misaligned)
    } else {
        None
    }
}
