//! The perch as a body: a rigid (fixed) perch or a branch's tip, whose state the harness
//! integrates together with the airframe's, and the frame change that lets the
//! [`Mechanism`](crate::Mechanism) see the moving tip as a perch at rest.
//!
//! **Model.** The branch's tip has two bending deflections δ₁, δ₂ \[m\] (along the two unit
//! directions b₁, b₂ normal to the branch's axis a, b₁ the one nearest to world +z), a twist φ
//! \[rad\] about a, and their rates. In each bending plane the tip's flexibility matrix
//! ([`BranchFigures::flexibility`]) inverted is the stiffness `EI/L³·[[12, −6L], [−6L, 4L²]]`;
//! the lumped model carries the tip mass m_eff on the deflection and no rotary inertia on the
//! slope, so the slope is condensed statically (the moment balance at the tip):
//!
//! ```text
//! m_eff δ̈ᵢ = Pᵢ + (3/2L)·Mᵢ − k δᵢ − c δ̇ᵢ,      θᵢ = (3/2L)·δᵢ + (L/4EI)·Mᵢ,
//! J_tip φ̈ = T − (GJ/L) φ − c_t φ̇,
//! ```
//!
//! with k = 3EI/L³, c = 2ζ√(k m_eff), c_t = 2ζ√((GJ/L) J_tip), Pᵢ = F·bᵢ the applied tip load,
//! Mᵢ = M·(a × bᵢ) the applied moment turning the tip toward +bᵢ and T = M·a the torque about
//! the axis. Statically this is the flexibility matrix exactly (δ = PL³/3EI + ML²/2EI,
//! θ = PL²/2EI + ML/EI); dynamically the bending mode is √(k/m_eff). The state is measured from
//! the branch's rest under its own weight, so gravity on the tip mass does not enter. The axis a
//! points from the trunk to the tip (the slope's sign depends on it).
//!
//! A rigid perch is the same interface with a tip that never moves: its derivative is zero and
//! its pose the identity.

use nalgebra::{Quaternion, RealField, SVector, Unit, UnitQuaternion, Vector2, Vector3};

use crate::branch::{Branch, BranchFigures};
use crate::checks::{bounded, conv, direction_and_length, finite, load_in_range, positive};
use crate::error::Error;
use crate::geometry::{MAX_DIAMETER, MechanismWrench, Perch, RelativeKinematics};

/// What kind of perch the mechanism grips.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PerchKind {
    /// A fixed rigid bar (the paper's construction steel pipe) of the given diameter \[m\]:
    /// the tip does not move.
    Rigid {
        /// Diameter \[m\], in (0, [`MAX_DIAMETER`]].
        diameter: f64,
    },
    /// A branch: a compliant cantilever whose tip moves under the grip's wrench.
    Branch(Branch),
}

impl PerchKind {
    /// The perch's diameter \[m\].
    pub fn diameter(&self) -> f64 {
        match self {
            PerchKind::Rigid { diameter } => *diameter,
            PerchKind::Branch(b) => b.diameter,
        }
    }
}

/// The state of a branch's tip (all zero for a rigid perch, and at rest).
///
/// Deflections along b₁, b₂ \[m\], twist about the axis \[rad\] and their rates \[m/s,
/// rad/s\]; see the [module docs](self). A derivative ([`PerchBody::derivative`]) has the same
/// shape, each field the rate of the state's field.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TipState<T: RealField + Copy> {
    /// Bending deflections (δ₁, δ₂) \[m\].
    pub deflection: Vector2<T>,
    /// Twist φ about the branch's axis \[rad\].
    pub twist: T,
    /// Deflection rates \[m/s\].
    pub deflection_rate: Vector2<T>,
    /// Twist rate \[rad/s\].
    pub twist_rate: T,
}

impl<T: RealField + Copy> TipState<T> {
    /// The tip at rest in its equilibrium.
    pub fn rest() -> Self {
        Self::from_vector(&SVector::zeros())
    }

    /// The state as `[δ₁, δ₂, φ, δ̇₁, δ̇₂, φ̇]`, for a harness that stacks it with the
    /// airframe's state in one integrator.
    pub fn to_vector(&self) -> SVector<T, 6> {
        SVector::<T, 6>::new(
            self.deflection.x,
            self.deflection.y,
            self.twist,
            self.deflection_rate.x,
            self.deflection_rate.y,
            self.twist_rate,
        )
    }

    /// The state from `[δ₁, δ₂, φ, δ̇₁, δ̇₂, φ̇]`.
    pub fn from_vector(v: &SVector<T, 6>) -> Self {
        Self {
            deflection: Vector2::new(v[0], v[1]),
            twist: v[2],
            deflection_rate: Vector2::new(v[3], v[4]),
            twist_rate: v[5],
        }
    }

