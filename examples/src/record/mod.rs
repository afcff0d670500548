//! The recorder: it watches every physics step of a mission ([`Recorder::record`] of one
//! [`Tick`]) and never steers it; [`Recorder::finish`] turns what it saw into [`Metrics`]
//! and the trace.

mod metrics;
mod trace;

use std::collections::VecDeque;

use nalgebra::{SVector, UnitQuaternion, Vector3};
use perch_model::{CaptureOutcome, State as Grip};
use quad_dynamics::RigidBodyState;

pub use metrics::{
    FREEZE_AVERAGE, IMPACT_PULSE, Impact, Metrics, Stat, TraceRow, difference_noise,
};
pub use trace::trace_csv;

use crate::flight::{FlightComputer, FlightTick, Phase};
use crate::scenario::{Reference, layout};
use crate::world::{StepReport, World};

/// Trace rows are taken every this many physics steps (100 Hz at 1 kHz).
const TRACE_EVERY: u64 = 10;

/// The window around the first contact that [`Recorder::contact_window`] keeps at every physics
/// step: this long before and after it \[s\] (Fig. 7's window).
pub const CONTACT_WINDOW: (f64, f64) = (1.0, 1.5);

/// The attitude at one physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeSample {
    /// Time \[s\].
    pub t: f64,
    /// True ZYX Euler angles \[deg\].
    pub euler_deg: Vector3<f64>,
    /// The attitude set-point the flight computer holds \[deg\].
    pub setpoint_deg: Vector3<f64>,
}

/// Everything one physics step offers the recorder.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    /// Physics step index.
    pub k: u64,
    /// Mission time at the start of the step \[s\].
    pub t: f64,
    /// The physics step \[s\].
    pub dt: f64,
    /// What the flight computer decided.
    pub flight: &'a FlightTick,
    /// What the world's step did.
    pub step: &'a StepReport,
    /// The flight computer after its tick.
    pub computer: &'a FlightComputer,
    /// The world after its step.
    pub world: &'a World,
}

/// Collects a mission's metrics as it runs.
#[derive(Debug, Clone)]
pub struct Recorder {
    hover_power: f64,
    position_period: f64,
    attitude_period: f64,
    nominal_mass: f64,
    wind_errors: Vec<[f64; 3]>,
    wind_commands: Vec<([f64; 2], [f64; 2])>,
    /// (t, true Euler angles, set-point) at the attitude rate \[s, rad, rad\].
    attitude_samples: Vec<(f64, [f64; 3], [f64; 3])>,
    contact: Option<(f64, Option<f64>)>,
    /// (t, true attitude, set-point) at every physics step around the first contact: the last
    /// [`CONTACT_WINDOW`]`.0` before it (a rolling window until then), then until
    /// [`CONTACT_WINDOW`]`.1` after it \[s, -, rad\]; in degrees only when read (most of the
    /// rolling window is dropped unread).
    contact_window: VecDeque<(f64, UnitQuaternion<f64>, Vector3<f64>)>,
    first_attempt_gripped: bool,
    impact: Option<Impact>,
    /// `∫F dt` of the first impact so far (world) \[N·s\].
    impulse: Vector3<f64>,
    capture_gap: Option<f64>,
    misses: u32,
    slips: u32,
    perched_since: Option<f64>,
    perched_s: f64,
    perched_energy: f64,
    energy: f64,
    peak_grip_force: f64,
    position_saturated: f64,
    attitude_saturated: f64,
    mixer_clipped: f64,
    held: f64,
    trace: Vec<TraceRow>,
}

