//! The replay's one contact with `ehgo`: the three observers on one vertical channel
//! (`x1' = x2`, `x2' = x3 + ν`, `y = x1`, up positive), built, reset, observed, propagated
//! with `ν` given directly, and read. Everything else in the replay sees plain `f64`s.

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, InputGain, LowPowerEhgo, LowPowerEhgoParams,
    Observer, StandardEhgo, StandardEhgoParams,
};
use nalgebra::Vector1;

/// The three observers the replay runs, in the order they are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// The paper's cascaded EHGO (`l1`, `l2`, `ε`).
    Cascaded,
    /// Khalil's standard EHGO, binomial gains (triple pole at `−1/ε`), filtered estimate.
    Standard,
    /// The Astolfi–Marconi low-power EHGO, binomial gains (quadruple pole at `−1/ε`).
    LowPower,
}

impl Kind {
    /// All three, in report order.
    pub const ALL: [Kind; 3] = [Kind::Cascaded, Kind::Standard, Kind::LowPower];

    /// The name in tables, CSV headers and legends.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Kind::Cascaded => "cascaded EHGO",
            Kind::Standard => "standard EHGO",
            Kind::LowPower => "low-power EHGO",
        }
    }

    /// The CSV column prefix.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Kind::Cascaded => "cascaded",
            Kind::Standard => "standard",
            Kind::LowPower => "low_power",
        }
    }
}

/// One observer's design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// `ε` \[s\].
    pub epsilon: f64,
    /// The cascaded EHGO's stage gains `l1`, `l2`.
    pub l1: f64,
    /// See `l1`.
    pub l2: f64,
    /// The step `h` \[s\].
    pub step: f64,
}

impl Design {
    /// The parameters in words, for the report.
    #[must_use]
    pub fn describe(&self, kind: Kind) -> String {
        let (e, h) = (self.epsilon, self.step * 1e3);
        match kind {
            Kind::Cascaded => format!(
                "l1 = {}, l2 = {}, ε = {e} s (velocity stage τ1 = ε/l1 = {:.1} ms), matched poles, h = {h} ms",
                self.l1,
                self.l2,
                e / self.l1 * 1e3
            ),
            Kind::Standard => format!(
                "α = (3, 3, 1) (triple pole at −1/ε), ε = {e} s, matched poles, filtered estimate, h = {h} ms"
            ),
            Kind::LowPower => {
                format!("gains (2, 2, 2, ½) (quadruple pole at −1/ε), ε = {e} s, h = {h} ms")
            }
        }
    }
}

/// One observer of one vertical channel, `ν` (the known acceleration) given directly.
#[derive(Debug, Clone)]
pub enum Vertical {
    /// See [`Kind::Cascaded`].
    Cascaded(CascadedEhgo<f64, 1>),
    /// See [`Kind::Standard`].
    Standard(StandardEhgo<f64, 1>),
    /// See [`Kind::LowPower`].
    LowPower(LowPowerEhgo<f64, 1>),
}

macro_rules! each {
    ($self:expr, $o:ident => $body:expr) => {
        match $self {
            Vertical::Cascaded($o) => $body,
            Vertical::Standard($o) => $body,
            Vertical::LowPower($o) => $body,
        }
    };
}

impl Vertical {
    /// Builds `kind` with `design`, `ν = u` (`InputGain::Acceleration`).
    ///
    /// # Errors
    /// The library refuses the parameters.
    pub fn new(kind: Kind, design: &Design) -> Result<Self, ehgo::Error> {
        let (e, h) = (design.epsilon, design.step);
        Ok(match kind {
            Kind::Cascaded => Vertical::Cascaded(CascadedEhgo::new(
                &CascadedEhgoParams::<1>::uniform(design.l1, design.l2, e, h)
                    .with_input_gain(InputGain::Acceleration),
            )?),
            Kind::Standard => Vertical::Standard(StandardEhgo::new(
                &StandardEhgoParams::<1>::binomial(e, h)
                    .with_filtered_estimate()
                    .with_input_gain(InputGain::Acceleration),
            )?),
            Kind::LowPower => Vertical::LowPower(LowPowerEhgo::new(
                &LowPowerEhgoParams::<1>::binomial(e, h).with_input_gain(InputGain::Acceleration),
            )?),
        })
    }

    /// Restarts at rest on the measurement `y`.
    ///
    /// # Errors
    /// A refused (non-finite, out-of-range) measurement; nothing changed.
    pub fn reset_at_rest(&mut self, y: f64) -> Result<(), ehgo::Error> {
        each!(self, o => o.reset_at_rest(&Vector1::new(y)))
    }

    /// Corrects with the new measurement `y`.
    ///
    /// # Errors
    /// The library's refusal; the sample was ignored.
    pub fn observe(&mut self, y: f64) -> Result<(), ehgo::Error> {
        each!(self, o => o.observe(&Vector1::new(y)).map(|_| ()))
    }

    /// Advances one step `h` with the known acceleration `nu`.
    ///
    /// # Errors
    /// The library's refusal; the input was ignored.
    pub fn propagate(&mut self, nu: f64) -> Result<(), ehgo::Error> {
        each!(self, o => o.propagate_acceleration(&Vector1::new(nu)))
    }

    /// How many times the observer restarted itself at rest
    /// ([`ChannelObserver::restarts`]).
    #[must_use]
    pub fn restarts(&self) -> u32 {
        each!(self, o => o.restarts())
    }

    /// The current `(x̂2, x̂3)`: rate \[m/s\] and disturbance \[m/s²\].
    #[must_use]
    pub fn estimate(&self) -> (f64, f64) {
        let e = each!(self, o => o.estimate());
        (e.rate[0], e.disturbance[0])
    }
}

/// A short name for a refusal, to count them by kind.
#[must_use]
pub fn refusal(e: &ehgo::Error) -> String {
    match e {
        ehgo::Error::MeasurementOutOfRange => "measurement out of range".into(),
        ehgo::Error::InputOutOfRange => "ν out of range".into(),
        ehgo::Error::NonFiniteMeasurement => "non-finite measurement".into(),
        ehgo::Error::NonFiniteInput => "non-finite ν".into(),
        other => other.to_string(),
    }
}
