//! The full 6-channel controller tick of the perching drone: the position loop (3 channels,
//! nominal mass, gravity as a known acceleration) and the attitude loop (3 channels, the
//! nominal inertia matrix `M0`), each a cascaded EHGO plus the saturated law, through
//! `sat-control`'s [`OutputFeedbackLoop`].
//!
//! Per tick, per loop: propagate the observer with the applied input (attitude: `ν = M0⁻¹τ`,
//! a 3×3 mat-vec), observe, law (attitude: `τ = B ⊙ sat(M0·a_c ⊘ B)`, a second 3×3 mat-vec).

use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain};
use nalgebra::{RealField, SVector, Vector3, convert};
use sat_control::{LawParams, NominalGain, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat};

use crate::observers::{CASCADED, INPUT_BOUND, MASS};
use crate::{SAMPLE_PERIOD, SAMPLES, Workload, advance, table};

/// Gravity \[m/s²\].
pub const GRAVITY: f64 = 9.81;
/// The nominal inertia `M0` \[kg·m²\]: the paper drone's principal moments with small products
/// of inertia, so that both attitude mat-vecs are full 3×3 products.
pub const INERTIA: [[f64; 3]; 3] = [
    [0.0125, 0.0002, -0.0001],
    [0.0002, 0.0155, 0.0001],
    [-0.0001, 0.0001, 0.021],
];
/// Attitude `l1`, `l2`, `ε` \[s\] (faster than the position loop).
pub const ATTITUDE: (f64, f64, f64) = (4.0, 1.0, 0.02);
/// Attitude gains `kp`, `kd` \[1/s², 1/s\] and torque bound \[N·m\].
pub const ATTITUDE_LAW: (f64, f64, f64) = (60.0, 15.0, 1.5);

type Loop<T> = OutputFeedbackLoop<CascadedEhgo<T, 3>, T, 3>;

/// One controller tick of both loops, on tables of position and attitude measurements.
#[derive(Debug, Clone)]
pub struct Tick6<T: RealField + Copy> {
    position: Loop<T>,
    attitude: Loop<T>,
    p: [SVector<T, 3>; SAMPLES],
    a: [SVector<T, 3>; SAMPLES],
    p_ref: Reference<T, 3>,
    a_ref: Reference<T, 3>,
    k: usize,
}

/// The two commands of one tick: force \[N\] and torque \[N·m\].
pub type Tick6Output<T> = (Vector3<T>, Vector3<T>);

impl<T: RealField + Copy> Tick6<T> {
    /// Both loops on the tables of `seed`, started and past their first tick.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let (l1, l2, eps) = CASCADED;
        let mut pos_observer = CascadedEhgo::new(
            &CascadedEhgoParams::<3>::uniform(l1, l2, eps, SAMPLE_PERIOD)
                .with_input_gain(InputGain::NominalMass([MASS; 3])),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let gravity = Vector3::new(T::zero(), T::zero(), convert(-GRAVITY));
        let _ = ehgo::Observer::set_known_acceleration(&mut pos_observer, &gravity);
        let (kp, kd) = crate::control::LAW_GAINS;
        let pos_law = SaturatedLaw::new(
            &LawParams::uniform(kp, kd, INPUT_BOUND, MASS)
                .with_known_acceleration([0.0, 0.0, -GRAVITY]),
            SmoothSat::closed_loop_test(),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));

        let (l1, l2, eps) = ATTITUDE;
        let att_observer = CascadedEhgo::new(
            &CascadedEhgoParams::<3>::uniform(l1, l2, eps, SAMPLE_PERIOD)
                .with_input_gain(InputGain::InverseOf(INERTIA)),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let (kp, kd, bound) = ATTITUDE_LAW;
        let att_law = SaturatedLaw::new(
            &LawParams::uniform(kp, kd, bound, 1.0)
                .with_nominal_gain(NominalGain::Inertia(INERTIA)),
            SmoothSat::closed_loop_test(),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));

        let p = table(seed, 1.5, 0.002, 0.0005);
        let a = table(seed ^ 0x77, 0.0, 0.001, 0.0002);
        let p_ref = Reference::hold(Vector3::new(T::zero(), T::zero(), convert(1.5)));
        let a_ref = Reference::zero();
        let mut position = OutputFeedbackLoop::new(pos_observer, pos_law);
        let mut attitude = OutputFeedbackLoop::new(att_observer, att_law);
        let _ = position.tick(&p[0], &p_ref);
        let _ = attitude.tick(&a[0], &a_ref);
        Tick6 {
            position,
            attitude,
            p,
            a,
            p_ref,
            a_ref,
            k: 1,
        }
    }
}

impl<T: RealField + Copy> Workload for Tick6<T> {
    type Output = Tick6Output<T>;
    #[inline(never)]
    fn step(&mut self) -> Tick6Output<T> {
        let k = advance(&mut self.k);
        let force = self.position.tick(&self.p[k], &self.p_ref).u;
        let torque = self.attitude.tick(&self.a[k], &self.a_ref).u;
        (force, torque)
    }
}
