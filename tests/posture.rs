//! Postures of a small three-body boom (issue 4): the mesh moves rigidly per body, pins stay
//! closed, cylinders follow their linkage, and every posture starts from the reference.
//!
//! ```text
//!   z
//!   |   12=21 (pin 1, CD 5 along +Y)  22 (H1)     23=31 (pin 2)  32 (H2)     33 (tip)
//!   |   o=======================o=======================o-----------o-----------o
//!   |   |  \                       \ boom 1              \ boom 2
//!   |   |   \ cylinder 901 (13–22)  \ 24                  cylinder 902 (25–32)
//!   |   | turntable                  25 (D2)
//!   |   11        13 (D1)
//!   |   2 (chassis, fixed)
//!   +------------------------------------------------------------------------- x
//! ```
//!
//! Slew about +Z through the origin; joint 1 hinge at (0, 0, 1), joint 2 at (3, 0, 1); both
//! booms horizontal in the reference (θ_ref = 0), so the reference is the linkage's θ = 0.

use boomdyn::fe::mass_properties::mass_properties;
use boomdyn::io::bdf;
use boomdyn::io::boom_toml::BoomToml;
use boomdyn::kinematics::{JointInput, Kinematics, Posture, PostureError};
use boomdyn::model::{ElementKind, Model};
use nalgebra::Vector3;
use std::path::Path;

#[path = "fixtures/three_body.rs"]
mod three_body;
use three_body::{BOOM_TOML, DECK};

/// A deck and its boom.toml as a model with its kinematics, or the boom.toml's error.
fn build(deck: &str, boom_toml: &str) -> Result<(Model, Kinematics), String> {
    let mut model = bdf::read_text(Path::new("deck.bdf"), deck)
        .expect("deck reads")
        .model;
    let file = Path::new("boom.toml");
    let spec = BoomToml::parse(file, boom_toml).map_err(|e| e.to_string())?;
    let kin = Kinematics::new(file, spec, &mut model).map_err(|e| e.to_string())?;
    Ok((model, kin))
}

fn setup() -> (Model, Kinematics) {
    build(DECK, BOOM_TOML).expect("kinematics builds")
}

fn pos(m: &Model, n: u32) -> Vector3<f64> {
    m.nodes.get(n).unwrap().position
}

fn edge_lengths(m: &Model) -> Vec<(u32, f64)> {
    let mut out = Vec::new();
    for e in m.elements.iter() {
        let nodes = e.nodes();
        for (i, &a) in nodes.iter().enumerate() {
            for &b in &nodes[i + 1..] {
                out.push((e.id, (pos(m, a) - pos(m, b)).norm()));
            }
        }
    }
    out
}

/// Tip from the angles alone: boom lengths 3 m and 3 m, pin 1 at height 1 m on the slew axis.
fn tip_forward(slew_deg: f64, abs_deg: [f64; 2]) -> Vector3<f64> {
    let (a1, a2) = (abs_deg[0].to_radians(), abs_deg[1].to_radians());
    let r = 3.0 * a1.cos() + 3.0 * a2.cos();
    let z = 1.0 + 3.0 * a1.sin() + 3.0 * a2.sin();
    let psi = slew_deg.to_radians();
    Vector3::new(r * psi.cos(), r * psi.sin(), z)
}

fn posture(slew_deg: f64, joints: JointInput) -> Posture {
    Posture {
        slew: slew_deg.to_radians(),
        joints,
    }
}

fn rel(deg: [f64; 2]) -> JointInput {
    JointInput::Relative(deg.iter().map(|d| d.to_radians()).collect())
}

#[test]
fn reference_angles_are_measured_from_the_mesh() {
    let (_, kin) = setup();
    assert_eq!(kin.joint_names(), ["boom1", "boom2"]);
    for t in &kin.state().relative {
        assert!(t.abs() < 1e-12, "{t}");
    }
}

