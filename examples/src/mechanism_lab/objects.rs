//! Perching on different objects, after the paper's Fig. 4(b) (a construction steel pipe and four
//! kinds and thicknesses of branches) and Fig. 4(c) (five objects of different materials and
//! sizes, a steel wire rope among them).
//!
//! For each object the mechanism, with the capacity scaled for the object's friction
//! ([`super::capacity_for_friction`]), perches under the drone's weight through its dynamics: the
//! body hovers with the mount point 10 mm under the object, the strips are triggered, the pinch
//! builds, then the rotors' thrust winds down over 1 s (the mission's spin-down) and the drone
//! hangs for 2 s. The result is **held** (still gripped), **slipped** (the load broke the grip) or
//! **not closed** (the strips closed on nothing: an object at most d₀ ≈ 30.95 mm thick). The
//! margin is the simulated pull-out force (a nominal [`super::pull_test`] trial on the object)
//! over the drone's weight.
//!
//! **What the model cannot represent.** It knows only a circular cylinder and one friction
//! coefficient. A non-circular section (square timber, a bundle of wire ropes, an irregular
//! branch) is replaced by an equivalent circle, stated per object; the pinch's concentration on
//! corners, the strips pressing into the grooves between ropes, bark crushing, a branch's own
//! compliance, and wet or dusty surfaces are not modelled, and the table cannot say what they do.
//! The paper names only the steel pipe, branches and the steel wire rope, and gives no diameters
//! or forces for Fig. 4(b, c); the diameters and the other objects here are \[est\] stand-ins.

use std::fmt::Write as _;

use nalgebra::Vector3;
use perch_model::{GripCapacity, MechanismParams, Perch, State};
use rayon::prelude::*;

use super::pull_test::{TrialOutcome, TrialSetup, run_trial};
use super::{RIG_STEP, RigBody, WOOD_FRICTION, capacity_for_friction, mechanism_for};
use crate::error::{Error, Result};

/// An object's cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrossSection {
    /// A circle of the given diameter \[m\]: represented exactly.
    Circle(f64),
    /// A square of the given side \[m\]: not representable; the circle of equal perimeter
    /// (d = 4a/π) is used.
    Square(f64),
    /// Several wire ropes side by side, described (as the paper does) by the diameter of the
    /// circle they form in the closed strips \[m\]: that circle is used; the grooves are not.
    RopeBundle(f64),
    /// An irregular, roughly round section (a branch) of mean diameter \[m\]: used as a circle.
    Irregular(f64),
}

impl CrossSection {
    /// The diameter of the circle the model uses \[m\].
    #[must_use]
    pub fn equivalent_diameter(&self) -> f64 {
        match *self {
            CrossSection::Circle(d) | CrossSection::RopeBundle(d) | CrossSection::Irregular(d) => d,
            CrossSection::Square(a) => 4.0 * a / std::f64::consts::PI,
        }
    }

    /// Whether the model represents it exactly.
    #[must_use]
    pub fn is_exact(&self) -> bool {
        matches!(self, CrossSection::Circle(_))
    }

    /// A short description with the equivalent used.
    #[must_use]
    pub fn describe(&self) -> String {
        match *self {
            CrossSection::Circle(d) => format!("circle Ø{:.1} mm (exact)", d * 1e3),
            CrossSection::Square(a) => format!(
                "square {0:.0}×{0:.0} mm → equal-perimeter circle Ø{1:.1} mm",
                a * 1e3,
                self.equivalent_diameter() * 1e3
            ),
            CrossSection::RopeBundle(d) => {
                format!("rope bundle → enclosing circle Ø{:.1} mm", d * 1e3)
            }
            CrossSection::Irregular(d) => {
                format!("irregular → mean circle Ø{:.1} mm", d * 1e3)
            }
        }
    }
}

/// A perch object.
#[derive(Debug, Clone, PartialEq)]
pub struct PerchObject {
    /// Name.
    pub name: &'static str,
    /// Where it comes from: "Fig. 4b", "Fig. 4c", or "edge case" (not in the paper).
    pub group: &'static str,
    /// Friction coefficient of the strips' silicone on it.
    pub friction: f64,
    /// Where the friction value comes from.
    pub friction_source: &'static str,
    /// Its cross-section.
    pub section: CrossSection,
    /// What the paper reports for it.
    pub paper: &'static str,
}

