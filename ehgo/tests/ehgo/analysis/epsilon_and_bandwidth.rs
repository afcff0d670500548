//! The optimal ε against brute force, frequency responses, noise densities, bandwidths and step peaks of `ehgo::analysis`.

use super::*;

/// The measured x̂3 error (|mean| + standard deviation, after the transient) of the real
/// observer on a disturbance ramp at rate `rate` with white noise `sigma`.
fn simulated_error(design: Design, sigma: f64, rate: f64, seed: u64) -> f64 {
    let h = design.h();
    let n = 60_000;
    let mut rng = SplitMix64::new(seed);
    let x3: Vec<f64> = (0..n).map(|k| rate * k as f64 * h).collect();
    let y: Vec<f64> = ExactPlant::measurements_from_rest(h, x3.iter().copied())
        .into_iter()
        .map(|y| y + sigma * rng.normal())
        .collect();
    let sim = design.simulate::<f64>(&y, &vec![0.0; n]);
    let skip = n / 4;
    let errors: Vec<f64> = (skip..n).map(|k| x3[k] - sim[k].1).collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / errors.len() as f64;
    mean.abs() + var.sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::by_profile(16, 2), .. ProptestConfig::default() })]

    /// For every observer family, the ε the analysis picks gives a simulated error within 10 % of the best one a
    /// brute-force search over 25 ε on the simulated observer finds, and its predicted error
    /// is within 10 % of its simulated one. 16 cases optimised, 2 unoptimised (each case runs
    /// 26 simulations of 60 000 samples).
    #[test]
    fn optimal_epsilon_is_near_the_brute_force_optimum(
        log_sigma in -4.0f64..-2.0,
        log_rate in -1.0f64..1.0,
        family in 0usize..4,
        attitude in any::<bool>(),
    ) {
        let (sigma, rate) = (10f64.powf(log_sigma), 10f64.powf(log_rate));
        let h = if attitude { 2e-3 } else { 1e-2 };
        let d = Discretization::MatchedPole;
        let make = |eps: f64| match family {
            0 => Design::Cascaded { l1: 2.0, l2: 1.0, eps, h, d },
            1 => Design::Standard { eps, h, filtered: true, d },
            2 => Design::Filtered { l1: 2.0, l2: 1.0, eps, h, tau: eps / 2.0, d },
            _ => Design::LowPower { eps, h },
        };
        let (lo, hi) = (4.0 * h, 400.0 * h);
        let choice = optimal_epsilon(|eps| Ok(make(eps).model()), Noise::Rms(sigma), rate, lo, hi).unwrap();
        let at_choice = simulated_error(make(choice.epsilon), sigma, rate, 7);
        prop_assert!((choice.predicted_error / at_choice - 1.0).abs() < 0.1,
            "predicted {} simulated {}", choice.predicted_error, at_choice);
        let best = (0..25)
            .map(|i| lo * (hi / lo).powf(i as f64 / 24.0))
            .map(|eps| simulated_error(make(eps), sigma, rate, 7))
            .fold(f64::INFINITY, f64::min);
        prop_assert!(at_choice <= 1.1 * best, "choice {} (eps {}) vs brute force {}", at_choice, choice.epsilon, best);
    }
}

/// `response` and `dc_gain` are the transforms of the impulse response (`Σ g_k e^{−jkωh}` and
/// `Σ g_k`), for every transfer function of every design; the sampling periods are the
/// design's.
#[test]
fn frequency_response_and_dc_gain_transform_the_impulse_response() {
    for design in designs() {
        let model = design.model();
        let h = design.h();
        assert_eq!(model.sample_period(), h);
        let mut tfs = Vec::new();
        for q in [Quantity::Rate, Quantity::Disturbance] {
            tfs.push(model.from_measurement(q));
            tfs.push(model.from_known_input(q));
            tfs.push(model.tracking(q).unwrap());
        }
        for tf in tfs {
            assert_eq!(tf.sample_period(), h);
            let g = impulse(&tf, 40_000);
            // An identically zero transfer (`ν → x̂2` of a cascade, whose model is not minimal)
            // evaluates on the state space to rounding, a few 1e-17, not to an exact 0: its
            // scale is that of the unit gains its state space solves with.
            let scale = g.iter().map(|v| v.abs()).sum::<f64>().max(1e-6);
            assert!(
                g[g.len() - 1].abs() < 1e-12 * scale,
                "{design:?}: impulse not decayed"
            );
            let dc: f64 = g.iter().sum();
            assert!(
                (tf.dc_gain() - dc).abs() <= 1e-9 * scale,
                "{design:?}: dc {} against {dc}",
                tf.dc_gain()
            );
            for omega_h in [0.05, 0.7, 2.5] {
                let omega = omega_h / h;
                let (mut re, mut im) = (0.0, 0.0);
                for (k, gk) in g.iter().enumerate() {
                    let angle = -(k as f64) * omega_h;
                    re += gk * angle.cos();
                    im += gk * angle.sin();
                }
                let (r, i) = tf.response(omega);
                assert!(
                    (r - re).abs() <= 1e-9 * scale && (i - im).abs() <= 1e-9 * scale,
                    "{design:?} at ωh = {omega_h}: ({r}, {i}) against ({re}, {im})"
                );
                assert!((tf.magnitude(omega) - re.hypot(im)).abs() <= 1e-9 * scale);
            }
        }
    }
}

