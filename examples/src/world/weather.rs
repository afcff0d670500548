//! The paper's fan gust with turbulence inside it, both gated by the fan's time window.

use nalgebra::Vector3;
use quad_dynamics::{
    Dryden, DrydenAxis, FanJet, GustWindow, SplitMix64, TimeGated, Turbulence, WindField,
};

use crate::error::{Error, Result};
use crate::scenario::{Scenario, TurbulenceModel, layout, layout::v};

/// The turbulence inside the gust, of the scenario's model.
enum Gusts {
    GaussMarkov(Turbulence<f64>),
    /// Dryden filters and their own normal stream.
    Dryden(Box<Dryden<f64>>, SplitMix64),
}

impl WindField<f64> for Gusts {
    fn velocity(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        match self {
            Gusts::GaussMarkov(field) => field.velocity(position, t),
            Gusts::Dryden(field, _) => field.velocity(position, t),
        }
    }
}

/// Gust + turbulence, both gated by the paper's fan window (strongest over 6–10 s).
pub(super) struct Weather {
    fan: TimeGated<FanJet<f64>, f64>,
    turbulence: TimeGated<Gusts, f64>,
}

impl Weather {
    /// The weather of `scenario`, its turbulence drawn every `dt` \[s\].
    pub(super) fn new(scenario: &Scenario, dt: f64) -> Result<Self> {
        let window = GustWindow::paper_fan();
        let jet = FanJet::new(
            v(layout::FAN_ORIGIN),
            Vector3::y(),
            scenario.fan_speed,
            layout::FAN_CORE,
        )
        .map_err(|e| Error::model("fan", e))?;
        let gusts = match scenario.turbulence_model {
            TurbulenceModel::GaussMarkov => {
                let sigma = Vector3::repeat(scenario.turbulence);
                Gusts::GaussMarkov(
                    Turbulence::new(Vector3::zeros(), sigma, 0.3, dt, scenario.seed ^ 0x7ab1e)
                        .map_err(|e| Error::model("turbulence", e))?,
                )
            }
            TurbulenceModel::Dryden => {
                // MIL-F-8785C low altitude at the cruise altitude (the 10 ft values below
                // 10 ft), its W20 chosen so that the horizontal intensity σ_u is the
                // scenario's turbulence; the jet sweeps the eddies past at the fan speed.
                let dryden = |e| Error::model("dryden turbulence", e);
                let unit = DrydenAxis::low_altitude(layout::ALTITUDE, 1.0).map_err(dryden)?;
                let axes =
                    DrydenAxis::low_altitude(layout::ALTITUDE, scenario.turbulence / unit[0].sigma)
                        .map_err(dryden)?;
                let field = Dryden::new(Vector3::zeros(), scenario.fan_speed.max(1.0), axes, dt)
                    .map_err(dryden)?;
                Gusts::Dryden(Box::new(field), SplitMix64::new(scenario.seed ^ 0xd17d))
            }
        };
        Ok(Weather {
            fan: TimeGated { inner: jet, window },
            turbulence: TimeGated {
                inner: gusts,
                window,
            },
        })
    }

    /// Draws the next turbulence sample (at the position-loop rate).
    pub(super) fn advance(&mut self) {
        match &mut self.turbulence.inner {
            Gusts::GaussMarkov(field) => field.advance(),
            Gusts::Dryden(field, normal) => field.advance(normal),
        }
    }
}

impl WindField<f64> for Weather {
    fn velocity(&self, position: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.fan.velocity(position, t) + self.turbulence.velocity(position, t)
    }
}
