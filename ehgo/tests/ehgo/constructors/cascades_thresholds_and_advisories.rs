//! Nested cascades, the Jury and Hurwitz thresholds, the advisories, per-channel constructors, the nominal inertia's checks, error display and the first measurement.

use super::*;
use test_support::edited;

/// A cascade nested to the left is the same block diagram as one nested to the right.
#[test]
fn left_and_right_nested_cascades_agree() {
    let st = |l: f64| {
        HighGainStage::<f64, 1>::new([l], [0.02], 1e-3, Discretization::MatchedPole).unwrap()
    };
    let mut right = Cascade::new(st(3.0), Cascade::new(st(2.0), st(1.0)));
    let mut left = Cascade::new(Cascade::new(st(3.0), st(2.0)), st(1.0));
    for k in 0..500 {
        let y = Vector1::new((k as f64 * 1e-3 * 4.0).sin());
        let (a2, (a3, a4)) = right.observe(&y).unwrap();
        let ((b2, b3), b4) = left.observe(&y).unwrap();
        assert_eq!((a2, a3, a4), (b2, b3, b4));
        right.propagate(&Vector1::new(0.3)).unwrap();
        left.propagate(&Vector1::new(0.3)).unwrap();
        assert_eq!(right.last_rate(), left.last_rate());
    }
    assert_ne!(left.last_rate(), Vector1::new(0.0));
}

/// The Jury test against the spectral radius of the forward-Euler error matrix, over a grid
/// of α (with α3 ≠ 1, so that `x³·α3` is exercised) and h/ε on both sides of the boundary.
#[test]
fn the_jury_test_agrees_with_the_spectral_radius() {
    let mut checked = (0, 0);
    for alpha in [
        [3.0, 3.0, 1.0],
        [6.0, 11.0, 6.0],
        [2.0, 5.0, 0.5],
        [1.5, 2.0, 2.5],
        [10.0, 3.0, 0.2],
        [1.0, 4.0, 3.9],
    ] {
        for i in 1..200 {
            let x = i as f64 * 0.01;
            let (eps, h) = (1.0, x);
            let [a1, a2, a3] = alpha;
            let l = [x * a1, x * x * a2 / h, x * x * x * a3 / (h * h)];
            // A_d − LC with A_d = [[1,h,0],[0,1,h],[0,0,1]] (Euler: no h²/2).
            let m = Matrix3::new(1.0 - l[0], h, 0.0, -l[1], 1.0, h, -l[2], 0.0, 1.0);
            // Spectral radius from ‖M^k‖^(1/k), k = 2^20, normalised at each squaring (so the
            // polynomial factor of repeated poles is negligible); skip a band around 1.
            let (mut p, mut log) = (m, 0.0_f64);
            for _ in 0..20 {
                p = p * p;
                let n = p.norm();
                log = 2.0 * log + n.ln();
                p /= n;
            }
            let radius = (log / f64::from(1u32 << 20)).exp();
            let result = discrete_gains(alpha, eps, h, Discretization::ForwardEuler);
            if radius < 0.9995 {
                assert!(
                    result.is_ok(),
                    "α {alpha:?} x {x} radius {radius}: {result:?}"
                );
                let g = result.unwrap();
                for j in 0..3 {
                    assert!(
                        (g[j] - l[j]).abs() <= 1e-12 * l[j].abs().max(1.0),
                        "α {alpha:?} x {x}: {g:?} vs {l:?}"
                    );
                }
                checked.0 += 1;
            } else if radius > 1.0005 {
                assert_eq!(
                    result,
                    Err(Error::UnstableDiscretization("epsilon")),
                    "α {alpha:?} x {x} radius {radius}"
                );
                checked.1 += 1;
            }
        }
    }
    assert!(checked.0 > 200 && checked.1 > 200, "{checked:?}");
}

