//! The mission sequence (the paper's Fig. 6) as a state machine of its own: it reads what the
//! flight computer knows (measured position, the camera's bar estimate, the mechanism's state)
//! and answers with the reference to fly and the requests to make. It owns no vehicle, no
//! mechanism and no controller, so its phase logic is tested without flying a mission.

use nalgebra::Vector3;
use perch_model::State as Grip;

use crate::scenario::{Leg, Reference, layout, layout::v};

/// The time from the trigger command to the strips' arrival at a perch that the sequence
/// plans with \[s\]: the servo latency (≈ 25 ms nominal) and the strips' travel (≈ 20 ms), a
/// little short of the 44 ms the mission measures, so the strips arrive just after the touch
/// rather than before it.
pub const TRIGGER_LEAD: f64 = 0.040;

/// Where the mission is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// On the ground, rotors off, before the controllers engage.
    Grounded,
    /// Climbing to the cruise altitude.
    Takeoff,
    /// Flying to the wind station.
    ToWindStation,
    /// Holding position in the fan's gust.
    WindHold,
    /// Flying to the point below the perch.
    ToPerch,
    /// Holding below the perch while the camera measures it.
    Align,
    /// Rising to the bar; the mechanism is triggered on the camera's range.
    Approach,
    /// Strips closed on the bar; the loops keep flying while the grip settles.
    Settle,
    /// Rotors winding down; the grip takes the weight.
    SpinDown,
    /// Hanging, propellers off.
    Perched,
    /// Rotors spinning up to hover before the escape.
    SpinUp,
    /// The reel re-tensions the strips; the drone is let go.
    Escape,
    /// Backing away below the perch.
    Descend,
    /// Flying to the landing point.
    ToLanding,
    /// Descending to the ground.
    Landing,
    /// Down, rotors off.
    Landed,
    /// A missed or failed perch: backing off and re-arming before another try.
    Retry,
    /// Something went wrong: descending to land where it is.
    Abort,
}

impl Phase {
    /// A stable small number for traces.
    #[must_use]
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// Why a mission aborted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AbortReason {
    /// The strips missed (or could not grip) too many times.
    PerchMissed,
    /// The grip slipped under the drone's weight.
    Slipped,
    /// Position error beyond what the vehicle can recover (a gust beyond authority).
    LostTracking,
    /// The attitude went past the safe tilt.
    ExcessiveTilt,
}

impl core::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            AbortReason::PerchMissed => "perch missed",
            AbortReason::Slipped => "grip slipped",
            AbortReason::LostTracking => "lost tracking",
            AbortReason::ExcessiveTilt => "excessive tilt",
        })
    }
}

/// The geometry of one mission's perch approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Centre-of-mass height at which the mount point touches the bar's underside \[m\].
    pub contact_height: f64,
    /// The pre-planned x of the approach (the bar's, plus the planning error) \[m\].
    pub planned_x: f64,
    /// The deliberate offset of the contact point off the bar's axis, world x \[m\].
    pub contact_offset: f64,
    /// Rise speed into the bar \[m/s\].
    pub approach_speed: f64,
    /// The bar's radius \[m\].
    pub perch_radius: f64,
    /// Height of the strips' mount point above the centre of mass \[m\].
    pub mount_height: f64,
}

/// What the sequence reads at a position-loop tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Time \[s\].
    pub t: f64,
    /// The measured position, NaN in a dropout \[m\].
    pub measured: Vector3<f64>,
    /// The camera's newest estimate of the bar's world position.
    pub bar: Option<Vector3<f64>>,
    /// The mechanism's state.
    pub grip: Grip,
    /// The mechanism holds the drone.
    pub holding: bool,
    /// True tilt from vertical \[rad\] (the IMU's; the estimate is good enough for a safety net).
    pub tilt: f64,
}

