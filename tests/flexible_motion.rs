//! Flexible boom motion (issue 9): rig4's booms as floating-frame bodies with their component
//! modes on oil-spring cylinders, checked against the full mesh (its linear static solution
//! under gravity and its modal solver), against conservation of energy, and for the paper's
//! findings on a manoeuvre (residual vibration decaying with the damping, cylinder forces above
//! the rigid model's).

use boomdyn::io::bdf;
use boomdyn::io::boom_toml::BoomToml;
use boomdyn::kinematics::{JointInput, JointValue, Kinematics, Posture};
use boomdyn::model::Model;
use boomdyn::multibody::{
    flexible_motion, rigid_motion, Drive, FlexibleOptions, FlexibleStart, Motion, MotionOptions,
    Step,
};
use boomdyn::solve::normal_modes::{normal_modes, ModesRequest};
use boomdyn::solve::static_solve::solve_gravity;
use nalgebra::Vector3;
use std::path::Path;
use std::sync::OnceLock;

const G: f64 = 9.80665;

fn posed(posture: &str) -> (Model, Kinematics) {
    posed_deck("models/rig4/rig4.bdf", posture)
}

fn posed_deck(deck: &str, posture: &str) -> (Model, Kinematics) {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join(deck);
    let mut model = bdf::read(&deck).expect("deck reads").model;
    let file = BoomToml::beside(&deck).expect("boom.toml");
    let spec = BoomToml::read(&file).expect("boom.toml reads");
    let mut kin = Kinematics::new(&file, spec, &mut model).expect("boom.toml checks");
    let p = kin.named(posture).expect("named posture");
    kin.set_posture(&mut model, &p).expect("posture sets");
    (model, kin)
}

fn tip(kin: &Kinematics) -> u32 {
    kin.spec.points["tip"]
}

fn options(
    kin: &Kinematics,
    drives: Vec<Option<Drive>>,
    duration: f64,
    dt: f64,
    g: f64,
) -> MotionOptions {
    MotionOptions {
        drives,
        duration,
        dt,
        outputs: vec![tip(kin)],
        gravity: Vector3::new(0.0, 0.0, -g),
    }
}

/// Table 4's horizontal manoeuvre: cylinder 1 out by 10 mm in 1 s.
fn lift() -> Vec<Option<Drive>> {
    vec![
        Some(Drive::Steps(vec![Step::new(0.0, 0.0, 1.0, 0.010).unwrap()])),
        None,
        None,
        None,
    ]
}

/// The tip's deflection (flexible minus rigid) at sample k.
fn deflection(m: &Motion, k: usize) -> Vector3<f64> {
    let d = &m.flexible.as_ref().expect("flexible").deflections[0];
    Vector3::new(d[0][k], d[1][k], d[2][k])
}

/// The tip's static deflection of the full mesh under gravity `g`.
fn full_mesh_deflection(model: &Model, kin: &Kinematics, g: f64) -> Vector3<f64> {
    let u = solve_gravity(model, None, Vector3::new(0.0, 0.0, -g))
        .expect("static solution")
        .at(0, tip(kin))
        .expect("tip grid");
    Vector3::new(u[0], u[1], u[2])
}

#[test]
fn static_deflection_is_the_full_mesh_linear_static_solution() {
    // Linear regime (1 % of gravity, deflections of millimetres) in every named posture: the
    // whole deflection. Then full gravity in the horizontal posture the manoeuvres start from:
    // the sag (0.67 m; the tip also comes 22 mm closer, a rotation the linear solution lacks).
    for (posture, g, tolerance) in [
        ("horizontal", 0.01 * G, 2e-3),
        ("ground", 0.01 * G, 2e-3),
        ("wall", 0.01 * G, 2e-3),
        ("roof", 0.01 * G, 2e-3),
        ("horizontal", G, 2e-2),
    ] {
        let (model, kin) = posed(posture);
        let full = full_mesh_deflection(&model, &kin, g);
        let m = flexible_motion(
            &model,
            &kin,
            &options(&kin, vec![None; 4], 0.01, 0.01, g),
            &FlexibleOptions::default(),
        )
        .expect("flexible model");
        let flexible = deflection(&m, 0);
        let error = if g < G {
            (flexible - full).norm() / full.norm()
        } else {
            (flexible.z / full.z - 1.0).abs()
        };
        println!("{posture} at {g} m/s²: full mesh {full:?}, flexible {flexible:?}, {error:.2e}");
        assert!(
            error <= tolerance,
            "{posture}: flexible {flexible:?} against the full mesh {full:?} ({error:.2e})"
        );
    }
}