impl Recorder {
    /// A recorder that compares perching with hovering at `hover_power` \[W\], for loops
    /// running every `position_period` and `attitude_period` \[s\] on a nominal mass \[kg\].
    #[must_use]
    pub fn new(
        hover_power: f64,
        position_period: f64,
        attitude_period: f64,
        nominal_mass: f64,
    ) -> Self {
        Recorder {
            hover_power,
            position_period,
            attitude_period,
            nominal_mass,
            wind_errors: Vec::new(),
            wind_commands: Vec::new(),
            attitude_samples: Vec::with_capacity(30_000),
            contact: None,
            contact_window: VecDeque::with_capacity(2600),
            first_attempt_gripped: false,
            impact: None,
            impulse: Vector3::zeros(),
            capture_gap: None,
            misses: 0,
            slips: 0,
            perched_since: None,
            perched_s: 0.0,
            perched_energy: 0.0,
            energy: 0.0,
            peak_grip_force: 0.0,
            position_saturated: 0.0,
            attitude_saturated: 0.0,
            mixer_clipped: 0.0,
            held: 0.0,
            trace: Vec::with_capacity(4600),
        }
    }

    /// Watches one physics step.
    pub fn record(&mut self, tick: &Tick<'_>) {
        let (t, step, computer) = (tick.t, tick.step, tick.computer);
        let sequence = computer.sequence();
        if tick.flight.contact {
            self.mark_contact(t, step.closure_time, sequence.attempts());
        }
        self.contact_sample(t, &step.before.attitude, computer.euler_setpoint());
        if let Some(perched) = tick.flight.perched {
            self.mark_perched(t, perched);
        }
        if let Some(p) = tick.flight.position {
            self.position_command(t, &p.force, &p.euler_setpoint);
            self.position_tick(
                t,
                &step.before.position,
                sequence.reference(),
                p.saturated,
                p.held,
            );
        }
        if let Some(a) = tick.flight.attitude {
            self.attitude_tick(
                t,
                &step.before.attitude,
                computer.euler_setpoint(),
                a.saturated,
                a.clipped,
            );
        }
        self.mechanism_force(
            t,
            tick.dt,
            &step.grip_force,
            sequence.attempts(),
            &step.mount_from_bar,
            step.before.velocity.z,
        );
        match step.capture {
            Some(CaptureOutcome::Captured { gap }) => {
                self.capture_gap.get_or_insert(gap);
            }
            Some(CaptureOutcome::Missed { .. }) => self.misses += 1,
            _ => {}
        }
        self.slips += u32::from(step.slipped);
        self.energy += step.energy;
        if sequence.phase() == Phase::Perched {
            self.perched_energy += step.energy;
        }
        self.peak_grip_force = self.peak_grip_force.max(step.grip_force.norm());
        if tick.k.is_multiple_of(TRACE_EVERY) {
            self.trace(
                t,
                sequence.phase(),
                &step.before,
                sequence.reference(),
                computer.euler_setpoint(),
                computer.rotor_command(),
                &tick.world.wind(&step.before.position, t),
                (step.grip, step.closure),
            );
        }
    }

    /// One physics step's attitude for the window around the first contact: kept while the
    /// window is open, the samples older than its start dropped until the contact.
    fn contact_sample(&mut self, t: f64, truth: &UnitQuaternion<f64>, setpoint: &Vector3<f64>) {
        let (before, after) = CONTACT_WINDOW;
        if self.contact.is_some_and(|(tc, _)| t > tc + after) {
            return;
        }
        self.contact_window.push_back((t, *truth, *setpoint));
        if self.contact.is_none() {
            while self
                .contact_window
                .front()
                .is_some_and(|&(ts, _, _)| ts < t - before)
            {
                self.contact_window.pop_front();
            }
        }
    }

    /// The attitude at every physics step from [`CONTACT_WINDOW`]`.0` before the first contact
    /// to [`CONTACT_WINDOW`]`.1` after it; empty without a contact.
    #[must_use]
    pub fn contact_window(&self) -> Vec<AttitudeSample> {
        if self.contact.is_none() {
            return Vec::new();
        }
        self.contact_window
            .iter()
            .map(|(t, truth, setpoint)| AttitudeSample {
                t: *t,
                euler_deg: quad_dynamics::quaternion_to_euler(truth).map(f64::to_degrees),
                setpoint_deg: setpoint.map(f64::to_degrees),
            })
            .collect()
    }

