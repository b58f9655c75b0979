//! Solver side of the dynamic response against independent references: the static solution and
//! the residual-flexibility correction on a CBAR cantilever (beam theory), the static start,
//! the damping table, the modal FRF (SDOF closed form, 2-DOF dense direct solve with Rayleigh
//! damping), outputs in a boom body frame (posture geometry), and the Rhai functions.

use boomdyn::excitation::route::LoadPoint;
use boomdyn::excitation::{Excitation, LoadTable};
use boomdyn::io::bdf::read_text;
use boomdyn::model::Model;
use boomdyn::solve::frf::{frf, FrfOptions, HarmonicLoad};
use boomdyn::solve::normal_modes::{normal_modes, Modes, ModesRequest};
use boomdyn::solve::static_solve::{solve_static, Flexibility, NodalForce};
use boomdyn::solve::transient::{
    run_transient, Damping, Quantity, Start, StaticCorrection, TransientOptions,
};
use nalgebra::{Complex, Vector3};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

const E: f64 = 2.1e11;
const I: f64 = 2.0e-6;
const LENGTH: f64 = 2.0;
const ELEMENTS: usize = 10;

/// Cantilever along X, clamped at grid 1, grids 1..=11 every 0.2 m, CBAR with I1 = I2 = I and
/// no shear flexibility (Euler–Bernoulli: nodal deflections exact for point loads).
///
/// ```text
///  |=o===o===o===o===o===o===o===o===o===o===o  → x
///  1   2   3   4   5   6   7   8   9  10  11
/// ```
fn cantilever() -> Model {
    cantilever_with(E)
}

fn cantilever_with(e: f64) -> Model {
    let mut deck = format!("SOL 103\nCEND\nBEGIN BULK\nMAT1,1,{e:e},,0.3,7850.\n");
    deck.push_str("PBAR,1,1,0.005,2.0e-6,2.0e-6,4.0e-6\n");
    for g in 1..=ELEMENTS + 1 {
        let x = LENGTH * (g - 1) as f64 / ELEMENTS as f64;
        let ps = if g == 1 { "123456" } else { "" };
        deck.push_str(&format!("GRID,{g},,{x},0.,0.,,{ps}\n"));
    }
    for e in 1..=ELEMENTS {
        deck.push_str(&format!("CBAR,{e},1,{e},{},0.,1.,0.\n", e + 1));
    }
    deck.push_str("ENDDATA\n");
    read_text(Path::new("cantilever.bdf"), &deck).unwrap().model
}

fn modes_of(model: &Model, count: usize) -> Modes {
    let request = ModesRequest {
        count: Some(count),
        ..Default::default()
    };
    normal_modes(model, &request, &|_| {}).unwrap()
}

/// Deflection at x of a cantilever under P at a (Timoshenko & Gere): P x²(3a − x)/(6EI) for
/// x ≤ a, P a²(3x − a)/(6EI) beyond.
fn beam_deflection(p: f64, a: f64, x: f64) -> f64 {
    if x <= a {
        p * x * x * (3.0 * a - x) / (6.0 * E * I)
    } else {
        p * a * a * (3.0 * x - a) / (6.0 * E * I)
    }
}

const TIP: u32 = 11;
const MID: u32 = 6;
const P_TIP_Z: f64 = 1000.0;
const P_MID_Y: f64 = -400.0;

/// u_z and u_y at (x of `node`) under the two loads.
fn beam_static(node: u32) -> Vector3<f64> {
    let x = LENGTH * (node - 1) as f64 / ELEMENTS as f64;
    Vector3::new(
        0.0,
        beam_deflection(P_MID_Y, LENGTH / 2.0, x),
        beam_deflection(P_TIP_Z, LENGTH, x),
    )
}

/// Constant loads held over the run: P_TIP_Z at the tip, P_MID_Y at mid-span.
fn constant_loads() -> Excitation {
    Excitation::Table(LoadTable {
        points: vec![LoadPoint::node(TIP), LoadPoint::node(MID)],
        times: vec![0.0, 100.0],
        forces: vec![vec![0.0, 0.0, P_TIP_Z, 0.0, P_MID_Y, 0.0]; 2],
    })
}

