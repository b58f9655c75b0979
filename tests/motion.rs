//! Boom motion under cylinder drives, rigid model (issue 9): the three-body boom of the posture
//! tests (tests/fixtures/three_body.rs; hinges at (0, 0, 1) and (3, 0, 1), booms 3 m long,
//! horizontal in the reference) driven by STEP strokes.

use boomdyn::io::bdf;
use boomdyn::io::boom_toml::BoomToml;
use boomdyn::kinematics::Kinematics;
use boomdyn::model::{ElementKind, Model};
use boomdyn::multibody::{rigid_motion, Drive, Motion, MotionOptions, Step};
use nalgebra::Vector3;
use std::path::Path;

#[path = "fixtures/three_body.rs"]
mod three_body;

const G: f64 = 9.81;

fn setup(deck: &str) -> (Model, Kinematics) {
    let mut model = bdf::read_text(Path::new("three_body.bdf"), deck)
        .unwrap()
        .model;
    let file = Path::new("boom.toml");
    let spec = BoomToml::parse(file, three_body::BOOM_TOML).unwrap();
    let kin = Kinematics::new(file, spec, &mut model).unwrap();
    (model, kin)
}

fn step(t0: f64, t1: f64, h: f64) -> Drive {
    Drive::Steps(vec![Step::new(t0, 0.0, t1, h).unwrap()])
}

fn run(model: &Model, kin: &Kinematics, drives: Vec<Option<Drive>>, dt: f64) -> Motion {
    rigid_motion(
        model,
        kin,
        &MotionOptions {
            drives,
            duration: 6.0,
            dt,
            outputs: vec![33],
            gravity: Vector3::new(0.0, 0.0, -G),
        },
    )
    .unwrap()
}

#[test]
fn rigid_tip_path_is_the_forward_kinematics_of_the_strokes() {
    let (model, kin) = setup(three_body::DECK);
    let (d1, d2) = (step(1.0, 4.0, 0.2), step(2.0, 5.0, -0.1));
    let motion = run(&model, &kin, vec![Some(d1.clone()), Some(d2.clone())], 0.01);
    let (l1, l2) = (kin.linkage(0).unwrap(), kin.linkage(1).unwrap());
    let (s1, s2) = (l1.stroke(0.0).unwrap(), l2.stroke(0.0).unwrap());
    let mut moved = 0.0_f64;
    for (k, &t) in motion.times.iter().enumerate() {
        let a1 = l1.angle(s1 + d1.eval(t)[0]).unwrap();
        let a2 = a1 + l2.angle(s2 + d2.eval(t)[0]).unwrap();
        // Independent forward kinematics of the chain from its absolute angles.
        let tip = Vector3::new(
            3.0 * a1.cos() + 3.0 * a2.cos(),
            0.0,
            1.0 + 3.0 * a1.sin() + 3.0 * a2.sin(),
        );
        let p = &motion.positions[0];
        let got = Vector3::new(p[0][k], p[1][k], p[2][k]);
        assert!((got - tip).norm() < 1e-9, "t = {t}: {got} vs {tip}");
        moved = moved.max((tip - Vector3::new(6.0, 0.0, 1.0)).norm());
        assert!((motion.strokes[0][k] - s1 - d1.eval(t)[0]).abs() < 1e-12);
    }
    assert!(moved > 0.5, "the drives move the tip ({moved} m)");
}

/// Gravity moment about a hinge at (xh, ·, 1), raising positive, of the bars (ρA L at their
/// midpoints) and CONM2s (at node + offset) of the given elements.
fn gravity_moment(model: &Model, elements: &[u32], masses: &[u32], xh: f64, rho: f64) -> f64 {
    let pos = |n: u32| model.nodes.get(n).unwrap().position;
    let mut tau = 0.0;
    for &e in elements {
        let nodes = model.elements.get(e).unwrap().nodes();
        let (a, b) = (pos(nodes[0]), pos(nodes[1]));
        tau += rho * 0.01 * (b - a).norm() * G * (0.5 * (a.x + b.x) - xh);
    }
    for &e in masses {
        let ElementKind::Conm2(c) = &model.masses.get(e).unwrap().kind else {
            panic!()
        };
        tau += c.mass * G * (pos(c.node).x + c.offset[0] - xh);
    }
    tau
}

#[test]
fn holding_forces_balance_the_weight_of_the_booms() {
    let (model, kin) = setup(three_body::DECK);
    let motion = run(
        &model,
        &kin,
        vec![Some(step(1.0, 4.0, 0.2)), Some(step(2.0, 5.0, -0.1))],
        0.01,
    );
    // At t = 0 nothing moves yet: F·dL/dθ is the gravity moment of everything after the joint.
    let boom2 = gravity_moment(&model, &[31, 32], &[701], 3.0, 7850.0);
    let booms = gravity_moment(&model, &[21, 22, 23, 24, 31, 32], &[701, 702], 0.0, 7850.0);
    for (j, tau) in [booms, boom2].into_iter().enumerate() {
        let dl = kin.linkage(j).unwrap().dl_dangle(0.0).unwrap();
        let f = motion.forces[j][0];
        assert!(
            (f * dl - tau).abs() < 1e-9 * tau.abs(),
            "joint {j}: F·L' = {} vs {tau}",
            f * dl
        );
    }
}

