//! Dryden turbulence: the sampled process against the MIL-F-8785C spectra (Welch estimate) and
//! variances, the low-altitude scale lengths and intensities, axes, and bad input.

#![allow(
    clippy::unwrap_used,
    clippy::needless_range_loop,
    clippy::cast_precision_loss
)]

use nalgebra::Vector3;
use quad_dynamics::{Dryden, DrydenAxis, Error, NormalSource, SplitMix64, WindField};

/// In-place radix-2 FFT of (re, im) (length a power of two).
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * core::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * c - im[b] * s;
                let ti = re[b] * s + im[b] * c;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// Welch estimate of the one-sided PSD per rad/s (so that ∫₀^∞ Φ dω = variance) at the bin
/// frequencies ω_k = 2π k/(N Δt), k = 0..N/2: Hann window, 50 % overlap, mean removed per segment.
fn welch(x: &[f64], n: usize, dt: f64) -> Vec<f64> {
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * core::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let mut psd = vec![0.0; n / 2 + 1];
    let mut segments = 0;
    let mut start = 0;
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        let mut re: Vec<f64> = seg
            .iter()
            .zip(&window)
            .map(|(v, w)| (v - mean) * w)
            .collect();
        let mut im = vec![0.0; n];
        fft(&mut re, &mut im);
        for k in 0..=n / 2 {
            psd[k] += re[k] * re[k] + im[k] * im[k];
        }
        segments += 1;
        start += n / 2;
    }
    // One-sided per Hz: 2 |X|² Δt / Σw²; per rad/s: divide by 2π.
    let scale = 2.0 * dt / power / segments as f64 / (2.0 * core::f64::consts::PI);
    psd.iter().map(|p| p * scale).collect()
}