/// A noise density `n_d` is `σ = n_d·√(1/(2h))` per sample; an RMS is itself.
#[test]
fn noise_density_converts_to_an_rms_per_sample() {
    assert_eq!(Noise::Rms(0.3).rms(1e-3), 0.3);
    let sigma = Noise::Density(0.01).rms(2e-3);
    assert!(
        (sigma - 0.01 * (1.0f64 / 4e-3).sqrt()).abs() < 1e-15,
        "{sigma}"
    );
}

/// The chosen ε is at least as good, on the analysis's own prediction, as the best of a fine
/// scan of the same prediction over the range (the objective is unimodal for these designs),
/// and lies in the range.
#[test]
fn optimal_epsilon_minimises_its_own_prediction() {
    let h = 2e-3;
    let (sigma, rate) = (1e-3, 2.0);
    let predict = |eps: f64| {
        let m =
            ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0).unwrap();
        rate * m.ramp_error(Quantity::Disturbance).unwrap().abs()
            + sigma * m.noise_gain(Quantity::Disturbance).unwrap()
    };
    // The ranges are shifted by quarter grid cells (the scan's 97 points are 4.9 % apart), so
    // that the optimum lies above the best grid point in some and below it in others: the
    // refinement must search both neighbouring cells.
    for shift in [1.0, 1.012, 1.024, 1.036] {
        let (lo, hi) = (4.0 * h * shift, 400.0 * h * shift);
        let choice = optimal_epsilon(
            |eps| ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0),
            Noise::Rms(sigma),
            rate,
            lo,
            hi,
        )
        .unwrap();
        assert!(choice.epsilon >= lo && choice.epsilon <= hi, "{choice:?}");
        assert!(
            (choice.predicted_error - predict(choice.epsilon)).abs()
                < 1e-12 * choice.predicted_error
        );
        assert!((choice.bias + choice.noise - choice.predicted_error).abs() < 1e-15);
        let best = (0..=2000)
            .map(|i| lo * (hi / lo).powf(f64::from(i) / 2000.0))
            .map(predict)
            .fold(f64::INFINITY, f64::min);
        assert!(
            choice.predicted_error <= best * (1.0 + 1e-9),
            "{choice:?} against a scan's {best}"
        );
        // The optimum is inside, not at an end of the range.
        assert!(
            choice.epsilon > lo * 1.01 && choice.epsilon < hi / 1.01,
            "{choice:?}"
        );
    }
}

/// When the best ε lies outside the range, the choice is the nearer end of the range, never a
/// value beyond it: the scan covers exactly `[min, max]`, and the refinement stays inside it.
#[test]
fn optimal_epsilon_stays_in_its_range() {
    let h = 2e-3;
    let design =
        |eps| ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0);
    let (sigma, rate) = (Noise::Rms(1e-3), 2.0);
    let free = optimal_epsilon(design, sigma, rate, 4.0 * h, 400.0 * h).unwrap();
    let best = free.epsilon;
    // The whole range below the optimum: the answer is its top.
    let (lo, hi) = (0.2 * best, 0.5 * best);
    let below = optimal_epsilon(design, sigma, rate, lo, hi).unwrap();
    assert!(
        below.epsilon <= hi && below.epsilon >= hi / 1.001,
        "{below:?} in [{lo}, {hi}]"
    );
    // The whole range above it: the answer is its bottom.
    let (lo, hi) = (2.0 * best, 5.0 * best);
    let above = optimal_epsilon(design, sigma, rate, lo, hi).unwrap();
    assert!(
        above.epsilon >= lo && above.epsilon <= lo * 1.001,
        "{above:?} in [{lo}, {hi}]"
    );
}

/// Each model has the state count of its observer: the cascade's two stages (ξ1, ξ2), the
/// standard EHGO's three error states, the filtered cascade's two more (the low-pass's
/// `w_f,k−1` and `ν_f,k−1`), the low-power EHGO's two blocks of two.
#[test]
fn every_model_counts_its_observers_states() {
    let (eps, h) = (0.05, 0.002);
    let cascaded = ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0);
    assert_eq!(cascaded.unwrap().states(), 2);
    for filtered in [false, true] {
        let params = Design::standard_params(eps, h, filtered, Discretization::MatchedPole);
        assert_eq!(ChannelModel::standard(&params, 0).unwrap().states(), 3);
    }
    let low_pass =
        FilteredCascadedEhgoParams::new(CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0.01);
    assert_eq!(
        ChannelModel::filtered_cascaded(&low_pass, 0)
            .unwrap()
            .states(),
        4
    );
    let low_power = LowPowerEhgoParams::<1>::binomial(eps, h);
    assert_eq!(ChannelModel::low_power(&low_power, 0).unwrap().states(), 4);
}