#[test]
fn cylinder_forces_carry_the_inertia_of_the_moving_booms() {
    // Massless bars: boom 2 is the 100 kg CONM2 at node 33 + (0.1, 0, 0.2), a point pendulum
    // about hinge 2; boom 1 carries the 50 kg CONM2 at node 22 (1.5, 0, 1).
    let deck = three_body::DECK.replace("MAT1,1,2.1e11,,0.3,7850.", "MAT1,1,2.1e11,,0.3,0.");
    let (model, kin) = setup(&deck);
    let dt = 1e-3;
    let motion = run(&model, &kin, vec![None, Some(step(1.0, 3.0, -0.15))], dt);
    let (m2, r) = (100.0, Vector3::new(3.1, 0.0, 0.2));
    let at = |theta: f64| {
        let (s, c) = theta.sin_cos();
        Vector3::new(3.0 + c * r.x - s * r.z, 0.0, 1.0 + s * r.x + c * r.z)
    };
    let theta = &motion.angles[1];
    let mut peak = 0.0_f64;
    let mut worst = [0.0_f64; 2];
    for k in 1..motion.times.len() - 1 {
        // The STEP's acceleration jumps at its ends (t = 1 s and 3 s), where a central
        // difference averages the two sides.
        let t = motion.times[k];
        if (t - 1.0).abs() < 1.5 * dt || (t - 3.0).abs() < 1.5 * dt {
            continue;
        }
        let accel = (theta[k + 1] - 2.0 * theta[k] + theta[k - 1]) / (dt * dt);
        let p = at(theta[k]);
        let a = (at(theta[k + 1]) - 2.0 * p + at(theta[k - 1])) / (dt * dt);
        // Joint 2: I_h θ̈ + weight moment; joint 1: moment of m(a − g) about hinge 1 plus
        // the weight of boom 1's mass.
        let tau2 = m2 * r.norm_squared() * accel + m2 * G * (p.x - 3.0);
        let force = m2 * (a - Vector3::new(0.0, 0.0, -G));
        let tau1 = -(p - Vector3::new(0.0, 0.0, 1.0)).cross(&force).y + 50.0 * G * 1.5;
        for (j, tau) in [tau1, tau2].into_iter().enumerate() {
            let dl = kin
                .linkage(j)
                .unwrap()
                .dl_dangle(motion.angles[j][k])
                .unwrap();
            worst[j] = worst[j].max((motion.forces[j][k] * dl - tau).abs());
        }
        peak = peak.max((m2 * r.norm_squared() * accel).abs());
    }
    assert!(
        peak > 100.0,
        "the drive accelerates boom 2 (inertia torque {peak} N·m)"
    );
    // Finite differences of the angles (dt = 1 ms): O(dt²), measured 7e-5 and 1.3e-4 N·m
    // against a weight moment of ~3000 N·m.
    assert!(
        worst[1] < 1e-6 * 3000.0,
        "joint 2 torque off by {}",
        worst[1]
    );
    assert!(
        worst[0] < 1e-6 * 3000.0,
        "joint 1 torque off by {}",
        worst[0]
    );
}

#[test]
fn bad_drives_are_refused_with_the_joint_named() {
    let (model, kin) = setup(three_body::DECK);
    let opts = |drives: Vec<Option<Drive>>| MotionOptions {
        drives,
        duration: 5.0,
        dt: 0.1,
        outputs: vec![],
        gravity: Vector3::zeros(),
    };
    let err = rigid_motion(&model, &kin, &opts(vec![None])).unwrap_err();
    assert!(
        err.to_string().contains("1 drives given for 2 joints"),
        "{err}"
    );
    // Far beyond the cylinder of joint 2 (1.2 to 2.0 m).
    let err = rigid_motion(&model, &kin, &opts(vec![None, Some(step(1.0, 2.0, 1.0))]))
        .unwrap_err()
        .to_string();
    assert!(err.contains("boom2") && err.contains("t = "), "{err}");
}

#[test]
fn scripts_drive_the_boom_and_read_forces() {
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("three_body.bdf");
    std::fs::write(&deck, three_body::DECK).unwrap();
    std::fs::write(dir.path().join("boom.toml"), three_body::BOOM_TOML).unwrap();
    let csv = dir.path().join("motion.csv");
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let script = format!(
        r#"
        let m = load_model({deck:?});
        let r = run_motion(m, #{{ drives: [step(1.0, 0.0, 4.0, 0.2), step(2.0, 0.0, 3.0, -0.05) + step(3.0, 0.0, 5.0, -0.05)],
                                  duration: 6.0, dt: 0.05, outputs: ["tip"] }});
        r.to_csv({csv:?});
        let p = r.path("tip");
        let bad = "";
        try {{ run_motion(m, #{{ drives: [(), ()], duration: 1.0, dt: 0.1, damping: 0.05 }}); }} catch (e) {{ bad = `${{e}}`; }}
        [r.strokes(2)[120] - r.strokes(2)[0], r.max_force(1), p.len(), r.angles("boom1")[0], bad]
        "#
    );
    let out: rhai::Array = engine.eval(&script).unwrap();
    assert!((out[0].as_float().unwrap() + 0.1).abs() < 1e-12);
    assert!(out[1].as_float().unwrap() > 0.0);
    assert_eq!(out[2].as_int().unwrap(), 121);
    assert!(out[3].as_float().unwrap().abs() < 1e-12);
    assert!(out[4]
        .to_string()
        .contains("`damping` belongs to the flexible and oil models"));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,boom1.angle_deg,boom1.stroke,boom1.force,boom2.angle_deg"));
    assert!(text.lines().next().unwrap().ends_with("tip.x,tip.y,tip.z"));
    assert_eq!(text.lines().count(), 122);
}