#[test]
fn pins_stay_closed_and_shapes_rigid_after_a_posture() {
    let (mut model, mut kin) = setup();
    let lengths = edge_lengths(&model);
    let mass = mass_properties(&model).mass[0];
    kin.set_posture(&mut model, &posture(87.0, rel([60.0, -25.0])))
        .unwrap();
    for (a, b) in [(12, 21), (23, 31)] {
        let gap = (pos(&model, a) - pos(&model, b)).norm();
        assert!(gap < 1e-9, "pin {a}-{b} opens by {gap}");
    }
    for ((id, before), (_, after)) in lengths.iter().zip(edge_lengths(&model)) {
        let rel_change = (after - before).abs() / before;
        // The cylinders change length by design.
        if *id < 900 {
            assert!(rel_change < 1e-9, "element {id}: {before} -> {after}");
        }
    }
    let moved = mass_properties(&model).mass[0];
    assert!((moved - mass).abs() <= 1e-12 * mass, "{mass} -> {moved}");
    // The chassis did not move.
    assert_eq!(pos(&model, 1), Vector3::new(-2.0, 0.0, 0.0));
    let tip = pos(&model, 33);
    let expected = tip_forward(87.0, [60.0, 35.0]);
    assert!((tip - expected).norm() < 1e-9, "{tip} vs {expected}");
}

#[test]
fn orientation_vectors_and_pin_frames_turn_with_their_body() {
    let (mut model, mut kin) = setup();
    kin.set_posture(&mut model, &posture(40.0, rel([30.0, 20.0])))
        .unwrap();
    // CBAR 32 (boom 2) keeps its orientation vector's angle to the bar axis.
    let ElementKind::Line(l) = &model.elements.get(32).unwrap().kind else {
        panic!()
    };
    let Some(boomdyn::model::element::Orientation::Vector(v)) = l.orientation else {
        panic!()
    };
    let v = Vector3::from(v);
    let axis = pos(&model, 33) - pos(&model, 32);
    let cos = v.dot(&axis) / (v.norm() * axis.norm());
    let cos_ref = Vector3::new(0.3, 0.0, 1.0).normalize().dot(&Vector3::x());
    assert!((cos - cos_ref).abs() < 1e-12);
    // Pin frames: axis 3 stays along the moved pin axis (Y turned by the slew) at both nodes.
    let pin = Vector3::new(-(40f64.to_radians().sin()), 40f64.to_radians().cos(), 0.0);
    for n in [12, 21, 23, 31] {
        let axes = model.displacement_axes(n).unwrap();
        let e3 = axes.column(2).into_owned();
        assert!((e3 - pin).norm() < 1e-12, "node {n}: {e3}");
    }
    // The two sides of pin 2 have their own systems, turned by their own bodies.
    let cd23 = model.nodes.get(23).unwrap().cd;
    let cd31 = model.nodes.get(31).unwrap().cd;
    assert_ne!(cd23, cd31);
}

#[test]
fn strokes_set_the_cylinder_length_and_stiffness() {
    let (mut model, mut kin) = setup();
    let strokes = [1.9, 1.6];
    kin.set_posture(
        &mut model,
        &posture(0.0, JointInput::Strokes(strokes.to_vec())),
    )
    .unwrap();
    for ((d, h), s) in [(13, 22), (25, 32)].into_iter().zip(strokes) {
        let len = (pos(&model, d) - pos(&model, h)).norm();
        assert!((len - s).abs() < 1e-9, "{d}-{h}: {len} vs {s}");
    }
    let k1 = |pid: u32| match &model.properties.get(pid).unwrap().kind {
        boomdyn::model::PropertyKind::Bush(p) => p.k[0].unwrap(),
        _ => panic!(),
    };
    assert!(k1(91) != 1e8 && k1(91) > 0.0);
    // Cylinder element axis along D–H: the orientation vector is the pin axis, normal to it.
    let ElementKind::Bush(b) = &model.elements.get(901).unwrap().kind else {
        panic!()
    };
    let Some(boomdyn::model::element::Orientation::Vector(v)) = b.orientation else {
        panic!()
    };
    let dh = pos(&model, 22) - pos(&model, 13);
    assert!(Vector3::from(v).dot(&dh).abs() < 1e-12);
    let got = kin.strokes();
    assert!((got[0].unwrap() - 1.9).abs() < 1e-9 && (got[1].unwrap() - 1.6).abs() < 1e-9);
}