/// The Hurwitz condition of `s³ + α1 s² + α2 s + α3` at its boundary `α1·α2 = α3`.
#[test]
fn hurwitz_threshold_is_exact() {
    let g = |alpha| discrete_gains(alpha, 0.02, 1e-3, Discretization::MatchedPole).err();
    assert_eq!(g([2.0, 2.0, 4.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([2.0, 2.0, 3.999]), None);
    assert_eq!(g([0.0, 2.0, 0.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([1.0, 2.0, 0.0]), Some(Error::NotHurwitz("alpha")));
    assert_eq!(g([-1.0, -2.0, 1.0]), Some(Error::NotHurwitz("alpha")));
}

/// Advisories switch exactly above `h·l/ε = 1` (and `oscillatory` only for forward Euler).
#[test]
fn advisory_thresholds() {
    let at = |x: f64, d| {
        HighGainStage::<f64, 1>::new([1.0], [1.0], x, d)
            .unwrap()
            .advisories()
    };
    for d in [Discretization::MatchedPole, Discretization::ForwardEuler] {
        assert!(at(1.0, d).is_clear(), "{d:?}");
        assert!(at(0.5, d).is_clear());
        let above = at(1.0 + 1e-9, d);
        assert!(above.finite_differencing);
        assert_eq!(above.oscillatory, d == Discretization::ForwardEuler);
        assert!(!above.is_clear());
    }
    let s = |h: f64| {
        StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(1.0, h))
            .unwrap()
            .advisories()
    };
    assert!(s(1.0).is_clear() && s(1.0 + 1e-9).finite_differencing && !s(1.0 + 1e-9).oscillatory);
    let l = |h: f64| {
        LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(1.0, h))
            .unwrap()
            .advisories()
    };
    assert!(l(1.0).is_clear() && l(1.0 + 1e-9).finite_differencing);
    let c = CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(1.0, 1.0, 1.0, 1.0 + 1e-9))
        .unwrap();
    assert!(c.advisories().finite_differencing);
}

/// The per-channel constructors set exactly the per-channel fields, and the rest as the
/// uniform constructors do.
#[test]
fn per_channel_constructors_set_each_channel() {
    let c = CascadedEhgoParams::per_channel([gains(4.0, 1.0, 0.02), gains(3.0, 2.0, 0.05)], 1e-3);
    let expected = edited(CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3), |p| {
        p.l1 = [4.0, 3.0];
        p.l2 = [1.0, 2.0];
        p.epsilon = [0.02, 0.05];
    });
    assert_eq!(c, expected);
    // Non-default α and gains, so that each field is seen to be set.
    let s = StandardEhgoParams::per_channel([6.0, 11.0, 6.0], [0.02, 0.05], 2e-3);
    let expected = edited(StandardEhgoParams::binomial(0.02, 2e-3), |p| {
        p.alpha = [6.0, 11.0, 6.0];
        p.epsilon = [0.02, 0.05];
    });
    assert_eq!(s, expected);
    let l = LowPowerEhgoParams::per_channel([3.0, 2.5, 2.0, 0.4], [0.02, 0.04], 1e-3);
    let expected = edited(LowPowerEhgoParams::binomial(0.02, 1e-3), |p| {
        p.gains = [3.0, 2.5, 2.0, 0.4];
        p.epsilon = [0.02, 0.04];
    });
    assert_eq!(l, expected);
    let f = FilteredCascadedEhgoParams::per_channel(c, [0.004, 0.008]);
    assert_eq!(f.filter_time_constant, [0.004, 0.008]);
    assert_eq!(f.cascaded, c);
    // Equal channels: the same observer as the uniform constructor.
    let uniform = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3);
    assert_eq!(
        CascadedEhgoParams::per_channel([gains(4.0, 1.0, 0.02); 2], 1e-3,),
        uniform
    );
}

