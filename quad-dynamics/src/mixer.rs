//! X-layout mixer: collective thrust and body torques ↔ rotor thrusts / speeds, with prioritised
//! saturation.
//!
//! Rotor numbering and spin (PX4 "quad X" order, 0-based), seen from above, body x forward, y left:
//!
//! | index | position (x, y) | spin (seen from above) | yaw torque on the body |
//! |---|---|---|---|
//! | 0 | front right (+a, −a) | counter-clockwise | −k_Q ω² (clockwise) |
//! | 1 | rear left (−a, +a) | counter-clockwise | −k_Q ω² |
//! | 2 | front left (+a, +a) | clockwise | +k_Q ω² (counter-clockwise) |
//! | 3 | rear right (−a, −a) | clockwise | +k_Q ω² |
//!
//! with a = arm/√2. The reaction torque opposes the rotor's spin. With thrusts T_i = k_T ω_i²:
//!
//! ```text
//! F  =        T0 + T1 + T2 + T3          (along +z body)
//! τx =  a (−T0 + T1 + T2 − T3)           (roll about +x = forward: positive raises the left side)
//! τy =  a (−T0 + T1 − T2 + T3)           (pitch about +y = left: positive is nose DOWN)
//! τz =  c (−T0 − T1 + T2 + T3),  c = k_Q / k_T
//! ```

use nalgebra::{Matrix4, RealField, SVector, Vector3, Vector4, convert};

use crate::Error;
use crate::checks::clamp;
use crate::params::QuadParams;

/// Collective thrust along +z body \[N\] and body torque \[N·m\].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ThrustTorque<T: RealField + Copy> {
    /// Collective thrust along +z body \[N\].
    pub thrust: T,
    /// Body torque (x roll, y pitch, z yaw) \[N·m\].
    pub torque: Vector3<T>,
}

impl<T: RealField + Copy> ThrustTorque<T> {
    /// A thrust and torque.
    #[must_use]
    pub fn new(thrust: T, torque: Vector3<T>) -> Self {
        Self { thrust, torque }
    }

    fn as_vector(&self) -> Vector4<T> {
        Vector4::new(self.thrust, self.torque.x, self.torque.y, self.torque.z)
    }

    fn from_vector(v: &Vector4<T>) -> Self {
        Self {
            thrust: v.x,
            torque: Vector3::new(v.y, v.z, v.w),
        }
    }
}

/// Which demand gives way first when the rotors saturate. Yaw always gives way before both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Priority {
    /// Keep the roll/pitch torque; move the collective thrust (within its limits) to make room,
    /// scaling roll/pitch only when even that does not suffice (PX4-like; default).
    #[default]
    RollPitchOverThrust,
    /// Keep the (feasible) collective thrust; scale the roll/pitch torque down to fit.
    ThrustOverRollPitch,
}

/// What an [`Allocation`] had to give up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Clipping {
    /// The collective thrust differs from the demand.
    pub thrust: bool,
    /// The roll/pitch torque was scaled down.
    pub roll_pitch: bool,
    /// The yaw torque was scaled down.
    pub yaw: bool,
    /// Some demanded component was non-finite (treated as zero).
    pub nonfinite: bool,
    /// Some demanded component was finite but beyond [`Mixer::demand_limit`] (refused like
    /// NaN: treated as zero).
    pub out_of_range: bool,
}

impl Clipping {
    /// `true` when anything was clipped.
    #[must_use]
    pub fn any(&self) -> bool {
        self.thrust || self.roll_pitch || self.yaw || self.nonfinite || self.out_of_range
    }
}

/// The result of [`Mixer::allocate`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Allocation<T: RealField + Copy> {
    /// Rotor speed commands within the limits \[rad/s\].
    pub rotor_speed: SVector<T, 4>,
    /// The corresponding rotor thrusts \[N\].
    pub rotor_thrust: SVector<T, 4>,
    /// The thrust and torque these rotors produce (in steady state).
    pub achieved: ThrustTorque<T>,
    /// What was given up.
    pub clipped: Clipping,
}

/// Allocation between (collective thrust, body torque) and the four rotors of the X layout
/// (numbering and signs in the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer<T: RealField + Copy> {
    /// Rows F, τx, τy, τz; columns rotors; acting on thrusts.
    effectiveness: Matrix4<T>,
    inverse: Matrix4<T>,
    rotor_x: Vector4<T>,
    rotor_y: Vector4<T>,
    yaw_sign: Vector4<T>,
    k_t: T,
    inv_k_t: T,
    k_q: T,
    thrust_min: T,
    thrust_max: T,
    /// The stated range of every demand component (see [`Mixer::demand_limit`]).
    demand_limit: T,
    priority: Priority,
}

