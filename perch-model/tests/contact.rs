use perch_model::{ContactExponent, HuntCrossley};

#[test]
fn print_calibration() {
    let hc = HuntCrossley::calibrated(ContactExponent::Linear, 2.7, 0.3, 0.25, 67.5).unwrap();
    println!("{hc:?}");
    println!("{:?}", hc.impact(2.7, 0.3).unwrap());
    println!("paper {:?}", HuntCrossley::paper().impact(2.7, 0.3).unwrap());
    let hz = HuntCrossley::calibrated(ContactExponent::Hertz, 2.7, 0.3, 0.25, 67.5).unwrap();
    println!("{hz:?} {:?}", hz.impact(2.7, 0.3).unwrap());
    let spec = HuntCrossley::from_restitution(hc.stiffness, ContactExponent::Linear, 0.25, 0.3).unwrap();
    println!("spec formula {:?}", spec.impact(2.7, 0.3).unwrap());
    for v in [0.1, 0.2, 0.5, 1.0] { println!("v {v}: {:?}", hc.impact(2.7, v).unwrap()); }
}
