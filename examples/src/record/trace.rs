//! The trace as CSV, with fixed formatting so that equal runs give equal bytes.

use std::fmt::Write as _;

use super::TraceRow;

/// The trace as CSV, with fixed formatting so that equal runs give equal bytes.
#[must_use]
pub fn trace_csv(trace: &[TraceRow]) -> String {
    let mut out = String::with_capacity(trace.len() * 200);
    out.push_str("t,phase,x,y,z,x_ref,y_ref,z_ref,roll_deg,pitch_deg,yaw_deg,roll_sp_deg,pitch_sp_deg,yaw_sp_deg,rotor0,rotor1,rotor2,rotor3,wind_x,wind_y,wind_z,grip,closure\n");
    for r in trace {
        let _ = write!(out, "{:.3},{:?}", r.t, r.phase);
        for v in r
            .position
            .iter()
            .chain(r.reference.iter())
            .chain(r.euler_deg.iter())
            .chain(r.euler_setpoint_deg.iter())
        {
            let _ = write!(out, ",{v:.6}");
        }
        for v in r.rotor_command.iter() {
            let _ = write!(out, ",{v:.3}");
        }
        for v in r.wind.iter() {
            let _ = write!(out, ",{v:.4}");
        }
        let _ = writeln!(out, ",{:?},{:.4}", r.grip, r.closure);
    }
    out
}
