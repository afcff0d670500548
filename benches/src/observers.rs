//! Observer updates: one first-order stage, the cascaded EHGO, the standard EHGO, the
//! low-pass-filtered cascaded EHGO, the limited-gain-power EHGO, and the `ladrc-no-std`
//! controller (its ESO plus its PD law) per channel, on the same tables.

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, Discretization, Estimate, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, HighGainStage, InputGain, LowPowerEhgo, LowPowerEhgoParams,
    Observer, Stage, StandardEhgo, StandardEhgoParams,
};
use ladrc_no_std::{LadrcSecondOrder, LadrcSecondOrderConfig, OutputLimit};
use nalgebra::{RealField, SVector};

use crate::{SAMPLE_PERIOD, SAMPLES, Workload, advance, table};

/// Nominal mass of every position channel here \[kg\] (the paper's drone).
pub const MASS: f64 = 2.7;
/// Stage gains and high-gain parameter of the cascaded EHGO: `l1`, `l2`, `ε` \[s\].
pub const CASCADED: (f64, f64, f64) = (4.0, 1.0, 0.05);
/// `ε` of the standard EHGO \[s\].
pub const STANDARD_EPSILON: f64 = 0.05;
/// Measurement-filter time constant of the filtered cascaded EHGO, `τ_f = ε/l1` \[s\].
pub const FILTER_TIME_CONSTANT: f64 = CASCADED.2 / CASCADED.0;
/// `ε` of the limited-gain-power EHGO \[s\].
pub const LOW_POWER_EPSILON: f64 = 0.05;
/// Input bound `B` of the saturated laws and the output clamp of LADRC \[N\].
pub const INPUT_BOUND: f64 = 20.0;

/// Measurement table: positions around 0.5 m.
pub fn measurements<T: RealField + Copy, const N: usize>(seed: u64) -> [SVector<T, N>; SAMPLES] {
    table(seed, 0.5, 0.002, 0.0005)
}

/// Applied-input table: forces around the hover share.
pub fn inputs<T: RealField + Copy, const N: usize>(seed: u64) -> [SVector<T, N>; SAMPLES] {
    table(seed ^ 0x5555, 1.0, 0.5, 0.1)
}

/// The cascaded EHGO's parameters used everywhere here.
pub fn cascaded_params<const N: usize>() -> CascadedEhgoParams<N> {
    let (l1, l2, eps) = CASCADED;
    CascadedEhgoParams::<N>::uniform(l1, l2, eps, SAMPLE_PERIOD)
        .with_input_gain(InputGain::NominalMass([MASS; N]))
}

/// One [`HighGainStage`]: `observe(y)` then `propagate(ν)`.
#[derive(Debug, Clone)]
pub struct StageUpdate<T: RealField + Copy, const N: usize> {
    stage: HighGainStage<T, N>,
    y: [SVector<T, N>; SAMPLES],
    u: [SVector<T, N>; SAMPLES],
    last: SVector<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> StageUpdate<T, N> {
    /// A stage `l = 4`, `ε = 0.05 s`, matched pole, at 1 kHz, on the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let stage = HighGainStage::new(
            [CASCADED.0; N],
            [CASCADED.2; N],
            SAMPLE_PERIOD,
            Discretization::MatchedPole,
        )
        .unwrap_or_else(|_| unreachable!("fixed parameters"));
        StageUpdate {
            stage,
            y: measurements(seed),
            u: inputs(seed),
            last: SVector::zeros(),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for StageUpdate<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        if let Ok(rate) = self.stage.observe(&self.y[k]) {
            self.last = rate;
        }
        let _ = self.stage.propagate(&self.u[k]);
        self.last
    }
}

/// One update of an extended high-gain observer over `N` channels: `observe(y)` then
/// `propagate(u)` on the tables of a seed, the observer at rest on the first sample.
#[derive(Debug, Clone)]
pub struct ObserverUpdate<O, T: RealField + Copy, const N: usize> {
    observer: O,
    y: [SVector<T, N>; SAMPLES],
    u: [SVector<T, N>; SAMPLES],
    last: Estimate<T, N>,
    k: usize,
}

/// The paper's cascaded EHGO, `ν = u/m0` (observer-math §4.5: 10 flops per channel, 11 with
/// the input gain).
pub type CascadedUpdate<T, const N: usize> = ObserverUpdate<CascadedEhgo<T, N>, T, N>;

