//! The output-feedback loop's own behaviour: its one known acceleration and its statuses
//! (`kappa_and_status`), and its self-reset after refused measurements (`self_reset`), both
//! driven by the scripted observer here. Its closed-loop bounds on a plant are in
//! `closed_loop`.

use ehgo::{ChannelObserver, Estimate, InputRange, Observer};
use nalgebra::SVector;

mod kappa_and_status;
mod self_reset;

/// An observer whose estimate, refusals and self-restarts the test sets, and which counts
/// what the loop asks of it.
#[derive(Debug, Clone, Copy, Default)]
struct Scripted {
    rate: f64,
    disturbance: f64,
    /// `observe` refuses (as for a measurement the observer will not take).
    refuses: bool,
    /// The next `observe` restarts the observer itself (as `ehgo`'s observers do when their
    /// state becomes unusable): it succeeds, at a rate equal to the measurement (so that the
    /// command depends on it), and the restart count goes up.
    restarts_next: bool,
    /// `reset_at_rest` calls so far; each zeroes the estimate and heals the refusals.
    resets: u32,
    restarts: u32,
    observed: u32,
}

impl ChannelObserver<f64, 1> for Scripted {
    fn input_range(&self) -> InputRange<f64> {
        InputRange {
            measurement: 1e9,
            input: 1e9,
            acceleration: 1e9,
            rate: 1e9,
        }
    }
    fn is_finite(&self) -> bool {
        self.rate.is_finite() && self.disturbance.is_finite()
    }
    fn restarts(&self) -> u32 {
        self.restarts
    }
}

impl Observer for Scripted {
    type Measurement = SVector<f64, 1>;
    type Input = SVector<f64, 1>;
    type Estimate = Estimate<f64, 1>;
    type Error = ehgo::Error;
    fn observe(&mut self, y: &SVector<f64, 1>) -> Result<Estimate<f64, 1>, ehgo::Error> {
        self.observed += 1;
        if self.refuses {
            return Err(ehgo::Error::MeasurementOutOfRange);
        }
        if self.restarts_next {
            self.restarts_next = false;
            (self.rate, self.disturbance) = (y[0], 0.0);
            self.restarts += 1;
        }
        Ok(self.estimate())
    }
    fn propagate(&mut self, _: &SVector<f64, 1>) -> Result<(), ehgo::Error> {
        Ok(())
    }
    fn propagate_acceleration(&mut self, _: &SVector<f64, 1>) -> Result<(), ehgo::Error> {
        Ok(())
    }
    fn estimate(&self) -> Estimate<f64, 1> {
        Estimate {
            rate: SVector::repeat(self.rate),
            disturbance: SVector::repeat(self.disturbance),
        }
    }
    fn reset_at_rest(&mut self, _: &SVector<f64, 1>) -> Result<(), ehgo::Error> {
        (self.rate, self.disturbance, self.refuses) = (0.0, 0.0, false);
        self.resets += 1;
        Ok(())
    }
    fn set_known_acceleration(&mut self, _: &SVector<f64, 1>) -> Result<(), ehgo::Error> {
        Ok(())
    }
    fn reset_to(&mut self, _: &SVector<f64, 1>, _: &Estimate<f64, 1>) -> Result<(), ehgo::Error> {
        Ok(())
    }
}