for_f32_f64! {
    use super::welch;

    /// Sample period, airspeed and the (u, v, w) axes of the spectral test: T = L/V of 2, 2 and
    /// 0.5 s, so the corners (1/(2πT): 0.08, 0.08 and 0.32 Hz) sit inside the band.
    const DT: f64 = 0.01;
    const V: f64 = 10.0;
    const AXES: [DrydenAxis; 3] = [
        DrydenAxis { scale_length: 20.0, sigma: 1.5 },
        DrydenAxis { scale_length: 20.0, sigma: 1.2 },
        DrydenAxis { scale_length: 5.0, sigma: 0.8 },
    ];
    /// Welch segment (40.96 s: resolution 0.024 Hz) and run length (400 segments, 16 384 s;
    /// Welch averages the 799 half-overlapping ones).
    const SEGMENT: usize = 4096;
    const SAMPLES: usize = 200 * SEGMENT * 2;
    /// Discarded start (the process starts at zero deviation): 100 s = 50 T_u.
    const BURN_IN: usize = 10_000;

    fn run() -> (Dryden<T>, [Vec<f64>; 3]) {
        let mut gust = Dryden::<T>::new(Vector3::new(2.0, 0.0, 0.0), V, AXES, DT).unwrap();
        let mut rng = SplitMix64::new(0x5eed_d12d);
        let mut out: [Vec<f64>; 3] = core::array::from_fn(|_| Vec::with_capacity(SAMPLES));
        for k in 0..BURN_IN + SAMPLES {
            gust.advance(&mut rng);
            if k >= BURN_IN {
                let c = gust.components();
                for a in 0..3 {
                    out[a].push(f(c[a]));
                }
            }
        }
        (gust, out)
    }

    #[test]
    fn welch_spectra_match_the_dryden_forms() {
        // Band 0.098–5 Hz: from the 4th Welch bin (Hann leakage of the low-frequency power is
        // below 1 % there) to a tenth of Nyquist (aliasing of the sampled process < 1 %). Bins
        // are averaged in 6 log-spaced bands (factor 1.93), each holding ≥ 4 bins of 799
        // half-overlapping segments (≈ 400 independent: relative standard error ≤ 2.5 %); each band must be within 10 %.
        let (gust, series) = run();
        let df = 1.0 / (SEGMENT as f64 * DT);
        let (f_lo, f_hi) = (4.0 * df, 5.0_f64);
        let bands = 6;
        for a in 0..3 {
            let psd = welch(&series[a], SEGMENT, DT);
            let mut worst = 0.0_f64;
            for b in 0..bands {
                let lo = f_lo * (f_hi / f_lo).powf(b as f64 / bands as f64);
                let hi = f_lo * (f_hi / f_lo).powf((b + 1) as f64 / bands as f64);
                let (mut est, mut ana, mut count) = (0.0, 0.0, 0);
                for k in 1..psd.len() {
                    let fk = k as f64 * df;
                    if fk >= lo * (1.0 - 1e-12) && fk < hi {
                        est += psd[k];
                        ana += gust.spectrum(a, 2.0 * core::f64::consts::PI * fk);
                        count += 1;
                    }
                }
                assert!(count >= 4, "band {b}: {count} bins");
                let ratio = est / ana;
                worst = worst.max((ratio - 1.0).abs());
                assert!((ratio - 1.0).abs() < 0.10, "axis {a}, {lo:.3}–{hi:.3} Hz: ratio {ratio:.3}");
            }
            println!("axis {a}: worst band |Welch/analytic − 1| = {worst:.3}");
        }
        // The lateral form is not the longitudinal one: at 2 Hz (T ω ≈ 25) the two differ by
        // 3/2, which the 10 % bands resolve.
        let w = 2.0 * core::f64::consts::PI * 2.0;
        let lateral = gust.spectrum(1, w) / (AXES[1].sigma * AXES[1].sigma);
        let longitudinal = gust.spectrum(0, w) / (AXES[0].sigma * AXES[0].sigma);
        assert!((lateral / longitudinal - 1.5).abs() < 0.01);
    }

    #[test]
    fn variances_match_sigma_squared() {
        // Standard error of a variance estimate over T_run: σ² √(2 ∫ρ²dτ / T_run), with
        // ∫ρ² = T for the first-order and 5T/8 for the lateral form; 3 standard errors allowed.
        let (_, series) = run();
        let t_run = SAMPLES as f64 * DT;
        for a in 0..3 {
            let x = &series[a];
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64;
            let t = AXES[a].scale_length / V;
            let corr = if a == 0 { t } else { 5.0 * t / 8.0 };
            let rel_se = (2.0 * corr / t_run).sqrt();
            let s2 = AXES[a].sigma * AXES[a].sigma;
            println!("axis {a}: variance {var:.4} vs σ² {s2:.4} (standard error {:.1} %)", 100.0 * rel_se);
            assert!((var / s2 - 1.0).abs() < 3.0 * rel_se, "axis {a}: {var} vs {s2}");
        }
    }

    #[test]
    fn axes_follow_the_mean_wind_and_world_z() {
        // Mean wind toward world +y: u along +y, v along −x (z × u), w along z.
        let axes = [DrydenAxis { scale_length: 10.0, sigma: 1.0 }; 3];
        let mut gust = Dryden::<T>::new(Vector3::new(0.0, 3.0, 0.0), 3.0, axes, 0.01).unwrap();
        let mut rng = SplitMix64::new(3);
        for _ in 0..50 {
            gust.advance(&mut rng);
        }
        let uvw = gust.components();
        let d = gust.deviation();
        let e = |x: T, y: T| f(x - y).abs() < tol(1e-12, 1e-5);
        assert!(e(d.x, -uvw.y) && e(d.y, uvw.x) && e(d.z, uvw.z), "{uvw:?} {d:?}");
        let v = gust.velocity(&Vector3::zeros(), c(0.0));
        assert!(e(v.y, c(3.0) + uvw.x));
        // Identical seeds give identical fields.
        let mut again = Dryden::<T>::new(Vector3::new(0.0, 3.0, 0.0), 3.0, axes, 0.01).unwrap();
        let mut rng = SplitMix64::new(3);
        for _ in 0..50 {
            again.advance(&mut rng);
        }
        assert_eq!(again, gust);
    }

    #[test]
    fn absurd_draws_never_enter_the_state() {
        struct Wild(u32);
        impl NormalSource<T> for Wild {
            fn standard_normal(&mut self) -> T {
                self.0 += 1;
                match self.0 % 3 {
                    0 => T::NAN,
                    1 => T::MAX,
                    _ => c(0.5),
                }
            }
        }
        let mut gust = Dryden::<T>::new(Vector3::zeros(), 5.0, DrydenAxis::low_altitude(1.5, 15.4).unwrap(), 0.01).unwrap();
        let mut wild = Wild(0);
        for _ in 0..100 {
            gust.advance(&mut wild);
            assert!(gust.deviation().iter().all(|x| x.is_finite()));
        }
        // With a large intensity a maximal draw keeps the filter states finite (their gains are
        // below 1) but not the components σ·state: those steps are refused too.
        let strong = [DrydenAxis { scale_length: 20.0, sigma: 50.0 }; 3];
        let mut gust = Dryden::<T>::new(Vector3::zeros(), 5.0, strong, 0.01).unwrap();
        let mut wild = Wild(0);
        for _ in 0..100 {
            gust.advance(&mut wild);
            assert!(gust.components().iter().all(|x| x.is_finite()));
            assert!(gust.deviation().iter().all(|x| x.is_finite()));
        }
        // Intensities beyond the scalar's range are refused, not turned into inf.
        let huge = [DrydenAxis { scale_length: 1.0, sigma: 1e300 }; 3];
        assert_eq!(Dryden::<T>::new(Vector3::zeros(), 1.0, huge, 0.01).err(),
            if IS_F32 { Some(Error::OutOfRange("sigma")) } else { None });
        // Extreme but finite time scales give finite coefficients and samples.
        for (l, v, dt) in [(1e-300, 1e300, 1.0), (1e300, 1e-300, 1e-300), (1.0, 1.0, 1e300)] {
            let axes = [DrydenAxis { scale_length: l, sigma: 1.0 }; 3];
            let mut g = Dryden::<T>::new(Vector3::zeros(), v, axes, dt).unwrap();
            let mut rng = SplitMix64::new(1);
            for _ in 0..10 {
                g.advance(&mut rng);
                assert!(g.deviation().iter().all(|x| x.is_finite()), "{l} {v} {dt}");
            }
        }
    }
}