/// Khalil's standard EHGO (binomial gains, discrete matched-pole design), `ν = u/m0`.
pub type StandardUpdate<T, const N: usize> = ObserverUpdate<StandardEhgo<T, N>, T, N>;

/// The cascaded EHGO of [`cascaded_params`] behind a low-pass filter (`τ_f = ε/l1`) of the
/// measurement and of `ν`.
pub type FilteredUpdate<T, const N: usize> = ObserverUpdate<FilteredCascadedEhgo<T, N>, T, N>;

/// Astolfi and Marconi's limited-gain-power EHGO (binomial `(s + 1)⁴` gains, matched poles),
/// `ν = u/m0`.
pub type LowPowerUpdate<T, const N: usize> = ObserverUpdate<LowPowerEhgo<T, N>, T, N>;

impl<O, T, const N: usize> ObserverUpdate<O, T, N>
where
    O: Observer<Measurement = SVector<T, N>, Input = SVector<T, N>, Estimate = Estimate<T, N>>,
    T: RealField + Copy,
{
    fn on_tables(mut observer: O, seed: u64) -> Self {
        let y = measurements(seed);
        let _ = observer.reset_at_rest(&y[0]);
        ObserverUpdate {
            observer,
            y,
            u: inputs(seed),
            last: Estimate::zero(),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> CascadedUpdate<T, N> {
    /// The observer of [`cascaded_params`] on the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let observer = CascadedEhgo::new(&cascaded_params())
            .unwrap_or_else(|_| unreachable!("fixed parameters"));
        Self::on_tables(observer, seed)
    }
}

impl<T: RealField + Copy, const N: usize> StandardUpdate<T, N> {
    /// `StandardEhgoParams::binomial(0.05, 1 ms)` with `ν = u/m0`, on the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let params = StandardEhgoParams::<N>::binomial(STANDARD_EPSILON, SAMPLE_PERIOD)
            .with_input_gain(InputGain::NominalMass([MASS; N]));
        let observer =
            StandardEhgo::new(&params).unwrap_or_else(|_| unreachable!("fixed parameters"));
        Self::on_tables(observer, seed)
    }
}

impl<T: RealField + Copy, const N: usize> FilteredUpdate<T, N> {
    /// The observer of [`cascaded_params`] behind a filter of [`FILTER_TIME_CONSTANT`], on
    /// the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let params = FilteredCascadedEhgoParams::new(cascaded_params(), FILTER_TIME_CONSTANT);
        let observer =
            FilteredCascadedEhgo::new(&params).unwrap_or_else(|_| unreachable!("fixed parameters"));
        Self::on_tables(observer, seed)
    }
}

impl<T: RealField + Copy, const N: usize> LowPowerUpdate<T, N> {
    /// `LowPowerEhgoParams::binomial(0.05, 1 ms)` with `ν = u/m0`, on the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let params = LowPowerEhgoParams::<N>::binomial(LOW_POWER_EPSILON, SAMPLE_PERIOD)
            .with_input_gain(InputGain::NominalMass([MASS; N]));
        let observer =
            LowPowerEhgo::new(&params).unwrap_or_else(|_| unreachable!("fixed parameters"));
        Self::on_tables(observer, seed)
    }
}

impl<O, T, const N: usize> Workload for ObserverUpdate<O, T, N>
where
    O: Observer<Measurement = SVector<T, N>, Input = SVector<T, N>, Estimate = Estimate<T, N>>,
    T: RealField + Copy,
{
    type Output = Estimate<T, N>;
    #[inline(never)]
    fn step(&mut self) -> Estimate<T, N> {
        let k = advance(&mut self.k);
        if let Ok(estimate) = self.observer.observe(&self.y[k]) {
            self.last = estimate;
        }
        let _ = self.observer.propagate(&self.u[k]);
        self.last
    }
}

/// `ladrc-no-std` 0.2's second-order LADRC, one controller per channel, `f32` (the crate's
/// only scalar): `update(0.5, y)` (the reference of the other loops here) runs its ESO (a discrete current observer of the same
/// triple-integrator chain), its PD law and its output clamp. Observer bandwidth `ω_o = l1/ε`
/// and `b0 = 1/m0`, as for the EHGO; the plain (unchecked) `update`, the crate's fastest.
#[derive(Debug, Clone)]
pub struct LadrcUpdate<const N: usize> {
    controllers: [LadrcSecondOrder; N],
    y: [SVector<f32, N>; SAMPLES],
    k: usize,
}