#[test]
fn out_of_range_input_is_refused_and_leaves_the_model_unchanged() {
    let (mut model, mut kin) = setup();
    kin.set_posture(&mut model, &posture(10.0, rel([20.0, 10.0])))
        .unwrap();
    let before = model.clone();
    let cases = [
        posture(0.0, rel([85.0, 0.0])),
        posture(0.0, rel([10.0, -31.0])),
        posture(0.0, JointInput::Strokes(vec![3.0, 1.5])),
        posture(0.0, JointInput::Relative(vec![0.1])),
        posture(190.0, rel([0.0, 0.0])),
    ];
    for p in &cases {
        let err = kin.set_posture(&mut model, p).unwrap_err();
        let text = err.to_string();
        match err {
            PostureError::AngleOutOfRange { joint, .. } => {
                assert!(
                    text.contains(&joint) && text.contains("valid range"),
                    "{text}"
                )
            }
            PostureError::Linkage(_) => assert!(text.contains("boom1"), "{text}"),
            PostureError::WrongCount { .. } | PostureError::SlewOutOfRange { .. } => {}
            other => panic!("{other}"),
        }
        assert_eq!(model, before, "{p:?} changed the model");
    }
    assert!(matches!(
        kin.named("nope"),
        Err(PostureError::UnknownPosture { .. })
    ));
}

#[test]
fn repeated_postures_do_not_accumulate_error() {
    let (mut model, mut kin) = setup();
    let reference = model.clone();
    for i in 0..200 {
        let a = (i as f64 * 7.3) % 70.0;
        kin.set_posture(&mut model, &posture(a * 2.0, rel([a, -a / 3.0])))
            .unwrap();
    }
    let named = kin.named("raised").unwrap();
    kin.set_posture(&mut model, &named).unwrap();
    let tip = pos(&model, 33);
    assert!((tip - tip_forward(30.0, [45.0, 20.0])).norm() < 1e-12);
    kin.set_posture(&mut model, &posture(0.0, rel([0.0, 0.0])))
        .unwrap();
    for n in reference.nodes.iter() {
        let d = (pos(&model, n.id) - n.position).norm();
        assert!(d < 1e-12, "node {}: {d}", n.id);
    }
}

#[test]
fn boom_toml_errors_name_the_key_and_problem() {
    let model = bdf::read_text(Path::new("three_body.bdf"), DECK)
        .unwrap()
        .model;
    let file = Path::new("boom.toml");
    let check = |text: &str| {
        let spec = BoomToml::parse(file, text).unwrap();
        spec.check(file, &model).unwrap_err().to_string()
    };
    let unknown = BOOM_TOML.replace("parent = \"turntable\"", "parent = \"tower\"");
    assert!(check(&unknown).contains("unknown body `tower`"));
    let twice = BOOM_TOML.replace("element_ranges = [[31, 32]]", "element_ranges = [[22, 32]]");
    let msg = check(&twice);
    assert!(
        msg.contains("boom.toml") && msg.contains("exactly one body"),
        "{msg}"
    );
    let apart = BOOM_TOML.replace("hinge = [23, 31]", "hinge = [22, 31]");
    let msg = check(&apart);
    assert!(
        msg.contains("do not coincide") || msg.contains("not in body"),
        "{msg}"
    );
    let count = BOOM_TOML.replace("absolute = [45.0, 20.0]", "absolute = [45.0]");
    assert!(check(&count).contains("1 values for 2 joints"));
    let missing = BOOM_TOML.replace("tip = 33", "tip = 99");
    assert!(check(&missing).contains("points.tip"));
}