/// The first step from rest is the noise term alone, with its sign: a unit draw for `u` moves
/// the longitudinal component to `+σ_u·√(1 − e^{−2Δt/T_u})` (the variance tests cannot see a
/// sign).
#[test]
fn a_unit_draw_moves_the_longitudinal_component_up() {
    struct First(bool);
    impl NormalSource<f64> for First {
        fn standard_normal(&mut self) -> f64 {
            if core::mem::replace(&mut self.0, false) {
                1.0
            } else {
                0.0
            }
        }
    }
    let (sigma, length, airspeed, dt) = (1.5, 20.0, 5.0, 0.01);
    let axes = [DrydenAxis {
        scale_length: length,
        sigma,
    }; 3];
    let mut gust = Dryden::<f64>::new(Vector3::zeros(), airspeed, axes, dt).unwrap();
    gust.advance(&mut First(true));
    let want = sigma * (-(-2.0 * dt * airspeed / length).exp_m1()).sqrt();
    let got = gust.components().x;
    assert!((got - want).abs() <= 1e-15 * want, "{got} against {want}");
}

/// A step whose components are finite but whose wind (mean plus components) would overflow is
/// refused like any other: the field never returns a non-finite velocity.
#[test]
fn a_step_that_would_overflow_the_wind_is_refused() {
    struct Constant(f64);
    impl NormalSource<f64> for Constant {
        fn standard_normal(&mut self) -> f64 {
            self.0
        }
    }
    let axes = [DrydenAxis {
        scale_length: 20.0,
        sigma: 50.0,
    }; 3];
    let mean = Vector3::new(0.9 * f64::MAX, 0.0, 0.0);
    let mut gust = Dryden::<f64>::new(mean, 5.0, axes, 0.01).unwrap();
    // σ·√(1 − e^{−2Δt/T})·1e307 ≈ 3.5e307: finite, but 0.9·MAX + 3.5e307 is not.
    gust.advance(&mut Constant(1e307));
    assert!(gust.components().iter().all(|c| c.is_finite()));
    assert_eq!(gust.components(), Vector3::zeros());
    assert!(
        gust.velocity(&Vector3::zeros(), 0.0)
            .iter()
            .all(|c| c.is_finite())
    );
}