#[test]
fn released_from_rest_the_boom_settles_to_its_static_equilibrium() {
    let (model, kin) = posed("horizontal");
    let opts = options(&kin, vec![None; 4], 14.0, 0.02, G);
    let settled = flexible_motion(
        &model,
        &kin,
        &opts,
        &FlexibleOptions {
            damping: 0.2,
            start: FlexibleStart::Rest,
            tolerance: 1e-5,
            ..Default::default()
        },
    )
    .expect("from rest");
    let equilibrium = flexible_motion(
        &model,
        &kin,
        &options(&kin, vec![None; 4], 0.02, 0.02, G),
        &FlexibleOptions::default(),
    )
    .expect("static start");
    let last = settled.times.len() - 1;
    let (end, statics) = (deflection(&settled, last), deflection(&equilibrium, 0));
    assert!(deflection(&settled, 0).norm() < 1e-12, "starts undeformed");
    let overshoot = (0..=last)
        .map(|k| deflection(&settled, k).z)
        .fold(0.0, f64::min);
    assert!(
        overshoot < 1.2 * statics.z,
        "the released boom overshoots: {overshoot} m"
    );
    assert!(
        (end - statics).norm() <= 1e-4 * statics.norm(),
        "settled at {end:?}, static equilibrium {statics:?}"
    );
    // The sag against the full mesh's linear static solution.
    let full = full_mesh_deflection(&model, &kin, G);
    assert!(
        (end.z / full.z - 1.0).abs() <= 0.02,
        "{end:?} against {full:?}"
    );
    // The kinetic energy has gone with the damping.
    let kinetic = &settled.flexible.as_ref().unwrap().kinetic;
    assert!(kinetic[last] < 1e-8 * kinetic.iter().fold(0.0, |a: f64, &b| a.max(b)));
}

/// The modal solver's first mode with the tip moving in the boom plane (normal to the pins).
fn first_in_plane(model: &Model, kin: &Kinematics) -> f64 {
    let (parent, _) = kin.joint_bodies(0).unwrap();
    let s = kin.state();
    let pin = kin.transforms(s.slew, &s.relative)[parent].rotation * kin.joint_axis(0).unwrap().1;
    let modes = normal_modes(
        model,
        &ModesRequest {
            count: Some(6),
            ..Default::default()
        },
        &|_| {},
    )
    .expect("modes");
    (0..modes.frequencies_hz.len())
        .find(|&i| {
            let u = modes.shape_at(i, tip(kin)).unwrap();
            let u = Vector3::new(u[0], u[1], u[2]);
            (u - pin * pin.dot(&u)).norm() > pin.dot(&u).abs()
        })
        .map(|i| modes.frequencies_hz[i])
        .expect("an in-plane mode among the first six")
}

/// The undamped run after the lift (ρ∞ = 1: the trapezoidal rule), shared by two tests.
fn free_vibration() -> &'static (Motion, f64) {
    static RUN: OnceLock<(Motion, f64)> = OnceLock::new();
    RUN.get_or_init(|| {
        let (mut model, mut kin) = posed("horizontal");
        let flex = FlexibleOptions {
            damping: 0.0,
            rho_infinity: 1.0,
            ..Default::default()
        };
        let m = flexible_motion(&model, &kin, &options(&kin, lift(), 13.0, 0.005, G), &flex)
            .expect("flexible lift");
        // The modal solver's first in-plane mode in the final posture.
        let stroke = kin.strokes()[0].unwrap() + 0.010;
        let rest = kin.state().relative.clone();
        let mut joints = vec![JointValue::Stroke(stroke)];
        joints.extend(rest[1..].iter().map(|&t| JointValue::Relative(t)));
        let end = Posture {
            slew: 0.0,
            joints: JointInput::Mixed(joints),
        };
        kin.set_posture(&mut model, &end).expect("final posture");
        let first = first_in_plane(&model, &kin);
        (m, first)
    })
}