/// A demand component is accepted up to this multiple of the airframe's authority.
pub const DEMAND_LIMIT_FACTOR: f64 = 1e3;

/// Rotor x coordinates in units of a = arm/√2.
const X_SIGN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];
/// Rotor y coordinates in units of a.
const Y_SIGN: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
/// Sign of the yaw reaction torque on the body (−1: counter-clockwise rotor).
const YAW_SIGN: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];

impl<T: RealField + Copy> Mixer<T> {
    /// Builds the mixer from the airframe parameters, with [`Priority::RollPitchOverThrust`].
    ///
    /// # Errors
    /// Whatever [`QuadParams::validate`] reports, and [`Error::OutOfRange`] naming the field at
    /// fault when a coefficient, the effectiveness matrix's inverse or the demand range is not
    /// representable in `T` (the field which, alone restored to the paper drone's value, makes
    /// the mixer buildable).
    pub fn new(params: &QuadParams) -> Result<Self, Error> {
        params.validate()?;
        match Self::build(params) {
            Err(Error::OutOfRange(name)) => {
                Err(Error::OutOfRange(params.blame(name, |p| {
                    p.validate().is_ok() && Self::build(p).is_ok()
                })))
            }
            other => other,
        }
    }

    /// The mixer of validated parameters; a refusal names the check that failed (see
    /// [`new`](Self::new)).
    pub(crate) fn build(params: &QuadParams) -> Result<Self, Error> {
        let a = params.arm_length * core::f64::consts::FRAC_1_SQRT_2;
        let c = params.torque_coefficient / params.thrust_coefficient;
        let mut e = Matrix4::<f64>::zeros();
        for i in 0..4 {
            e[(0, i)] = 1.0;
            e[(1, i)] = a * Y_SIGN[i];
            e[(2, i)] = -a * X_SIGN[i];
            e[(3, i)] = c * YAW_SIGN[i];
        }
        // Not invertible in f64 only for a lever or yaw coefficient far below any airframe's
        // (an arm of 1e-272 m): refused as the arm's, or the field `new` finds at fault.
        let inv = e.try_inverse().ok_or(Error::OutOfRange("arm_length"))?;
        let cv = |s: [f64; 4], k: f64| Vector4::from_fn(|i, _| convert::<f64, T>(k * s[i]));
        let thrust_max =
            params.thrust_coefficient * params.rotor_speed_max * params.rotor_speed_max;
        // The authority: the largest |F|, |τx|, |τy|, |τz| four rotors at T_max can produce.
        let authority = 4.0 * thrust_max * a.max(c).max(1.0);
        let demand_limit = DEMAND_LIMIT_FACTOR * authority;
        // Every coefficient must be representable in T, and inverse·demand must stay finite
        // with margin (arm_length 1e300 would give NaN thrusts): checked in f64 and in T.
        let (t_max, _) = crate::checks::float_limits::<T>();
        // Each coefficient itself first, so that a derived quantity's refusal is not blamed on
        // another field (a thrust coefficient of 1e-46 is zero in f32, its ratio k_Q/k_T
        // infinite).
        crate::checks::in_type::<T>(params.thrust_coefficient, "thrust_coefficient")?;
        crate::checks::in_type::<T>(params.torque_coefficient, "torque_coefficient")?;
        crate::checks::in_type::<T>(params.rotor_speed_max, "rotor_speed_max")?;
        crate::checks::in_type::<T>(params.arm_length, "arm_length")?;
        let inv_max = inv.amax();
        let e_max = e.amax();
        let fits = |x: f64| x.is_finite() && x <= t_max / 64.0;
        if !(fits(4.0 * inv_max * demand_limit) && fits(4.0 * e_max * thrust_max * 4.0)) {
            return Err(Error::OutOfRange("arm_length"));
        }
        if !(fits(demand_limit) && thrust_max > 0.0) {
            return Err(Error::OutOfRange("rotor_speed_max"));
        }
        // Rotor geometry and yaw coefficient must not vanish in T either.
        crate::checks::in_type::<T>(a, "arm_length")?;
        crate::checks::in_type::<T>(c, "torque_coefficient")?;
        crate::checks::in_type::<T>(params.thrust_coefficient, "thrust_coefficient")?;
        let inv_k_t = 1.0 / params.thrust_coefficient;
        if !fits(inv_k_t) || !fits(inv_k_t * thrust_max) {
            return Err(Error::OutOfRange("thrust_coefficient"));
        }
        let mixer = Self {
            effectiveness: e.map(convert::<f64, T>),
            inverse: inv.map(convert::<f64, T>),
            rotor_x: cv(X_SIGN, a),
            rotor_y: cv(Y_SIGN, a),
            yaw_sign: cv(YAW_SIGN, 1.0),
            k_t: convert(params.thrust_coefficient),
            inv_k_t: convert(1.0 / params.thrust_coefficient),
            k_q: convert(params.torque_coefficient),
            thrust_min: convert(
                params.thrust_coefficient * params.rotor_speed_min * params.rotor_speed_min,
            ),
            thrust_max: convert(thrust_max),
            demand_limit: convert(demand_limit),
            priority: Priority::RollPitchOverThrust,
        };
        let all_finite = mixer
            .effectiveness
            .iter()
            .chain(mixer.inverse.iter())
            .all(|x| x.is_finite())
            && mixer.k_t > T::zero()
            && mixer.inv_k_t.is_finite()
            && mixer.k_q > T::zero()
            && mixer.thrust_max.is_finite()
            && mixer.demand_limit.is_finite();
        if !all_finite {
            return Err(Error::OutOfRange("thrust_coefficient"));
        }
        Ok(mixer)
    }

