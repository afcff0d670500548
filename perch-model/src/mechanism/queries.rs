//! The mechanism's queries and the kinematics helper.

use nalgebra::{RealField, UnitQuaternion, Vector3};

use super::{Mechanism, max, min};
use crate::capacity::GripCapacity;
use crate::geometry::{Perch, RelativeKinematics};
use crate::laws::GripPoint;
use crate::outcome::CaptureOutcome;
use crate::state::State;

impl<T: RealField + Copy, C: GripCapacity<T>> Mechanism<T, C> {
    // ----------------------------------------------------------------------------- helpers, queries

    /// The mount point's kinematics from the centre-of-mass state: p_m = p + R r,
    /// v_m = v + R(ω × r), with r the mount point in the body frame. `com_position` is measured
    /// from a fixed point on the perch axis and, like `com_velocity`, in the world frame;
    /// `angular_velocity` is in the body frame.
    pub fn kinematics(
        &self,
        perch: Perch<T>,
        com_position: Vector3<T>,
        com_velocity: Vector3<T>,
        attitude: UnitQuaternion<T>,
        angular_velocity: Vector3<T>,
    ) -> RelativeKinematics<T> {
        let r = self.config.mount;
        RelativeKinematics {
            perch,
            position: com_position + attitude * r,
            velocity: com_velocity + attitude * angular_velocity.cross(&r),
            attitude,
            angular_velocity,
        }
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Closure fraction s ∈ \[0, 1\] (0 open, d₀/d on a perch of diameter d, 1 fully coiled).
    pub fn closure_fraction(&self) -> T {
        self.s
    }

    /// Time from the last `trigger()` to contact with the perch \[s\] (latency included); `None`
    /// before a contact and after a miss.
    pub fn closure_time(&self) -> Option<T> {
        self.closure_time
    }

    /// The grip capacity available now \[N\]: F(d) scaled by the pinch build-up in `Gripped`,
    /// ramping linearly to 0 over the reel time in `Opening`, 0 when not holding.
    pub fn capacity_now(&self) -> T {
        match self.grip.filter(|g| g.holding) {
            Some(g) => match self.state {
                State::Gripped => {
                    g.full_capacity * min(T::one(), self.phase_time / self.config.pinch_time)
                }
                State::Opening => {
                    g.full_capacity
                        * max(
                            T::zero(),
                            T::one() - self.phase_time / self.config.reel_time,
                        )
                }
                _ => T::zero(),
            },
            None => T::zero(),
        }
    }

    /// The capacity model's F(d) \[N\] for a perch of `diameter` \[m\].
    pub fn capacity(&self, diameter: T) -> T {
        self.model.capacity(diameter)
    }

    /// The capacity model.
    pub fn capacity_model(&self) -> &C {
        &self.model
    }

    /// Whether the joint holds the airframe (`Gripped`, or `Opening` before the grip let go).
    pub fn is_holding(&self) -> bool {
        self.grip.is_some_and(|g| g.holding)
    }

    /// Diameter of the gripped perch \[m\] while the strips are around it.
    pub fn grip_diameter(&self) -> Option<T> {
        self.grip.map(|g| g.diameter)
    }

    /// Magnitude of the joint force at the end of the last step \[N\] (0 when not holding).
    pub fn load(&self) -> T {
        self.load
    }

    /// Time spent in the current state \[s\] (in `Gripped`: since contact).
    pub fn time_in_state(&self) -> T {
        self.phase_time
    }

    /// Time the reel takes to open the strips \[s\].
    pub fn reel_time(&self) -> T {
        self.config.reel_time
    }

    /// The drone's weight m g \[N\].
    pub fn weight(&self) -> T {
        self.config.weight
    }

    /// Mount point in the body frame \[m\].
    pub fn mount_point(&self) -> Vector3<T> {
        self.config.mount
    }

    /// Kelvin–Voigt contact damping solved from the restitution \[N·s/m\].
    pub fn contact_damping(&self) -> T {
        self.config.contact_damping
    }

    /// The gap between the mount point and the perch surface when the strips captured it \[m\]
    /// (negative: the mount point was pressed into the surface); `None` before a capture of the
    /// current closure (cleared by `trigger()`).
    pub fn capture_gap(&self) -> Option<T> {
        self.capture_gap
    }

    /// Whether the last closure missed the perch: the strips passed the perch's d₀/d without
    /// wrapping it (out of reach, on the wrong side or misaligned) and closed on air. Cleared by
    /// `trigger()`.
    pub fn missed_perch(&self) -> bool {
        self.missed
    }

    /// The angle the slipping grip has slid about the perch axis since the capture \[rad\]
    /// (positive about the perch axis as [`Perch::axis`] points; always 0 with
    /// [`GripJoint::Clamp`](crate::GripJoint::Clamp)).
    pub fn slip_angle(&self) -> T {
        self.slip_angle
    }

    /// The slip torque about the perch axis available now, μ·F·d/2 with F the capacity
    /// available now ([`capacity_now`](Self::capacity_now)) \[N·m\]; 0 when not holding.
    pub fn slip_torque(&self) -> T {
        match self.grip.filter(|g| g.holding) {
            Some(g) => self.slip_torque_of(&g),
            None => T::zero(),
        }
    }

    /// Where the grip holds while the strips are around the perch: its anchor (on the perch
    /// surface with [`CaptureRule::OnSurface`](crate::CaptureRule::OnSurface)), normal, axis and
    /// reference attitude (turned about the axis as a slipping grip slides).
    pub fn grip_point(&self) -> Option<GripPoint<T>> {
        self.grip.map(|g| g.point)
    }

    /// How the last closure ended: [`CaptureOutcome::Captured`] with the gap at arrival, or
    /// [`CaptureOutcome::Missed`] (the strips closed on air) with the gap and the
    /// [`MissReason`](crate::MissReason); `None` while closing and before the first trigger
    /// (cleared by `trigger()`). Unlike [`missed_perch`](Self::missed_perch) it also reports
    /// a perch too thin to pinch ([`MissReason::TooThin`](crate::MissReason::TooThin)).
    pub fn capture_outcome(&self) -> Option<CaptureOutcome<T>> {
        self.outcome
    }
}
