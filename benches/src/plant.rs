//! The simulation side: one rigid-body step of the quadrotor and one step of the perching
//! mechanism.

use nalgebra::{RealField, SVector, UnitQuaternion, Vector3, convert};
use perch_model::{Mechanism, MechanismWrench, Perch, RelativeKinematics, State};
use quad_dynamics::{Calm, Inputs, QuadParams, Quadrotor, RigidBodyState};

use crate::{SAMPLE_PERIOD, SAMPLES, Workload, advance, table};

/// One 1 ms [`Quadrotor::step`] of the paper's drone (one RK4 sub-step: `max_step` = 1 ms),
/// near hover, with rotor commands that jitter by up to ±2 rad/s around hover, calm air.
#[derive(Debug, Clone)]
pub struct RigidBodyStep<T: RealField + Copy> {
    quad: Quadrotor<T>,
    state: RigidBodyState<T>,
    start: RigidBodyState<T>,
    commands: [SVector<T, 4>; SAMPLES],
    t: T,
    k: usize,
}

impl<T: RealField + Copy> RigidBodyStep<T> {
    /// The paper's drone hovering at 1.5 m, rotor jitter from `seed`.
    ///
    /// # Panics
    /// Never: the paper's parameters are valid.
    pub fn new(seed: u64) -> Self {
        let quad = Quadrotor::new(QuadParams::paper_drone())
            .unwrap_or_else(|_| unreachable!("paper parameters"));
        let state = quad.hover_state(Vector3::new(T::zero(), T::zero(), convert(1.5)), T::zero());
        let hover = quad.hover_inputs().rotor_command;
        let mut commands = table::<T, 4>(seed, 0.0, 0.0, 2.0);
        for c in commands.iter_mut() {
            *c += hover;
        }
        RigidBodyStep {
            quad,
            state,
            start: state,
            commands,
            t: T::zero(),
            k: 0,
        }
    }
}

impl<T: RealField + Copy> Workload for RigidBodyStep<T> {
    type Output = Vector3<T>;
    #[inline(never)]
    fn step(&mut self) -> Vector3<T> {
        let k = advance(&mut self.k);
        let dt = convert(SAMPLE_PERIOD);
        let inputs = Inputs::rotors(self.commands[k]);
        let (next, _report) = self.quad.step(&self.state, &inputs, &Calm, self.t, dt);
        // Restart every table period so that the state stays near hover however long it runs.
        if k == SAMPLES - 1 {
            self.state = self.start;
            self.t = T::zero();
        } else {
            self.state = next;
            self.t += dt;
        }
        next.position
    }
}

/// One 1 ms [`Mechanism::step`] of the paper's mechanism while it holds a 50 mm perch (the
/// state with the most work per step: contact, joint spring–damper, torsion, grip check).
#[derive(Debug, Clone)]
pub struct MechanismStep<T: RealField + Copy> {
    mechanism: Mechanism<T>,
    start: Mechanism<T>,
    kinematics: [RelativeKinematics<T>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy> MechanismStep<T> {
    /// Triggered and stepped until it grips, then held; mount-point jitter of ±0.2 mm from
    /// `seed`.
    ///
    /// # Panics
    /// Never with the paper's mechanism and this geometry.
    pub fn new(seed: u64) -> Self {
        let mut mechanism = Mechanism::<T>::paper();
        let perch = Perch::horizontal_y(convert(0.050)).unwrap_or_else(|_| unreachable!("50 mm"));
        let com = Vector3::new(T::zero(), T::zero(), convert(-(0.025 + 0.010) - 0.09));
        let at = |offset: Vector3<T>| {
            mechanism.kinematics(
                perch,
                com + offset,
                Vector3::zeros(),
                UnitQuaternion::identity(),
                Vector3::zeros(),
            )
        };
        let jitter = table::<T, 3>(seed, 0.0, 0.0, 2e-4);
        let mut kinematics = [at(Vector3::zeros()); SAMPLES];
        for (kin, j) in kinematics.iter_mut().zip(jitter.iter()) {
            *kin = at(*j);
        }
        let dt = convert(SAMPLE_PERIOD);
        let _ = mechanism.trigger();
        for _ in 0..200 {
            let _ = mechanism.step(dt, &kinematics[0]);
        }
        debug_assert_eq!(mechanism.state(), State::Gripped);
        MechanismStep {
            mechanism: mechanism.clone(),
            start: mechanism,
            kinematics,
            k: 0,
        }
    }

    /// The mechanism's state (for tests: [`State::Gripped`] throughout).
    pub fn state(&self) -> State {
        self.mechanism.state()
    }
}

impl<T: RealField + Copy> Workload for MechanismStep<T> {
    type Output = MechanismWrench<T>;
    #[inline(never)]
    fn step(&mut self) -> MechanismWrench<T> {
        let k = advance(&mut self.k);
        let wrench = self
            .mechanism
            .step(convert(SAMPLE_PERIOD), &self.kinematics[k])
            .unwrap_or_else(|_| MechanismWrench::zero());
        if k == SAMPLES - 1 {
            self.mechanism = self.start.clone();
        }
        wrench
    }
}
