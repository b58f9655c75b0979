//! Dynamic response of a single degree of freedom (CELAS2 k + CONM2 m on grid 1, component 2)
//! against closed forms: free decay, harmonic steady state, step overshoot, transient → periodic,
//! and an independent Newmark average-acceleration integration.

use boomdyn::excitation::route::LoadPoint;
use boomdyn::excitation::{Excitation, FourierSeries, LoadTable};
use boomdyn::io::bdf::read_text;
use boomdyn::solve::normal_modes::{normal_modes, Modes, ModesRequest};
use boomdyn::solve::periodic::{periodic, PeriodicOptions};
use boomdyn::solve::transient::{
    run_transient, transient, Damping, Quantity, Response, Start, TransientOptions,
};
use nalgebra::{Complex, Vector3};
use std::f64::consts::PI;
use std::path::Path;

const K: f64 = 1000.0;
const M: f64 = 2.5;
/// ω = √(k/m) = 20 rad/s.
const OMEGA: f64 = 20.0;
const F: f64 = 150.0;

fn sdof() -> Modes {
    let deck = format!(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nCELAS2,10,{K},1,2\nCONM2,20,1,,{M}\n\
         ENDDATA\n"
    );
    let model = read_text(Path::new("sdof.bdf"), &deck).unwrap().model;
    let request = ModesRequest {
        count: Some(1),
        ..Default::default()
    };
    let modes = normal_modes(&model, &request, &|_| {}).unwrap();
    assert!((modes.eigenvalues[0].sqrt() / OMEGA - 1.0).abs() < 1e-12);
    modes
}

fn options(dt: f64, duration: f64, zeta: f64) -> TransientOptions {
    TransientOptions {
        modes: None,
        dt,
        duration,
        damping: Damping::Ratio(zeta),
        outputs: vec![1],
        start: Start::Rest,
        statics: None,
    }
}

fn uy(r: &Response) -> &[f64] {
    r.series(Quantity::Displacement, 1, 1).unwrap()
}

/// A table of forces in Y at grid 1.
fn table(times: &[f64], fy: &[f64]) -> Excitation {
    Excitation::Table(LoadTable {
        points: vec![LoadPoint::node(1)],
        times: times.to_vec(),
        forces: fy.iter().map(|&f| vec![0.0, f, 0.0]).collect(),
    })
}

