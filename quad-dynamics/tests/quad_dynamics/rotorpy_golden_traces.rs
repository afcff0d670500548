//! Golden traces from a peer simulator: RotorPy 3.0.0's `Multirotor` configured as the paper drone
//! (`scripts/rotorpy_golden.py`, run by hand; its output is committed under `tests/data/`).
//!
//! Each trace is 3 s of an open-loop rotor command profile from hover (hover, roll doublet, yaw
//! step, collective step, sines on all rotors) with drag off (`aero=False`) or on (`aero=True`:
//! ‖v‖ C v parasitic drag, rotor H-force k_d |ω_i| v_hub,⊥ at each hub on v_a + ω × r_i, in a
//! constant (3, 4, 0.5) m/s wind), plus one drag-on run with RotorPy's vertical inflow term k_z.
//! Rows are 10 ms apart; row k has the state at t_k and the command held over \[t_k, t_k + 10 ms).
//! The test replays the commands through [`Quadrotor::step`] (10 ms = 10 RK4 sub-steps of 1 ms),
//! free-running from the first row, and compares every row with error
//! |x − x_peer| / max(|x_peer|, 1 unit) per state component (m, m/s, quaternion, rad/s).
//!
//! **Integrator.** RotorPy's own `step` integrates with scipy's adaptive `solve_ivp`, which cannot
//! be reproduced bit for bit. The script therefore integrates RotorPy's state derivative
//! (`Multirotor._s_dot_fn`, the model itself) with the crate's scheme: classic RK4 at 1 kHz, the
//! quaternion renormalised and the rotor speeds clipped after each step. The same script runs
//! RotorPy's `step` with DOP853 at rtol = atol = 1e-12 and reports the RK4 trace within 1.4e-9 rad/s
//! and 5.2e-10 m of it on every profile, so the traces are also RotorPy's exact solution to that
//! accuracy.
//!
//! **Motor model.** RotorPy has one motor time constant; the paper drone's 70 ms spin-down cannot
//! be expressed there, so the replay sets spin-down = spin-up = 40 ms (see
//! [`QuadParams::motor_time_constant_down`]).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use nalgebra::{SVector, UnitQuaternion, Vector3, Vector4};
use quad_dynamics::{ParasiticDragLaw, QuadParams, Quadrotor, RigidBodyState};
use test_support::edited;

/// Agreement with drag off (`aero=False`): thrust, yaw reaction, rotor lag, rigid body.
const TOL_DRAG_OFF: f64 = 1e-9;
/// Agreement with drag on (parasitic ‖v‖ C v, rotor drag at the hubs, constant wind).
const TOL_DRAG_ON: f64 = 1e-6;

const PARAMS: &str = include_str!("../data/rotorpy_params.csv");

/// (name, CSV, drag on, with k_z, tolerance in f64).
const TRACES: [(&str, &str, bool, bool, f64); 11] = [
    (
        "hover_drag_off",
        include_str!("../data/rotorpy_hover_drag_off.csv"),
        false,
        false,
        TOL_DRAG_OFF,
    ),
    (
        "roll_doublet_drag_off",
        include_str!("../data/rotorpy_roll_doublet_drag_off.csv"),
        false,
        false,
        TOL_DRAG_OFF,
    ),
    (
        "yaw_step_drag_off",
        include_str!("../data/rotorpy_yaw_step_drag_off.csv"),
        false,
        false,
        TOL_DRAG_OFF,
    ),
    (
        "collective_step_drag_off",
        include_str!("../data/rotorpy_collective_step_drag_off.csv"),
        false,
        false,
        TOL_DRAG_OFF,
    ),
    (
        "sines_drag_off",
        include_str!("../data/rotorpy_sines_drag_off.csv"),
        false,
        false,
        TOL_DRAG_OFF,
    ),
    (
        "hover_drag_on",
        include_str!("../data/rotorpy_hover_drag_on.csv"),
        true,
        false,
        TOL_DRAG_ON,
    ),
    (
        "roll_doublet_drag_on",
        include_str!("../data/rotorpy_roll_doublet_drag_on.csv"),
        true,
        false,
        TOL_DRAG_ON,
    ),
    (
        "yaw_step_drag_on",
        include_str!("../data/rotorpy_yaw_step_drag_on.csv"),
        true,
        false,
        TOL_DRAG_ON,
    ),
    (
        "collective_step_drag_on",
        include_str!("../data/rotorpy_collective_step_drag_on.csv"),
        true,
        false,
        TOL_DRAG_ON,
    ),
    (
        "sines_drag_on",
        include_str!("../data/rotorpy_sines_drag_on.csv"),
        true,
        false,
        TOL_DRAG_ON,
    ),
    (
        "sines_drag_on_kz",
        include_str!("../data/rotorpy_sines_drag_on_kz.csv"),
        true,
        true,
        TOL_DRAG_ON,
    ),
];