    /// The strips closed on the bar on perch attempt `attempt` (1 = the first).
    fn mark_contact(&mut self, t: f64, closure_time: Option<f64>, attempt: u32) {
        if self.contact.is_none() {
            self.first_attempt_gripped = attempt == 1;
        }
        self.contact.get_or_insert((t, closure_time));
    }

    /// The mechanism pushes on the airframe with `force` at `t`, on perch attempt `attempt`,
    /// with the mount point at `mount_from_bar` (world, from the bar's axis) \[N, s, m\].
    fn mechanism_force(
        &mut self,
        t: f64,
        dt: f64,
        force: &Vector3<f64>,
        attempt: u32,
        mount_from_bar: &Vector3<f64>,
        climb_speed: f64,
    ) {
        let magnitude = force.norm();
        match self.impact.as_mut() {
            None if attempt == 1 && magnitude > 0.0 => {
                self.impulse = force * dt;
                self.impact = Some(Impact {
                    first_touch: t,
                    peak_force: magnitude,
                    force_integral: magnitude * dt,
                    net_impulse: self.impulse.norm(),
                    contact_point: [mount_from_bar.x, mount_from_bar.z],
                    touch_speed: climb_speed,
                });
            }
            Some(impact) if t < impact.first_touch + IMPACT_PULSE => {
                impact.peak_force = impact.peak_force.max(magnitude);
                impact.force_integral += magnitude * dt;
                self.impulse += force * dt;
                impact.net_impulse = self.impulse.norm();
            }
            _ => {}
        }
    }

    /// The propellers stopped (`true`) or are about to restart (`false`).
    fn mark_perched(&mut self, t: f64, perched: bool) {
        match (perched, self.perched_since) {
            (true, None) => self.perched_since = Some(t),
            (false, Some(since)) => {
                self.perched_s += t - since;
                self.perched_since = None;
            }
            _ => {}
        }
    }

    /// A position-loop tick.
    fn position_tick(
        &mut self,
        t: f64,
        truth: &Vector3<f64>,
        reference: &Reference,
        saturated: bool,
        held: bool,
    ) {
        let (lo, hi) = layout::WIND_WINDOW;
        if t >= lo && t < hi {
            let e = (truth - reference.position) * 100.0;
            self.wind_errors.push([e.x, e.y, e.z]);
        }
        if saturated {
            self.position_saturated += self.position_period;
        }
        if held {
            self.held += self.position_period;
        }
    }

    /// The position loop's command at `t`: its world force \[N\] and the tilt set-point
    /// (roll, pitch) it asked for \[rad\].
    fn position_command(&mut self, t: f64, force: &Vector3<f64>, euler_setpoint: &Vector3<f64>) {
        let (lo, hi) = layout::WIND_WINDOW;
        if t >= lo && t < hi {
            self.wind_commands.push((
                [force.x / self.nominal_mass, force.y / self.nominal_mass],
                [euler_setpoint.x.to_degrees(), euler_setpoint.y.to_degrees()],
            ));
        }
    }

    /// An attitude-loop tick.
    fn attitude_tick(
        &mut self,
        t: f64,
        truth: &UnitQuaternion<f64>,
        setpoint: &Vector3<f64>,
        saturated: bool,
        clipped: bool,
    ) {
        let euler = quad_dynamics::quaternion_to_euler(truth);
        self.attitude_samples.push((
            t,
            [euler.x, euler.y, euler.z],
            [setpoint.x, setpoint.y, setpoint.z],
        ));
        if saturated {
            self.attitude_saturated += self.attitude_period;
        }
        if clipped {
            self.mixer_clipped += self.attitude_period;
        }
    }