/// The bandwidth is the first −3 dB crossing of the tracking response: below the Nyquist
/// frequency, where the magnitude is `1/√2` of the DC gain to rounding, and at or above that
/// level at every lower frequency of a fine grid (so a later crossing is not taken). `None`
/// means the level is kept up to Nyquist.
#[test]
fn bandwidth_is_the_first_crossing() {
    for design in designs() {
        let model = design.model();
        let nyquist = core::f64::consts::PI / design.h();
        for quantity in [Quantity::Rate, Quantity::Disturbance] {
            let tf = model.tracking(quantity).unwrap();
            let target = tf.dc_gain().abs() * core::f64::consts::FRAC_1_SQRT_2;
            let below = match model.bandwidth(quantity).unwrap() {
                Some(bw) => {
                    assert!(bw <= nyquist, "{design:?} {quantity:?}: {bw} above Nyquist");
                    let at = tf.magnitude(bw);
                    assert!(
                        (at - target).abs() <= 1e-9 * target,
                        "{design:?} {quantity:?}: |T({bw})| = {at}, want {target}"
                    );
                    bw
                }
                None => nyquist,
            };
            let floor = nyquist * 1e-6;
            for i in 0..4000 {
                let w = floor * (below / floor).powf(f64::from(i) / 4000.0);
                assert!(
                    tf.magnitude(w) >= target * (1.0 - 1e-9),
                    "{design:?} {quantity:?}: |T({w})| below the level before {below}"
                );
            }
        }
    }
}

/// A crossing below the scan's floor (`10⁻⁶` of the Nyquist frequency) is reported as the
/// floor: a very slow observer.
#[test]
fn a_bandwidth_below_the_scan_is_its_floor() {
    let h = 0.002;
    let model =
        ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, 1e4, h), 0).unwrap();
    let floor = core::f64::consts::PI / h * 1e-6;
    assert_eq!(model.bandwidth(Quantity::Disturbance).unwrap(), Some(floor));
}

/// The limited-gain-power observer's discrete gains put its poles at `e^{hλ}` of the
/// continuous error polynomial's roots. With the gains (5, 10, 5, 2.4) that polynomial is
/// `s⁴ + 10s³ + 35s² + 50s + 24 = (s+1)(s+2)(s+3)(s+4)` (in units of 1/ε; `c0 = k12·k22`,
/// `c1 = k12·k21`, `c2 = k11·k21 + k12`, `c3 = k11 + k21`), so the discrete denominator is
/// `∏ (1 − e^{−i·h/ε} z⁻¹)`, i = 1…4.
#[test]
fn low_power_poles_are_the_sampled_continuous_poles() {
    let (eps, h) = (0.05, 0.002);
    let params = LowPowerEhgoParams::<1>::per_channel([5.0, 10.0, 5.0, 2.4], [eps], h);
    let model = ChannelModel::low_power(&params, 0).unwrap();
    let tf = model.from_measurement(Quantity::Rate);
    let den = tf.denominator();
    let mut want = vec![1.0];
    for i in 1..=4 {
        let pole = (-f64::from(i) * h / eps).exp();
        let mut next = vec![0.0; want.len() + 1];
        for (k, &c) in want.iter().enumerate() {
            next[k] += c;
            next[k + 1] -= pole * c;
        }
        want = next;
    }
    for (k, &d) in den.iter().enumerate() {
        let w = want.get(k).copied().unwrap_or(0.0);
        assert!(
            (d / den[0] - w).abs() < 1e-12,
            "z^-{k}: {} against {w}",
            d / den[0]
        );
    }
}

/// An underdamped standard EHGO (error polynomial `s³ + 2s² + 2s + 1.5`, a lightly damped
/// complex pair) overshoots a disturbance step: the summary's peak and its time are those of
/// the step response run through the tracking transfer function.
#[test]
fn an_overshooting_step_reports_its_peak_and_its_time() {
    let (eps, h) = (0.02, 1e-3);
    let params = StandardEhgoParams::<1>::per_channel([2.0, 2.0, 1.5], [eps], h);
    let model = ChannelModel::standard(&params, 0).unwrap();
    let n = 20_000;
    let mut response = vec![0.0; n];
    model
        .tracking(Quantity::Disturbance)
        .unwrap()
        .filter(&vec![1.0; n], &mut response);
    let (peak_k, peak) =
        response
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |(bk, b), (k, &v)| if v > b { (k, v) } else { (bk, b) },
            );
    assert!(peak > 1.05, "the design overshoots: {peak}");
    let summary = model.disturbance_step().unwrap();
    assert!(
        (summary.peak - peak).abs() < 1e-9,
        "{summary:?} against {peak}"
    );
    assert!(
        (summary.peak_time - peak_k as f64 * h).abs() < 1e-12,
        "{summary:?} against k = {peak_k}"
    );
    assert!(summary.peak_time > summary.rise_time);
}