    /// The stated demand range: every component of a [`ThrustTorque`] given to
    /// [`allocate`](Self::allocate) must satisfy `|x| ≤ demand_limit = 1e3 · 4 T_max ·
    /// max(1, a, c)` (a thousand times the airframe's authority; ≈ 4.2e4 for the paper
    /// drone); beyond it the component is refused like NaN (treated as zero) and
    /// [`Clipping::out_of_range`] says so.
    #[must_use]
    pub fn demand_limit(&self) -> T {
        self.demand_limit
    }

    /// The same mixer with another saturation priority.
    #[must_use]
    pub fn with_priority(mut self, priority: Priority) -> Self {
        self.priority = priority;
        self
    }

    /// Rotor hub positions in body axes \[m\] (z = 0), by rotor index.
    #[must_use]
    pub fn rotor_positions(&self) -> [Vector3<T>; 4] {
        core::array::from_fn(|i| {
            Vector3::new(
                self.rotor_x.get(i).copied().unwrap_or_else(T::zero),
                self.rotor_y.get(i).copied().unwrap_or_else(T::zero),
                T::zero(),
            )
        })
    }

    /// Sign of each rotor's yaw reaction torque on the body (+1: clockwise rotor, pushes the body
    /// counter-clockwise seen from above).
    #[must_use]
    pub fn yaw_signs(&self) -> Vector4<T> {
        self.yaw_sign
    }

    /// Per-rotor thrust limits k_T ω_min², k_T ω_max² \[N\].
    #[must_use]
    pub fn thrust_limits(&self) -> (T, T) {
        (self.thrust_min, self.thrust_max)
    }

    /// The 4×4 effectiveness matrix B: [F, τx, τy, τz]ᵀ = B · [T0..T3]ᵀ.
    #[must_use]
    pub fn effectiveness(&self) -> &Matrix4<T> {
        &self.effectiveness
    }

    /// Thrust and torque from rotor thrusts \[N\].
    #[must_use]
    pub fn from_thrusts(&self, thrusts: &SVector<T, 4>) -> ThrustTorque<T> {
        ThrustTorque::from_vector(&(self.effectiveness * thrusts))
    }

    /// Thrust and torque from rotor speeds \[rad/s\] (thrust k_T ω|ω|).
    #[must_use]
    pub fn from_speeds(&self, speeds: &SVector<T, 4>) -> ThrustTorque<T> {
        self.from_thrusts(&speeds.map(|w| self.k_t * w * w.abs()))
    }

    /// Body torque from squared rotor speeds (used by the truth model).
    pub(crate) fn torque_from_squares(&self, sq: &SVector<T, 4>) -> Vector3<T> {
        let thrusts = sq * self.k_t;
        Vector3::new(
            self.rotor_y.dot(&thrusts),
            -self.rotor_x.dot(&thrusts),
            self.k_q * self.yaw_sign.dot(sq),
        )
    }

    /// Unconstrained inverse: the rotor thrusts \[N\] that produce `demand` exactly (may be
    /// negative or above the limits).
    #[must_use]
    pub fn thrusts_for(&self, demand: &ThrustTorque<T>) -> SVector<T, 4> {
        self.inverse * demand.as_vector()
    }

    /// Rotor speeds \[rad/s\] for rotor thrusts \[N\] (negative thrusts give 0).
    #[must_use]
    pub fn speeds_for_thrusts(&self, thrusts: &SVector<T, 4>) -> SVector<T, 4> {
        thrusts.map(|f| (f.max(T::zero()) * self.inv_k_t).sqrt())
    }

