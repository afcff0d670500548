//! The parameters of a PID, as the user gives them (in `f64`, checked by [`Pid::new`](crate::Pid::new)).

/// How the integral is kept from winding up while the output is limited. Both schemes are
/// driven by the **applied** output (the controller's own limit, or what
/// [`Pid::report_applied`](crate::Pid::report_applied) says after downstream clipping), not by the requested one.
///
/// Every scheme but [`None`](Self::None) also clamps the integral after each update to
/// `[output_min − bias, output_max − bias]` per channel (integrator clamping): conditional
/// integration only blocks an increment once the output is already limited, so without the
/// clamp one finite outlier (a measurement of `1e30`) would push the integral far beyond
/// anything the limits can use, and the output would stay at its limit for good.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AntiWindup {
    /// No protection (to show what windup does): not even the integrator clamping the
    /// other schemes add.
    None,
    /// Back-calculation: `İ = ki·e + (u_applied − u_requested)/T_t`, discretised implicitly
    /// (gain `dt/(T_t + dt)`, stable for every `dt`).
    BackCalculation {
        /// Tracking time constant `T_t` \[s\], `> 0`. A common choice is `√(T_i·T_d)`
        /// (`T_i = kp/ki`, `T_d = kd/kp`), or `T_i/2` for a PI.
        tracking_time: f64,
    },
    /// Conditional integration: the integral does not move in a direction that would push a
    /// limited output further into its limit.
    ConditionalIntegration,
    /// Both: conditional integration and back-calculation.
    Both {
        /// Tracking time constant `T_t` \[s\], `> 0`.
        tracking_time: f64,
    },
}

/// Parameters of a [`Pid`](crate::Pid) over `N` independent channels, in `f64`.
///
/// Convention (the usual PID one): the error is `e = r − y` (**reference − measured**),
/// gains are non-negative, and
/// `u = clamp( kp·e + I + kd·(ṙ − ẏ_f) + bias + ff·r̈ )`, `İ = ki·e` (+ anti-windup), where
/// `ẏ_f` is the measurement's derivative through a first-order filter `1/(T_f s + 1)`.
/// On a double integrator `m ÿ = u` this is the same sign as the saturated law's
/// `u = −m0·(kp·(y − r) + …)` with `kp_pid = m0·kp_law`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidParams<const N: usize> {
    /// Proportional gain per channel \[N/m\] (output per unit error), `≥ 0`.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub kp: [f64; N],
    /// Integral gain per channel \[N/(m·s)\], `≥ 0`.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub ki: [f64; N],
    /// Derivative gain per channel \[N·s/m\], `≥ 0`; acts on the measurement.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub kd: [f64; N],
    /// Derivative filter time constant `T_f` \[s\], `≥ 0` (0: a plain backward difference).
    /// A common choice is `T_d/N_f` with `N_f` in 5–20.
    pub derivative_filter: f64,
    /// Anti-windup scheme.
    pub anti_windup: AntiWindup,
    /// Lower output limit per channel \[N\].
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub output_min: [f64; N],
    /// Upper output limit per channel \[N\], `> output_min`.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub output_max: [f64; N],
    /// Constant output offset per channel \[N\] (for example hover thrust `m0·g` on `z`).
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub bias: [f64; N],
    /// Reference-acceleration feed-forward gain per channel \[kg\] (`m0`, or 0 for none).
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub feed_forward: [f64; N],
    /// Nominal sampling period \[s\], used by [`Controller::tick`](crate::Controller::tick).
    pub sample_period: f64,
}

impl<const N: usize> PidParams<N> {
    /// The same gains on every channel, symmetric limits `±limit`, no derivative filter,
    /// conditional integration, no bias, no feed-forward.
    #[must_use]
    pub fn uniform(kp: f64, ki: f64, kd: f64, limit: f64, sample_period: f64) -> Self {
        PidParams {
            kp: [kp; N],
            ki: [ki; N],
            kd: [kd; N],
            derivative_filter: 0.0,
            anti_windup: AntiWindup::ConditionalIntegration,
            output_min: [-limit; N],
            output_max: [limit; N],
            bias: [0.0; N],
            feed_forward: [0.0; N],
            sample_period,
        }
    }

    /// The same parameters with a derivative filter time constant \[s\].
    #[must_use]
    pub fn with_derivative_filter(mut self, time_constant: f64) -> Self {
        self.derivative_filter = time_constant;
        self
    }

    /// The same parameters with another anti-windup scheme.
    #[must_use]
    pub fn with_anti_windup(mut self, anti_windup: AntiWindup) -> Self {
        self.anti_windup = anti_windup;
        self
    }

    /// The same parameters with other output limits.
    #[must_use]
    pub fn with_limits(mut self, output_min: [f64; N], output_max: [f64; N]) -> Self {
        self.output_min = output_min;
        self.output_max = output_max;
        self
    }

    /// The same parameters with a constant output offset.
    #[must_use]
    pub fn with_bias(mut self, bias: [f64; N]) -> Self {
        self.bias = bias;
        self
    }

    /// The same parameters with reference-acceleration feed-forward gains.
    #[must_use]
    pub fn with_feed_forward(mut self, gains: [f64; N]) -> Self {
        self.feed_forward = gains;
        self
    }
}