#[test]
fn static_solution_matches_beam_theory() {
    let model = cantilever();
    let cases = vec![vec![
        NodalForce {
            node: TIP,
            force: Vector3::new(0.0, 0.0, P_TIP_Z),
        },
        NodalForce {
            node: MID,
            force: Vector3::new(0.0, P_MID_Y, 0.0),
        },
    ]];
    let s = solve_static(&model, None, &cases).unwrap();
    for node in [3, MID, 8, TIP] {
        let u = s.at(0, node).unwrap();
        let exact = beam_static(node);
        for d in [1, 2] {
            let err = (u[d] / exact[d] - 1.0).abs();
            assert!(err < 1e-9, "grid {node} dir {d}: {} vs {}", u[d], exact[d]);
        }
    }
}

/// Goal: with the residual correction the static response equals the direct static solution
/// (to 1e-8) for any number of modes; without it the reported error is the truncation error
/// computed independently from the mode shapes and beam theory, and it falls with more modes.
#[test]
fn residual_correction_recovers_the_static_solution() {
    let model = cantilever();
    let modes = modes_of(&model, 12);
    let outputs = vec![TIP, MID, 8];
    let flex = Arc::new(Flexibility::new(&model, &modes, &[TIP, MID], &outputs).unwrap());
    let exc = constant_loads();
    let mut previous = f64::INFINITY;
    for n in [1, 2, 4, 8, 12] {
        for apply in [false, true] {
            let options = TransientOptions {
                modes: Some(n),
                dt: 0.01,
                duration: 0.2,
                damping: Damping::Ratio(0.02),
                outputs: outputs.clone(),
                start: Start::Static,
                statics: Some(StaticCorrection {
                    flexibility: flex.clone(),
                    apply,
                }),
            };
            let r = run_transient(&modes, &exc, &options).unwrap();
            // Independent modal static sum Σ φ φᵀF / ω² and beam theory.
            let (mut err2, mut norm2) = (0.0, 0.0);
            let mut worst: f64 = 0.0;
            for &o in &outputs {
                let exact = beam_static(o);
                let modal: Vector3<f64> = (0..n)
                    .map(|i| {
                        let s = |g: u32| {
                            let v = modes.shape_at(i, g).unwrap();
                            Vector3::new(v[0], v[1], v[2])
                        };
                        let pf = s(TIP).z * P_TIP_Z + s(MID).y * P_MID_Y;
                        s(o) * pf / modes.eigenvalues[i]
                    })
                    .sum();
                err2 += (modal - exact).norm_squared();
                norm2 += exact.norm_squared();
                let expected = if apply { exact } else { modal };
                for d in [1, 2] {
                    for &u in r.series(Quantity::Displacement, o, d).unwrap() {
                        worst = worst.max((u - expected[d]).abs() / exact.norm());
                    }
                }
            }
            let truncation = (err2 / norm2).sqrt();
            let reported = r.static_error.unwrap();
            println!(
                "{n} modes, residual {apply}: max |u − u_ref|/|u_static| = {worst:.1e}, reported \
                 static error {reported:.3e}, independent truncation error {truncation:.3e}"
            );
            // Constant under the constant load from the static start.
            assert!(worst < 1e-8, "{worst}");
            if apply {
                assert!(reported < 1e-12, "{reported}");
            } else {
                assert!((reported / truncation - 1.0).abs() < 1e-6);
                assert!(truncation < previous);
                previous = truncation;
            }
        }
    }
    assert!(previous < 1e-2, "12 modes still leave {previous}");
}

#[test]
fn modes_from_another_state_are_refused() {
    let model = cantilever();
    let modes = modes_of(&model, 3);
    let stiffer = cantilever_with(2.0 * E);
    let e = Flexibility::new(&stiffer, &modes, &[TIP], &[TIP]).unwrap_err();
    assert!(e.to_string().contains("φᵀKφ"), "{e}");
}

/// Single degree of freedom, k and m on grid 1 component 2 (as tests/response.rs).
fn sdof(k: f64, m: f64) -> (Model, Modes) {
    let deck = format!(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nCELAS2,10,{k},1,2\nCONM2,20,1,,{m}\n\
         ENDDATA\n"
    );
    let model = read_text(Path::new("sdof.bdf"), &deck).unwrap().model;
    let modes = modes_of(&model, 1);
    (model, modes)
}

