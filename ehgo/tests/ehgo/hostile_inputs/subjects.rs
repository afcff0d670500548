//! The campaign run over every observer (the subjects) and its tally's report.

use super::*;

fn report(name: &str, entry: Entry, t: &Tally, tau_over_h: f64) {
    println!(
        "{name:<28} {entry:<22?} hostile {:>8} refused {:>8} restarted {:>4} worst recovery {:>6} samples = {:.0} τ",
        t.hostile,
        t.refused,
        t.restarted,
        t.worst_recovery,
        t.worst_recovery as f64 / tau_over_h
    );
}

fn subjects_campaign<T: Scalar>(hostile_per_entry: usize, seed: u64) {
    let cascaded = CascadedEhgoParams::<3>::uniform(4.0, 1.0, EPS, H)
        .with_input_gain(InputGain::NominalMass([2.0, 2.0, 0.5]));
    let standard =
        StandardEhgoParams::<3>::binomial(EPS, H).with_input_gain(InputGain::InverseOf([
            [0.02, 0.001, 0.0],
            [0.001, 0.03, 0.0],
            [0.0, 0.0, 0.05],
        ]));
    let tau_cascade = EPS / 1.0 / H;
    let tau_standard = EPS / H;
    // One campaign of `entry` on a fresh `observer`, reported under `name`.
    fn run<T: Scalar, O: Subject<T, 3>>(
        name: &str,
        observer: O,
        (entry, inputs, tau, seed): (Entry, usize, f64, u64),
    ) {
        report(
            name,
            entry,
            &campaign::<T, 3, _>(observer, entry, inputs, tau, seed),
            tau,
        );
    }
    for entry in ENTRIES {
        let cascade_run = (entry, hostile_per_entry, tau_cascade, seed);
        let standard_run = (entry, hostile_per_entry, tau_standard, seed);
        let filtered = FilteredCascadedEhgoParams::new(cascaded, 0.002);
        run(
            "CascadedEhgo",
            CascadedEhgo::<T, 3>::new(&cascaded).unwrap(),
            cascade_run,
        );
        run(
            "StandardEhgo (predictor)",
            StandardEhgo::<T, 3>::new(&standard).unwrap(),
            standard_run,
        );
        let filtered_standard = StandardEhgo::<T, 3>::new(&standard.with_filtered_estimate());
        run(
            "StandardEhgo (filtered)",
            filtered_standard.unwrap(),
            standard_run,
        );
        let filtered_cascade = FilteredCascadedEhgo::<T, 3>::new(&filtered).unwrap();
        run("FilteredCascadedEhgo", filtered_cascade, cascade_run);
        let low_power = LowPowerEhgo::<T, 3>::new(&LowPowerEhgoParams::binomial(EPS, H));
        run("LowPowerEhgo", low_power.unwrap(), standard_run);
    }
}