/// `h·l/ε` so small that the stage coefficient underflows to zero is refused (the stage would
/// never move), not accepted as a frozen observer.
#[test]
fn a_stage_coefficient_that_underflows_is_refused() {
    let params = CascadedEhgoParams::<1>::uniform(1.0, 1.0, 1e300, 1e-300);
    assert_eq!(
        CascadedEhgo::<f64, 1>::new(&params).err(),
        Some(Error::NonPositive("h*l/epsilon"))
    );
}

/// `NominalInertia` (behind `InputGain::InverseOf` and sat-control's `NominalGain::Inertia`)
/// accepts a symmetric positive-definite, well-conditioned `M0` and refuses the rest by kind.
#[test]
fn a_nominal_inertia_is_symmetric_positive_definite_and_well_conditioned() {
    use ehgo::{MAX_CONDITION, NominalInertia};
    let good = [[0.02, 0.001, 0.0], [0.001, 0.03, 0.0], [0.0, 0.0, 0.04]];
    let m0 = NominalInertia::new(&good).unwrap();
    assert!((m0.matrix() * m0.inverse() - Matrix3::identity()).amax() < 1e-12);
    assert_eq!(m0.matrix()[(0, 1)], 0.001);
    let cases: [([[f64; 2]; 2], Error); 5] = [
        ([[f64::NAN, 0.0], [0.0, 1.0]], Error::NonFinite("M0")),
        ([[1.0, 1.0], [1.0, 1.0]], Error::Singular("M0")),
        // Condition number 2e12 ≥ MAX_CONDITION.
        (
            [[1.0, 0.0], [0.0, 0.5 / MAX_CONDITION]],
            Error::Singular("M0"),
        ),
        ([[1.0, 0.5], [0.0, 1.0]], Error::NotPositiveDefinite("M0")),
        ([[1.0, 0.0], [0.0, -1.0]], Error::NotPositiveDefinite("M0")),
    ];
    for (rows, error) in cases {
        assert_eq!(NominalInertia::new(&rows), Err(error), "{rows:?}");
        let params = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::InverseOf(rows));
        assert_eq!(
            CascadedEhgo::<f64, 2>::new(&params).err(),
            Some(error),
            "{rows:?}"
        );
    }
    // Just inside the condition limit, and asymmetry within 1e-9 of the largest entry.
    assert!(NominalInertia::new(&[[1.0, 0.0], [0.0, 2.0 / MAX_CONDITION]]).is_ok());
    assert!(NominalInertia::new(&[[1.0, 0.5], [0.5 + 0.5e-9, 1.0]]).is_ok());
    assert!(NominalInertia::new(&[[1.0, 0.5], [0.5 + 2e-9, 1.0]]).is_err());
}

/// The limited-gain-power observer's Hurwitz test uses the error polynomial's own `s²`
/// coefficient `k11·k21 + k12`: `(1, 1, 1, 1)` gives `s⁴ + 2s³ + 2s² + s + 1`, which fails
/// Routh–Hurwitz (`c3·c2·c1 = 4 < c1² + c3²·c0 = 5`), while `(2, 2, 2, ½)` is `(s + 1)⁴`.
#[test]
fn the_low_power_gains_are_checked_on_their_error_polynomial() {
    assert_eq!(
        ehgo::low_power_gains([1.0, 1.0, 1.0, 1.0], 0.02, 1e-3),
        Err(Error::NotHurwitz("gains"))
    );
    assert!(ehgo::low_power_gains([2.0, 2.0, 2.0, 0.5], 0.02, 1e-3).is_ok());
    // Near the boundary, with c1, c3 ≠ 1, 2 (so that no product equals a sum): gains
    // (2, 3, 1, k22) give c3 = 3, c2 = 5, c1 = 3, c0 = 3·k22, and c3·c2·c1 = 45 against
    // c1² + c3²·c0 = 9 + 27·k22: stable below k22 = 4/3, not at it (exactly 45 = 45) or above.
    let gains = |k22: f64| ehgo::low_power_gains([2.0, 3.0, 1.0, k22], 0.02, 1e-3);
    assert!(gains(1.25).is_ok());
    for k22 in [4.0 / 3.0, 1.4] {
        assert_eq!(gains(k22), Err(Error::NotHurwitz("gains")), "k22 = {k22}");
    }
    // Every gain must be positive: a zero one is refused before the polynomial is looked at.
    assert_eq!(
        ehgo::low_power_gains([2.0, 2.0, 2.0, 0.0], 0.02, 1e-3),
        Err(Error::NotHurwitz("gains"))
    );
}