#[test]
fn free_vibration_after_a_manoeuvre_has_the_modal_frequency_of_the_final_posture() {
    let (m, modal) = free_vibration();
    let from = m.times.iter().position(|&t| t >= 1.5).unwrap();
    let z: Vec<f64> = (from..m.times.len()).map(|k| deflection(m, k).z).collect();
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    // Upward crossings of the mean, interpolated.
    let crossings: Vec<f64> = (1..z.len())
        .filter(|&i| z[i - 1] < mean && z[i] >= mean)
        .map(|i| {
            let t0 = m.times[from + i - 1];
            t0 + (mean - z[i - 1]) / (z[i] - z[i - 1]) * (m.times[from + i] - t0)
        })
        .collect();
    assert!(crossings.len() >= 8, "{} periods only", crossings.len());
    let frequency = (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0]);
    let linear = m
        .flexible
        .as_ref()
        .unwrap()
        .frequencies
        .iter()
        .copied()
        .min_by(|a, b| (a - modal).abs().total_cmp(&(b - modal).abs()))
        .unwrap();
    println!(
        "free vibration {frequency} Hz, linearised mechanism {linear} Hz, modal solver {modal} Hz"
    );
    assert!(
        (frequency / modal - 1.0).abs() <= 0.02,
        "free vibration at {frequency} Hz, first in-plane mode {modal} Hz"
    );
}

#[test]
fn without_damping_energy_is_conserved_over_ten_periods() {
    let (m, _) = free_vibration();
    let f = m.flexible.as_ref().unwrap();
    let from = m.times.iter().position(|&t| t >= 1.0).unwrap();
    let (low, high) = f.energy[from..]
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &e| (a.min(e), b.max(e)));
    let vibration = f.kinetic[from..].iter().fold(0.0, |a: f64, &k| a.max(k));
    println!(
        "energy within {:e} J of a vibration energy of {vibration} J",
        high - low
    );
    assert!(
        vibration > 1e-3,
        "the lift leaves a vibration: {vibration} J"
    );
    assert!(
        high - low <= 1e-3 * vibration,
        "total energy varies by {:e} J, vibration energy {vibration} J",
        high - low
    );
}

#[test]
fn the_lift_leaves_residual_vibration_that_decays_and_raises_the_cylinder_force() {
    let (model, kin) = posed("horizontal");
    let zeta = 0.02;
    let opts = options(&kin, lift(), 12.0, 0.01, G);
    let flex = flexible_motion(
        &model,
        &kin,
        &opts,
        &FlexibleOptions {
            damping: zeta,
            ..Default::default()
        },
    )
    .expect("flexible");
    let rigid = rigid_motion(&model, &kin, &opts).expect("rigid");
    // Amplitude of the residual tip vibration in two windows after the drive stops.
    let amplitude = |t0: f64, t1: f64| {
        let ks: Vec<usize> = (0..flex.times.len())
            .filter(|&k| flex.times[k] >= t0 && flex.times[k] < t1)
            .collect();
        let z: Vec<f64> = ks.iter().map(|&k| deflection(&flex, k).z).collect();
        let (lo, hi) = z
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        0.5 * (hi - lo)
    };
    let (early, late) = (amplitude(1.5, 4.5), amplitude(8.5, 11.5));
    assert!(
        early > 1e-3,
        "a residual vibration of {early} m after the stop"
    );
    // Decay over 7 s at the first in-plane mode of the mechanism (0.84 Hz) with ζ = 2 %:
    // exp(−ζωΔt) ≈ 0.48.
    let first = flex
        .flexible
        .as_ref()
        .unwrap()
        .frequencies
        .iter()
        .copied()
        .min_by(|a, b| (a - 0.84).abs().total_cmp(&(b - 0.84).abs()))
        .unwrap();
    let expected = (-zeta * 2.0 * std::f64::consts::PI * first * 7.0).exp();
    println!(
        "residual amplitude {early} m → {late} m (ratio {}, expected {expected})",
        late / early
    );
    assert!(
        (late / early / expected - 1.0).abs() < 0.05,
        "decay {} against {expected}",
        late / early
    );
    let peak = |m: &Motion| m.forces[0].iter().fold(0.0, |a: f64, &f| a.max(f));
    println!(
        "peak cylinder 1 force: flexible {} N, rigid {} N",
        peak(&flex),
        peak(&rigid)
    );
    assert!(
        peak(&flex) > peak(&rigid),
        "the flexible boom's peak cylinder force is higher"
    );
}

