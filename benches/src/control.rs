//! Control: the smooth saturation, the saturated law, `sat-control`'s PID next to the `pid`
//! crate's on the same gains, and the cascaded-EHGO output-feedback loop (observer + law) next
//! to `ladrc-no-std`'s controller update.

use ehgo::{CascadedEhgo, Estimate};
use nalgebra::{RealField, SVector, convert};
use sat_control::{
    ControlOutput, Controller, LawParams, OutputFeedbackLoop, Pid, PidParams, Reference,
    SaturatedLaw, Saturation, SmoothSat, Status,
};

use crate::observers::{CheckedCascaded, INPUT_BOUND, MASS, cascaded_params, measurements};
use crate::{SAMPLE_PERIOD, SAMPLES, Workload, advance, table};

/// Proportional and derivative gains of the position laws \[1/s², 1/s\] (`kp`, `kd` of
/// `LawParams`, acceleration per metre and per metre per second).
pub const LAW_GAINS: (f64, f64) = (6.0, 5.0);
/// Integral gain of the PIDs \[N/(m·s)\].
pub const PID_KI: f64 = 2.0;

/// The smooth saturation `sat` of the paper (`h_s = 0.5`, [`SmoothSat::closed_loop_test`]) on `N`
/// arguments spread over `[-2, 2]`: a third in the linear part, the rest in the knee or flat.
#[derive(Debug, Clone)]
pub struct Saturate<T: RealField + Copy, const N: usize> {
    sat: SmoothSat<T>,
    v: [SVector<T, N>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy, const N: usize> Saturate<T, N> {
    /// On the argument table of `seed`.
    pub fn new(seed: u64) -> Self {
        Saturate {
            sat: SmoothSat::closed_loop_test(),
            v: table(seed, 0.0, 0.0, 2.0),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for Saturate<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        self.sat.saturate(&self.v[k])
    }
}

/// The position law `u = B ⊙ sat(m0·a_c ⊘ B)` on a measurement and an estimate (no observer).
#[derive(Debug, Clone)]
pub struct LawStep<T: RealField + Copy, const N: usize> {
    law: SaturatedLaw<T, N>,
    y: [SVector<T, N>; SAMPLES],
    estimates: [Estimate<T, N>; SAMPLES],
    reference: Reference<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> LawStep<T, N> {
    /// `LawParams::uniform(6, 5, 20 N, 2.7 kg)` with the smooth saturation, tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let (kp, kd) = LAW_GAINS;
        let law = SaturatedLaw::new(
            &LawParams::uniform(kp, kd, INPUT_BOUND, MASS),
            SmoothSat::closed_loop_test(),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let rates = table::<T, N>(seed ^ 0xA1, 0.0, 0.05, 0.2);
        let disturbances = table::<T, N>(seed ^ 0xA2, 0.0, 0.5, 0.5);
        let mut estimates = [Estimate::zero(); SAMPLES];
        for ((e, r), d) in estimates
            .iter_mut()
            .zip(rates.iter())
            .zip(disturbances.iter())
        {
            *e = Estimate {
                rate: *r,
                disturbance: *d,
            };
        }
        LawStep {
            law,
            y: measurements(seed),
            estimates,
            reference: Reference::hold(SVector::repeat(convert(0.5))),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for LawStep<T, N> {
    type Output = ControlOutput<T, N>;
    #[inline(never)]
    fn step(&mut self) -> ControlOutput<T, N> {
        let k = advance(&mut self.k);
        self.law
            .command(&self.y[k], &self.estimates[k], &self.reference)
    }
}

/// `sat-control`'s PID through its [`Controller::tick`]: `kp = m0·6`, `ki = 2`, `kd = m0·5`,
/// output `±20 N`, conditional integration, plain backward-difference derivative on the
/// measurement.
#[derive(Debug, Clone)]
pub struct SatPidStep<T: RealField + Copy, const N: usize> {
    pid: Pid<T, N>,
    y: [SVector<T, N>; SAMPLES],
    reference: Reference<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> SatPidStep<T, N> {
    /// On the measurement table of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let (kp, kd) = LAW_GAINS;
        let params =
            PidParams::<N>::uniform(MASS * kp, PID_KI, MASS * kd, INPUT_BOUND, SAMPLE_PERIOD);
        let y = measurements(seed);
        let mut pid = Pid::new(&params).unwrap_or_else(|_| unreachable!("fixed parameters"));
        let _ = pid.reset(&y[0]);
        SatPidStep {
            pid,
            y,
            reference: Reference::hold(SVector::repeat(convert(0.5))),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for SatPidStep<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        self.pid.tick(&self.y[k], &self.reference).u
    }
}

/// The `pid` crate (4.0) on the same gains, one `Pid` per channel: per-sample gains
/// `kp`, `ki·h`, `kd/h` (it has no time step), each term and the output limited to `±20 N`.
#[derive(Debug, Clone)]
pub struct PidCrateStep<T: RealField + Copy + num_traits::float::FloatCore, const N: usize> {
    pids: [pid::Pid<T>; N],
    y: [SVector<T, N>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy + num_traits::float::FloatCore, const N: usize> PidCrateStep<T, N> {
    /// On the measurement table of `seed`.
    pub fn new(seed: u64) -> Self {
        let (kp, kd) = LAW_GAINS;
        let limit: T = convert(INPUT_BOUND);
        let mut one = pid::Pid::new(convert::<f64, T>(0.5), limit);
        one.p(convert::<f64, T>(MASS * kp), limit)
            .i(convert::<f64, T>(PID_KI * SAMPLE_PERIOD), limit)
            .d(convert::<f64, T>(MASS * kd / SAMPLE_PERIOD), limit);
        let y = measurements::<T, N>(seed);
        let mut pids = [one; N];
        // Prime the derivative so the first measured step has a previous measurement.
        for (p, &y0) in pids.iter_mut().zip(y[0].iter()) {
            let _ = p.next_control_output(y0);
        }
        PidCrateStep { pids, y, k: 0 }
    }
}

impl<T: RealField + Copy + num_traits::float::FloatCore, const N: usize> Workload
    for PidCrateStep<T, N>
{
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        let y = &self.y[k];
        let mut out = SVector::<T, N>::zeros();
        for ((o, p), &yi) in out.iter_mut().zip(self.pids.iter_mut()).zip(y.iter()) {
            *o = p.next_control_output(yi).output;
        }
        out
    }
}

/// The position loop of `N` channels: `sat-control`'s [`OutputFeedbackLoop`] around the
/// cascaded EHGO (propagate with the applied input, observe, saturated law). What
/// `ladrc-no-std`'s `update` does, plus the finite checks and the disturbance cancellation
/// through `m0`.
#[derive(Debug, Clone)]
pub struct CascadedLoop<T: RealField + Copy, const N: usize> {
    control: OutputFeedbackLoop<CascadedEhgo<T, N>, T, N>,
    y: [SVector<T, N>; SAMPLES],
    reference: Reference<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> CascadedLoop<T, N> {
    /// The observer of [`cascaded_params`] and the law of [`LawStep`], tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let (kp, kd) = LAW_GAINS;
        let observer = CascadedEhgo::new(&cascaded_params())
            .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let law = SaturatedLaw::new(
            &LawParams::uniform(kp, kd, INPUT_BOUND, MASS),
            SmoothSat::closed_loop_test(),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let y = measurements(seed);
        let reference = Reference::hold(SVector::repeat(convert(0.5)));
        let mut control = OutputFeedbackLoop::new(observer, law);
        // Past the first (starting) tick, into the steady path.
        let _ = control.tick(&y[0], &reference);
        CascadedLoop {
            control,
            y,
            reference,
            k: 1,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for CascadedLoop<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        self.control.tick(&self.y[k], &self.reference).u
    }
}

/// A hand-written cascaded-EHGO position loop with the promises of [`CascadedLoop`]'s tick,
/// and nothing else: the **checked** reference the crate's loop is measured against. The
/// observer is [`CheckedCascaded`]; the law and the loop are written out here:
/// - the measurement and the three reference vectors are range-checked against the law's
///   `input_limit` (NaN fails), the estimate against its `estimate_limit`: a refused
///   measurement or reference holds the previous command, the observer coasting;
/// - the observer is propagated with the applied input (the previous command) first; a
///   refusal is reported (`ObserverRejectedInput`);
/// - an implausible estimate restarts the observer at rest on the measurement (cold);
/// - `u = B ⊙ sat(m0/B ⊙ a_c)`, `a_c = r̈ − kp (y − r) − kd (x̂2 − ṙ) − x̂3 − κ`, the status
///   `Saturated` when the saturation changed its argument.
///
/// Not in it: the finiteness check of `a_c`, which the law's bound on `input_limit` makes
/// redundant (`sat-control/src/law.rs`, its construction), and the count of refused in-range
/// measurements (the checked observer refuses none). `tests/workloads.rs` checks that it
/// returns what the crate's loop returns, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedLoop<T: RealField + Copy, const N: usize> {
    observer: CheckedCascaded<T, N>,
    kp: SVector<T, N>,
    kd: SVector<T, N>,
    scale: SVector<T, N>,
    bound: SVector<T, N>,
    known_acceleration: SVector<T, N>,
    sat: SmoothSat<T>,
    input_limit: T,
    estimate_limit: SVector<T, N>,
    applied: SVector<T, N>,
    last: SVector<T, N>,
    started: bool,
    pending: bool,
}

impl<T: RealField + Copy, const N: usize> CheckedLoop<T, N> {
    /// The observer of [`cascaded_params`] and the law of [`LawStep`] (gains, bound and
    /// limits taken from the crate's law), not started.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new() -> Self {
        let (kp, kd) = LAW_GAINS;
        let law = SaturatedLaw::<T, N>::new(
            &LawParams::uniform(kp, kd, INPUT_BOUND, MASS),
            SmoothSat::closed_loop_test(),
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let (kp, kd) = law.gains();
        CheckedLoop {
            observer: CheckedCascaded::new(),
            kp,
            kd,
            scale: SVector::repeat(convert(MASS / INPUT_BOUND)),
            bound: law.bound(),
            known_acceleration: law.known_acceleration(),
            sat: SmoothSat::closed_loop_test(),
            input_limit: law.input_limit(),
            estimate_limit: law.estimate_limit(),
            applied: SVector::zeros(),
            last: SVector::zeros(),
            started: false,
            pending: false,
        }
    }

    /// The law on a plausible estimate and in-range inputs.
    #[inline(always)]
    fn law(
        &self,
        y: &SVector<T, N>,
        e: &Estimate<T, N>,
        r: &Reference<T, N>,
    ) -> ControlOutput<T, N> {
        let a_c = r.acceleration
            - self.kp.component_mul(&(y - r.position))
            - self.kd.component_mul(&(e.rate - r.velocity))
            - e.disturbance
            - self.known_acceleration;
        let v = self.scale.component_mul(&a_c);
        let s = v.map(|x| self.sat.apply(x));
        ControlOutput {
            u: self.bound.component_mul(&s),
            status: if s == v {
                Status::Ok
            } else {
                Status::Saturated
            },
        }
    }

    /// An implausible estimate: restart the observer at rest on `y` and command from there.
    #[cold]
    #[inline(never)]
    fn restart(&mut self, y: &SVector<T, N>, r: &Reference<T, N>) -> ControlOutput<T, N> {
        match self
            .observer
            .reset_at_rest(y)
            .and_then(|()| self.observer.observe(y))
        {
            Ok(fresh) => ControlOutput {
                status: Status::ObserverReset,
                ..self.law(y, &fresh, r)
            },
            Err(_) => ControlOutput {
                u: self.last,
                status: Status::HeldMeasurementRejected,
            },
        }
    }

    /// One sampling period: propagate with the applied input, observe `y`, command.
    #[inline(always)]
    pub fn tick(&mut self, y: &SVector<T, N>, r: &Reference<T, N>) -> ControlOutput<T, N> {
        let limit = self.input_limit;
        let propagated = !self.pending || self.observer.propagate(&self.applied).is_ok();
        let estimate = if !gate(y, limit) {
            None
        } else {
            if !self.started {
                let _ = self.observer.reset_at_rest(y);
            }
            self.observer.observe(y).ok()
        };
        let reference_ok = (0..N).fold(true, |ok, i| {
            ok & (r.position[i].abs() <= limit)
                & (r.velocity[i].abs() <= limit)
                & (r.acceleration[i].abs() <= limit)
        });
        let mut command = match estimate {
            None => ControlOutput {
                u: self.last,
                status: Status::HeldMeasurementRejected,
            },
            Some(_) if !reference_ok => ControlOutput {
                u: self.last,
                status: Status::HeldReferenceRejected,
            },
            Some(e) => {
                let plausible = (0..N).fold(true, |ok, i| {
                    ok & (e.rate[i].abs() <= self.estimate_limit[i])
                        & (e.disturbance[i].abs() <= self.estimate_limit[i])
                });
                if plausible {
                    self.law(y, &e, r)
                } else {
                    self.restart(y, r)
                }
            }
        };
        if !propagated && matches!(command.status, Status::Ok | Status::Saturated) {
            command.status = Status::ObserverRejectedInput;
        }
        self.started |= estimate.is_some();
        self.pending = self.started;
        self.applied = command.u;
        self.last = command.u;
        command
    }
}

impl<T: RealField + Copy, const N: usize> Default for CheckedLoop<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// `|v_i| ≤ limit` for every channel, one fold (NaN fails).
#[inline(always)]
fn gate<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

/// [`CheckedLoop`] on the tables and reference of [`CascadedLoop`], past its first tick
/// like it: the checked hand-written row next to the crate's loop.
#[derive(Debug, Clone)]
pub struct CheckedHandWrittenLoop<T: RealField + Copy, const N: usize> {
    control: CheckedLoop<T, N>,
    y: [SVector<T, N>; SAMPLES],
    reference: Reference<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> CheckedHandWrittenLoop<T, N> {
    /// On the tables of `seed`.
    pub fn new(seed: u64) -> Self {
        let y = measurements(seed);
        let reference = Reference::hold(SVector::repeat(convert(0.5)));
        let mut control = CheckedLoop::new();
        let _ = control.tick(&y[0], &reference);
        CheckedHandWrittenLoop {
            control,
            y,
            reference,
            k: 1,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for CheckedHandWrittenLoop<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        self.control.tick(&self.y[k], &self.reference).u
    }
}
