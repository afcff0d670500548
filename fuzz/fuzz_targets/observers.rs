//! Every observer, every hot-path entry point, arbitrary bytes as f32/f64 values: no panic,
//! no non-finite `Ok`, refusals change nothing, and after the hostile bytes a run of good samples
//! is never refused (no trapped state).
#![no_main]

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, Estimate, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPowerEhgo, LowPowerEhgoParams, StandardEhgo, StandardEhgoParams,
};
use libfuzzer_sys::fuzz_target;
use nalgebra::{RealField, Vector2};

fn drive<T, O>(mut o: O, data: &[u8], read: impl Fn(&[u8]) -> T, width: usize)
where
    T: RealField + Copy,
    O: ChannelObserver<T, 2> + Copy + PartialEq + core::fmt::Debug,
{
    let finite = |e: &Estimate<T, 2>| {
        e.rate
            .iter()
            .chain(e.disturbance.iter())
            .all(|v| v.is_finite())
    };
    for chunk in data.chunks_exact(1 + 4 * width) {
        let v = |i: usize| read(&chunk[1 + i * width..1 + (i + 1) * width]);
        let a = Vector2::new(v(0), v(1));
        let b = Vector2::new(v(2), v(3));
        let before = o;
        let result = match chunk[0] % 6 {
            0 => o.observe(&a).map(|e| assert!(finite(&e), "{e:?}")),
            1 => o.propagate(&a),
            2 => o.set_known_acceleration(&a),
            3 => o.reset_at_rest(&a),
            4 => o.reset_to(
                &a,
                &Estimate {
                    rate: b,
                    disturbance: a,
                },
            ),
            _ => o.observe(&a).map(|_| ()).and_then(|()| o.propagate(&b)),
        };
        if let Err(e) = result {
            if chunk[0] % 6 != 5 {
                assert_eq!(before, o, "{e:?} changed the state");
            }
        }
        assert!(finite(&o.estimate()));
    }
    let _ = o.set_known_acceleration(&Vector2::zeros());
    let mut refused = 0;
    for _ in 0..50 {
        refused += usize::from(o.observe(&Vector2::zeros()).is_err());
        refused += usize::from(o.propagate(&Vector2::zeros()).is_err());
    }
    assert!(refused <= 2, "trapped: {refused} good calls refused: {o:?}");
}

fn f32_of(b: &[u8]) -> f32 {
    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
}
fn f64_of(b: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(b);
    f64::from_le_bytes(a)
}

fuzz_target!(|data: &[u8]| {
    let (Some(&selector), rest) = (data.first(), data.get(1..).unwrap_or(&[])) else {
        return;
    };
    let c = CascadedEhgoParams::<2>::uniform(4.0, 1.0, 0.02, 1e-3);
    let s = StandardEhgoParams::<2>::binomial(0.02, 1e-3);
    let f = FilteredCascadedEhgoParams::new(c, 0.005);
    let l = LowPowerEhgoParams::<2>::binomial(0.02, 1e-3);
    match selector % 10 {
        0 => drive(CascadedEhgo::<f32, 2>::new(&c).unwrap(), rest, f32_of, 4),
        1 => drive(CascadedEhgo::<f64, 2>::new(&c).unwrap(), rest, f64_of, 8),
        2 => drive(StandardEhgo::<f32, 2>::new(&s).unwrap(), rest, f32_of, 4),
        3 => drive(
            StandardEhgo::<f64, 2>::new(&s.with_filtered_estimate()).unwrap(),
            rest,
            f64_of,
            8,
        ),
        4 => drive(
            StandardEhgo::<f32, 2>::new(&s.with_filtered_estimate()).unwrap(),
            rest,
            f32_of,
            4,
        ),
        5 => drive(
            FilteredCascadedEhgo::<f32, 2>::new(&f).unwrap(),
            rest,
            f32_of,
            4,
        ),
        6 => drive(
            FilteredCascadedEhgo::<f64, 2>::new(&f).unwrap(),
            rest,
            f64_of,
            8,
        ),
        7 => drive(LowPowerEhgo::<f32, 2>::new(&l).unwrap(), rest, f32_of, 4),
        8 => drive(LowPowerEhgo::<f64, 2>::new(&l).unwrap(), rest, f64_of, 8),
        _ => drive(StandardEhgo::<f64, 2>::new(&s).unwrap(), rest, f64_of, 8),
    }
});