/// Ground level and calm air are within the low-altitude model: its scale lengths are clamped to the
/// model's lowest altitude there, so altitude 0 gives the same axes as that altitude; a calm
/// day (no wind at 6 m) gives zero intensities.
#[test]
fn ground_level_takes_the_lowest_altitude() {
    let at_ground = DrydenAxis::low_altitude(0.0, 7.7).unwrap();
    let near_ground = DrydenAxis::low_altitude(1e-9, 7.7).unwrap();
    assert_eq!(at_ground, near_ground);
    let calm = DrydenAxis::low_altitude(10.0, 0.0).unwrap();
    assert!(calm.iter().all(|axis| axis.sigma == 0.0));
}

#[test]
fn low_altitude_scales_and_intensities() {
    // MIL-F-8785C low altitude, W₂₀ = 7.7 m/s (15 kt, light), values from the formulas in ft:
    // at 20 ft L_w = 20 ft, L_u = L_v = 20/(0.177 + 0.000823·20)^1.2 ft, σ_w = 0.77 m/s,
    // σ_u = σ_v = σ_w/(0.177 + 0.000823·20)^0.4.
    let [u, v, w] = DrydenAxis::low_altitude(6.096, 7.7).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b;
    assert!(close(w.scale_length, 6.096) && close(w.sigma, 0.77));
    assert!(close(u.scale_length, 43.765_867_197_765_38), "{u:?}");
    assert!(close(u.sigma, 1.485_437_049_462_773), "{u:?}");
    assert_eq!(u, v);
    // Below 10 ft the 10 ft values are used.
    let [u1, _, w1] = DrydenAxis::low_altitude(1.5, 7.7).unwrap();
    assert!(close(w1.scale_length, 3.048) && close(u1.scale_length, 23.054_800_611_602_21));
    assert_eq!(
        DrydenAxis::low_altitude(0.0, 7.7).unwrap(),
        DrydenAxis::low_altitude(3.0, 7.7).unwrap()
    );
    // At 1000 ft the model becomes isotropic (L_u = L_w = h, σ_u = σ_w), as the handbook says.
    let [u2, _, w2] = DrydenAxis::low_altitude(304.8, 7.7).unwrap();
    assert!(close(u2.scale_length, w2.scale_length) && (u2.sigma - w2.sigma).abs() < 1e-3);
    // Bad input.
    assert_eq!(
        DrydenAxis::low_altitude(305.0, 7.7).err(),
        Some(Error::OutOfRange("altitude"))
    );
    assert_eq!(
        DrydenAxis::low_altitude(-1.0, 7.7).err(),
        Some(Error::Negative("altitude"))
    );
    assert_eq!(
        DrydenAxis::low_altitude(f64::NAN, 7.7).err(),
        Some(Error::NonFinite("altitude"))
    );
    assert_eq!(
        DrydenAxis::low_altitude(2.0, -1.0).err(),
        Some(Error::Negative("wind_at_6m"))
    );
    let ok = [DrydenAxis {
        scale_length: 1.0,
        sigma: 1.0,
    }; 3];
    let bad = |r: Result<Dryden<f64>, Error>| r.err();
    assert_eq!(
        bad(Dryden::new(Vector3::zeros(), 0.0, ok, 0.01)),
        Some(Error::NonPositive("airspeed"))
    );
    assert_eq!(
        bad(Dryden::new(Vector3::zeros(), 1.0, ok, -0.01)),
        Some(Error::NonPositive("dt"))
    );
    assert_eq!(
        bad(Dryden::new(Vector3::new(f64::NAN, 0.0, 0.0), 1.0, ok, 0.01)),
        Some(Error::NonFinite("mean"))
    );
    let mut neg = ok;
    neg[1].sigma = -1.0;
    assert_eq!(
        bad(Dryden::new(Vector3::zeros(), 1.0, neg, 0.01)),
        Some(Error::Negative("sigma"))
    );
    let mut zero = ok;
    zero[2].scale_length = 0.0;
    assert_eq!(
        bad(Dryden::new(Vector3::zeros(), 1.0, zero, 0.01)),
        Some(Error::NonPositive("scale_length"))
    );
}