/// The filtered cascade reports its cascade's advisories.
#[test]
fn the_filtered_cascade_reports_its_advisories() {
    // h·l1/ε = 1e-2·4/0.02 = 2 > 1: finite differencing.
    let params = FilteredCascadedEhgoParams::new(
        CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-2),
        0.005,
    );
    let observer = FilteredCascadedEhgo::<f64, 1>::new(&params).unwrap();
    assert!(
        observer.advisories().finite_differencing,
        "{:?}",
        observer.advisories()
    );
    let calm = FilteredCascadedEhgoParams::new(
        CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3),
        0.005,
    );
    assert!(
        FilteredCascadedEhgo::<f64, 1>::new(&calm)
            .unwrap()
            .advisories()
            .is_clear()
    );
}

/// The filter's own discretisation is advised on like a stage's: a time constant shorter
/// than the sample period (`h/τ_f = 2`) makes the filter a finite difference, and forward
/// Euler at `1 < h/τ_f < 2` rings, behind a cascade that is itself clear.
#[test]
fn the_filter_reports_its_own_advisories() {
    let (h, eps) = (1e-3, 0.02);
    let filtered = |tau: f64, d: Discretization| {
        let cascade = CascadedEhgoParams::<1>::uniform(4.0, 1.0, eps, h).with_discretization(d);
        assert!(
            CascadedEhgo::<f64, 1>::new(&cascade)
                .unwrap()
                .advisories()
                .is_clear()
        );
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(cascade, tau))
            .unwrap()
            .advisories()
    };
    let fast = filtered(0.5 * h, Discretization::MatchedPole);
    assert!(fast.finite_differencing && !fast.oscillatory, "{fast:?}");
    let ringing = filtered(h / 1.5, Discretization::ForwardEuler);
    assert!(
        ringing.finite_differencing && ringing.oscillatory,
        "{ringing:?}"
    );
    assert!(filtered(5.0 * h, Discretization::ForwardEuler).is_clear());
}

/// The measurement range shrinks with the stages' amplification `(1 + β/h)·c`, where a
/// forward-Euler stage that rings (`1 < β < 2`) has `c = β/(2 − β)`: at `β1 = 1.5` (c = 3)
/// against `β1 = 0.75` (c = 1), with the same stage 2, the ranges are in the ratio
/// `(1 + 1500)·3 / (1 + 750)`.
#[test]
fn a_ringing_stage_narrows_the_measurement_range_by_its_peak_gain() {
    let (h, eps) = (1e-3, 0.02);
    let range = |x1: f64| {
        let p = CascadedEhgoParams::<1>::uniform(x1 * eps / h, 0.5 * eps / h, eps, h)
            .with_discretization(Discretization::ForwardEuler);
        CascadedEhgo::<f64, 1>::new(&p)
            .unwrap()
            .input_range()
            .measurement
    };
    let ratio = range(0.75) / range(1.5);
    let expected = (1.0 + 1.5 / h) * 3.0 / (1.0 + 0.75 / h);
    assert!(
        (ratio / expected - 1.0).abs() < 1e-12,
        "{ratio} against {expected}"
    );
}