    /// Rotor speeds within the limits that realise `demand` as closely as the priorities allow:
    ///
    /// When the exact inverse is within the rotor limits it is used as is (nothing clipped: every
    /// feasible demand is realised exactly, up to rounding). Otherwise a priority cascade runs:
    ///
    /// 1. the collective thrust is clamped to \[4 T_min, 4 T_max\];
    /// 2. roll/pitch: if the differential thrust spans more than T_max − T_min it is scaled down;
    ///    then either the collective is moved to fit it ([`Priority::RollPitchOverThrust`]) or it
    ///    is scaled further to fit the collective ([`Priority::ThrustOverRollPitch`]);
    /// 3. yaw is scaled by the largest factor in \[0, 1\] that keeps every rotor within limits.
    ///
    /// Near the edge of the feasible set, where the yaw demand itself relieves a saturated rotor,
    /// the cascade's answer is not continuous with the exact one (yaw is given up first by
    /// design). Non-finite demand components, and finite ones beyond
    /// [`demand_limit`](Self::demand_limit), are treated as zero and flagged. The output is
    /// finite for every input (`tests/quad_dynamics/hostile_inputs.rs`).
    #[must_use]
    pub fn allocate(&self, demand: &ThrustTorque<T>) -> Allocation<T> {
        let mut clipped = Clipping::default();
        let mut d = demand.as_vector();
        for v in d.iter_mut() {
            // One range check per component; NaN fails it too.
            if !(v.abs() <= self.demand_limit) {
                if v.is_finite() {
                    clipped.out_of_range = true;
                } else {
                    clipped.nonfinite = true;
                }
                *v = T::zero();
            }
        }
        let (lo, hi) = (self.thrust_min, self.thrust_max);
        let four = convert::<f64, T>(4.0);
        // Rounding-level corrections are applied but not reported as clipping.
        let slack = hi * T::default_epsilon() * convert::<f64, T>(64.0);
        let f = clamp(d.x, lo * four, hi * four);
        if (f - d.x).abs() > slack * four {
            clipped.thrust = true;
        }
        // Inside the feasible set the exact inverse is the answer.
        let exact = self.inverse * d;
        if exact.iter().all(|&t| t >= lo - slack && t <= hi + slack) {
            let thrusts = exact.map(|x| clamp(x, lo, hi));
            return Allocation {
                rotor_speed: self.speeds_for_thrusts(&thrusts),
                rotor_thrust: thrusts,
                achieved: self.from_thrusts(&thrusts),
                clipped,
            };
        }
        let col = |j: usize| self.inverse.column(j).into_owned();
        // Per-rotor collective share (1/4 of F for the X layout).
        let mut c = f / four;
        let mut rp = col(1) * d.y + col(2) * d.z;
        let yaw = col(3) * d.w;
        let spread = rp.max() - rp.min();
        let room = hi - lo;
        if spread > room {
            rp *= room / spread;
            if spread > room + slack {
                clipped.roll_pitch = true;
            }
        }
        let (c_lo, c_hi) = (lo - rp.min(), hi - rp.max());
        match self.priority {
            Priority::RollPitchOverThrust => {
                let moved = clamp(c, c_lo, c_hi.max(c_lo));
                if (moved - c).abs() > slack {
                    clipped.thrust = true;
                }
                c = moved;
            }
            Priority::ThrustOverRollPitch => {
                let s = max_scale(&Vector4::repeat(c), &rp, lo, hi);
                if (rp * (T::one() - s)).amax() > slack {
                    clipped.roll_pitch = true;
                }
                rp *= s;
            }
        }
        let base = Vector4::repeat(c) + rp;
        let s = max_scale(&base, &yaw, lo, hi);
        if (yaw * (T::one() - s)).amax() > slack {
            clipped.yaw = true;
        }
        let thrusts = (base + yaw * s).map(|x| clamp(x, lo, hi));
        Allocation {
            rotor_speed: self.speeds_for_thrusts(&thrusts),
            rotor_thrust: thrusts,
            achieved: self.from_thrusts(&thrusts),
            clipped,
        }
    }
}

/// Largest s in \[0, 1\] with lo ≤ base_i + s·dir_i ≤ hi for all i (base assumed within limits).
fn max_scale<T: RealField + Copy>(base: &Vector4<T>, dir: &Vector4<T>, lo: T, hi: T) -> T {
    let mut s = T::one();
    for (&b, &d) in base.iter().zip(dir.iter()) {
        let limit = if d > T::zero() {
            (hi - b) / d
        } else if d < T::zero() {
            (lo - b) / d
        } else {
            T::one()
        };
        s = s.min(limit.max(T::zero()));
    }
    s
}
