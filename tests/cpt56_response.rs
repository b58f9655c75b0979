//! Issue 6 on a bundled truck: cpt56 in its horizontal posture pumping at 7 MPa and 0.267 Hz.
//! The tip spectrum of the periodic steady state has its peaks on multiples of 0.267 Hz, and
//! every peak is labelled with its nearest natural frequency.

use boomdyn::script::new_engine;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

#[test]
fn horizontal_cpt56_tip_peaks_lie_on_pumping_harmonics_and_name_the_nearest_mode() {
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/models/cpt56/cpt56.bdf");
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let script = format!(
        r#"
        let m = load_model({deck:?});
        set_posture(m, "horizontal");
        let modes = run_modal(m, #{{ count: 20 }});
        let exc = load_excitation(m, #{{ pressure_mpa: 7.0, frequency_hz: 0.267 }});
        let r = run_periodic(m, exc, #{{ modes: modes, damping: 0.02, outputs: ["tip"] }});
        [modes.frequencies(), r.peaks("tip", "y", 6), r.peaks("tip", "z", 6)]
        "#
    );
    let out: rhai::Array = engine.eval(&script).unwrap();
    let natural: Vec<f64> = out[0]
        .clone()
        .into_array()
        .unwrap()
        .iter()
        .map(|f| f.as_float().unwrap())
        .collect();
    let mut labelled_near = 0;
    for dir in [1, 2] {
        for p in out[dir].clone().into_array().unwrap() {
            let p = p.cast::<rhai::Map>();
            let f = p["frequency_hz"].as_float().unwrap();
            let k = p["harmonic"].as_int().unwrap() as f64;
            assert!(
                (f - k * 0.267).abs() < 1e-6,
                "peak at {f} Hz is not k·0.267"
            );
            // The label is the nearest natural frequency, independently found here.
            let (nearest, fn_hz) = natural
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
                .map(|(i, &fr)| (i + 1, fr))
                .unwrap();
            assert_eq!(
                p["mode"].as_int().unwrap() as usize,
                nearest,
                "peak at {f} Hz"
            );
            assert!((p["mode_hz"].as_float().unwrap() - fn_hz).abs() < 1e-12);
            if ((f - fn_hz) / fn_hz).abs() < 0.05 {
                labelled_near += 1;
            }
        }
    }
    // At least one harmonic sits within 5 % of a natural frequency and carries its label.
    assert!(
        labelled_near >= 1,
        "no peak near a natural frequency: {natural:?}"
    );
}