    /// `self + h·rate`, field by field (an integrator's stage).
    pub fn add_scaled(&self, rate: &Self, h: T) -> Self {
        Self::from_vector(&(self.to_vector() + rate.to_vector() * h))
    }

    fn check(&self) -> Result<(), Error> {
        bounded(&self.to_vector(), "tip_state")
    }
}

/// The branch's coefficients in `T`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TipCoeffs<T: RealField + Copy> {
    mass: T,
    stiffness: T,
    damping: T,
    slope_per_deflection: T,
    slope_per_moment: T,
    torsion_inertia: T,
    torsion_stiffness: T,
    torsion_damping: T,
}

/// A perch as a body: its kind, its axis and bending directions, and (for a branch) the tip's
/// coefficients, converted once to `T`.
///
/// ```
/// use nalgebra::Vector3;
/// use perch_model::{Branch, PerchBody, PerchKind, TipState};
///
/// // A 35 mm branch, 1.2 m long, along world y; the hanging drone's weight at the tip.
/// let body = PerchBody::<f64>::new(PerchKind::Branch(Branch::wooden(0.035, 1.2)), [0.0, 1.0, 0.0])?;
/// let weight = Vector3::new(0.0, 0.0, -26.49);
/// let mut tip = TipState::rest();
/// let h = 1e-4;
/// for _ in 0..100_000 {
///     // Semi-implicit Euler here for brevity; the mission integrates it with the vehicle (RK4).
///     let rate = body.derivative(&tip, &weight, &Vector3::zeros())?;
///     tip.deflection_rate += rate.deflection_rate * h;
///     tip.deflection += tip.deflection_rate * h;
/// }
/// // It settles at the static sag P/k = 20.7 mm (b₁ is world +z, so the sag is negative).
/// assert!((tip.deflection.x + 0.0207).abs() < 2e-4);
/// let pose = body.pose(&tip, &Vector3::zeros())?;
/// assert!((pose.position().z - tip.deflection.x).abs() < 1e-12);
/// # Ok::<(), perch_model::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerchBody<T: RealField + Copy> {
    kind: PerchKind,
    perch: Perch<T>,
    axis: Unit<Vector3<T>>,
    bend: [Unit<Vector3<T>>; 2],
    tip: Option<TipCoeffs<T>>,
}

impl<T: RealField + Copy> PerchBody<T> {
    /// A perch of `kind` whose axis points along `axis` (world frame, any length; for a branch
    /// from the trunk to the tip).
    ///
    /// # Errors
    /// What [`Branch::validate`] refuses; for a rigid perch what [`Perch::new`] refuses for its
    /// diameter; [`Error::NonFinite`]`("perch_axis")` or [`Error::ZeroVector`]`("perch_axis")`.
    pub fn new(kind: PerchKind, axis: [f64; 3]) -> Result<Self, Error> {
        let tip = match kind {
            PerchKind::Rigid { diameter } => {
                positive(diameter, "diameter")?;
                if diameter > MAX_DIAMETER {
                    return Err(Error::OutOfRange("diameter"));
                }
                None
            }
            PerchKind::Branch(b) => Some(Self::tip_coeffs(&b.figures()?)),
        };
        for x in axis {
            finite(x, "perch_axis")?;
        }
        let axis = nalgebra::Vector3::from(axis);
        if axis.amax() == 0.0 {
            return Err(Error::ZeroVector("perch_axis"));
        }
        let (a, _) = direction_and_length(&axis);
        let up = nalgebra::Vector3::z();
        let vertical = up - a * a.dot(&up);
        // Within 1e-6 of vertical, the first bending direction is the world x axis instead.
        let b1 = if vertical.norm() > 1e-6 {
            vertical.normalize()
        } else {
            let x = nalgebra::Vector3::x();
            (x - a * a.dot(&x)).normalize()
        };
        let b2 = a.cross(&b1);
        let to_t = |v: nalgebra::Vector3<f64>| {
            Unit::new_unchecked(Vector3::new(conv::<T>(v.x), conv(v.y), conv(v.z)))
        };
        let axis_t = to_t(a);
        Ok(Self {
            kind,
            perch: Perch::new(conv(kind.diameter()), axis_t.into_inner())?,
            axis: axis_t,
            bend: [to_t(b1), to_t(b2)],
            tip,
        })
    }