/// Columns: t, cmd0..3, p, v, q (i, j, k, w), ω, rotor0..3.
const COLUMNS: usize = 22;

fn rows(csv: &str) -> Vec<[f64; COLUMNS]> {
    csv.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            v.try_into().unwrap()
        })
        .collect()
}

fn param(name: &str) -> f64 {
    PARAMS
        .lines()
        .find_map(|l| l.strip_prefix(name).and_then(|r| r.strip_prefix(',')))
        .unwrap_or_else(|| panic!("{name} missing from rotorpy_params.csv"))
        .parse()
        .unwrap()
}

/// The paper drone as RotorPy was configured (one motor constant; drag per `drag_on`).
fn peer_params(drag_on: bool, with_kz: bool) -> QuadParams {
    let p = QuadParams::paper_drone();
    let mut q = edited(p, |p| p.motor_time_constant_down = p.motor_time_constant_up);
    if !drag_on {
        q.parasitic_drag = [0.0; 3];
        q.rotor_drag = 0.0;
    }
    if with_kz {
        q.rotor_inflow_drag = param("rotor_inflow_drag_kz_variant");
    }
    q
}

fn wind(drag_on: bool) -> Vector3<f64> {
    if drag_on {
        Vector3::new(param("wind_on0"), param("wind_on1"), param("wind_on2"))
    } else {
        Vector3::zeros()
    }
}

fn state_of<T: nalgebra::RealField + Copy>(r: &[f64; COLUMNS]) -> RigidBodyState<T> {
    let c = nalgebra::convert::<f64, T>;
    RigidBodyState {
        position: Vector3::new(c(r[5]), c(r[6]), c(r[7])),
        velocity: Vector3::new(c(r[8]), c(r[9]), c(r[10])),
        attitude: UnitQuaternion::new_normalize(nalgebra::Quaternion::from(Vector4::new(
            c(r[11]),
            c(r[12]),
            c(r[13]),
            c(r[14]),
        ))),
        body_rate: Vector3::new(c(r[15]), c(r[16]), c(r[17])),
        rotor_speed: SVector::from([c(r[18]), c(r[19]), c(r[20]), c(r[21])]),
    }
}

/// Free-running replay; the largest per-component error over the trace and where it occurred.
fn replay<T: nalgebra::RealField + Copy + Into<f64>>(
    params: QuadParams,
    csv: &str,
    wind: Vector3<f64>,
) -> (f64, usize, usize) {
    let c = nalgebra::convert::<f64, T>;
    let quad = Quadrotor::<T>::new(params).unwrap();
    let data = rows(csv);
    assert_eq!(data.len(), 301, "3 s at 10 ms");
    let wind = wind.map(c);
    let mut state = state_of::<T>(&data[0]);
    let mut worst = (0.0_f64, 0, 0);
    for k in 0..data.len() - 1 {
        let r = &data[k];
        let cmd = SVector::from([c(r[1]), c(r[2]), c(r[3]), c(r[4])]);
        let dt = data[k + 1][0] - r[0];
        let (next, report) = quad.step(
            &state,
            &quad_dynamics::Inputs::rotors(cmd),
            &wind,
            c(r[0]),
            c(dt),
        );
        assert!(report.is_clean() && report.substeps == 10, "{report:?}");
        state = next;
        let got: Vec<f64> = state
            .position
            .iter()
            .chain(state.velocity.iter())
            .chain(state.attitude.coords.iter())
            .chain(state.body_rate.iter())
            .chain(state.rotor_speed.iter())
            .map(|&x| x.into())
            .collect();
        for (j, (&x, &g)) in got.iter().zip(data[k + 1][5..].iter()).enumerate() {
            let e = (x - g).abs() / g.abs().max(1.0);
            if e > worst.0 {
                worst = (e, k + 1, j);
            }
        }
    }
    worst
}