    /// A trace row.
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &mut self,
        t: f64,
        phase: Phase,
        state: &RigidBodyState<f64>,
        reference: &Reference,
        euler_setpoint: &Vector3<f64>,
        rotor_command: &SVector<f64, 4>,
        wind: &Vector3<f64>,
        (grip, closure): (Grip, f64),
    ) {
        self.trace.push(TraceRow {
            t,
            phase,
            position: state.position,
            reference: reference.position,
            euler_deg: quad_dynamics::quaternion_to_euler(&state.attitude).map(f64::to_degrees),
            euler_setpoint_deg: euler_setpoint.map(f64::to_degrees),
            rotor_command: *rotor_command,
            wind: *wind,
            grip,
            closure,
        });
    }

    /// The attitude set-point frozen at `tf`: the mean set-point over the [`FREEZE_AVERAGE`]
    /// before it, yaw's the circular mean (a single sample of a noisy set-point would put its
    /// noise into every error measured against it) \[rad\]; `None` without a sample there.
    fn frozen_setpoint(&self, tf: f64) -> Option<[f64; 3]> {
        let window: Vec<[f64; 3]> = self
            .attitude_samples
            .iter()
            .filter(|(t, _, _)| *t <= tf && *t > tf - FREEZE_AVERAGE)
            .map(|(_, _, sp)| *sp)
            .collect();
        (!window.is_empty()).then(|| {
            let n = window.len() as f64;
            let mean = |i: usize| window.iter().map(|sp| sp[i]).sum::<f64>() / n;
            // Yaw is the one angle a flight crosses ±π in: its mean is the circular one (the
            // mean of 179° and −179° is 180°, not 0°). Roll and pitch stay far from ±π.
            let (sin, cos) = window
                .iter()
                .fold((0.0, 0.0), |(s, c), sp| (s + sp[2].sin(), c + sp[2].cos()));
            [mean(0), mean(1), sin.atan2(cos)]
        })
    }

    /// The set-point frozen at the first contact, as the impact metrics measure against it
    /// \[deg\]; `None` without a contact.
    #[must_use]
    pub fn frozen_setpoint_at_contact(&self) -> Option<Vector3<f64>> {
        let (tc, _) = self.contact?;
        self.frozen_setpoint(tc)
            .map(|sp| Vector3::from(sp).map(f64::to_degrees))
    }

    /// Attitude errors in degrees (yaw wrapped) of the samples in `[from, to)`, against the
    /// live set-point or against the set-point frozen at `frozen_at`.
    fn attitude_errors(&self, from: f64, to: f64, frozen_at: Option<f64>) -> Vec<[f64; 3]> {
        let frozen = frozen_at.and_then(|tf| self.frozen_setpoint(tf));
        self.attitude_samples
            .iter()
            .filter(|(t, _, _)| *t >= from && *t < to)
            .map(|(_, truth, live)| {
                let sp = frozen.unwrap_or(*live);
                [
                    (truth[0] - sp[0]).to_degrees(),
                    (truth[1] - sp[1]).to_degrees(),
                    wrap(truth[2] - sp[2]).to_degrees(),
                ]
            })
            .collect()
    }

    /// Closes the books at time `t`.
    #[must_use]
    pub fn finish(mut self, t: f64) -> (Metrics, Vec<TraceRow>) {
        self.mark_perched(t, false);
        let axes = |samples: &[[f64; 3]], period: f64| -> [Stat; 3] {
            core::array::from_fn(|i| Stat::of(samples.iter().map(move |s| s[i]), period))
        };
        let attitude_period = self.attitude_period;
        let contact = self.contact.map(|c| c.0);
        let around = match contact {
            Some(tc) => {
                let (before, after) = layout::IMPACT_WINDOW;
                self.attitude_errors(tc - before, tc + after, None)
            }
            None => Vec::new(),
        };
        let grip_rejection = contact.map(|tc| {
            axes(
                &self.attitude_errors(tc, tc + layout::REJECTION_WINDOW, Some(tc)),
                attitude_period,
            )
        });
        let comparable = contact.filter(|_| self.first_attempt_gripped);
        let rejection = grip_rejection.filter(|_| self.first_attempt_gripped);
        let quiet = comparable.map(|tc| {
            let end = tc - layout::QUIET_GAP;
            let start = end - layout::REJECTION_WINDOW;
            axes(
                &self.attitude_errors(start, end, Some(start)),
                attitude_period,
            )
        });
        let tilt: Vec<f64> = self.wind_commands.iter().map(|c| c.1[0]).collect();
        let pitch: Vec<f64> = self.wind_commands.iter().map(|c| c.1[1]).collect();
        let fx: Vec<f64> = self.wind_commands.iter().map(|c| c.0[0]).collect();
        let fy: Vec<f64> = self.wind_commands.iter().map(|c| c.0[1]).collect();
        let pooled = |a: f64, b: f64| ((a * a + b * b) / 2.0).sqrt();
        let metrics = Metrics {
            position_error_cm: axes(&self.wind_errors, self.position_period),
            attitude_error_deg: axes(&around, attitude_period),
            impact_rejection_deg: rejection,
            grip_rejection_deg: grip_rejection,
            quiet_rejection_deg: quiet,
            impact: self.impact,
            first_attempt_gripped: self.first_attempt_gripped,
            tilt_setpoint_noise_deg: pooled(difference_noise(&tilt), difference_noise(&pitch)),
            command_noise: pooled(difference_noise(&fx), difference_noise(&fy)),
            contact_time: contact,
            capture_gap: self.capture_gap,
            misses: self.misses,
            slips: self.slips,
            closure_time_ms: self.contact.and_then(|c| c.1).map(|s| s * 1e3),
            peak_grip_force: self.peak_grip_force,
            position_saturated_s: self.position_saturated,
            attitude_saturated_s: self.attitude_saturated,
            mixer_clipped_s: self.mixer_clipped,
            held_s: self.held,
            energy_j: self.energy,
            perched_s: self.perched_s,
            perched_energy_j: self.perched_energy,
            energy_saved_j: self.hover_power * self.perched_s - self.perched_energy,
            hover_power_w: self.hover_power,
            duration_s: t,
        };
        (metrics, self.trace)
    }
}