/// The objects of the table.
///
/// Friction coefficients of silicone rubber on each surface are \[est\]: the paper gives none,
/// and only their ratio to the wooden specimens' ([`WOOD_FRICTION`]) enters the capacity.
#[must_use]
pub fn catalogue() -> Vec<PerchObject> {
    let fig4b = "perched (Fig. 4b; no diameter or force given)";
    let fig4c = "perched (Fig. 4c; no diameter or force given)";
    let unnamed = "perched (Fig. 4c names only the wire rope; this object is [est])";
    vec![
        PerchObject {
            name: "construction steel pipe",
            group: "Fig. 4b",
            friction: 0.45,
            friction_source: "[est] rubber on dry galvanised steel, 0.4–0.6",
            section: CrossSection::Circle(0.0483),
            paper: fig4b,
        },
        PerchObject {
            name: "branch, thin",
            group: "Fig. 4b",
            friction: 0.6,
            friction_source: "[est] rubber on dry bark, 0.5–0.8",
            section: CrossSection::Irregular(0.038),
            paper: fig4b,
        },
        PerchObject {
            name: "branch, medium",
            group: "Fig. 4b",
            friction: 0.6,
            friction_source: "[est] rubber on dry bark, 0.5–0.8",
            section: CrossSection::Irregular(0.050),
            paper: fig4b,
        },
        PerchObject {
            name: "branch, thick",
            group: "Fig. 4b",
            friction: 0.6,
            friction_source: "[est] rubber on dry bark, 0.5–0.8",
            section: CrossSection::Irregular(0.065),
            paper: fig4b,
        },
        PerchObject {
            name: "branch, smooth-barked, thickest",
            group: "Fig. 4b",
            friction: 0.5,
            friction_source: "[est] smooth bark ≈ planed wood",
            section: CrossSection::Irregular(0.080),
            paper: fig4b,
        },
        PerchObject {
            name: "steel wire rope (bundle)",
            group: "Fig. 4c",
            friction: 0.35,
            friction_source: "[est] rubber on lubricated steel wire, 0.25–0.45",
            section: CrossSection::RopeBundle(0.055),
            paper: fig4c,
        },
        PerchObject {
            name: "PVC pipe DN40",
            group: "Fig. 4c",
            friction: 0.4,
            friction_source: "[est] rubber on smooth PVC, 0.3–0.5",
            section: CrossSection::Circle(0.050),
            paper: unnamed,
        },
        PerchObject {
            name: "aluminium tube",
            group: "Fig. 4c",
            friction: 0.45,
            friction_source: "[est] rubber on dry aluminium, 0.4–0.6",
            section: CrossSection::Circle(0.040),
            paper: unnamed,
        },
        PerchObject {
            name: "square timber",
            group: "Fig. 4c",
            friction: WOOD_FRICTION,
            friction_source: "[est] planed wood, the reference",
            section: CrossSection::Square(0.040),
            paper: unnamed,
        },
        PerchObject {
            name: "cardboard tube",
            group: "Fig. 4c",
            friction: 0.55,
            friction_source: "[est] rubber on dry cardboard, 0.5–0.7",
            section: CrossSection::Circle(0.076),
            paper: unnamed,
        },
        PerchObject {
            name: "wooden dowel, thin",
            group: "edge case",
            friction: WOOD_FRICTION,
            friction_source: "[est] planed wood, the reference",
            section: CrossSection::Circle(0.025),
            paper: "— (below the paper's range)",
        },
        PerchObject {
            name: "wooden rod",
            group: "edge case",
            friction: WOOD_FRICTION,
            friction_source: "[est] planed wood, the reference",
            section: CrossSection::Circle(0.032),
            paper: "— (below the paper's 35 mm)",
        },
        PerchObject {
            name: "wooden post",
            group: "edge case",
            friction: WOOD_FRICTION,
            friction_source: "[est] planed wood, the reference",
            section: CrossSection::Circle(0.100),
            paper: "— (above the paper's 85 mm)",
        },
        PerchObject {
            name: "PTFE-sleeved rod",
            group: "edge case",
            friction: 0.15,
            friction_source: "[est] rubber on PTFE, 0.1–0.2",
            section: CrossSection::Circle(0.050),
            paper: "— (inside the range, slippery)",
        },
    ]
}

/// What happened to the drone on an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PerchOutcome {
    /// Still gripped after the hang.
    Held,
    /// The weight broke the grip.
    Slipped,
    /// The strips closed without gripping.
    NotClosed,
}

impl PerchOutcome {
    /// Lower-case name.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            PerchOutcome::Held => "held",
            PerchOutcome::Slipped => "slipped",
            PerchOutcome::NotClosed => "not closed",
        }
    }
}

/// One object's result.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectResult {
    /// The object.
    pub object: PerchObject,
    /// Perched under the weight.
    pub outcome: PerchOutcome,
    /// Simulated pull-out force (peak hold of a nominal pull test at 5 mm/s) \[N\].
    pub pull_out: f64,
    /// The model's static capacity F(d) at the object's friction \[N\].
    pub static_capacity: f64,
    /// Pull-out over the drone's weight \[-\].
    pub margin: f64,
    /// Largest joint load while hanging \[N\].
    pub peak_load: f64,
    /// The smallest friction coefficient at which the static capacity F(d) holds the weight
    /// (`None` when no friction does: the strips cannot pinch a section at most d₀ thick).
    pub friction_to_hold: Option<f64>,
}