/// Local maxima refined by a parabola through the three samples: (time, value).
fn peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    (1..x.len() - 1)
        .filter(|&j| x[j] > x[j - 1] && x[j] >= x[j + 1])
        .map(|j| {
            let (a, b, c) = (x[j - 1], x[j], x[j + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            (t[j] + d * (t[1] - t[0]), b - 0.25 * (a - c) * d)
        })
        .collect()
}

#[test]
fn free_decay_matches_the_logarithmic_decrement() {
    let modes = sdof();
    for zeta in [0.01, 0.05, 0.2] {
        // A triangular pulse over 0.02 s, then free vibration.
        let exc = table(&[0.0, 0.01, 0.02], &[0.0, F, 0.0]);
        let r = run_transient(&modes, &exc, &options(2.0e-4, 3.0, zeta)).unwrap();
        let start = r.times.partition_point(|&t| t <= 0.02);
        let p = peaks(&r.times[start..], &uy(&r)[start..]);
        let expected = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
        let td = 2.0 * PI / (OMEGA * (1.0 - zeta * zeta).sqrt());
        let mut worst: f64 = 0.0;
        for w in p.windows(2).take(4) {
            let delta = (w[0].1 / w[1].1).ln();
            worst = worst.max((delta / expected - 1.0).abs());
            assert!(((w[1].0 - w[0].0) / td - 1.0).abs() < 1e-5);
        }
        println!("free decay ζ = {zeta}: δ = {expected:.6}, worst relative error {worst:.2e}");
        assert!(p.len() >= 5 && worst < 1e-5, "{worst}");
    }
}

fn sine(frequency: f64) -> FourierSeries {
    FourierSeries {
        frequency,
        mean: vec![Vector3::zeros()],
        // F sin(Ωt) = Re(−iF e^{iΩt}).
        coefficients: vec![vec![Vector3::new(
            Complex::new(0.0, 0.0),
            Complex::new(0.0, -F),
            Complex::new(0.0, 0.0),
        )]],
    }
}

fn periodic_options(zeta: f64, periods: usize) -> PeriodicOptions {
    PeriodicOptions {
        modes: None,
        damping: Damping::Ratio(zeta),
        outputs: vec![1],
        periods,
        samples_per_period: 2000,
        statics: None,
    }
}

#[test]
fn harmonic_steady_state_amplitude() {
    let modes = sdof();
    let zeta = 0.05;
    let mut worst: f64 = 0.0;
    for r in [0.1, 0.3, 0.5, 0.8, 0.95, 1.0, 1.05, 1.5, 2.0, 3.0] {
        let series = sine(r * OMEGA / (2.0 * PI));
        let resp = periodic(
            &modes,
            &[LoadPoint::node(1)],
            &series,
            &periodic_options(zeta, 1),
        )
        .unwrap();
        let got = resp.amplitude(1, 1).unwrap();
        let exact = (F / K) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
        let err = (got / exact - 1.0).abs();
        worst = worst.max(err);
        println!("r = {r}: amplitude {got:.6e}, exact {exact:.6e}, rel err {err:.1e}");
        assert!(err < 1e-3, "r = {r}: {err}");
        // Nothing in X or Z.
        assert_eq!(resp.amplitude(1, 0), Some(0.0));
    }
    println!("harmonic worst relative error {worst:.2e}");
}

#[test]
fn periodic_mean_is_the_static_response() {
    let modes = sdof();
    let mut series = sine(3.0);
    series.mean = vec![Vector3::new(0.0, 2.0 * F, 0.0)];
    let resp = periodic(
        &modes,
        &[LoadPoint::node(1)],
        &series,
        &periodic_options(0.02, 2),
    )
    .unwrap();
    let u = uy(&resp);
    let mean = u[..u.len() - 1].iter().sum::<f64>() / (u.len() - 1) as f64;
    assert!((mean / (2.0 * F / K) - 1.0).abs() < 1e-12, "{mean}");
}

#[test]
fn step_response_overshoot() {
    let modes = sdof();
    for zeta in [0.02, 0.1, 0.3] {
        let exc = table(&[0.0, 10.0], &[F, F]);
        let r = run_transient(&modes, &exc, &options(1.0e-4, 1.0, zeta)).unwrap();
        let p = peaks(&r.times, uy(&r));
        let stat = F / K;
        let overshoot = p[0].1 / stat - 1.0;
        let exact = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        let err = (overshoot / exact - 1.0).abs();
        println!("step ζ = {zeta}: overshoot {overshoot:.6}, exact {exact:.6}, rel err {err:.1e}");
        assert!(err < 1e-5, "{err}");
        // Velocity and acceleration start from rest under the full load.
        assert_eq!(r.series(Quantity::Velocity, 1, 1).unwrap()[0], 0.0);
        let a0 = r.series(Quantity::Acceleration, 1, 1).unwrap()[0];
        assert!((a0 / (F / M) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn long_transient_converges_to_the_periodic_solution() {
    let modes = sdof();
    let zeta = 0.05;
    for r in [0.8, 1.0, 2.0] {
        let big_omega = r * OMEGA;
        let period = 2.0 * PI / big_omega;
        let dt = period / 1000.0;
        let duration = period * (20.0 / period).ceil();
        let forces = |t: f64| vec![Vector3::new(0.0, F * (big_omega * t).sin(), 0.0)];
        let tr = transient(
            &modes,
            &[LoadPoint::node(1)],
            &forces,
            Some(period),
            &options(dt, duration, zeta),
        )
        .unwrap();
        let series = sine(big_omega / (2.0 * PI));
        let mut popts = periodic_options(zeta, 5);
        popts.samples_per_period = 1000;
        let st = periodic(&modes, &[LoadPoint::node(1)], &series, &popts).unwrap();
        let (a_tr, a_st) = (tr.amplitude(1, 1).unwrap(), st.amplitude(1, 1).unwrap());
        let err = (a_tr / a_st - 1.0).abs();
        // Pointwise over the last period: the same phase (t = nT is the same instant).
        let u_tr = &uy(&tr)[uy(&tr).len() - 1001..];
        let u_st = &uy(&st)[uy(&st).len() - 1001..];
        let diff = u_tr
            .iter()
            .zip(u_st)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "r = {r}: transient amplitude {a_tr:.6e}, periodic {a_st:.6e}, rel {err:.1e}, \
             max pointwise difference / amplitude {:.1e}",
            diff / a_st
        );
        assert!(err < 1e-3 && diff / a_st < 1e-3, "{err} {diff}");
    }
}

/// Newmark average acceleration (γ = 1/2, β = 1/4) for a single mode of unit mass.
fn newmark(omega: f64, zeta: f64, dt: f64, steps: usize, p: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let (c, k) = (2.0 * zeta * omega, omega * omega);
    let (mut u, mut v) = (0.0, 0.0);
    let mut a = p(0.0) - c * v - k * u;
    let keff = k + 2.0 * c / dt + 4.0 / (dt * dt);
    let mut out = Vec::with_capacity(steps + 1);
    out.push(u);
    for j in 1..=steps {
        let rhs = p(j as f64 * dt)
            + (4.0 / (dt * dt)) * u
            + (4.0 / dt) * v
            + a
            + c * ((2.0 / dt) * u + v);
        let u1 = rhs / keff;
        let v1 = 2.0 * (u1 - u) / dt - v;
        a = 4.0 * (u1 - u) / (dt * dt) - 4.0 * v / dt - a;
        (u, v) = (u1, v1);
        out.push(u);
    }
    out
}

#[test]
fn exact_integrator_agrees_with_fine_newmark() {
    let modes = sdof();
    let zeta = 0.03;
    let dt = 0.005;
    // A piecewise-linear load on the coarse grid (exact for the recurrence at dt).
    let knots: Vec<f64> = (0..=400).map(|j| j as f64 * dt).collect();
    let fy: Vec<f64> = knots
        .iter()
        .map(|&t| F * ((7.0 * t).sin() + if t < 0.3 { 2.0 * t / 0.3 } else { 0.0 }))
        .collect();
    let exc = table(&knots, &fy);
    let r = run_transient(&modes, &exc, &options(dt, 2.0, zeta)).unwrap();
    let fine = newmark(OMEGA, zeta, dt / 100.0, 40_000, &|t| {
        exc.forces_at(t)[0].y / M
    });
    let u = uy(&r);
    let scale = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = u
        .iter()
        .enumerate()
        .map(|(j, x)| (x - fine[100 * j]).abs())
        .fold(0.0, f64::max);
    println!(
        "exact (dt = {dt}) vs Newmark (dt/100): max |Δu| / max |u| = {:.2e}",
        diff / scale
    );
    assert!(diff / scale < 1e-5);
}

#[test]
fn damping_forms_and_csv() {
    let omegas = [10.0, 40.0];
    let z = Damping::Rayleigh {
        alpha: 0.4,
        beta: 0.001,
    }
    .ratios(&omegas)
    .unwrap();
    assert!((z[0] - 0.025).abs() < 1e-15 && (z[1] - 0.025).abs() < 1e-15);
    assert!(Damping::PerMode(vec![0.01]).ratios(&omegas).is_err());
    assert!(Damping::Ratio(1.0).ratios(&omegas).is_err());

    let modes = sdof();
    let exc = table(&[0.0, 1.0], &[F, F]);
    let r = run_transient(&modes, &exc, &options(0.1, 0.3, 0.05)).unwrap();
    let text = r.csv_text(&[Quantity::Displacement, Quantity::Velocity]);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,1.ux,1.uy,1.uz,1.vx,1.vy,1.vz"));
    assert_eq!(lines.count(), 4);
    let dir = std::env::temp_dir().join(format!("boomdyn-response-{}", std::process::id()));
    let path = dir.join("tip.csv");
    r.to_csv(&path).unwrap();
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(written.starts_with("t,1.ux,1.uy,1.uz\n0,"));
    std::fs::remove_dir_all(&dir).unwrap();
    // Unknown outputs and load points are errors.
    let mut o = options(0.1, 0.3, 0.05);
    o.outputs = vec![7];
    assert!(run_transient(&modes, &exc, &o).is_err());
}

#[test]
fn rhai_run_transient_and_amplitude() {
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let dir = std::env::temp_dir().join(format!("boomdyn-response-rhai-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let deck = dir.join("sdof.bdf");
    std::fs::write(
        &deck,
        format!(
            "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nCELAS2,10,{K},1,2\n\
             CONM2,20,1,,{M}\nEIGRL,1,,,1\nENDDATA\n"
        ),
    )
    .unwrap();
    let loads = dir.join("loads.csv");
    std::fs::write(
        &loads,
        format!("t,1.fx,1.fy,1.fz\n0,0,{F},0\n100,0,{F},0\n"),
    )
    .unwrap();
    let out = dir.join("u.csv");
    let script = format!(
        r#"let m = load_model("{}");
           let modes = run_modal(m, #{{ count: 1 }});
           let exc = load_excitation("{}");
           let r = run_transient(m, exc, #{{ modes: modes, dt: 0.0005, duration: 1.0, damping: 0.1, outputs: [1] }});
           r.to_csv("{}");
           r.amplitude(1, "y")"#,
        deck.display(),
        loads.display(),
        out.display()
    );
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let a: f64 = engine.eval(&script).unwrap();
    // Step response: from 0 to the first peak (1 + overshoot)·F/k, halved.
    let exact = 0.5 * (F / K) * (1.0 + (-0.1 * PI / (1.0f64 - 0.01).sqrt()).exp());
    println!("Rhai step amplitude {a:.6e}, exact {exact:.6e}");
    assert!((a / exact - 1.0).abs() < 1e-5);
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .starts_with("t,1.ux,1.uy,1.uz\n"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pumping_excitation_transient_converges_to_periodic() {
    use boomdyn::excitation::PumpingCondition;
    use boomdyn::solve::periodic::run_periodic;
    let deck = format!(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nGRID,2,,-1.,0.,0.,,123456\n\
         GRID,3,,0.,1.,0.,,123456\nCELAS2,10,{K},1,2\nCONM2,20,1,,{M}\nENDDATA\n"
    );
    let model = read_text(Path::new("bend.bdf"), &deck).unwrap().model;
    let request = ModesRequest {
        count: Some(1),
        ..Default::default()
    };
    let modes = normal_modes(&model, &request, &|_| {}).unwrap();
    let mut condition = PumpingCondition::new(7.0e6, 0.267);
    condition.harmonics = Some(12);
    let route = [
        (LoadPoint::node(2), Vector3::new(-1.0, 0.0, 0.0)),
        (LoadPoint::node(1), Vector3::zeros()),
        (LoadPoint::node(3), Vector3::new(0.0, 1.0, 0.0)),
    ];
    let exc = Excitation::from_route(&route, &[0.0625], &condition).unwrap();
    let period = exc.period().unwrap();
    let zeta = 0.05;
    let st = run_periodic(
        &modes,
        &exc,
        &PeriodicOptions {
            modes: None,
            damping: Damping::Ratio(zeta),
            outputs: vec![1],
            periods: 5,
            samples_per_period: 4000,
            statics: None,
        },
    )
    .unwrap();
    let tr = run_transient(&modes, &exc, &options(period / 4000.0, 10.0 * period, zeta)).unwrap();
    let (a_tr, a_st) = (tr.amplitude(1, 1).unwrap(), st.amplitude(1, 1).unwrap());
    let err = (a_tr / a_st - 1.0).abs();
    println!(
        "pumping, 12 harmonics: transient amplitude {a_tr:.6e}, periodic {a_st:.6e}, rel {err:.1e}"
    );
    assert!(a_st > 0.0 && err < 1e-3, "{a_tr} {a_st}");
}
