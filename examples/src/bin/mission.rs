//! Runs the perching mission (placeholder CLI while the harness is built).
use perching_mission::{Family, Scenario, Tuning, mission, output};

fn main() {
    for family in Family::ALL {
        match mission::run(family, &Scenario::nominal(1), &Tuning::default()) {
            Ok(r) => {
                println!("{family}: {:?}", r.outcome);
                output::write(
                    std::path::Path::new("/tmp/out"),
                    &format!("{}.csv", family.slug()),
                    &output::trace_csv(&r.trace),
                )
                .unwrap();
            }
            Err(e) => println!("{family}: {e}"),
        }
    }
}