/// `angle` \[rad\] in [−π, π] (π itself only by rounding).
fn wrap(angle: f64) -> f64 {
    (angle + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::Recorder;
    use std::f64::consts::PI;

    /// A recorder whose attitude loop saw `samples` of `(t, yaw, yaw set-point)` (level).
    fn with_yaw(samples: &[(f64, f64, f64)]) -> Recorder {
        let mut r = Recorder::new(100.0, 0.01, 0.002, 2.7);
        for &(t, yaw, setpoint) in samples {
            r.attitude_samples
                .push((t, [0.0, 0.0, yaw], [0.01, -0.02, setpoint]));
        }
        r
    }

    /// The yaw set-point frozen across ±π is the circular mean (π, not 0); roll and pitch
    /// are the plain means.
    #[test]
    fn the_frozen_yaw_setpoint_is_the_circular_mean() {
        let a = PI - 0.01;
        let r = with_yaw(&[(0.99, 0.0, a), (1.0, 0.0, -a)]);
        let [roll, pitch, yaw] = r.frozen_setpoint(1.0).unwrap();
        assert!((roll - 0.01).abs() < 1e-15 && (pitch + 0.02).abs() < 1e-15);
        assert!((yaw.abs() - PI).abs() < 1e-12, "{yaw}");
        let r = with_yaw(&[(0.99, 0.0, 0.25), (1.0, 0.0, 0.5)]);
        assert!((r.frozen_setpoint(1.0).unwrap()[2] - 0.375).abs() < 1e-12);
        assert_eq!(
            r.frozen_setpoint(5.0),
            None,
            "no sample in the window before 5 s"
        );
    }

    /// A yaw of −178° against a set-point of 179° is an error of 3°, not −357°.
    #[test]
    fn yaw_errors_are_wrapped() {
        let r = with_yaw(&[(1.0, -PI + 2f64.to_radians(), 179f64.to_radians())]);
        let errors = r.attitude_errors(0.0, 2.0, None);
        assert_eq!(errors.len(), 1);
        assert!((errors[0][2] - 3.0).abs() < 1e-9, "{:?}", errors[0]);
        let frozen = r.attitude_errors(0.0, 2.0, Some(1.0));
        assert!((frozen[0][2] - 3.0).abs() < 1e-9, "{:?}", frozen[0]);
    }
}