test_support::for_f32_f64! {

    /// ≥ 10⁵ hostile inputs per entry point, per observer (500 unoptimised).
    #[test]
    fn hostile_campaign() {
        subjects_campaign::<T>(campaign_size(), 0x16);
    }

    /// ≥ 10⁶ hostile inputs per entry point, per observer (`-- --ignored`).
    #[test]
    #[ignore = "the 10⁶ campaign: cargo test --profile ci-test -p ehgo --test ehgo hostile_inputs -- --ignored"]
    fn hostile_campaign_million() {
        subjects_campaign::<T>(1_000_000, 0x1616);
    }

    /// The filtered standard EHGO never returns `Ok` with a non-finite estimate: not for
    /// measurements up to twice its stated range (most of them accepted), nor near
    /// `observe(&[1e307])` (f32: `1e37`, all refused).
    #[test]
    fn filtered_standard_never_returns_a_non_finite_ok() {
        let mut s = StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3).with_filtered_estimate()).unwrap();
        let huge = if T::UNIT > 1e-10 { 1e37 } else { 1e307 };
        let limit = Into::<f64>::into(s.input_range().measurement);
        let mut rng = SplitMix64::new(1);
        let (mut accepted, mut non_finite_ok) = (0, 0);
        for k in 0..100_000 {
            // Alternately about the stated range and about `huge`, over three decades.
            let scale = if k % 2 == 0 { 2.0 * limit } else { huge };
            let v = to::<T>(scale * rng.symmetric() * 10f64.powf(-3.0 * rng.unit()));
            if let Ok(e) = s.observe(&Vector1::new(v)) {
                accepted += 1;
                non_finite_ok += usize::from(!e.all_finite_test());
            }
            let _ = s.propagate(&Vector1::new(to::<T>(0.0)));
        }
        assert_eq!(non_finite_ok, 0);
        // Half the draws are about the range, and most of those within it: the check ran.
        assert!(accepted > 30_000, "{accepted} accepted");
        assert_eq!(s.observe(&Vector1::new(to::<T>(huge))), Err(Error::MeasurementOutOfRange));
    }

    /// After `reset_at_rest`/`reset_to` with near-maximum values, or a
    /// run of huge samples, every observer accepts good samples again at once.
    #[test]
    fn no_observer_is_trapped() {
        let max: T = <T as RealField>::max_value().unwrap();
        let near_max = max * to::<T>(0.1);
        fn probe<O: Subject<T, 1>>(mut o: O, name: &str, near_max: T) {
            let r = o.range();
            let limit = Vector1::new(r.measurement);
            // Beyond the range: refused, nothing changes.
            assert_eq!(o.reset_at_rest(&Vector1::new(near_max)), Err(Error::MeasurementOutOfRange), "{name}");
            let est = Estimate { rate: Vector1::new(near_max), disturbance: Vector1::new(near_max) };
            assert_eq!(o.reset_to(&Vector1::new(to(0.0)), &est), Err(Error::EstimateOutOfRange), "{name}");
            // At the edge of the range, then a run of the largest in-range samples of
            // alternating sign, then good samples: never refused, never trapped.
            let edge = Estimate { rate: Vector1::new(r.rate), disturbance: Vector1::new(-r.acceleration) };
            o.reset_to(&limit, &edge).unwrap();
            for k in 0..1000 {
                let s = if k % 2 == 0 { <T as nalgebra::ComplexField>::from_real(to(1.0)) } else { -<T as nalgebra::ComplexField>::from_real(to(1.0)) };
                let result = o.observe(&Vector1::new(r.measurement * s));
                assert!(matches!(result, Ok(e) if e.all_finite_test()), "{name}: {result:?}");
                let result = o.propagate(&Vector1::new(r.input * s));
                assert!(result.is_ok(), "{name}: {result:?}");
            }
            let mut refused = 0;
            for _ in 0..10_000 {
                refused += usize::from(o.observe(&Vector1::new(to(0.5))).is_err());
                refused += usize::from(o.propagate(&Vector1::new(to(0.0))).is_err());
            }
            assert!(refused <= 2, "{name}: {refused} good calls refused");
            assert!(o.finite());
        }
        let c = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        probe(CascadedEhgo::<T, 1>::new(&c).unwrap(), "cascaded", near_max);
        probe(CascadedEhgo::<T, 1>::new(&c.with_discretization(Discretization::ForwardEuler)).unwrap(), "cascaded Euler", near_max);
        probe(StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3)).unwrap(), "standard", near_max);
        probe(StandardEhgo::<T, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3).with_filtered_estimate()).unwrap(), "standard filtered", near_max);
        probe(FilteredCascadedEhgo::<T, 1>::new(&FilteredCascadedEhgoParams::new(c, 0.005)).unwrap(), "filtered cascade", near_max);
        probe(LowPowerEhgo::<T, 1>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3)).unwrap(), "low power", near_max);
    }

    /// The same for bare stages and cascades of every depth, nested either way:
    /// they have no stated range, so a near-maximum state restarts at rest instead
    /// of trapping.
    #[test]
    fn cascades_of_every_depth_restart_instead_of_trapping() {
        let stage = || HighGainStage::<T, 1>::new([2.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
        let huge = <T as RealField>::max_value().unwrap() * to::<T>(0.5);
        fn run<S: Stage<Signal = Vector1<T>> + Copy>(mut s: S, huge: T, name: &str)
        where
            S::Known: Default,
            S::Rates: PartialEq + core::fmt::Debug,
        {
            s.reset_at_rest(&Vector1::new(huge)).unwrap();
            // Restarted at rest on the new signal: the rates of a twin reset there.
            let mut twin = s;
            twin.reset_at_rest(&Vector1::new(to(0.0))).unwrap();
            assert_eq!(s.observe(&Vector1::new(to(0.0))), Ok(twin.rates()), "{name}");
            let mut refused = 0;
            for k in 0..10_000 {
                refused += usize::from(s.observe(&Vector1::new(to(0.001 * (k % 7) as f64))).is_err());
                refused += usize::from(s.propagate(&S::Known::default()).is_err());
            }
            assert_eq!(refused, 0, "{name}");
            assert!(s.is_finite());
            // A run of huge samples: at most restarts, then good samples are taken.
            for k in 0..20 {
                let v = if k % 2 == 0 { huge } else { -huge };
                let r = s.observe(&Vector1::new(v));
                assert!(r.is_ok(), "{name}: {:?}", r.err());
                assert!(s.is_finite());
                let _ = s.propagate(&S::Known::default());
            }
            let mut refused = 0;
            for _ in 0..1000 {
                refused += usize::from(s.observe(&Vector1::new(to(0.0))).is_err());
                let _ = s.propagate(&S::Known::default());
            }
            assert!(refused <= 1, "{name}: {refused}");
        }
        run(stage(), huge, "depth 1");
        run(Cascade::new(stage(), stage()), huge, "depth 2");
        run(Cascade::new(stage(), Cascade::new(stage(), stage())), huge, "depth 3, right");
        run(Cascade::new(Cascade::new(stage(), stage()), stage()), huge, "depth 3, left");
        run(Cascade::new(stage(), Cascade::new(stage(), Cascade::new(stage(), stage()))), huge, "depth 4");
        run(Cascade::new(Cascade::new(stage(), stage()), Cascade::new(stage(), stage())), huge, "depth 4, balanced");
        let filter = LowPassStage::<T, 1>::new([0.005], 1e-3, Discretization::MatchedPole).unwrap();
        run(Cascade::new(filter, Cascade::new(stage(), stage())), huge, "filtered, depth 3");
    }

    /// A propagation that overflows a bare stage: an absurd known input is refused
    /// (nothing changes), an unusable state restarts on the last signal.
    #[test]
    fn stage_propagate_tells_an_absurd_input_from_an_unusable_state() {
        let max: T = <T as RealField>::max_value().unwrap();
        // h = 10 s: h·ν overflows even from rest for ν = ±MAX.
        let mut slow = HighGainStage::<T, 1>::new([2.0], [0.02], 10.0, Discretization::MatchedPole).unwrap();
        slow.observe(&Vector1::new(to(1.0))).unwrap();
        let before = slow;
        assert_eq!(slow.propagate(&Vector1::new(max)), Err(Error::Overflow));
        assert_eq!(slow, before);
        assert_eq!(slow.propagate(&Vector1::new(-max)), Err(Error::Overflow));
        assert_eq!(slow.propagate(&Vector1::new(to(f64::NAN))), Err(Error::NonFiniteInput));
        assert_eq!(slow, before);
        let fresh = HighGainStage::<T, 1>::new([2.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
        let mut s = fresh;
        // A signal large enough that restarting on any other one would show.
        let signal = Vector1::new(max * to::<T>(1e-3));
        s.observe(&signal).unwrap();
        // A state at the edge of the scalar: rate + ν overflows, ν from rest fits.
        s.reset_to(&signal, &Vector1::new(max * to::<T>(0.9))).unwrap();
        let known = Vector1::new(max * to::<T>(0.2));
        assert_eq!(s.propagate(&known), Ok(()));
        assert!(s.is_finite());
        assert_eq!(s.last_rate(), Vector1::new(to(0.0)));
        // Exactly a twin restarted at rest on the last signal and advanced with ν.
        let mut twin = fresh;
        twin.reset_at_rest(&signal).unwrap();
        twin.propagate(&known).unwrap();
        assert_eq!(s, twin);
        s.observe(&signal).unwrap();
        assert!(s.propagate(&Vector1::new(to(0.0))).is_ok());
    }
}
