//! The harness's one error type: each variant's message says where to look, the I/O variant
//! keeps its cause, the libraries' errors keep their crate's name.

use std::error::Error as _;
use std::path::PathBuf;

use perching_mission::error::{LibraryError, LoopKind};
use perching_mission::{Error, Family};

#[test]
fn a_field_error_names_the_field_the_value_and_the_range() {
    let e = Error::field("scenario.fan_speed", 41.5, "[0, 40] m/s");
    assert_eq!(
        e.to_string(),
        "scenario.fan_speed = 41.5 is outside [0, 40] m/s"
    );
    assert!(e.source().is_none());
    let e = Error::field("controllers", "[]", String::from("at least one family"));
    assert_eq!(
        e.to_string(),
        "controllers = [] is outside at least one family"
    );
}

#[test]
fn a_build_error_names_the_family_and_the_loop() {
    let source = sat_control::tuning::pd_from_bandwidth(-1.0, 1.0).expect_err("refused");
    let e = Error::build(Family::LowPowerEhgo, LoopKind::Attitude, source);
    let text = e.to_string();
    assert!(
        text.starts_with("low-power EHGO attitude loop: sat-control: "),
        "{text}"
    );
    assert!(matches!(
        e,
        Error::Build {
            family: Family::LowPowerEhgo,
            loop_kind: LoopKind::Attitude,
            source: LibraryError::SatControl(_),
        }
    ));
    assert_eq!(LoopKind::Position.to_string(), "position");
}

#[test]
fn a_model_error_names_what_was_built_and_the_library() {
    let source = perch_model::Perch::<f64>::horizontal_y(-1.0).expect_err("refused");
    let e = Error::model("perch", source);
    assert!(e.to_string().starts_with("perch: perch-model: "), "{e}");
    let source = quad_dynamics::FanJet::new(
        nalgebra::Vector3::zeros(),
        nalgebra::Vector3::y(),
        -1.0,
        1.0,
    )
    .expect_err("refused");
    let e = Error::model("fan", source);
    assert!(e.to_string().starts_with("fan: quad-dynamics: "), "{e}");
}

#[test]
fn a_harness_error_gives_the_time_to_the_millisecond_and_its_cause_if_any() {
    let e = Error::harness(17.51234, "the mechanism refused escape in Armed", None);
    assert_eq!(
        e.to_string(),
        "t = 17.512 s: the mechanism refused escape in Armed"
    );
    let cause =
        LibraryError::from(sat_control::tuning::pd_from_bandwidth(0.0, 1.0).expect_err("refused"));
    let e = Error::harness(1.0, "position loop reset", Some(cause.clone()));
    assert_eq!(
        e.to_string(),
        format!("t = 1.000 s: position loop reset: {cause}")
    );
}

#[test]
fn a_parse_error_gives_the_file_and_the_line_when_known() {
    let e = Error::Parse {
        path: PathBuf::from("out/records-0-of-2.csv"),
        line: Some(7),
        message: "expected 24 fields".into(),
    };
    assert_eq!(
        e.to_string(),
        "out/records-0-of-2.csv:7: expected 24 fields"
    );
    let e = Error::Parse {
        path: PathBuf::from("a.toml"),
        line: None,
        message: "unknown field".into(),
    };
    assert_eq!(e.to_string(), "a.toml: unknown field");
}

#[test]
fn an_io_error_names_the_path_and_keeps_the_cause() {
    let cause = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
    let e = Error::io("/nonexistent/x", cause);
    assert_eq!(e.to_string(), "/nonexistent/x: no such file");
    let source = e.source().expect("the I/O cause");
    assert_eq!(source.to_string(), "no such file");
}

#[test]
fn study_and_figure_errors_say_what() {
    assert_eq!(Error::Study("no seeds".into()).to_string(), "no seeds");
    let e = Error::figure("out/fig.png", "no font");
    assert_eq!(e.to_string(), "out/fig.png: no font");
    assert!(e.source().is_none());
}

#[test]
fn library_errors_carry_their_crates_name() {
    let ehgo_error =
        ehgo::CascadedEhgo::<f64, 1>::new(&ehgo::CascadedEhgoParams::uniform(2.0, 1.0, -1.0, 0.01))
            .expect_err("a negative epsilon is refused");
    let e = LibraryError::from(ehgo_error);
    assert!(e.to_string().starts_with("ehgo: "), "{e}");
    let quad = quad_dynamics::Quadrotor::<f64>::new(quad_dynamics::QuadParams {
        mass: -1.0,
        ..quad_dynamics::QuadParams::paper_drone()
    })
    .expect_err("a negative mass is refused");
    assert!(
        LibraryError::from(quad)
            .to_string()
            .starts_with("quad-dynamics: ")
    );
}