impl<const N: usize> LadrcUpdate<N> {
    /// `N` controllers on the measurement table of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let y = measurements::<f32, N>(seed);
        let bound = INPUT_BOUND as f32;
        let config = LadrcSecondOrderConfig::from_bandwidth(
            SAMPLE_PERIOD as f32,
            (1.0 / MASS) as f32,
            10.0,
            (CASCADED.0 / CASCADED.2) as f32,
        )
        .with_output_limit(OutputLimit::new(-bound, bound));
        let one = LadrcSecondOrder::new(config).unwrap_or_else(|_| unreachable!("fixed config"));
        let mut controllers = [one; N];
        for (i, c) in controllers.iter_mut().enumerate() {
            c.reset(y[0][i]);
        }
        LadrcUpdate {
            controllers,
            y,
            k: 0,
        }
    }
}

impl<const N: usize> Workload for LadrcUpdate<N> {
    type Output = SVector<f32, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<f32, N> {
        let k = advance(&mut self.k);
        let y = &self.y[k];
        let mut out = SVector::<f32, N>::zeros();
        for ((o, c), &yi) in out
            .iter_mut()
            .zip(self.controllers.iter_mut())
            .zip(y.iter())
        {
            *o = c.update(0.5, yi).control;
        }
        out
    }
}