/// What the sequence asks for at this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Requests {
    /// Start (or restart) the loops on the current measurement.
    pub engage: bool,
    /// Fire the mechanism.
    pub trigger: bool,
    /// Re-tension (re-arm) the strips after a miss.
    pub tension: bool,
    /// Open the strips and let go.
    pub escape: bool,
    /// The strips closed on the bar: record the contact.
    pub contact: bool,
    /// The propellers stop (`Some(true)`) or restart (`Some(false)`): bookkeeping of the hang.
    pub perched: Option<bool>,
    /// Stop flying the loops: the rotors follow a ramp from their last command.
    pub release_rotors: bool,
}

/// The sequence's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequencer {
    plan: Plan,
    phase: Phase,
    phase_start: f64,
    leg: Leg,
    reference: Reference,
    flying: bool,
    attempts: u32,
    abort: Option<AbortReason>,
    reached_perched: bool,
    released: bool,
    landed: bool,
    steady: SteadyGate,
    bar_average: BarAverage,
}

/// The longest the alignment waits for a steady hover before climbing anyway \[s\].
///
/// Long enough for the slowest tuned loop to settle in calm air (the PID's integral pole at
/// `−ω/4` has a 2 s time constant and needs about 8 s after the 4 m transit), so every family
/// starts its final rise from the same point when it can; a loop that cannot (gusts, noise,
/// a wrong nominal model) climbs anyway after this wait and meets a different contact, which
/// the impact report then shows.
const WAIT_LIMIT: f64 = 15.0;

/// The same limit before a retry: the impact is compared on the first attempt only, and
/// three attempts, the landing and the hang must fit in the mission's time.
const RETRY_WAIT_LIMIT: f64 = 4.0;

/// The bar's position as the flight computer knows it: an exponential average of the
/// camera's world-frame estimates with a [`Self::TIME_CONSTANT`] of 1 s. Each estimate
/// carries the position noise and, while the drone moves, the camera's latency times its
/// speed; the average forgets the second within a few seconds of hovering and cuts the first
/// by about 7× at 100 Hz, so that the hover can converge on the aim point to a millimetre.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct BarAverage {
    last: Option<(f64, Vector3<f64>)>,
}

impl BarAverage {
    const TIME_CONSTANT: f64 = 1.0;
    /// The smallest correction worth a new leg \[m\].
    const REPLAN: f64 = 0.0005;

    fn update(&mut self, t: f64, bar: Vector3<f64>) {
        if !bar.iter().all(|c| c.is_finite()) {
            return;
        }
        self.last = Some(match self.last {
            None => (t, bar),
            Some((t_last, mean)) => {
                let weight = 1.0 - (-(t - t_last).max(0.0) / Self::TIME_CONSTANT).exp();
                (t, mean + (bar - mean) * weight)
            }
        });
    }

    fn value(&self) -> Option<Vector3<f64>> {
        self.last.map(|(_, mean)| mean)
    }
}

/// Decides that the hover over the aim point is steady from the *mean* of the measured
/// offset over consecutive blocks, so that white sensor noise (3 mm per 100 Hz sample) cannot
/// keep it from ever passing the way a per-sample test would: two consecutive
/// [`Self::BLOCK`]-long blocks whose mean offset is within [`Self::TOLERANCE`] (the block
/// mean of 25 samples has a noise std of 0.6 mm).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct SteadyGate {
    block_start: Option<f64>,
    sum: f64,
    count: u32,
    blocks_on_aim: u32,
}

impl SteadyGate {
    const BLOCK: f64 = 0.25;
    const TOLERANCE: f64 = 0.001;

    /// Feeds one measured offset from the aim point (`None` in a dropout, which restarts the
    /// count) and says whether the hover is steady.
    fn update(&mut self, t: f64, offset: Option<f64>) -> bool {
        let Some(offset) = offset else {
            *self = SteadyGate::default();
            return false;
        };
        let start = *self.block_start.get_or_insert(t);
        self.sum += offset;
        self.count += 1;
        if t - start + 1e-9 >= Self::BLOCK {
            let mean = self.sum / f64::from(self.count);
            self.blocks_on_aim = if mean.abs() < Self::TOLERANCE {
                self.blocks_on_aim + 1
            } else {
                0
            };
            self.block_start = None;
            self.sum = 0.0;
            self.count = 0;
        }
        self.blocks_on_aim >= 2
    }
}