/// Every error says what went wrong, naming the parameter where it has one.
#[test]
fn errors_display_what_went_wrong() {
    let cases: [(Error, &str); 20] = [
        (Error::NonPositive("l1"), "`l1` must be strictly positive"),
        (Error::NonFinite("epsilon"), "`epsilon` must be finite"),
        (Error::Zero("b0"), "`b0` must be non-zero"),
        (Error::Singular("M0"), "`M0` is singular"),
        (
            Error::NotPositiveDefinite("M0"),
            "`M0` is not symmetric positive definite",
        ),
        (
            Error::UnstableStage {
                gain: "l2",
                channel: 1,
                step: 2.5,
            },
            "forward Euler is unstable for `l2` on channel 1: its step h·l/ε is 2.5",
        ),
        (
            Error::UnstableDiscretization("epsilon"),
            "`epsilon`: a pole of the discretised observer lies on or outside the unit circle",
        ),
        (Error::NotHurwitz("alpha"), "`alpha` is not Hurwitz"),
        (
            Error::GainRatioTooLarge {
                channel: 2,
                product: 2.25,
            },
            "on channel 2, `max_gain_ratio`·β2 is 2.25",
        ),
        (Error::NonFiniteMeasurement, "measurement is not finite"),
        (Error::NonFiniteInput, "input is not finite"),
        (Error::Overflow, "overflow"),
        (Error::MeasurementOutOfRange, "measurement beyond"),
        (Error::InputOutOfRange, "beyond the observer's stated range"),
        (Error::EstimateOutOfRange, "reset refused"),
        (
            Error::ChannelOutOfRange {
                channel: 3,
                channels: 2,
            },
            "channel 3 does not exist: there are 2",
        ),
        (
            Error::TooManyStates { states: 9, max: 8 },
            "would need 9 states; the analysis holds at most 8",
        ),
        (
            Error::EmptyRange {
                name: "epsilon",
                min: 0.5,
                max: 0.1,
            },
            "interval of `epsilon` is empty: max 0.1 is not above min 0.5",
        ),
        (
            Error::Unrepresentable {
                name: "filter_time_constant",
                value: 1e39,
                bound: 1.6e4,
            },
            "`filter_time_constant` = 1e39 is beyond what the scalar type represents (bound 1.6e4)",
        ),
        (Error::NoChannels, "at least one channel"),
    ];
    for (error, words) in cases {
        let text = error.to_string();
        assert!(text.contains(words), "{error:?}: {text}");
    }
}

/// `NominalInertia`'s two tolerances at their exact edges. Symmetry within `1e-9·max|M0|`,
/// inclusive: with `max|M0| = 4` an asymmetry of exactly `4e-9` (4·fl(1e-9), exact) is
/// accepted, twice that refused. Condition number below `MAX_CONDITION`, exclusive:
/// `diag(1e12, 1)` has ‖M0‖∞·‖M0⁻¹‖∞ = 1e12·1 exactly and is refused, `diag(5e11, 1)` is not.
#[test]
fn the_nominal_inertia_tolerances_hold_at_their_exact_edges() {
    use ehgo::{MAX_CONDITION, NominalInertia};
    assert!(NominalInertia::new(&[[4.0, 4e-9], [0.0, 4.0]]).is_ok());
    assert_eq!(
        NominalInertia::new(&[[4.0, 8e-9], [0.0, 4.0]]),
        Err(Error::NotPositiveDefinite("M0"))
    );
    assert_eq!(
        NominalInertia::new(&[[MAX_CONDITION, 0.0], [0.0, 1.0]]),
        Err(Error::Singular("M0"))
    );
    assert!(NominalInertia::new(&[[0.5 * MAX_CONDITION, 0.0], [0.0, 1.0]]).is_ok());
    // The product of the two norms, not their sum: diag(2e6, 1e-6) has norms 2e6 and 1e6.
    assert_eq!(
        NominalInertia::new(&[[2e6, 0.0], [0.0, 1e-6]]),
        Err(Error::Singular("M0"))
    );
}