    fn tip_coeffs(f: &BranchFigures) -> TipCoeffs<T> {
        let l = f.length();
        TipCoeffs {
            mass: conv(f.tip_mass()),
            stiffness: conv(f.bending_stiffness()),
            damping: conv(f.bending_damping()),
            slope_per_deflection: conv(1.5 / l),
            slope_per_moment: conv(l / (4.0 * f.flexural_rigidity())),
            torsion_inertia: conv(f.tip_polar_inertia()),
            torsion_stiffness: conv(f.torsion_stiffness()),
            torsion_damping: conv(f.torsion_damping()),
        }
    }

    /// The kind of perch.
    pub fn kind(&self) -> PerchKind {
        self.kind
    }

    /// The perch at rest, as the [`Mechanism`](crate::Mechanism) sees it in the tip's frame
    /// (its axis is [`axis`](Self::axis)).
    pub fn perch(&self) -> Perch<T> {
        self.perch
    }

    /// The unit axis a (world frame; for a branch, from the trunk to the tip).
    pub fn axis(&self) -> Unit<Vector3<T>> {
        self.axis
    }

    /// The bending directions b₁ (the one nearest world +z; world x for a vertical axis) and
    /// b₂ = a × b₁, unit, world frame.
    pub fn bending_directions(&self) -> [Unit<Vector3<T>>; 2] {
        self.bend
    }

    /// Whether the tip moves (a branch) or not (a rigid perch).
    pub fn is_compliant(&self) -> bool {
        self.tip.is_some()
    }

    /// The tip's state derivative under the `force` \[N\] and `moment` \[N·m\] applied to the
    /// tip (world frame, the moment about the tip point; what the mechanism's wrench puts on
    /// the perch: [`TipPose::reaction`]). Zero for a rigid perch. See the [module docs](self)
    /// for the equations.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming `tip_state` (a component beyond
    /// ±[`MAX_KINEMATIC`](crate::MAX_KINEMATIC)), `force` or `moment` (a component beyond
    /// ±[`MAX_TIP_LOAD`](crate::MAX_TIP_LOAD)).
    pub fn derivative(
        &self,
        state: &TipState<T>,
        force: &Vector3<T>,
        moment: &Vector3<T>,
    ) -> Result<TipState<T>, Error> {
        state.check()?;
        load_in_range(force, "force")?;
        load_in_range(moment, "moment")?;
        let Some(k) = self.tip else {
            return Ok(TipState::rest());
        };
        let a = self.axis.into_inner();
        let mut acc = Vector2::zeros();
        for i in 0..2 {
            let b = self.bend[i].into_inner();
            // The moment's share of the condensed load, (3/2L)·Mᵢ: the same 3/2L as the slope's.
            let load = force.dot(&b) + moment.dot(&a.cross(&b)) * k.slope_per_deflection;
            acc[i] =
                (load - k.stiffness * state.deflection[i] - k.damping * state.deflection_rate[i])
                    / k.mass;
        }
        let torque = moment.dot(&a);
        let twist_acc =
            (torque - k.torsion_stiffness * state.twist - k.torsion_damping * state.twist_rate)
                / k.torsion_inertia;
        Ok(TipState {
            deflection: state.deflection_rate,
            twist: state.twist_rate,
            deflection_rate: acc,
            twist_rate: twist_acc,
        })
    }

    /// The tip's pose for `state` under the applied `moment` (world frame, about the tip
    /// point; the slope's static share L/4EI·M, below 10⁻³ rad per N·m for the paper's
    /// branches: pass the last step's moment, or zero). The identity for a rigid perch.
    ///
    /// # Errors
    /// As [`PerchBody::derivative`] for `state` and `moment`.
    pub fn pose(&self, state: &TipState<T>, moment: &Vector3<T>) -> Result<TipPose<T>, Error> {
        state.check()?;
        load_in_range(moment, "moment")?;
        let Some(k) = self.tip else {
            return Ok(TipPose::fixed());
        };
        let a = self.axis.into_inner();
        let [b1, b2] = self.bend.map(Unit::into_inner);
        let position = b1 * state.deflection.x + b2 * state.deflection.y;
        let velocity = b1 * state.deflection_rate.x + b2 * state.deflection_rate.y;
        let mut rotation = a * state.twist;
        let mut angular_velocity = a * state.twist_rate;
        for (i, b) in [b1, b2].iter().enumerate() {
            let n = a.cross(b);
            let slope =
                k.slope_per_deflection * state.deflection[i] + k.slope_per_moment * moment.dot(&n);
            rotation += n * slope;
            angular_velocity += n * (k.slope_per_deflection * state.deflection_rate[i]);
        }
        let half: T = conv(0.5);
        let attitude =
            UnitQuaternion::new_normalize(Quaternion::from_parts(T::one(), rotation * half));
        Ok(TipPose {
            position,
            velocity,
            attitude,
            angular_velocity,
        })
    }
}