/// The sampled filters' noise is exact: a unit draw at the first step (each of the five draws
/// in turn, zeros after) gives impulse responses whose summed squares are each component's
/// stationary variance σ², to rounding (the discrete Lyapunov identity of an exactly
/// discretised process). A sign error in one noise term changes the cross-covariance and
/// breaks it.
#[test]
fn impulse_responses_carry_exactly_sigma_squared() {
    struct Impulse {
        at: usize,
        count: usize,
    }
    impl NormalSource<f64> for Impulse {
        fn standard_normal(&mut self) -> f64 {
            let v = if self.count == self.at { 1.0 } else { 0.0 };
            self.count += 1;
            v
        }
    }
    let axes = [
        DrydenAxis {
            scale_length: 20.0,
            sigma: 1.5,
        },
        DrydenAxis {
            scale_length: 12.0,
            sigma: 1.2,
        },
        DrydenAxis {
            scale_length: 4.0,
            sigma: 0.8,
        },
    ];
    let (airspeed, dt) = (5.0, 0.01);
    let mut energy = Vector3::<f64>::zeros();
    for at in 0..5 {
        let mut gust = Dryden::<f64>::new(Vector3::zeros(), airspeed, axes, dt).unwrap();
        let mut source = Impulse { at, count: 0 };
        for _ in 0..100_000 {
            gust.advance(&mut source);
            let c = gust.components();
            energy += c.component_mul(&c);
        }
    }
    for (i, axis) in axes.iter().enumerate() {
        let ratio = energy[i] / (axis.sigma * axis.sigma);
        assert!((ratio - 1.0).abs() < 1e-9, "axis {i}: Σ y² / σ² = {ratio}");
    }
}

/// The sign convention of the second-order filters' noise: a positive unit draw of the second
/// normal of v (draw 2) or of w (draw 4) moves that component up at once (the output gain
/// `σ√3/2` and the Cholesky factor's diagonal are both positive).
#[test]
fn a_positive_second_draw_moves_its_component_up() {
    struct One(usize, usize);
    impl NormalSource<f64> for One {
        fn standard_normal(&mut self) -> f64 {
            self.1 += 1;
            if self.1 - 1 == self.0 { 1.0 } else { 0.0 }
        }
    }
    let axes = [DrydenAxis {
        scale_length: 10.0,
        sigma: 1.0,
    }; 3];
    for (draw, component) in [(2, 1), (4, 2)] {
        let mut gust = Dryden::<f64>::new(Vector3::zeros(), 5.0, axes, 0.01).unwrap();
        gust.advance(&mut One(draw, 0));
        let c = gust.components();
        assert!(c[component] > 0.0, "draw {draw}: {c:?}");
        assert_eq!(c[3 - component], 0.0, "draw {draw}: {c:?}");
    }
}
