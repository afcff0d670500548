//! Host time of the simulation steps: one 1 ms RK4 step of the rigid body and one mechanism
//! step while gripping (criterion).
//!
//! `cargo bench -p benches --bench plant -- --warm-up-time 1 --measurement-time 2`

mod common;

use benches::plant::{MechanismStep, RigidBodyStep};
use common::{SEED, bench};
use criterion::{Criterion, criterion_group, criterion_main};

fn rigid_body_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("rigid_body_step");
    bench(&mut g, "f32", 1, RigidBodyStep::<f32>::new(SEED));
    bench(&mut g, "f64", 1, RigidBodyStep::<f64>::new(SEED));
    g.finish();
}

fn mechanism_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("mechanism_step");
    bench(&mut g, "f32", 1, MechanismStep::<f32>::new(SEED));
    bench(&mut g, "f64", 1, MechanismStep::<f64>::new(SEED));
    g.finish();
}

criterion_group!(plant, rigid_body_step, mechanism_step);
criterion_main!(plant);