/// The pose of a perch's tip: its displacement, velocity, attitude and angular velocity, world
/// frame, from its rest (the identity for a rigid perch). Built by [`PerchBody::pose`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TipPose<T: RealField + Copy> {
    position: Vector3<T>,
    velocity: Vector3<T>,
    attitude: UnitQuaternion<T>,
    angular_velocity: Vector3<T>,
}

impl<T: RealField + Copy> TipPose<T> {
    /// The pose of a tip at rest (a rigid perch).
    pub fn fixed() -> Self {
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// Displacement of the tip point from its rest \[m\] (world frame).
    pub fn position(&self) -> Vector3<T> {
        self.position
    }

    /// Velocity of the tip point \[m/s\] (world frame).
    pub fn velocity(&self) -> Vector3<T> {
        self.velocity
    }

    /// Rotation of the tip from its rest (maps tip-frame vectors to world vectors).
    pub fn attitude(&self) -> UnitQuaternion<T> {
        self.attitude
    }

    /// Angular velocity of the tip \[rad/s\] (world frame).
    pub fn angular_velocity(&self) -> Vector3<T> {
        self.angular_velocity
    }

    /// The airframe's kinematics relative to the moving tip, in the tip's frame: what the
    /// [`Mechanism`](crate::Mechanism) is stepped with, so that the perch it sees
    /// ([`PerchBody::perch`]) is at rest. `world` is the mount point's kinematics relative to
    /// the tip's rest point in the world frame ([`Mechanism::kinematics`](crate::Mechanism::kinematics)
    /// with the perch at rest): `p' = Rᵀ(p − u)`, `v' = Rᵀ(v − u̇ − ω_t × (p − u))`,
    /// `q' = R⁻¹q`, `ω' = ω − q⁻¹ω_t` (body frame).
    ///
    /// # Errors
    /// What [`RelativeKinematics::validate`] refuses of `world`, and of the result.
    pub fn relative(&self, world: &RelativeKinematics<T>) -> Result<RelativeKinematics<T>, Error> {
        world.validate()?;
        let r = world.position - self.position;
        let v = world.velocity - self.velocity - self.angular_velocity.cross(&r);
        let attitude = self.attitude.inverse() * world.attitude;
        let kin = RelativeKinematics {
            perch: world.perch,
            position: self.attitude.inverse_transform_vector(&r),
            velocity: self.attitude.inverse_transform_vector(&v),
            attitude: UnitQuaternion::new_normalize(attitude.into_inner()),
            angular_velocity: world.angular_velocity
                - world
                    .attitude
                    .inverse_transform_vector(&self.angular_velocity),
        };
        kin.validate()?;
        Ok(kin)
    }

    /// A wrench in the tip's frame (the mechanism's, stepped with [`relative`](Self::relative)
    /// kinematics) in the world frame: both vectors rotated by the tip's attitude.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming `force` or `moment` beyond
    /// ±[`MAX_TIP_LOAD`](crate::MAX_TIP_LOAD).
    pub fn to_world(&self, wrench: &MechanismWrench<T>) -> Result<MechanismWrench<T>, Error> {
        load_in_range(&wrench.force, "force")?;
        load_in_range(&wrench.torque, "moment")?;
        Ok(MechanismWrench {
            force: self.attitude * wrench.force,
            torque: self.attitude * wrench.torque,
        })
    }

    /// The reaction on the tip of a world-frame wrench on the airframe (force at the mount
    /// point, torque a couple): force −F and moment −τ − (p − u) × F about the tip point,
    /// with `mount_position` p the mount point relative to the tip's rest point (world frame).
    /// Pass the pair to [`PerchBody::derivative`].
    ///
    /// # Errors
    /// As [`to_world`](Self::to_world) for the wrench; [`Error::NonFinite`] or
    /// [`Error::OutOfRange`]`("position")` for a `mount_position` beyond
    /// ±[`MAX_KINEMATIC`](crate::MAX_KINEMATIC).
    pub fn reaction(
        &self,
        wrench: &MechanismWrench<T>,
        mount_position: &Vector3<T>,
    ) -> Result<(Vector3<T>, Vector3<T>), Error> {
        load_in_range(&wrench.force, "force")?;
        load_in_range(&wrench.torque, "moment")?;
        bounded(mount_position, "position")?;
        let arm = mount_position - self.position;
        Ok((-wrench.force, -wrench.torque - arm.cross(&wrench.force)))
    }
}
