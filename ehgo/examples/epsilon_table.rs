//! Estimates a disturbance with both observers and prints the error-versus-ε table.
//!
//! A 2.7 kg body on a 1 kHz loop is pushed by a smooth unknown force
//! `d(t) = 1 + 0.8 sin 1.5t + 0.5 tanh(4(t − 3))` \[N/kg\] while a known input
//! `u = 2 sin 3t` \[N\] is applied. After a 1 s transient the worst velocity and disturbance
//! errors are printed per ε with the fitted log–log slopes: the cascaded EHGO is O(ε) in both,
//! the standard EHGO O(ε²) in velocity and O(ε) in disturbance (`observer-math` §3.3).
//!
//! Run: `cargo run --release -p ehgo --example epsilon_table`

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, InputGain, StandardEhgo, StandardEhgoParams,
};
use nalgebra::Vector1;

fn disturbance(t: f64) -> f64 {
    1.0 + 0.8 * (1.5 * t).sin() + 0.5 * (4.0 * (t - 3.0)).tanh()
}

fn worst_errors<O>(mut observer: O, h: f64, mass: f64) -> Result<(f64, f64), ehgo::Error>
where
    O: ChannelObserver<f64, 1>,
{
    let (mut x1, mut x2) = (0.2, 0.0);
    observer.reset_at_rest(&Vector1::new(x1))?;
    let (mut e2, mut e3) = (0.0f64, 0.0f64);
    let steps = (6.0 / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let estimate = observer.observe(&Vector1::new(x1))?;
        let u = 2.0 * (3.0 * t).sin();
        observer.propagate(&Vector1::new(u))?;
        if t >= 1.0 {
            e2 = e2.max((x2 - estimate.rate[0]).abs());
            e3 = e3.max((disturbance(t) - estimate.disturbance[0]).abs());
        }
        // Exact sampled plant over one period (the disturbance held, as the observer assumes).
        let a = disturbance(t) + u / mass;
        x1 += h * x2 + 0.5 * h * h * a;
        x2 += h * a;
    }
    Ok((e2, e3))
}

fn slope(eps: &[f64], err: &[f64]) -> f64 {
    let n = eps.len() as f64;
    let lx: Vec<f64> = eps.iter().map(|e| e.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|e| e.ln()).collect();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn main() -> Result<(), ehgo::Error> {
    let (h, mass) = (1e-3, 2.7);
    let epsilons = [0.08, 0.04, 0.02, 0.01, 0.005];
    println!(
        "Disturbance estimation, h = {h} s, m0 = m = {mass} kg, errors = max over t in [1, 6] s"
    );
    println!(
        "cascaded: l1 = 4, l2 = 1 (critically damped in closed loop); standard: alpha = (3, 3, 1)\n"
    );
    println!(
        "{:>8} | {:>12} {:>12} | {:>12} {:>12}",
        "eps", "casc |e2|", "casc |e3|", "std |e2|", "std |e3|"
    );
    let mut rows = Vec::new();
    for &eps in &epsilons {
        let cascaded = CascadedEhgo::<f64, 1>::new(
            &CascadedEhgoParams::uniform(4.0, 1.0, eps, h)
                .with_input_gain(InputGain::NominalMass([mass])),
        )?;
        let standard = StandardEhgo::<f64, 1>::new(
            &StandardEhgoParams::binomial(eps, h).with_input_gain(InputGain::NominalMass([mass])),
        )?;
        let (c2, c3) = worst_errors(cascaded, h, mass)?;
        let (s2, s3) = worst_errors(standard, h, mass)?;
        println!("{eps:>8} | {c2:>12.3e} {c3:>12.3e} | {s2:>12.3e} {s3:>12.3e}");
        rows.push([c2, c3, s2, s3]);
    }
    let column = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<_>>();
    println!(
        "{:>8} | {:>12.2} {:>12.2} | {:>12.2} {:>12.2}",
        "slope",
        slope(&epsilons, &column(0)),
        slope(&epsilons, &column(1)),
        slope(&epsilons, &column(2)),
        slope(&epsilons, &column(3))
    );
    Ok(())
}