#[test]
fn static_start_under_a_constant_load_stays_constant() {
    let (k, m, f) = (1000.0, 2.5, 150.0);
    let (_, modes) = sdof(k, m);
    let exc = Excitation::Table(LoadTable {
        points: vec![LoadPoint::node(1)],
        times: vec![0.0, 10.0],
        forces: vec![vec![0.0, f, 0.0]; 2],
    });
    let mut o = TransientOptions {
        modes: None,
        dt: 1e-3,
        duration: 2.0,
        damping: Damping::Ratio(0.02),
        outputs: vec![1],
        start: Start::Static,
        statics: None,
    };
    let r = run_transient(&modes, &exc, &o).unwrap();
    let u = r.series(Quantity::Displacement, 1, 1).unwrap();
    let worst = u
        .iter()
        .map(|x| (x / (f / k) - 1.0).abs())
        .fold(0.0, f64::max);
    let a = r.series(Quantity::Acceleration, 1, 1).unwrap();
    let v = r.series(Quantity::Velocity, 1, 1).unwrap();
    let moving = v.iter().chain(a).map(|x| x.abs()).fold(0.0, f64::max);
    println!("static start: max |u/(F/k) − 1| = {worst:.1e}, max |v|, |a| = {moving:.1e}");
    assert!(worst < 1e-12 && moving < 1e-9);
    // From rest the same load overshoots.
    o.start = Start::Rest;
    let r = run_transient(&modes, &exc, &o).unwrap();
    let peak = r
        .series(Quantity::Displacement, 1, 1)
        .unwrap()
        .iter()
        .fold(0.0f64, |m, &x| m.max(x));
    assert!(peak > 1.9 * f / k);
}

#[test]
fn damping_table_interpolates_by_frequency() {
    // 1 Hz and 3 Hz modes on a table 0.02 at 0.5 Hz … 0.06 at 2.5 Hz: ζ(1) = 0.03, ζ(3) = 0.06.
    let table = Damping::Table(vec![[0.5, 0.02], [2.5, 0.06]]);
    let w = [2.0 * PI, 6.0 * PI, 0.2 * PI];
    let z = table.ratios(&w).unwrap();
    assert!((z[0] - 0.03).abs() < 1e-15 && (z[1] - 0.06).abs() < 1e-15);
    assert!((z[2] - 0.02).abs() < 1e-15);
    for bad in [
        vec![],
        vec![[2.0, 0.02], [1.0, 0.03]],
        vec![[1.0, 0.02], [1.0, 0.03]],
        vec![[-1.0, 0.02]],
        vec![[1.0, -0.02]],
        vec![[1.0, 1.5]],
    ] {
        let e = Damping::Table(bad.clone()).ratios(&w).unwrap_err();
        assert!(e.to_string().starts_with("damping table:"), "{bad:?}: {e}");
    }
    // A run with the table decays at the interpolated ratio: SDOF at 20/(2π) Hz.
    let (_, modes) = sdof(1000.0, 2.5);
    let f0 = 20.0 / (2.0 * PI);
    let exc = Excitation::Table(LoadTable {
        points: vec![LoadPoint::node(1)],
        times: vec![0.0, 0.01, 0.02],
        forces: vec![vec![0.0, 0.0, 0.0], vec![0.0, 100.0, 0.0], vec![0.0; 3]],
    });
    let run = |damping: Damping| {
        let o = TransientOptions {
            modes: None,
            dt: 1e-3,
            duration: 1.0,
            damping,
            outputs: vec![1],
            start: Start::Rest,
            statics: None,
        };
        run_transient(&modes, &exc, &o).unwrap()
    };
    let by_table = run(Damping::Table(vec![[0.0, 0.01], [2.0 * f0, 0.09]]));
    let by_ratio = run(Damping::Ratio(0.05));
    assert_eq!(by_table.displacement, by_ratio.displacement);
}