/// The smallest friction coefficient μ in (0.01, 5) at which the static capacity F(d; μ) of the
/// paper's model reaches `weight` on a perch of `diameter` \[m\] (bisection; F grows with μ).
#[must_use]
pub fn friction_to_hold(diameter: f64, weight: f64) -> Option<f64> {
    let holds = |mu: f64| super::static_capacity(diameter, mu) >= weight;
    let (mut lo, mut hi) = (0.01, 5.0);
    if !holds(hi) {
        return None;
    }
    if holds(lo) {
        return Some(lo);
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The spin-down and hang: the thrust fraction winds from 1 to 0 over this \[s\] …
pub const SPIN_DOWN: f64 = 1.0;
/// … then the drone hangs for this long \[s\].
pub const HANG: f64 = 2.0;

/// Perches on `object` under the drone's weight and runs its pull test.
///
/// # Errors
/// An invalid object (friction, diameter) or mechanism error.
pub fn run_object(object: &PerchObject, params: &MechanismParams) -> Result<ObjectResult> {
    let d = object.section.equivalent_diameter();
    let perch = Perch::horizontal_y(d).map_err(|e| Error::model("perch", e))?;
    let mut mech = mechanism_for(params, object.friction)?;
    let weight = params.weight();
    let dt = RIG_STEP;
    let mut body = RigBody::below(params.drone_mass, &perch, 0.010, 0.0);
    mech.trigger()
        .map_err(|e| Error::model("mechanism trigger", e))?;
    let mut wrench = mech
        .wrench(&body.kinematics(perch))
        .map_err(|e| Error::model("mechanism trigger", e))?;
    let mut t = 0.0;
    let mut peak_load: f64 = 0.0;
    // Hover until the strips have closed and pinched, then spin down and hang.
    let settle = params.trigger_latency + 0.1 + params.pinch_time;
    let end = settle + SPIN_DOWN + HANG;
    let outcome = loop {
        let thrust_fraction = ((t - settle) / SPIN_DOWN).clamp(0.0, 1.0);
        let gravity = Vector3::new(0.0, 0.0, -weight * thrust_fraction);
        body.advance(&(wrench.force + gravity), dt);
        t += dt;
        wrench = mech
            .step(dt, &body.kinematics(perch))
            .map_err(|e| Error::model("mechanism step", e))?;
        peak_load = peak_load.max(mech.load());
        match mech.state() {
            State::FreeClosed => break PerchOutcome::NotClosed,
            State::Slipped => break PerchOutcome::Slipped,
            _ if t >= end => {
                break if mech.state() == State::Gripped {
                    PerchOutcome::Held
                } else {
                    PerchOutcome::NotClosed
                };
            }
            _ => {}
        }
    };
    let pull = run_trial(
        &TrialSetup::nominal(d, object.friction),
        0.005,
        2.0e4,
        params,
    )?;
    let pull_out = if pull.outcome == TrialOutcome::NotGripped {
        0.0
    } else {
        pull.peak_force
    };
    Ok(ObjectResult {
        object: object.clone(),
        outcome,
        pull_out,
        static_capacity: capacity_for_friction(object.friction)?.capacity(d),
        margin: pull_out / weight,
        peak_load,
        friction_to_hold: friction_to_hold(d, weight),
    })
}

/// Every object of `objects`, in parallel, in order.
///
/// # Errors
/// The first object's error.
pub fn run_all(objects: &[PerchObject], params: &MechanismParams) -> Result<Vec<ObjectResult>> {
    objects.par_iter().map(|o| run_object(o, params)).collect()
}

/// The table as CSV (fixed formatting).
#[must_use]
pub fn table_csv(results: &[ObjectResult]) -> String {
    let mut out = String::from(
        "object,group,friction,friction_source,section,model_diameter_mm,exact_section,outcome,pull_out_n,static_capacity_n,margin,peak_hang_load_n,friction_to_hold,paper\n",
    );
    for r in results {
        let o = &r.object;
        let _ = writeln!(
            out,
            "{},{},{:.3},\"{}\",\"{}\",{:.2},{},{},{:.3},{:.3},{:.4},{:.3},{},\"{}\"",
            o.name,
            o.group,
            o.friction,
            o.friction_source,
            o.section.describe(),
            o.section.equivalent_diameter() * 1e3,
            o.section.is_exact(),
            r.outcome.slug(),
            r.pull_out,
            r.static_capacity,
            r.margin,
            r.peak_load,
            r.friction_to_hold
                .map_or_else(String::new, |m| format!("{m:.4}")),
            o.paper
        );
    }
    out
}

/// The table as Markdown (what the README shows).
#[must_use]
pub fn table_markdown(results: &[ObjectResult], weight: f64) -> String {
    let mut out = format!(
        "Perching under the drone's weight ({weight:.2} N): held / slipped / not closed; margin = simulated pull-out / weight; μ to hold = the smallest friction at which the model's static F(d) reaches the weight\n\n\
         | object | group | μ (source) | section (model) | result | pull-out [N] | margin | μ to hold | paper |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
    for r in results {
        let o = &r.object;
        let _ = writeln!(
            out,
            "| {} | {} | {:.2} ({}) | {} | **{}** | {:.1} | {:.2} | {} | {} |",
            o.name,
            o.group,
            o.friction,
            o.friction_source,
            o.section.describe(),
            r.outcome.slug(),
            r.pull_out,
            r.margin,
            r.friction_to_hold
                .map_or_else(|| "none".to_string(), |m| format!("{m:.2}")),
            o.paper
        );
    }
    out
}
