//! Edges and derived values that no other test pins down: each assertion here is one that a
//! plausible slip in the code (a sign, an operator, a boundary) would break.

use perch_model::{
    Error, MAX_CLOSURE_FREQUENCY, MechanismCommand, MechanismParams, PinchCapstan, State,
};

/// Every error says what went wrong and names its input.
#[test]
fn errors_display_their_input() {
    let cases = [
        (Error::NonFinite("a"), "`a` is not finite"),
        (Error::NonPositive("b"), "`b`"),
        (Error::Negative("c"), "`c`"),
        (Error::OutOfRange("d"), "`d`"),
        (Error::ZeroVector("e"), "`e`"),
        (Error::NoSolution("f"), "`f`"),
        (Error::Mismatch("g"), "`g`"),
    ];
    for (error, expected) in cases {
        let text = error.to_string();
        assert!(text.contains(expected), "{error:?}: {text}");
        assert!(text.len() >= 12, "{error:?}: {text}");
    }
    let illegal = Error::IllegalCommand {
        command: MechanismCommand::Trigger,
        state: State::Gripped,
    };
    let text = illegal.to_string();
    assert!(
        text.contains("Trigger") && text.contains("Gripped"),
        "{text}"
    );
}

/// The weight is `m·g`, exactly.
#[test]
fn the_weight_is_mass_times_gravity() {
    let p = MechanismParams::paper_mechanism();
    assert_eq!(p.weight(), p.drone_mass * p.gravity);
    let other = MechanismParams {
        drone_mass: 3.0,
        gravity: 4.0,
        ..p
    };
    assert_eq!(other.weight(), 12.0);
}

/// The closure frequency's upper edge is inclusive.
#[test]
fn the_closure_frequency_limit_is_inclusive() {
    let p = MechanismParams::paper_mechanism();
    let at = MechanismParams {
        closure_natural_frequency: MAX_CLOSURE_FREQUENCY,
        ..p
    };
    assert_eq!(at.validate(), Ok(()));
    let beyond = MechanismParams {
        closure_natural_frequency: MAX_CLOSURE_FREQUENCY * (1.0 + 1e-15),
        ..p
    };
    assert_eq!(
        beyond.validate(),
        Err(Error::OutOfRange("closure_natural_frequency"))
    );
}

/// A shape that underflows to zero (β the smallest subnormal: `e^{βx} − 1 = 0`) has no
/// solution: it is refused as such, not as a non-finite stall force.
#[test]
fn a_degenerate_capstan_shape_has_no_solution() {
    assert_eq!(
        PinchCapstan::<f64>::calibrated(5e-324, 0.035, 0.085, 26.5).err(),
        Some(Error::NoSolution("pinch_capstan"))
    );
    assert!(PinchCapstan::<f64>::calibrated(3.0, 0.035, 0.085, 26.5).is_ok());
}