#[test]
fn sdof_frf_matches_the_closed_form() {
    let (k, m, zeta) = (1000.0, 2.5, 0.05);
    let (_, modes) = sdof(k, m);
    let omega = (k / m).sqrt();
    let options = FrfOptions {
        modes: None,
        damping: Damping::Ratio(zeta),
        from_hz: 0.0,
        to_hz: 3.0 * omega / (2.0 * PI),
        steps: 300,
        outputs: vec![1],
        statics: None,
    };
    let load = [HarmonicLoad {
        node: 1,
        force: Vector3::new(
            Complex::new(0.0, 0.0),
            Complex::new(2.0, 0.0),
            Complex::new(0.0, 0.0),
        ),
    }];
    let h = frf(&modes, &load, &options).unwrap();
    assert_eq!(h.frequencies_hz.len(), 301);
    let (mag, phase) = (h.magnitude(1, 1).unwrap(), h.phase_deg(1, 1).unwrap());
    let mut worst: f64 = 0.0;
    for (j, f) in h.frequencies_hz.iter().enumerate() {
        let r = 2.0 * PI * f / omega;
        let exact = 2.0 / k / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
        let exact_phase = -(2.0 * zeta * r).atan2(1.0 - r * r).to_degrees();
        worst = worst.max((mag[j] / exact - 1.0).abs());
        assert!((phase[j] - exact_phase).abs() < 1e-9, "{f}: {}", phase[j]);
    }
    println!("SDOF FRF: worst relative magnitude error {worst:.1e}");
    assert!(worst < 1e-12);
    assert_eq!(h.magnitude(1, 0).unwrap()[5], 0.0);
    let text = h.csv_text();
    assert!(text.starts_with("f,1.ux_mag,1.ux_phase,1.uy_mag,1.uy_phase,1.uz_mag,1.uz_phase\n0,"));
    assert_eq!(text.lines().count(), 302);
}

/// Goal: two masses on two springs (k1 to ground, k2 between) with Rayleigh damping
/// C = αM + βK: the modal FRF with both modes equals the direct solution of
/// (K − Ω²M + iΩC) u = F (2 × 2 complex, Cramer's rule).
///
/// ```text
///  ground ─k1─ m1 ─k2─ m2      F on m1, outputs u1, u2 (Y)
/// ```
#[test]
fn two_dof_frf_matches_the_direct_solution_with_rayleigh_damping() {
    let (k1, k2, m1, m2) = (2000.0, 800.0, 3.0, 1.5);
    let (alpha, beta) = (0.3, 0.002);
    let deck = format!(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nGRID,2,,1.,0.,0.,,13456\n\
         CELAS2,10,{k1},1,2\nCELAS2,11,{k2},1,2,2,2\nCONM2,20,1,,{m1}\nCONM2,21,2,,{m2}\nENDDATA\n"
    );
    let model = read_text(Path::new("2dof.bdf"), &deck).unwrap().model;
    let modes = modes_of(&model, 2);
    let f1 = Complex::new(5.0, -2.0);
    let load = [HarmonicLoad {
        node: 1,
        force: Vector3::new(Complex::new(0.0, 0.0), f1, Complex::new(0.0, 0.0)),
    }];
    let options = FrfOptions {
        modes: None,
        damping: Damping::Rayleigh { alpha, beta },
        from_hz: 0.0,
        to_hz: 10.0,
        steps: 200,
        outputs: vec![1, 2],
        statics: None,
    };
    let h = frf(&modes, &load, &options).unwrap();
    let (s1, s2) = (h.series(1, 1).unwrap(), h.series(2, 1).unwrap());
    let mut worst: f64 = 0.0;
    for (j, f) in h.frequencies_hz.iter().enumerate() {
        let w = 2.0 * PI * f;
        let a = |k: f64, m: f64| Complex::new(k - w * w * m, w * (alpha * m + beta * k));
        let (a11, a12, a22) = (a(k1 + k2, m1), a(-k2, 0.0), a(k2, m2));
        let det = a11 * a22 - a12 * a12;
        let (u1, u2) = (a22 * f1 / det, -a12 * f1 / det);
        worst = worst
            .max((s1[j] - u1).norm() / u1.norm())
            .max((s2[j] - u2).norm() / u2.norm());
    }
    println!("2-DOF Rayleigh FRF vs direct solve: worst relative error {worst:.1e}");
    assert!(worst < 1e-10);
}