impl Sequencer {
    /// On the ground at the origin.
    #[must_use]
    pub fn new(plan: Plan) -> Self {
        Sequencer {
            plan,
            phase: Phase::Grounded,
            phase_start: 0.0,
            leg: Leg::Hold(Vector3::zeros()),
            reference: Reference::hold(Vector3::zeros()),
            flying: false,
            attempts: 0,
            abort: None,
            reached_perched: false,
            released: false,
            landed: false,
            steady: SteadyGate::default(),
            bar_average: BarAverage::default(),
        }
    }

    /// The current phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        self.phase
    }
    /// When the current phase began \[s\].
    #[must_use]
    pub fn phase_start(&self) -> f64 {
        self.phase_start
    }
    /// The reference of the last tick.
    #[must_use]
    pub fn reference(&self) -> &Reference {
        &self.reference
    }
    /// The loops fly the vehicle (otherwise the rotors follow a ramp or are off).
    #[must_use]
    pub fn flying(&self) -> bool {
        self.flying
    }
    /// Perch attempts made.
    #[must_use]
    pub fn attempts(&self) -> u32 {
        self.attempts
    }
    /// The first abort, if any.
    #[must_use]
    pub fn abort(&self) -> Option<AbortReason> {
        self.abort
    }
    /// Reached the hang with the propellers off.
    #[must_use]
    pub fn reached_perched(&self) -> bool {
        self.reached_perched
    }
    /// The strips let go after the hang.
    #[must_use]
    pub fn released(&self) -> bool {
        self.released
    }
    /// Landed under control.
    #[must_use]
    pub fn landed(&self) -> bool {
        self.landed
    }

    /// Where the sequence aims the climb: the bar as the camera sees it, plus the offset.
    fn below_bar(&self, bar: Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            bar.x + self.plan.contact_offset,
            0.0,
            self.plan.contact_height - layout::APPROACH_DEPTH,
        )
    }

    /// One position-loop tick of the sequence.
    pub fn advance(&mut self, obs: &Observation) -> Requests {
        let t = obs.t;
        let mut req = Requests::default();
        let elapsed = t - self.phase_start;
        let measured_ok = obs.measured.iter().all(|c| c.is_finite());
        // Where the drone is, as far as the flight computer knows (the reference in a dropout).
        let here = if measured_ok {
            obs.measured
        } else {
            self.reference.position
        };
        let mut next = self.phase;
        let from = self.reference.position;
        match self.phase {
            Phase::Grounded if t >= layout::ENGAGE => {
                req.engage = true;
                let cruise = Vector3::new(0.0, 0.0, layout::ALTITUDE);
                self.leg = Leg::min_jerk(t, layout::TAKEOFF_DONE, here, cruise);
                next = Phase::Takeoff;
            }
            Phase::Takeoff if t >= layout::TAKEOFF_DONE => {
                self.leg = Leg::min_jerk(t, layout::AT_WIND_STATION, from, v(layout::WIND_STATION));
                next = Phase::ToWindStation;
            }
            Phase::ToWindStation if t >= layout::AT_WIND_STATION => {
                self.leg = Leg::Hold(v(layout::WIND_STATION));
                next = Phase::WindHold;
            }
            Phase::WindHold if t >= layout::LEAVE_WIND_STATION => {
                let below = Vector3::new(
                    self.plan.planned_x + self.plan.contact_offset,
                    0.0,
                    self.plan.contact_height - layout::APPROACH_DEPTH,
                );
                self.leg = Leg::min_jerk(t, layout::BELOW_PERCH, from, below);
                next = Phase::ToPerch;
            }
            Phase::ToPerch if t >= layout::BELOW_PERCH => {
                self.leg = Leg::Hold(from);
                next = Phase::Align;
            }
            Phase::Align => {
                // Centre under the bar as the camera sees it, averaged (`BarAverage`): a
                // move of more than a centimetre is re-planned at once; a finer correction
                // once the previous move is done, so the hover converges on the aim point.
                if let Some(bar) = obs.bar {
                    self.bar_average.update(t, bar);
                }
                if let Some(bar) = self.bar_average.value() {
                    let target = self.below_bar(bar);
                    let (goal, moving) = match self.leg {
                        Leg::MinJerk(segment) => (segment.p1, t < segment.t1),
                        Leg::Hold(p) => (p, false),
                        Leg::Climb { .. } => (from, false),
                    };
                    let gap = (target - goal).norm();
                    if gap > 0.01 || (!moving && gap > BarAverage::REPLAN) {
                        self.leg = Leg::min_jerk(t, t + 0.8, from, target);
                    }
                }
                // Climb only from a steady hover over the aim point (see `SteadyGate`), so
                // that every controller starts the same final rise; after `WAIT_LIMIT`,
                // climb anyway.
                let aim_x = self
                    .bar_average
                    .value()
                    .map_or(self.plan.planned_x, |b| b.x)
                    + self.plan.contact_offset;
                let offset = measured_ok.then(|| obs.measured.x - aim_x);
                let steady = self.steady.update(t, offset);
                let waited = elapsed >= (layout::START_APPROACH - layout::BELOW_PERCH);
                let limit = if self.attempts == 0 {
                    WAIT_LIMIT
                } else {
                    RETRY_WAIT_LIMIT
                };
                let settled = waited && (steady || elapsed >= limit);
                if settled && obs.grip == Grip::Armed {
                    self.steady = SteadyGate::default();
                    self.attempts += 1;
                    self.leg = Leg::Climb {
                        t0: t,
                        p0: from,
                        speed: self.plan.approach_speed,
                        blend: 0.4,
                    };
                    next = Phase::Approach;
                }
            }
            Phase::Approach => {
                // Trigger when the strips, fired now, arrive as the mount meets the bar: they
                // reach a perch [`TRIGGER_LEAD`] after the command (servo latency plus their
                // travel), and they grip only within a few millimetres of the surface, so the
                // lead is that time at the climb speed (10 mm at 0.25 m/s).
                let lead = TRIGGER_LEAD * self.plan.approach_speed;
                let gap = obs.bar.filter(|_| measured_ok).map(|b| {
                    b.z - self.plan.perch_radius - (obs.measured.z + self.plan.mount_height)
                });
                if obs.grip == Grip::Armed && gap.is_some_and(|g| g <= lead) {
                    req.trigger = true;
                }
                // The reference has risen 15 cm past the contact height without a trigger: the
                // bar was not seen in time. A trigger in progress is waited for (the strips
                // settle within ~0.1 s), whatever the reference does: a loop that trails its
                // climb may still be short of the bar.
                let overshoot = from.z > self.plan.contact_height + 0.15;
                match obs.grip {
                    Grip::Gripped => {
                        req.contact = true;
                        self.leg = Leg::Hold(here);
                        next = Phase::Settle;
                    }
                    // Closed on nothing, or gripped and lost it at once: open and try again.
                    Grip::FreeClosed | Grip::Slipped => {
                        req.tension = true;
                        next = self.begin_retry(t);
                    }
                    // Not in the tick that asks for the trigger: its closure is waited for.
                    Grip::Armed if overshoot && !req.trigger => next = self.begin_retry(t),
                    _ => {}
                }
            }
            Phase::Retry => {
                match obs.grip {
                    // The strips closed on the bar after all (a late closure during the back-off):
                    // the drone is perched.
                    Grip::Gripped => {
                        req.contact = true;
                        self.leg = Leg::Hold(here);
                        next = Phase::Settle;
                    }
                    Grip::FreeClosed | Grip::Slipped => req.tension = true,
                    _ if self.attempts >= 3 => {
                        self.abort.get_or_insert(AbortReason::PerchMissed);
                        next = self.begin_abort(here, t);
                    }
                    Grip::Armed if elapsed >= 1.5 => next = Phase::Align,
                    _ => {}
                }
            }
            Phase::Settle | Phase::SpinDown | Phase::Perched | Phase::SpinUp
                if obs.grip == Grip::Slipped =>
            {
                // Fell off: catch it and land (in `Settle` the loops are still flying).
                self.abort.get_or_insert(AbortReason::Slipped);
                req.engage = !self.flying;
                next = self.begin_abort(here, t);
            }
            Phase::Settle if elapsed >= layout::SETTLE && obs.holding => {
                req.release_rotors = true;
                self.flying = false;
                next = Phase::SpinDown;
            }
            Phase::SpinDown if elapsed >= layout::SPIN_DOWN => {
                self.reached_perched = true;
                req.perched = Some(true);
                next = Phase::Perched;
            }
            Phase::Perched if elapsed >= layout::HANG => {
                req.perched = Some(false);
                req.release_rotors = true;
                next = Phase::SpinUp;
            }
            Phase::SpinUp if elapsed >= layout::SPIN_UP => {
                req.engage = true;
                req.escape = true;
                self.leg = Leg::Hold(here);
                next = Phase::Escape;
            }
            Phase::Escape if matches!(obs.grip, Grip::Released | Grip::Slipped) => {
                self.released = true;
                let below = here - Vector3::new(0.0, 0.0, 0.5);
                self.leg = Leg::min_jerk(t, t + 2.0, from, below);
                next = Phase::Descend;
            }
            Phase::Descend if elapsed >= 2.0 => {
                let over = Vector3::new(layout::LANDING[0], layout::LANDING[1], 0.6);
                self.leg = Leg::min_jerk(t, t + 4.0, from, over);
                next = Phase::ToLanding;
            }
            Phase::ToLanding if elapsed >= 4.0 => {
                self.leg = Leg::Climb {
                    t0: t,
                    p0: from,
                    speed: -0.3,
                    blend: 0.5,
                };
                next = Phase::Landing;
            }
            // Down: the ground is below 3 cm, or the reference has descended below the
            // ground while the drone stayed 15 cm above it (a biased altitude reading must
            // not keep the rotors on for ever). A drone merely lagging or overshooting its
            // descending reference in the air is not down: the reference is still above
            // the ground then.
            Phase::Landing | Phase::Abort
                if self.descending()
                    && (here.z < 0.03 || (from.z < 0.0 && here.z - from.z > 0.15)) =>
            {
                self.flying = false;
                self.landed = true;
                next = Phase::Landed;
            }
            Phase::Abort if !self.descending() && elapsed >= 2.0 => {
                self.leg = Leg::Climb {
                    t0: t,
                    p0: from,
                    speed: -0.4,
                    blend: 0.5,
                };
            }
            _ => {}
        }
        // A gust beyond authority or a tumble: abort to a safe landing where it is.
        if self.flying && !matches!(next, Phase::Abort | Phase::Landed | Phase::Landing) {
            // Lost: 1.5 m from the reference, or sunk to the ground while the reference flies
            // (the hover height is about 1.2 m, less than the 1.5 m a drone would have to
            // sink to trip the first test).
            let sunk = self.phase != Phase::Takeoff
                && measured_ok
                && here.z < 0.15
                && self.reference.position.z > 0.5;
            let lost = (here - self.reference.position).norm() > 1.5 || sunk;
            if lost || obs.tilt > 70_f64.to_radians() {
                self.abort.get_or_insert(if lost {
                    AbortReason::LostTracking
                } else {
                    AbortReason::ExcessiveTilt
                });
                next = self.begin_abort(here, t);
            }
        }
        if req.engage {
            self.flying = true;
        }
        if next != self.phase {
            self.phase = next;
            self.phase_start = t;
        }
        self.reference = self.leg.at(t);
        req
    }

    fn descending(&self) -> bool {
        matches!(self.leg, Leg::Climb { speed, .. } if speed < 0.0)
    }

    /// Backs off 0.3 m before another try.
    fn begin_retry(&mut self, t: f64) -> Phase {
        let from = self.reference.position;
        self.leg = Leg::min_jerk(t, t + 1.5, from, from - Vector3::new(0.0, 0.0, 0.3));
        Phase::Retry
    }

    /// Stops where it is, then descends to the ground.
    fn begin_abort(&mut self, here: Vector3<f64>, t: f64) -> Phase {
        self.leg = Leg::min_jerk(t, t + 2.0, here, here);
        Phase::Abort
    }
}

#[cfg(test)]
mod tests;