#[test]
fn rigid_booms_on_oil_springs_sag_by_the_compression_of_the_cylinders() {
    // Reference: each cylinder shortened by its rigid holding force over its oil stiffness,
    // F/k, turns its joint by −(F/k)/L′ and everything outboard with it about the hinge.
    let (model, kin) = posed("wall");
    let opts = options(&kin, vec![None; 4], 0.01, 0.01, G);
    let oil = flexible_motion(
        &model,
        &kin,
        &opts,
        &FlexibleOptions {
            rigid_booms: true,
            ..Default::default()
        },
    )
    .expect("oil model");
    let rigid = rigid_motion(&model, &kin, &opts).expect("rigid");
    let at = |g: u32| model.nodes.get(g).unwrap().position;
    let raise = Vector3::new(0.0, -1.0, 0.0); // rig4's pins lie along +Y
    let mut expected = Vector3::zeros();
    for j in 0..4 {
        let theta = kin.state().relative[j];
        let linkage = kin.linkage(j).unwrap();
        let dl = linkage.dl_dangle(theta).unwrap();
        let k = kin
            .cylinder(j)
            .unwrap()
            .1
            .stiffness(linkage.stroke(theta).unwrap())
            .unwrap()
            .total;
        let turn = -rigid.forces[j][0] / k / dl;
        expected += turn * raise.cross(&(at(tip(&kin)) - at(kin.spec.joints[j].hinge[1])));
    }
    let got = deflection(&oil, 0);
    println!("oil model sag {got:?}, from F/k {expected:?}");
    assert!(
        (got - expected).norm() <= 5e-3 * expected.norm(),
        "{got:?} against {expected:?}"
    );
    // Stiffer than the flexible booms: its first frequency lies above.
    let flex = flexible_motion(&model, &kin, &opts, &FlexibleOptions::default()).unwrap();
    let first = |m: &Motion| m.flexible.as_ref().unwrap().frequencies[0];
    assert!(
        first(&oil) > 2.0 * first(&flex),
        "{} against {}",
        first(&oil),
        first(&flex)
    );
}

#[test]
fn cpt56_with_its_flexible_chassis_matches_the_full_mesh() {
    // The 56 m truck: five booms on their cylinders and the ground (turntable, chassis,
    // outriggers) flexible on the deck's supports. Linear regime (1 % of gravity).
    let (model, kin) = posed_deck("models/cpt56/cpt56.bdf", "horizontal");
    let g = 0.01 * G;
    let opts = options(&kin, vec![None; kin.joint_count()], 0.02, 0.02, g);
    let m = flexible_motion(&model, &kin, &opts, &FlexibleOptions::default()).expect("flexible");
    let full = full_mesh_deflection(&model, &kin, g);
    let flexible = deflection(&m, 0);
    let error = (flexible - full).norm() / full.norm();
    println!("cpt56: full mesh {full:?}, flexible {flexible:?}, {error:.2e}");
    assert!(error <= 5e-3, "{flexible:?} against {full:?}");
    // The first in-plane mode of the mechanism against the modal solver's.
    let modal = first_in_plane(&model, &kin);
    let linear = m.flexible.as_ref().unwrap().frequencies[0];
    println!("cpt56 first in-plane: mechanism {linear} Hz, modal solver {modal} Hz");
    assert!(
        (linear / modal - 1.0).abs() <= 0.01,
        "{linear} Hz against {modal} Hz"
    );
}

#[test]
fn a_six_bar_joint_is_refused_by_name_and_bad_options_are_named() {
    #[path = "fixtures/six_bar.rs"]
    #[allow(dead_code)] // its pin tables serve the posture tests
    mod six_bar;
    let mut model = bdf::read_text(Path::new("six_bar.bdf"), six_bar::DECK)
        .expect("deck")
        .model;
    let file = Path::new("boom.toml");
    let spec = BoomToml::parse(file, six_bar::BOOM_TOML).expect("boom.toml");
    let kin = Kinematics::new(file, spec, &mut model).expect("checks");
    let opts = MotionOptions {
        drives: vec![None],
        duration: 1.0,
        dt: 0.1,
        outputs: vec![],
        gravity: Vector3::new(0.0, 0.0, -G),
    };
    let err = flexible_motion(&model, &kin, &opts, &FlexibleOptions::default())
        .expect_err("six-bar refused")
        .to_string();
    assert!(err.contains("joint `boom1` moves link, rocker"), "{err}");
    let (model, kin) = posed("horizontal");
    let opts = options(&kin, vec![None; 4], 1.0, 0.1, G);
    for (flex, name) in [
        (
            FlexibleOptions {
                damping: -0.1,
                ..Default::default()
            },
            "`damping` = -0.1",
        ),
        (
            FlexibleOptions {
                rho_infinity: 1.5,
                ..Default::default()
            },
            "`rho_infinity` = 1.5",
        ),
        (
            FlexibleOptions {
                tolerance: 0.0,
                ..Default::default()
            },
            "`tolerance` = 0",
        ),
    ] {
        let err = flexible_motion(&model, &kin, &opts, &flex)
            .expect_err("refused")
            .to_string();
        assert!(err.contains(name), "{err}");
    }
}