#[test]
fn frf_residual_correction_gives_the_static_limit() {
    let model = cantilever();
    let modes = modes_of(&model, 3);
    let flex = Arc::new(Flexibility::new(&model, &modes, &[TIP], &[TIP]).unwrap());
    let load = [HarmonicLoad {
        node: TIP,
        force: Vector3::new(
            Complex::new(0.0, 0.0),
            Complex::new(0.0, 0.0),
            Complex::new(P_TIP_Z, 0.0),
        ),
    }];
    for apply in [false, true] {
        let options = FrfOptions {
            modes: Some(1),
            damping: Damping::Ratio(0.02),
            from_hz: 0.0,
            to_hz: 1.0,
            steps: 4,
            outputs: vec![TIP],
            statics: Some(StaticCorrection {
                flexibility: flex.clone(),
                apply,
            }),
        };
        let h = frf(&modes, &load, &options).unwrap();
        let u0 = Vector3::from_fn(|d, _| h.series(TIP, d).unwrap()[0]);
        let exact = Vector3::new(0.0, 0.0, beam_deflection(P_TIP_Z, LENGTH, LENGTH));
        let err = (u0.map(|c| c.re) - exact).norm() / exact.norm();
        println!("FRF at 0 Hz, 1 mode, residual {apply}: relative error {err:.2e}");
        assert!(u0.iter().all(|c| c.im.abs() < 1e-12 * exact.norm()));
        if apply {
            assert!(err < 1e-8);
        } else {
            // The lowest mode (one of the equal-frequency pair in Y and Z) misses part of the
            // tip flexibility; the reported error is that miss.
            assert!(err > 1e-3 && (h.static_error.unwrap() / err - 1.0).abs() < 1e-9);
        }
    }
}

#[path = "fixtures/three_body.rs"]
mod three_body;

/// Goal: the boom body frame at a posture: x along the arm (root pin to tip), y the pin axis,
/// z up in the boom plane; responses in that frame are the global ones projected on its axes.
#[test]
fn outputs_in_a_boom_body_frame() {
    use boomdyn::io::boom_toml::BoomToml;
    use boomdyn::kinematics::posture::{JointInput, Posture};
    use boomdyn::kinematics::Kinematics;
    let deck = three_body::DECK.replace("ENDDATA", "SPC1,1,123456,1,11\nENDDATA");
    let mut model = read_text(Path::new("three_body.bdf"), &deck).unwrap().model;
    let file = Path::new("boom.toml");
    let spec = BoomToml::parse(file, three_body::BOOM_TOML).unwrap();
    let mut kin = Kinematics::new(file, spec, &mut model).unwrap();
    let (slew, a1, a2) = (30f64.to_radians(), 45f64.to_radians(), 20f64.to_radians());
    let posture = Posture {
        slew,
        joints: JointInput::Absolute(vec![a1, a2]),
    };
    kin.set_posture(&mut model, &posture).unwrap();
    for (body, a) in [("boom1", a1), ("boom2", a2)] {
        let axes = kin.body_axes(body).unwrap();
        let x = Vector3::new(a.cos() * slew.cos(), a.cos() * slew.sin(), a.sin());
        let y = Vector3::new(-slew.sin(), slew.cos(), 0.0);
        let z = x.cross(&y);
        let err =
            (axes.column(0) - x).norm() + (axes.column(1) - y).norm() + (axes.column(2) - z).norm();
        assert!(err < 1e-12, "{body}: {axes}");
        assert!(z.z > 0.0);
    }
    let turntable = kin.body_axes("turntable").unwrap();
    assert!((turntable.column(0) - Vector3::new(slew.cos(), slew.sin(), 0.0)).norm() < 1e-12);
    assert!(kin.body_axes("chassis").is_none() && kin.body_axes("nope").is_none());

    let modes = modes_of(&model, 4);
    let exc = Excitation::Table(LoadTable {
        points: vec![LoadPoint::node(33)],
        times: vec![0.0, 0.05, 10.0],
        forces: vec![
            vec![0.0; 3],
            vec![300.0, -200.0, 500.0],
            vec![300.0, -200.0, 500.0],
        ],
    });
    let o = TransientOptions {
        modes: None,
        dt: 0.005,
        duration: 0.5,
        damping: Damping::Ratio(0.02),
        outputs: vec![33],
        start: Start::Rest,
        statics: None,
    };
    let global = run_transient(&modes, &exc, &o).unwrap();
    let axes = kin.body_axes("boom2").unwrap();
    let local = global.clone().in_frame(&axes, "boom2");
    assert_eq!(local.frame, "boom2");
    for q in [Quantity::Displacement, Quantity::Acceleration] {
        for j in 0..global.times.len() {
            let g = Vector3::from_fn(|d, _| global.series(q, 33, d).unwrap()[j]);
            for d in 0..3 {
                let expected = axes.column(d).dot(&g);
                let got = local.series(q, 33, d).unwrap()[j];
                assert!((got - expected).abs() <= 1e-12 * g.norm().max(1e-30));
            }
        }
    }
}