/// A minimal hand-written cascaded EHGO, written here from `observer-math` §4.4's sketch (the
/// ξ-form, matched poles, `ν = u/m0`), with no check of any kind: the floor the crate's
/// [`CascadedUpdate`] is compared with in every run (the same parameters and tables).
///
/// ```text
/// observe:    x̂2 = g1 (y − ξ1);  x̂3 = g2 (x̂2 − ξ2)
/// propagate:  ξ1 += h·x̂2;  ξ2 += h·x̂3 + (h·b0)·u
/// ```
#[derive(Debug, Clone)]
pub struct HandWrittenCascaded<T: RealField + Copy, const N: usize> {
    g1: T,
    g2: T,
    h: T,
    h_b0: T,
    xi1: SVector<T, N>,
    xi2: SVector<T, N>,
    estimate: Estimate<T, N>,
    y: [SVector<T, N>; SAMPLES],
    u: [SVector<T, N>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy, const N: usize> HandWrittenCascaded<T, N> {
    /// The observer of [`cascaded_params`], at rest on the first sample of the tables of `seed`.
    pub fn new(seed: u64) -> Self {
        let (l1, l2, eps) = CASCADED;
        let h = SAMPLE_PERIOD;
        // Matched pole: β = 1 − exp(−h·l/ε), g = β/h (observer-math §4.1).
        let gain = |l: f64| -nalgebra::ComplexField::exp_m1(-h * l / eps) / h;
        let y = measurements(seed);
        HandWrittenCascaded {
            g1: nalgebra::convert(gain(l1)),
            g2: nalgebra::convert(gain(l2)),
            h: nalgebra::convert(h),
            h_b0: nalgebra::convert(h / MASS),
            xi1: y[0],
            xi2: SVector::zeros(),
            estimate: Estimate::zero(),
            y,
            u: inputs(seed),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for HandWrittenCascaded<T, N> {
    type Output = Estimate<T, N>;
    #[inline(never)]
    fn step(&mut self) -> Estimate<T, N> {
        let k = advance(&mut self.k);
        let (y, u) = (&self.y[k], &self.u[k]);
        for i in 0..N {
            let rate = self.g1 * (y[i] - self.xi1[i]);
            let disturbance = self.g2 * (rate - self.xi2[i]);
            self.xi1[i] += self.h * rate;
            self.xi2[i] += self.h * disturbance + self.h_b0 * u[i];
            self.estimate.rate[i] = rate;
            self.estimate.disturbance[i] = disturbance;
        }
        self.estimate
    }
}

/// The cascaded EHGO of [`cascaded_params`] fed a constant measurement (`y ≡ 0.5`, `u ≡ 0`:
/// a hovering drone whose quantised position sensor reads the same value every tick), after
/// 20 000 such ticks, which is where its residuals have decayed to: the case where a
/// residual that is allowed to decay into the subnormal range would stall every update.
#[derive(Debug, Clone)]
pub struct CascadedHover<T: RealField + Copy, const N: usize> {
    observer: CascadedEhgo<T, N>,
    y: SVector<T, N>,
    u: SVector<T, N>,
    last: Estimate<T, N>,
}

impl<T: RealField + Copy, const N: usize> CascadedHover<T, N> {
    /// Ticks enough for the residuals of a decaying observer to reach the bottom of `f64`'s
    /// range (the slowest stage decays by `1 − β2 ≈ e^−0.02` per tick).
    pub const SETTLING_TICKS: usize = 60_000;

    /// The observer of [`cascaded_params`], settled on a constant measurement (`seed` is
    /// unused: the inputs are constant).
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(_seed: u64) -> Self {
        let mut observer = CascadedEhgo::new(&cascaded_params())
            .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let y = SVector::repeat(nalgebra::convert(0.5));
        let u = SVector::zeros();
        // Start off rest, so that there is something to decay.
        let _ = observer.reset_at_rest(&SVector::repeat(nalgebra::convert(0.4)));
        let mut hover = CascadedHover {
            observer,
            y,
            u,
            last: Estimate::zero(),
        };
        for _ in 0..Self::SETTLING_TICKS {
            hover.step();
        }
        hover
    }

    /// The observer as it is after settling.
    pub fn observer(&self) -> &CascadedEhgo<T, N> {
        &self.observer
    }
}

impl<T: RealField + Copy, const N: usize> Workload for CascadedHover<T, N> {
    type Output = Estimate<T, N>;
    #[inline(never)]
    fn step(&mut self) -> Estimate<T, N> {
        if let Ok(estimate) = self.observer.observe(&self.y) {
            self.last = estimate;
        }
        let _ = self.observer.propagate(&self.u);
        self.last
    }
}

/// A minimal hand-written standard EHGO, written here from `observer-math` §2 and §4.5 (the
/// discrete matched-pole design with binomial `(s + 1)³` gains, `ν = u/m0`), with no check of
/// any kind: the floor [`StandardUpdate`] is compared with in every run (the same parameters
/// and tables). A one-step predictor, like the crate's: the estimate of sample `k` is formed
/// from the samples before it.
///
/// ```text
/// e = y − x̂1
/// x̂1 ← x̂1 + h·x̂2 + (h²/2)(x̂3 + ν) + L1·e,   x̂2 ← x̂2 + h(x̂3 + ν) + L2·e,   x̂3 ← x̂3 + L3·e
/// L = [3(1 − ρ), (1 − ρ)²(5 + ρ)/(2h), (1 − ρ)³/h²],  ρ = e^(−h/ε)
/// ```
#[derive(Debug, Clone)]
pub struct HandWrittenStandard<T: RealField + Copy, const N: usize> {
    l: [T; 3],
    h: T,
    half_h2: T,
    inv_m0: T,
    x: [SVector<T, N>; 3],
    y: [SVector<T, N>; SAMPLES],
    u: [SVector<T, N>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy, const N: usize> HandWrittenStandard<T, N> {
    /// The observer of [`StandardUpdate`], at rest on the first sample of the tables of `seed`.
    pub fn new(seed: u64) -> Self {
        let h = SAMPLE_PERIOD;
        let rho = nalgebra::ComplexField::exp(-h / STANDARD_EPSILON);
        let a = 1.0 - rho;
        let y = measurements(seed);
        HandWrittenStandard {
            l: [
                nalgebra::convert(3.0 * a),
                nalgebra::convert(a * a * (5.0 + rho) / (2.0 * h)),
                nalgebra::convert(a * a * a / (h * h)),
            ],
            h: nalgebra::convert(h),
            half_h2: nalgebra::convert(0.5 * h * h),
            inv_m0: nalgebra::convert(1.0 / MASS),
            x: [y[0], SVector::zeros(), SVector::zeros()],
            y,
            u: inputs(seed),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for HandWrittenStandard<T, N> {
    type Output = Estimate<T, N>;
    #[inline(never)]
    fn step(&mut self) -> Estimate<T, N> {
        let k = advance(&mut self.k);
        let (y, u) = (&self.y[k], &self.u[k]);
        let estimate = Estimate {
            rate: self.x[1],
            disturbance: self.x[2],
        };
        let [x1, x2, x3] = &mut self.x;
        for i in 0..N {
            let e = y[i] - x1[i];
            let acceleration = x3[i] + self.inv_m0 * u[i];
            x1[i] += self.h * x2[i] + self.half_h2 * acceleration + self.l[0] * e;
            x2[i] += self.h * acceleration + self.l[1] * e;
            x3[i] += self.l[2] * e;
        }
        estimate
    }
}

/// What [`CheckedCascaded`] refused (the state is unchanged in both cases).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// A measurement beyond the range, or NaN / ±∞.
    Measurement,
    /// An applied input beyond the range, or NaN / ±∞.
    Input,
}

/// A hand-written cascaded EHGO with the promises of [`ehgo::CascadedEhgo`]'s update, and
/// nothing else: the reference the crate's update is measured against (the
/// downstream-profile table in `benches/README.md`).
///
/// The crate's stored form (`HighGainStage`: the previous signal, the residual
/// `r = w_prev − ξ` and the rate of each stage, so the same arithmetic in the same order: it
/// agrees with the crate bit for bit, `tests/workloads.rs`), written out per channel over
/// nalgebra `SVector`s, with
/// - a **range gate** on the measurement and on the applied input, the crate's own limits
///   ([`ehgo::InputRange`], taken from the crate at construction): `|v_i| ≤ limit` folded
///   with `&` into one branch, which NaN fails;
/// - **a refusal keeps the state**: the gates are tested before anything is written;
/// - the **residual flush** `(r + C) − C`, `C = 2^32·MIN_POSITIVE/EPSILON` (ehgo
///   `range::flush_constant`), so that no residual decays into the subnormal range;
/// - **start at rest on the first measurement**: until the first propagation (or a reset)
///   the measurement gate is −1, so the first `observe` takes a cold path that starts the
///   observer at rest there (the crate's `observe_limit`); one comparison serves both.
///
/// Not in it (what the crate does beyond these promises, itemised in the README): the
/// finiteness checks of the chain's output in `observe` and of the new residuals in
/// `propagate` (a backstop for a state that has become unusable, which the range already
/// excludes for in-range inputs), the restart on such a state, the error's kind (NaN or out
/// of range), and the input map's run-time match (`ν = u/m0` only here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedCascaded<T: RealField + Copy, const N: usize> {
    g1: SVector<T, N>,
    g2: SVector<T, N>,
    h: T,
    inv_m0: SVector<T, N>,
    known_acceleration: SVector<T, N>,
    flush: T,
    measurement_limit: T,
    input_limit: T,
    /// `measurement_limit` once started, −1 before (the first measurement's cold path).
    observe_limit: T,
    // Stage 1 (velocity): previous signal, residual, rate; stage 2 (disturbance): residual,
    // rate (its previous signal is stage 1's rate).
    w1: SVector<T, N>,
    r1: SVector<T, N>,
    rate: SVector<T, N>,
    r2: SVector<T, N>,
    disturbance: SVector<T, N>,
}

/// `|v_i| ≤ limit` for every channel, one branch (NaN fails).
#[inline(always)]
fn gate<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

impl<T: RealField + Copy, const N: usize> CheckedCascaded<T, N> {
    /// The observer of [`cascaded_params`] (gains, period and stated range taken from the
    /// crate's, so that both compute the same numbers), not started.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new() -> Self {
        let reference = CascadedEhgo::<T, N>::new(&cascaded_params())
            .unwrap_or_else(|_| unreachable!("fixed parameters"));
        let (head, tail) = (reference.stages().head(), reference.stages().tail());
        let range = reference.input_range();
        // ehgo `range::flush_constant`: (4/T::MAX)/EPSILON/2^-32, in f64, converted.
        let largest = nalgebra::try_convert::<T, f64>(T::max_value().unwrap_or_else(T::one))
            .filter(|m| m.is_finite())
            .unwrap_or(f64::MAX);
        let epsilon = nalgebra::try_convert::<T, f64>(T::default_epsilon()).unwrap_or(f64::EPSILON);
        let flush = nalgebra::convert(4.0 / largest / epsilon / 2.328_306_436_538_696_3e-10);
        CheckedCascaded {
            g1: head.gain(),
            g2: tail.gain(),
            h: head.sample_period(),
            inv_m0: SVector::repeat(nalgebra::convert(1.0 / MASS)),
            known_acceleration: SVector::zeros(),
            flush,
            measurement_limit: range.measurement,
            input_limit: range.input,
            observe_limit: -T::one(),
            w1: SVector::zeros(),
            r1: SVector::zeros(),
            rate: SVector::zeros(),
            r2: SVector::zeros(),
            disturbance: SVector::zeros(),
        }
    }

    /// At rest on `y` (both stages: zero residuals and rates), unchecked.
    #[inline(always)]
    fn set_at_rest(&mut self, y: &SVector<T, N>) {
        self.w1 = *y;
        self.r1 = SVector::zeros();
        self.rate = SVector::zeros();
        self.r2 = SVector::zeros();
        self.disturbance = SVector::zeros();
    }

    /// The cold path of `observe`: refuse an out-of-range measurement, or start at rest on
    /// the first one.
    #[cold]
    #[inline(always)]
    fn first_measurement(&mut self, y: &SVector<T, N>) -> Result<(), Refused> {
        if !gate(y, self.measurement_limit) {
            return Err(Refused::Measurement);
        }
        self.set_at_rest(y);
        Ok(())
    }

    /// Restarts at rest on `y`.
    ///
    /// # Errors
    /// [`Refused::Measurement`] beyond the range or non-finite; nothing changes.
    pub fn reset_at_rest(&mut self, y: &SVector<T, N>) -> Result<(), Refused> {
        if !gate(y, self.measurement_limit) {
            return Err(Refused::Measurement);
        }
        self.set_at_rest(y);
        self.observe_limit = self.measurement_limit;
        Ok(())
    }

    /// Observes `y` at the current sample (again: replaces the sample) and returns the
    /// estimate.
    ///
    /// # Errors
    /// [`Refused::Measurement`] beyond the range or non-finite; nothing changes.
    #[inline(always)]
    pub fn observe(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Refused> {
        if !gate(y, self.observe_limit) {
            self.first_measurement(y)?;
        }
        let innovation1 = (y - self.w1) + self.r1;
        let rate = self.g1.component_mul(&innovation1);
        // Stage 2's previous signal is stage 1's previous rate (`self.rate`): not stored twice.
        let innovation2 = (rate - self.rate) + self.r2;
        let disturbance = self.g2.component_mul(&innovation2);
        self.w1 = *y;
        self.r1 = innovation1;
        self.rate = rate;
        self.r2 = innovation2;
        self.disturbance = disturbance;
        Ok(Estimate { rate, disturbance })
    }

    /// Advances one period with the applied input `u` (`ν = u/m0 + κ`).
    ///
    /// # Errors
    /// [`Refused::Input`] beyond the range or non-finite; nothing changes.
    #[inline(always)]
    pub fn propagate(&mut self, u: &SVector<T, N>) -> Result<(), Refused> {
        if !gate(u, self.input_limit) {
            return Err(Refused::Input);
        }
        let c = self.flush;
        let nu = self.inv_m0.component_mul(u) + self.known_acceleration;
        // ξ2 += h(x̂3 + ν), ξ1 += h·x̂2, as residuals; flushed.
        self.r2 = (self.r2 - (self.disturbance + nu) * self.h).map(|r| (r + c) - c);
        self.r1 = (self.r1 - self.rate * self.h).map(|r| (r + c) - c);
        self.observe_limit = self.measurement_limit;
        Ok(())
    }

    /// The last committed estimate.
    #[inline(always)]
    pub fn estimate(&self) -> Estimate<T, N> {
        Estimate {
            rate: self.rate,
            disturbance: self.disturbance,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Default for CheckedCascaded<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// [`CheckedCascaded`] on the tables of [`CascadedUpdate`], started like it (at rest on the
/// first sample), with the same harness (`observe`, keep the estimate if accepted,
/// `propagate`): the **checked** hand-written row next to the unchecked
/// [`HandWrittenCascaded`].
#[derive(Debug, Clone)]
pub struct CheckedHandWrittenCascaded<T: RealField + Copy, const N: usize> {
    observer: CheckedCascaded<T, N>,
    y: [SVector<T, N>; SAMPLES],
    u: [SVector<T, N>; SAMPLES],
    last: Estimate<T, N>,
    k: usize,
}

impl<T: RealField + Copy, const N: usize> CheckedHandWrittenCascaded<T, N> {
    /// The observer of [`cascaded_params`], at rest on the first sample of the tables of `seed`.
    ///
    /// # Panics
    /// Never with these constants.
    pub fn new(seed: u64) -> Self {
        let y = measurements(seed);
        let mut observer = CheckedCascaded::new();
        let _ = observer.reset_at_rest(&y[0]);
        CheckedHandWrittenCascaded {
            observer,
            y,
            u: inputs(seed),
            last: Estimate::zero(),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for CheckedHandWrittenCascaded<T, N> {
    type Output = Estimate<T, N>;
    #[inline(never)]
    fn step(&mut self) -> Estimate<T, N> {
        let k = advance(&mut self.k);
        if let Ok(estimate) = self.observer.observe(&self.y[k]) {
            self.last = estimate;
        }
        let _ = self.observer.propagate(&self.u[k]);
        self.last
    }
}