#[test]
fn scripts_load_boom_toml_and_move_the_model() {
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("three_body.bdf");
    std::fs::write(&deck, DECK).unwrap();
    std::fs::write(dir.path().join("boom.toml"), BOOM_TOML).unwrap();
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let script = format!(
        r#"
        let m = load_model({:?});
        set_posture(m, "raised");
        let p = posture(m);
        let named = [p.slew, p.absolute[0], p.absolute[1], p.relative[1], p.tip[0], p.tip[1], p.tip[2]];
        set_posture(m, #{{ slew: 10.0, strokes: [1.9, 1.6] }});
        let q = posture(m);
        let s = solve_linkage(m, 1, #{{ stroke: 1.9 }});
        let t = solve_linkage(m, "boom2", #{{ angle: q.relative[1] }});
        let bad = false;
        try {{ set_posture(m, #{{ relative: [95.0, 0.0] }}); }} catch (e) {{ bad = `${{e}}`.contains("boom1"); }}
        let after = posture(m);
        set_posture(m, #{{ slew: 10.0, joints: [#{{ stroke: 1.9 }}, #{{ absolute: q.absolute[1] }}] }});
        let mixed = posture(m);
        named + [q.strokes[0], q.strokes[1], s.angle - q.relative[0], t.stroke, s.dl_dangle, bad, after.slew,
                 mixed.relative[1] - q.relative[1], q.cylinder_stiffness[0]]
        "#,
        deck.to_str().unwrap()
    );
    let out: rhai::Array = engine.eval(&script).unwrap();
    let f = |i: usize| out[i].as_float().unwrap();
    let tip = tip_forward(30.0, [45.0, 20.0]);
    let expected = [30.0, 45.0, 20.0, -25.0, tip.x, tip.y, tip.z];
    for (i, e) in expected.iter().enumerate() {
        assert!((f(i) - e).abs() < 1e-9, "{i}: {} vs {e}", f(i));
    }
    assert!((f(7) - 1.9).abs() < 1e-9 && (f(8) - 1.6).abs() < 1e-9);
    assert!(f(9).abs() < 1e-9);
    assert!((f(10) - 1.6).abs() < 1e-9);
    assert!(f(11) > 0.0);
    assert!(
        out[12].as_bool().unwrap(),
        "out-of-range error names the joint"
    );
    assert!(
        (f(13) - 10.0).abs() < 1e-12,
        "the failed posture left the model as it was"
    );
    assert!(
        f(14).abs() < 1e-9,
        "mixed stroke + absolute gives the same joint 2"
    );
    assert!(f(15) > 1e6, "cylinder stiffness reported: {}", f(15));
}

#[test]
fn a_deck_meshed_in_a_raised_posture_measures_its_reference_angles() {
    let (mut model, mut kin) = setup();
    let reference = model.clone();
    kin.set_posture(&mut model, &posture(0.0, rel([20.0, 10.0])))
        .unwrap();
    let file = Path::new("boom.toml");
    let spec = BoomToml::parse(file, BOOM_TOML).unwrap();
    let mut raised = Kinematics::new(file, spec, &mut model).unwrap();
    let measured: Vec<f64> = raised
        .state()
        .relative
        .iter()
        .map(|t| t.to_degrees())
        .collect();
    assert!((measured[0] - 20.0).abs() < 1e-9 && (measured[1] - 10.0).abs() < 1e-9);
    raised
        .set_posture(&mut model, &posture(0.0, rel([0.0, 0.0])))
        .unwrap();
    for n in reference.nodes.iter() {
        let d = (pos(&model, n.id) - n.position).norm();
        assert!(d < 1e-12, "node {}: {d}", n.id);
    }
}

/// The pumping excitation of the model's `[pipe]` follows the posture: `load_excitation(m, …)`
/// gives the forces of a bare route through the pipe nodes at their moved positions, and
/// different forces in another posture (the elbows turn with the booms).
#[test]
fn model_pipe_excitation_follows_the_posture() {
    use boomdyn::excitation::route::LoadPoint;
    use boomdyn::excitation::{Excitation, PumpingCondition};
    use boomdyn::script::new_engine;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let toml = format!("{BOOM_TOML}\n[pipe]\nnodes = [2, 12, 23, 33]\nradius = 0.0625\n");
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("three_body.bdf");
    std::fs::write(&deck, DECK).unwrap();
    std::fs::write(dir.path().join("boom.toml"), &toml).unwrap();
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let script = format!(
        r#"
        let m = load_model({:?});
        set_posture(m, "raised");
        let a = load_excitation(m, #{{ pressure_mpa: 7.0, frequency_hz: 0.267 }}).stage_forces().pumping;
        set_posture(m, #{{ slew: 0.0, absolute: [10.0, 0.0] }});
        let b = load_excitation(m, #{{ pressure_mpa: 7.0, frequency_hz: 0.267 }}).stage_forces().pumping;
        [a, b]
        "#,
        deck.to_str().unwrap()
    );
    let out: rhai::Array = engine.eval(&script).unwrap();
    let forces = |v: &rhai::Dynamic| -> Vec<[f64; 3]> {
        v.clone()
            .cast::<rhai::Array>()
            .iter()
            .map(|f| {
                let f = f.clone().cast::<rhai::Array>();
                std::array::from_fn(|i| f[i].as_float().unwrap())
            })
            .collect()
    };
    let (raised, low) = (forces(&out[0]), forces(&out[1]));

    // Independent route: the same posture set in Rust, positions read off the moved model.
    let toml_path = Path::new("boom.toml");
    let mut model = bdf::read_text(Path::new("three_body.bdf"), DECK)
        .unwrap()
        .model;
    let spec = BoomToml::parse(toml_path, &toml).unwrap();
    let mut kin = Kinematics::new(toml_path, spec, &mut model).unwrap();
    let posture = kin.named("raised").unwrap();
    kin.set_posture(&mut model, &posture).unwrap();
    let points: Vec<(LoadPoint, Vector3<f64>)> = [2, 12, 23, 33]
        .iter()
        .map(|&n| (LoadPoint::node(n), pos(&model, n)))
        .collect();
    let expected =
        Excitation::from_route(&points, &[0.0625], &PumpingCondition::new(7e6, 0.267)).unwrap();
    let Excitation::Pumping(p) = expected else {
        panic!("pumping excitation")
    };
    let want = &p.stage_forces().pumping.forces;
    assert_eq!(raised.len(), 4);
    for (got, want) in raised.iter().zip(want) {
        for i in 0..3 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-9 * want.norm().max(1.0),
                "{got:?} vs {want}"
            );
        }
    }
    // Another posture turns the elbows: the elbow force at the boom-1 hinge changes.
    let d: f64 = (0..3)
        .map(|i| (raised[1][i] - low[1][i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        d > 1.0,
        "elbow force unchanged between postures: {:?} vs {:?}",
        raised[1],
        low[1]
    );
}

/// `posture_svg` draws the moved boom: one polyline through the hinges to the tip, a line per
/// cylinder, the angles and strokes the posture reports, and the tip's height and reach.
#[test]
fn posture_svg_draws_the_boom_plane_with_angles_strokes_and_tip() {
    use boomdyn::kinematics::picture::posture_svg;
    let (mut model, mut kin) = setup();
    let posture = kin.named("raised").unwrap();
    kin.set_posture(&mut model, &posture).unwrap();
    let svg = posture_svg(&model, &kin);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let polyline = svg.lines().find(|l| l.starts_with("<polyline")).unwrap();
    let points = polyline.split('"').nth(1).unwrap().split(' ').count();
    assert_eq!(points, 3, "two hinges and the tip");
    assert_eq!(svg.matches("<line").count(), 3, "ground and two cylinders");
    let state = kin.state();
    for (name, (rel, abs)) in ["boom1", "boom2"]
        .iter()
        .zip(state.relative.iter().zip(state.absolute()))
    {
        let label = format!(
            "{name}: θ = {:.1}°, abs {:.1}°",
            rel.to_degrees(),
            abs.to_degrees()
        );
        assert!(svg.contains(&label), "missing {label}");
    }
    for (name, stroke) in ["boom1", "boom2"].iter().zip(kin.strokes()) {
        let label = format!("{name} cylinder L = {:.3} m", stroke.unwrap());
        assert!(svg.contains(&label), "missing {label}");
    }
    // The tip in the boom plane: height z, reach along the slewed boom direction from the centre.
    let tip = pos(&model, 33);
    let reach = (tip.x * tip.x + tip.y * tip.y).sqrt();
    let label = format!("tip: height {:.3} m, reach {reach:.3} m, slew 30.0°", tip.z);
    assert!(svg.contains(&label), "missing {label}");
}

#[path = "fixtures/six_bar.rs"]
mod six_bar;

fn setup_six_bar(boom_toml: &str) -> Result<(Model, Kinematics), String> {
    build(six_bar::DECK, boom_toml)
}

#[test]
fn six_bar_link_and_rocker_bodies_follow_their_closure() {
    let (mut model, mut kin) = setup_six_bar(six_bar::BOOM_TOML).unwrap();
    let lengths = edge_lengths(&model);
    let range = kin.linkage(0).unwrap().range().clone();
    assert!(
        range.max_angle - range.min_angle > 40f64.to_radians(),
        "{range:?}"
    );
    for k in 0..=8 {
        let theta = range.min_angle + (range.max_angle - range.min_angle) * k as f64 / 8.0;
        kin.set_posture(&mut model, &posture(0.0, JointInput::Relative(vec![theta])))
            .unwrap();
        // Every pin closes: the link (turned about F) and the rocker (placed by G and I) were
        // moved independently, so a wrong closure opens F, I or G.
        for (a, b) in six_bar::PINS {
            let gap = (pos(&model, a) - pos(&model, b)).norm();
            assert!(gap < 1e-9, "θ = {theta}: pin {a}-{b} opens by {gap}");
        }
        let (d, h) = six_bar::CYLINDER;
        let len = (pos(&model, d) - pos(&model, h)).norm();
        let stroke = kin.linkage(0).unwrap().stroke(theta).unwrap();
        assert!(
            (len - stroke).abs() < 1e-9,
            "θ = {theta}: |DH| {len} vs {stroke}"
        );
        for ((id, before), (_, after)) in lengths.iter().zip(edge_lengths(&model)) {
            if *id < 900 {
                assert!((after - before).abs() < 1e-9 * before, "element {id}");
            }
        }
        // The tip turns about the hinge by θ.
        let tip = pos(&model, 13);
        let expected = Vector3::new(4.0 * theta.cos(), 0.0, 1.0 + 4.0 * theta.sin());
        assert!((tip - expected).norm() < 1e-9, "{tip} vs {expected}");
        // The drawn link and rocker end on the moved pins.
        let pins = kin.six_bar_pins(0).unwrap();
        for (p, node) in pins.iter().zip([21, 22, 31, 33]) {
            assert!((p - pos(&model, node)).norm() < 1e-9, "pin at node {node}");
        }
    }
    let svg = boomdyn::kinematics::picture::posture_svg(&model, &kin);
    assert_eq!(svg.matches("class=\"link\"").count(), 1);
}

#[test]
fn six_bar_bodies_are_checked_against_the_mesh() {
    let moved_d = six_bar::BOOM_TOML.replace("D = [-2.0, 0.5]", "D = [-2.0, 0.45]");
    let err = setup_six_bar(&moved_d).unwrap_err();
    assert!(
        err.contains("joints[0] (boom1).linkage") && err.contains("point D lies"),
        "{err}"
    );
    let in_chain = six_bar::BOOM_TOML.replace("link_body = \"link1\"", "link_body = \"boom1\"");
    let err = setup_six_bar(&in_chain).unwrap_err();
    assert!(
        err.contains("link_body") && err.contains("moved by another joint"),
        "{err}"
    );
    let direct = BOOM_TOML.replace(
        "name = \"boom1\"\nparent",
        "name = \"boom1\"\nlink_body = \"boom2\"\nparent",
    );
    let err = build(DECK, &direct).unwrap_err();
    assert!(err.contains("only a six_bar linkage has one"), "{err}");
}

#[test]
fn mixed_joint_inputs_equal_the_single_kind_they_stand_for() {
    let (mut model, mut kin) = setup();
    kin.set_posture(&mut model, &posture(10.0, rel([50.0, -20.0])))
        .unwrap();
    let stroke2 = kin.strokes()[1].unwrap();
    let reference: Vec<_> = model.nodes.iter().map(|n| n.position).collect();
    use boomdyn::kinematics::JointValue;
    // Absolute 50° for boom 1, then boom 2 by its stroke; and relative then absolute 30°.
    for joints in [
        vec![
            JointValue::Absolute(50f64.to_radians()),
            JointValue::Stroke(stroke2),
        ],
        vec![
            JointValue::Relative(50f64.to_radians()),
            JointValue::Absolute(30f64.to_radians()),
        ],
    ] {
        kin.set_posture(&mut model, &posture(10.0, JointInput::Mixed(joints)))
            .unwrap();
        for (n, r) in model.nodes.iter().zip(&reference) {
            assert!((n.position - r).norm() < 1e-9, "node {}", n.id);
        }
    }
    // Named mixed postures in boom.toml, and their check.
    let toml = format!(
        "{BOOM_TOML}\n[postures.mixed]\nslew = 10.0\njoints = [{{ absolute = 50.0 }}, {{ stroke = {stroke2} }}]\n"
    );
    let (mut model2, mut kin2) = build(DECK, &toml).unwrap();
    let p = kin2.named("mixed").unwrap();
    kin2.set_posture(&mut model2, &p).unwrap();
    for (n, r) in model2.nodes.iter().zip(&reference) {
        assert!((n.position - r).norm() < 1e-9, "node {}", n.id);
    }
    let bad = toml.replace("{ absolute = 50.0 }", "{ absolute = 50.0, relative = 3.0 }");
    let err = build(DECK, &bad).unwrap_err();
    assert!(err.contains("postures.mixed.joints[0]"), "{err}");
}

#[test]
fn posture_reports_the_cylinder_stiffness_at_the_current_stroke() {
    let (mut model, mut kin) = setup();
    kin.set_posture(
        &mut model,
        &posture(0.0, JointInput::Strokes(vec![1.9, 1.6])),
    )
    .unwrap();
    let k = kin.cylinder_stiffness(&model);
    let pbush_k1 = |pid: u32| match &model.properties.get(pid).unwrap().kind {
        boomdyn::model::PropertyKind::Bush(p) => p.k[0].unwrap(),
        _ => panic!(),
    };
    // The report is the stiffness written into the cylinder's PBUSH at that posture.
    assert!((k[0].unwrap() - pbush_k1(91)).abs() <= 1e-12 * pbush_k1(91));
    assert!((k[1].unwrap() - pbush_k1(92)).abs() <= 1e-12 * pbush_k1(92));
}

#[test]
fn cylinder_barrel_and_rod_bodies_turn_along_the_cylinder() {
    // Barrel 41–42 pinned at D (node 3), rod 43–44 pinned at H (node 33), as bars of their own.
    let extra = "\
PBAR,5,1,0.002,1e-7,1e-7,2e-7
PBAR,6,1,0.001,1e-7,1e-7,2e-7
GRID,41,,-2.,0.,0.5,5
GRID,42,,-1.08,0.,0.34
GRID,43,,-0.62,0.,0.26
GRID,44,,0.3,0.,0.1,5
CBAR,41,5,41,42,0.,1.,0.
CBAR,43,6,43,44,0.,1.,0.
RBE2,805,3,12345,41
RBE2,806,33,12345,44
ENDDATA";
    let deck = six_bar::DECK.replace("ENDDATA", extra);
    let toml = six_bar::BOOM_TOML
        .replace(
            "rocker_body = \"rocker1\"",
            "rocker_body = \"rocker1\"\nbarrel_body = \"barrel1\"\nrod_body = \"rod1\"",
        )
        .replace(
            "[[joints]]",
            "[[bodies]]\nname = \"barrel1\"\nproperties = [5]\n\n[[bodies]]\nname = \"rod1\"\nproperties = [6]\n\n[[joints]]",
        );
    let (mut model, mut kin) = build(&deck, &toml).unwrap();
    let lengths = edge_lengths(&model);
    let range = kin.linkage(0).unwrap().range().clone();
    for k in 0..=6 {
        let theta = range.min_angle + (range.max_angle - range.min_angle) * k as f64 / 6.0;
        kin.set_posture(&mut model, &posture(0.0, JointInput::Relative(vec![theta])))
            .unwrap();
        for (a, b) in [(3, 41), (33, 44)] {
            let gap = (pos(&model, a) - pos(&model, b)).norm();
            assert!(gap < 1e-9, "θ = {theta}: pin {a}-{b} opens by {gap}");
        }
        // Barrel and rod stay on the cylinder's line D–H.
        let (d, h) = (pos(&model, 3), pos(&model, 33));
        let u = (h - d).normalize();
        for n in [42, 43] {
            let off = (pos(&model, n) - d).cross(&u).norm();
            assert!(
                off < 1e-9,
                "θ = {theta}: node {n} is {off} off the cylinder axis"
            );
        }
        for ((id, before), (_, after)) in lengths.iter().zip(edge_lengths(&model)) {
            if *id < 900 {
                assert!((after - before).abs() < 1e-9 * before, "element {id}");
            }
        }
    }
    // Cylinder bodies need the joint's linkage.
    let direct = BOOM_TOML.replace(
        "name = \"boom1\"\nparent",
        "name = \"boom1\"\nbarrel_body = \"boom2\"\nparent",
    );
    let err = build(DECK, &direct).unwrap_err();
    assert!(
        err.contains("barrel_body") && err.contains("moved by another joint"),
        "{err}"
    );
}