#[test]
fn modal_history_reconstructs_the_outputs() {
    let model = cantilever();
    let modes = modes_of(&model, 5);
    let exc = constant_loads();
    let o = TransientOptions {
        modes: Some(4),
        dt: 0.002,
        duration: 0.1,
        damping: Damping::Ratio(0.05),
        outputs: vec![TIP],
        start: Start::Rest,
        statics: None,
    };
    let r = run_transient(&modes, &exc, &o).unwrap();
    assert_eq!(r.modal.modes, 4);
    for j in [0, 7, r.times.len() - 1] {
        let q = r.modal.at(j);
        let uz: f64 = (0..4)
            .map(|i| modes.shape_at(i, TIP).unwrap()[2] * q[i])
            .sum();
        let got = r.series(Quantity::Displacement, TIP, 2).unwrap()[j];
        assert!((uz - got).abs() <= 1e-12 * got.abs().max(1e-20));
    }
}

/// The Rhai functions: damping table, static start, residual, frame errors, CSV quantities,
/// run_frf, static_error and the ParaView time series.
#[test]
fn rhai_response_options_frf_and_vtk() {
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("sdof.bdf");
    let (k, m, f) = (1000.0, 2.5, 150.0);
    std::fs::write(
        &deck,
        format!(
            "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nCELAS2,10,{k},1,2\n\
             CONM2,20,1,,{m}\nENDDATA\n"
        ),
    )
    .unwrap();
    let loads = dir.path().join("loads.csv");
    std::fs::write(
        &loads,
        format!("t,1.fx,1.fy,1.fz\n0,0,{f},0\n100,0,{f},0\n"),
    )
    .unwrap();
    let d = dir.path().display();
    let script = format!(
        r#"let m = load_model("{d}/sdof.bdf");
           let modes = run_modal(m, #{{ count: 1 }});
           let exc = load_excitation("{d}/loads.csv");
           let r = run_transient(m, exc, #{{ modes: modes, dt: 0.01, duration: 0.5,
               damping: #{{ table: [[0.0, 0.02], [10.0, 0.04]] }}, outputs: [1],
               start: "static", residual: true }});
           r.to_csv("{d}/uva.csv", #{{ quantities: ["u", "v", "a"] }});
           export_vtk(m, r, "{d}/run.pvd", #{{ every: 10 }});
           let h = run_frf(m, #{{ node: 1, dir: "y", value: [0.0, 2.0] }},
               #{{ modes: modes, damping: 0.05, to_hz: 6.0, steps: 3, outputs: [1] }});
           h.to_csv("{d}/frf.csv");
           [r.static_error(), r.amplitude(1, "y"), h.magnitude(1, "y")[0], h.phase(1, "y")[0],
            h.frequencies().len()]"#
    );
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let out: rhai::Array = engine.eval(&script).unwrap();
    let num = |i: usize| out[i].as_float().unwrap();
    assert!(num(0) < 1e-12, "static error {}", num(0));
    assert!(
        num(1) < 1e-12 * f / k,
        "a static start does not move: {}",
        num(1)
    );
    assert!((num(2) / (2.0 / k) - 1.0).abs() < 1e-12);
    assert!((num(3) - 90.0).abs() < 1e-9);
    assert_eq!(out[4].as_int().unwrap(), 4);
    let csv = std::fs::read_to_string(dir.path().join("uva.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t,1.ux,1.uy,1.uz,1.vx,1.vy,1.vz,1.ax,1.ay,1.az")
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((first[2] / (f / k) - 1.0).abs() < 1e-12);
    // 51 samples, every 10th: 0, 10, …, 50.
    let pvd = std::fs::read_to_string(dir.path().join("run.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 6);
    assert!(pvd.contains("timestep=\"0.5\" part=\"0\" file=\"run_000050.vtu\""));
    assert!(dir.path().join("run_000050.vtu").exists());
    assert!(std::fs::read_to_string(dir.path().join("frf.csv"))
        .unwrap()
        .starts_with("f,1.ux_mag,1.ux_phase,"));

    for (call, message) in [
        (
            "run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 0.5, damping: #{ table: [[2.0, 0.02], [1.0, 0.04]] }, outputs: [1] })",
            "damping table: point 2: frequency 1 Hz does not increase",
        ),
        (
            "run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 0.5, damping: 0.02, outputs: [1], start: \"moving\" })",
            "argument `start` must be \"rest\" or \"static\"",
        ),
        (
            "run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 0.5, damping: 0.02, outputs: [1], frame: \"boom1\" })",
            "argument `frame` must be \"global\" (the model has no boom.toml",
        ),
        (
            "r.to_csv(\"x.csv\", #{ quantities: [\"u\", \"w\"] })",
            "argument `quantities` must be an array of",
        ),
        (
            "run_frf(m, #{ node: 1, dir: \"q\" }, #{ modes: modes, damping: 0.02, to_hz: 5.0, outputs: [1] })",
            "run_frf: argument `direction` must be",
        ),
    ] {
        let text = format!(
            r#"let m = load_model("{d}/sdof.bdf");
               let modes = run_modal(m, #{{ count: 1 }});
               let exc = load_excitation("{d}/loads.csv");
               let r = run_transient(m, exc, #{{ modes: modes, dt: 0.1, duration: 0.2, damping: 0.02, outputs: [1] }});
               {call}"#
        );
        let e = engine.eval::<rhai::Dynamic>(&text).unwrap_err().to_string();
        assert!(e.contains(message), "{call}: {e}");
    }
}

/// The `frame` option in scripts: the same run written in the global frame and in the frame of
/// boom2 at the "raised" posture (slew 30°, boom2 at 20°), compared through the analytic axes.
#[test]
fn rhai_frame_option_resolves_outputs_in_the_boom_frame() {
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    let dir = tempfile::tempdir().unwrap();
    let deck = three_body::DECK.replace("ENDDATA", "SPC1,1,123456,1,11\nENDDATA");
    std::fs::write(dir.path().join("three_body.bdf"), deck).unwrap();
    std::fs::write(dir.path().join("boom.toml"), three_body::BOOM_TOML).unwrap();
    std::fs::write(
        dir.path().join("loads.csv"),
        "t,33.fx,33.fy,33.fz\n0,0,0,0\n0.05,300,-200,500\n10,300,-200,500\n",
    )
    .unwrap();
    let d = dir.path().display();
    let script = format!(
        r#"let m = load_model("{d}/three_body.bdf");
           set_posture(m, "raised");
           let modes = run_modal(m, #{{ count: 4 }});
           let exc = load_excitation("{d}/loads.csv");
           for f in ["global", "boom2"] {{
               let r = run_transient(m, exc, #{{ modes: modes, dt: 0.01, duration: 0.3,
                   damping: 0.03, outputs: ["tip"], frame: f, residual: true }});
               r.to_csv(`{d}/${{f}}.csv`, #{{ quantities: ["u", "a"] }});
           }}
           let e = "";
           try {{ run_transient(m, exc, #{{ modes: modes, dt: 0.01, duration: 0.3, damping: 0.03,
               outputs: ["tip"], frame: "chassis" }}); }} catch (err) {{ e = `${{err}}`; }}
           e"#
    );
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let message: String = engine.eval(&script).unwrap();
    assert!(
        message.contains("argument `frame` must be \"global\" or a boom arm or the turntable"),
        "{message}"
    );
    let read = |name: &str| -> Vec<Vec<f64>> {
        let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let (global, local) = (read("global.csv"), read("boom2.csv"));
    let (slew, a2) = (30f64.to_radians(), 20f64.to_radians());
    let x = Vector3::new(a2.cos() * slew.cos(), a2.cos() * slew.sin(), a2.sin());
    let y = Vector3::new(-slew.sin(), slew.cos(), 0.0);
    let axes = [x, y, x.cross(&y)];
    let mut scale: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for (g, l) in global.iter().zip(&local) {
        for block in [1, 4] {
            let u = Vector3::new(g[block], g[block + 1], g[block + 2]);
            scale = scale.max(u.norm());
            for (k, axis) in axes.iter().enumerate() {
                worst = worst.max((l[block + k] - axis.dot(&u)).abs());
            }
        }
    }
    println!("frame boom2 vs projected global: max difference {worst:.1e} (scale {scale:.1e})");
    assert!(scale > 0.0 && worst < 1e-12 * scale);
}