#[test]
fn data_were_generated_from_the_current_paper_drone() {
    let p = QuadParams::paper_drone();
    let regenerate = "paper_drone() changed: re-run scripts/rotorpy_golden.py";
    // Each field named once (in alphabetical order): the data's key is the field's name (an
    // array's element with its index appended).
    macro_rules! same_as_the_data {
        ($($field:ident),*) => {$(
            assert_eq!(param(stringify!($field)), p.$field, "{}: {regenerate}", stringify!($field));
        )*};
        ($($field:ident[3]),*) => {$(
            for (i, &value) in p.$field.iter().enumerate() {
                let name = format!("{}{i}", stringify!($field));
                assert_eq!(param(&name), value, "{name}: {regenerate}");
            }
        )*};
    }
    same_as_the_data!(
        arm_length,
        gravity,
        mass,
        max_step,
        motor_time_constant_up,
        rotor_drag,
        rotor_speed_max,
        rotor_speed_min,
        thrust_coefficient,
        torque_coefficient
    );
    same_as_the_data!(inertia[3], parasitic_drag[3]);
    assert_eq!(
        p.parasitic_drag_law,
        ParasiticDragLaw::SpeedScaled,
        "RotorPy's law"
    );
}

/// Replays every trace in `T`, each within `tol` of its `f64` tolerance.
fn replays_rotorpy<T: nalgebra::RealField + Copy + Into<f64>>(tol: impl Fn(f64) -> f64) {
    let scalar = core::any::type_name::<T>();
    for (name, csv, drag_on, kz, f64_tol) in TRACES {
        let (e, row, col) = replay::<T>(peer_params(drag_on, kz), csv, wind(drag_on));
        let tol = tol(f64_tol);
        println!("{name:26} {scalar} max relative error {e:.2e} (row {row}, state column {col})");
        assert!(
            e <= tol,
            "{name} ({scalar}): {e:.3e} > {tol:e} at row {row}, column {col}"
        );
    }
}

#[test]
fn replays_rotorpy_f64() {
    replays_rotorpy::<f64>(|f64_tol| f64_tol);
}

#[test]
fn replays_rotorpy_f32() {
    // In f32 a rotor speed near 1067 rad/s carries 1.2e-4 rad/s of rounding per RK4 step, and the
    // roll doublet's residual rate is the small difference of ±2.9 rad/s swings: measured worst
    // 5.5e-3 rad/s (roll doublet, ω_x at 3 s), 7.3e-4 elsewhere. The bound is that with a margin
    // of 2; it still catches the model differences below (0.13 and 0.79 relative).
    replays_rotorpy::<f32>(|_| 1e-2);
}

#[test]
fn the_replay_detects_the_choices_rotorpy_does_not_make() {
    // The per-axis parasitic law and the 70 ms spin-down are real model differences: the replay
    // must see them (so the tolerances above are not vacuous).
    let (_, on_hover, ..) = TRACES[5];
    let per_axis = edited(peer_params(true, false), |p| {
        p.parasitic_drag_law = ParasiticDragLaw::PerAxis
    });
    let (e, ..) = replay::<f64>(per_axis, on_hover, wind(true));
    println!("per-axis law vs RotorPy: {e:.2e}");
    assert!(e > 1e3 * TOL_DRAG_ON, "per-axis law: {e:e}");
    let (_, sines, ..) = TRACES[4];
    let slow_down = edited(peer_params(false, false), |p| {
        p.motor_time_constant_down = 0.070
    });
    let (e, ..) = replay::<f64>(slow_down, sines, Vector3::zeros());
    println!("70 ms spin-down vs RotorPy: {e:.2e}");
    assert!(e > 1e3 * TOL_DRAG_OFF, "70 ms spin-down: {e:e}");
    // And the aerodynamic yaw damping: with drag the yaw rate after the step is far below the
    // undamped one (RotorPy: 1.16 vs 3.08 rad/s at 3 s).
    let last = |csv: &str| rows(csv).last().unwrap()[17];
    let (damped, undamped) = (last(TRACES[7].1), last(TRACES[2].1));
    assert!(damped < 0.5 * undamped, "{damped} vs {undamped}");
}
