//! The parameters of a [`CascadedEhgo`](super::CascadedEhgo), in `f64`.

use crate::{Discretization, InputGain};

/// Parameters of a [`CascadedEhgo`](super::CascadedEhgo) over `N` channels, in `f64`.
///
/// Per channel `i`: stage gains `l1_i`, `l2_i` and `ε_i`. The continuous open-loop poles are
/// `−l1/ε` and `−l2/ε`; in the unsaturated closed loop the stage-2 self-feedback cancels and
/// the fast poles become the roots of `ε²s² + ε·l1·s + (1+Δ)·l1·l2` (`observer-math` §3.4),
/// so `l1 = 4·l2` gives a critically damped pair at nominal mass, `l1 = l2` a 16 % overshoot.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadedEhgoParams<const N: usize> {
    /// Stage-1 gain `l1` per channel (velocity stage) \[-\].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub l1: [f64; N],
    /// Stage-2 gain `l2` per channel (disturbance stage) \[-\].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub l2: [f64; N],
    /// High-gain parameter `ε` per channel \[s\] (with `l` dimensionless).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub epsilon: [f64; N],
    /// Sampling period `h` \[s\].
    pub sample_period: f64,
    /// How each stage is discretised.
    pub discretization: Discretization,
    /// How the applied input becomes the known acceleration `ν`.
    pub input_gain: InputGain<N>,
    /// Optional design limit `r_max` on the ratio of the true input gain to the nominal one
    /// (`m0/m` in the position loop). The sampled loop is stable only for `r·β2 < 2`
    /// (`observer-math` §4.2), so construction fails when `r_max·β2 ≥ 2`.
    pub max_gain_ratio: Option<f64>,
}

/// One channel's gains of a [`CascadedEhgo`](super::CascadedEhgo), named so that a per-channel design cannot
/// swap them ([`CascadedEhgoParams::per_channel`]).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadedGains {
    /// Stage-1 gain `l1` (velocity stage) \[-\].
    pub l1: f64,
    /// Stage-2 gain `l2` (disturbance stage) \[-\].
    pub l2: f64,
    /// High-gain parameter `ε` \[s\].
    pub epsilon: f64,
}

impl<const N: usize> CascadedEhgoParams<N> {
    /// The same `l1`, `l2`, `ε` on every channel, matched-pole discretisation, `ν = u`.
    #[must_use]
    pub fn uniform(l1: f64, l2: f64, epsilon: f64, sample_period: f64) -> Self {
        CascadedEhgoParams {
            l1: [l1; N],
            l2: [l2; N],
            epsilon: [epsilon; N],
            sample_period,
            discretization: Discretization::MatchedPole,
            input_gain: InputGain::Acceleration,
            max_gain_ratio: None,
        }
    }

    /// Gains and `ε` per channel, each channel's three numbers named (matched poles,
    /// `ν = u`): e.g. a fast attitude channel and a slower vertical one in one observer.
    ///
    /// ```
    /// use ehgo::{CascadedEhgo, CascadedEhgoParams, CascadedGains};
    ///
    /// let params = CascadedEhgoParams::per_channel(
    ///     [
    ///         CascadedGains { l1: 4.0, l2: 1.0, epsilon: 0.02 },
    ///         CascadedGains { l1: 4.0, l2: 2.0, epsilon: 0.05 },
    ///     ],
    ///     1e-3,
    /// );
    /// assert_eq!(params.l2, [1.0, 2.0]);
    /// assert_eq!(params.channel(1), Some(CascadedGains { l1: 4.0, l2: 2.0, epsilon: 0.05 }));
    /// let observer = CascadedEhgo::<f32, 2>::new(&params)?;
    /// # let _ = observer;
    /// # Ok::<(), ehgo::Error>(())
    /// ```
    #[must_use]
    pub fn per_channel(channels: [CascadedGains; N], sample_period: f64) -> Self {
        CascadedEhgoParams {
            l1: channels.map(|c| c.l1),
            l2: channels.map(|c| c.l2),
            epsilon: channels.map(|c| c.epsilon),
            ..Self::uniform(1.0, 1.0, 1.0, sample_period)
        }
    }

    /// Channel `i`'s gains, `None` for `i ≥ N`.
    #[must_use]
    pub fn channel(&self, i: usize) -> Option<CascadedGains> {
        Some(CascadedGains {
            l1: *self.l1.get(i)?,
            l2: *self.l2.get(i)?,
            epsilon: *self.epsilon.get(i)?,
        })
    }

    crate::observer::params_setters!(input_gain, discretization);

    /// The same parameters with a design limit on the input-gain ratio.
    #[must_use]
    pub fn with_max_gain_ratio(mut self, r_max: f64) -> Self {
        self.max_gain_ratio = Some(r_max);
        self
    }
}