/// The first measurement of a new observer starts it at rest there, so that forgetting
/// `reset_at_rest` does not spike the rate by `(β1/h)·y0` (≈ 3 900 m/s at |y| = 80). Until
/// the first propagation a second measurement replaces the first the same way; an explicit
/// reset is kept as the rest point.
fn first_measurement_starts_at_rest<O>(fresh: O)
where
    O: ChannelObserver<f64, 1> + Copy + PartialEq + core::fmt::Debug,
{
    let y0 = Vector1::new(80.0);
    let mut o = fresh;
    assert_eq!(o.observe(&y0), Ok(Estimate::zero()));
    // A replacement before any propagation primes again, at its own value.
    let y1 = Vector1::new(80.3);
    assert_eq!(o.observe(&y1), Ok(Estimate::zero()));
    // Exactly a twin reset at rest on the measurement by hand, from the first propagation on.
    let mut twin = fresh;
    twin.reset_at_rest(&y1).unwrap();
    assert_eq!(twin.observe(&y1), Ok(Estimate::zero()));
    for k in 1..=20 {
        o.propagate(&Vector1::new(0.5)).unwrap();
        twin.propagate(&Vector1::new(0.5)).unwrap();
        assert_eq!(o, twin, "step {k}");
        let y = Vector1::new(80.3 + 1e-3 * f64::from(k));
        assert_eq!(o.observe(&y), twin.observe(&y));
    }
    // After a propagation, a second observation replaces the first (no priming): observing
    // 85 then 90 gives what observing 90 alone gives, to rounding (the state is stored
    // relative to the last measurement), and so does the next sample.
    let close = |a: Estimate<f64, 1>, b: Estimate<f64, 1>| {
        let near = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0);
        near(a.rate[0], b.rate[0]) && near(a.disturbance[0], b.disturbance[0])
    };
    o.propagate(&Vector1::new(0.5)).unwrap();
    let mut alone = o;
    o.observe(&Vector1::new(85.0)).unwrap();
    let e1 = o.observe(&Vector1::new(90.0)).unwrap();
    assert_ne!(e1, Estimate::zero());
    let e_alone = alone.observe(&Vector1::new(90.0)).unwrap();
    assert!(
        close(e1, e_alone),
        "{}: {e1:?} against {e_alone:?}",
        core::any::type_name::<O>()
    );
    o.propagate(&Vector1::new(0.5)).unwrap();
    alone.propagate(&Vector1::new(0.5)).unwrap();
    let (next, next_alone) = (
        o.observe(&Vector1::new(91.0)).unwrap(),
        alone.observe(&Vector1::new(91.0)).unwrap(),
    );
    assert!(close(next, next_alone), "{next:?} against {next_alone:?}");
    // An explicit reset is the rest point: the first measurement after it is a step.
    let mut reset = fresh;
    reset.reset_at_rest(&Vector1::new(5.0)).unwrap();
    let mut step = Estimate::zero();
    for _ in 0..3 {
        reset.observe(&y0).unwrap();
        reset.propagate(&Vector1::new(0.0)).unwrap();
        step = reset.estimate();
    }
    assert!(step.rate[0] > 10.0, "{step:?}");
    // A refused first measurement primes nothing.
    let mut refused = fresh;
    assert_eq!(
        refused.observe(&Vector1::new(f64::NAN)),
        Err(Error::NonFiniteMeasurement)
    );
    assert_eq!(refused, fresh);
}

#[test]
fn every_observer_starts_on_its_first_measurement() {
    let cascaded = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
    first_measurement_starts_at_rest(CascadedEhgo::<f64, 1>::new(&cascaded).unwrap());
    first_measurement_starts_at_rest(
        FilteredCascadedEhgo::<f64, 1>::new(&FilteredCascadedEhgoParams::new(cascaded, 0.005))
            .unwrap(),
    );
    first_measurement_starts_at_rest(
        StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap(),
    );
    first_measurement_starts_at_rest(
        LowPowerEhgo::<f64, 1>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3)).unwrap(),
    );
}
