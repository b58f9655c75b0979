//! Cylinder linkages (issue 4): stroke ⇄ angle for a direct and a six-bar joint of a 56 m class
//! boom, checked against the paper's chain of triangles (equations 1–10 of
//! papers/000_358ae5b2420c3046.txt), central differences and hand calculations.
//!
//! The two joints (assumed dimensions; no manufacturer's drawing is public, notes/domain.md
//! §1.1). Joint plane, x along the parent boom, z up, metres, reference θ = 0:
//!
//! ```text
//!  boom1: direct, boom 1 luffing on the turret          boom2: six-bar, boom 2 on the tip of boom 1
//!
//!        E (0, 0) foot pin                                 F (-1.10, 0.064)   E (0, 0)   G (0.49, 0.023)
//!        |\                                                 \________________ * ______/
//!        | \___________ H (2.60, -0.40) on boom 1            \            I (0.015, -0.241)
//!        |    cylinder /                                      \  link F–I  /   \  rocker G–I–H
//!        |            /                                        \          H (-0.466, -0.723)
//!        D (0.45, -1.85) on the turret                D (-3.29, -1.156) ---- cylinder ---- H
//! ```
//!
//! - boom1: limits -5° to 90°; stroke 2.44 m to 4.45 m (2.0 m of stroke, retracted 2.4 m),
//!   lever arm dL/dθ 1.83 m/rad to 0.43 m/rad. Dead point (D, E, H collinear) at 112.4°.
//! - boom2: limits -5° to 165°, the cylinder under boom 1 extending as boom 2 rises over the top
//!   (Z fold); stroke 2.83 m to 4.20 m, lever arm 0.18 m/rad to 0.62 m/rad. F and G sit just
//!   above the hinge line and I, H, D below it, the arrangement the paper's equations are
//!   written for (the angle sums of eq. 2, 6 and 10 hold without sign changes for θ between
//!   −(∠BEF + ∠GEA) ≈ −6.0° and 174°). The link and rocker stop closing at 171.0°
//!   (|FG| = |FI| − |GI|).

use boomdyn::kinematics::{Cylinder, Linkage, LinkageError, LinkagePoints, Range, RangeEnd};
use nalgebra::Vector2;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

type P = Vector2<f64>;

fn p(x: f64, z: f64) -> P {
    P::new(x, z)
}

const DEG: f64 = PI / 180.0;

fn boom1_points() -> LinkagePoints {
    LinkagePoints::Direct {
        e: p(0.0, 0.0),
        d: p(0.45, -1.85),
        h: p(2.60, -0.40),
    }
}

struct SixBarPoints {
    e: P,
    d: P,
    f: P,
    g: P,
    i: P,
    h: P,
}

const BOOM2: SixBarPoints = SixBarPoints {
    e: P::new(0.0, 0.0),
    d: P::new(-3.29, -1.156),
    f: P::new(-1.10, 0.064),
    g: P::new(0.49, 0.023),
    i: P::new(0.015, -0.241),
    h: P::new(-0.466, -0.723),
};

fn boom2_points() -> LinkagePoints {
    let b = BOOM2;
    LinkagePoints::SixBar {
        e: b.e,
        d: b.d,
        f: b.f,
        g: b.g,
        i: b.i,
        h: b.h,
    }
}

fn boom1() -> Linkage {
    Linkage::new("boom1", boom1_points(), -5.0 * DEG, 90.0 * DEG).unwrap()
}

fn boom2() -> Linkage {
    Linkage::new("boom2", boom2_points(), -5.0 * DEG, 165.0 * DEG).unwrap()
}

/// `n + 1` evenly spaced values from `a` to `b`.
fn spaced(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |j| a + (b - a) * j as f64 / n as f64)
}

fn assert_round_trip(k: &Linkage) {
    let r = k.range();
    let mut worst = 0.0_f64;
    for stroke in spaced(r.min_stroke(), r.max_stroke(), 2000) {
        let theta = k.angle(stroke).unwrap();
        worst = worst.max((k.stroke(theta).unwrap() - stroke).abs());
    }
    assert!(
        worst <= 1e-10,
        "{}: |L(θ(L)) − L| up to {worst:e}",
        k.joint()
    );
    for theta in spaced(r.min_angle, r.max_angle, 500) {
        let back = k.angle(k.stroke(theta).unwrap()).unwrap();
        assert!(
            (back - theta).abs() < 1e-9,
            "{}: θ {theta} → {back}",
            k.joint()
        );
    }
}

#[test]
fn direct_boom1_stroke_of_angle_of_stroke_is_the_stroke_over_the_range() {
    let k = boom1();
    let r = k.range();
    assert_eq!((r.min_angle, r.max_angle), (-5.0 * DEG, 90.0 * DEG));
    assert_eq!(
        (r.min_angle_end, r.max_angle_end),
        (RangeEnd::Limit, RangeEnd::Limit)
    );
    // Hand check of the ends: |D − H(θ)| with H rotated about E.
    let at = |deg: f64| {
        let (s, c) = (deg * DEG).sin_cos();
        (p(2.60 * c + 0.40 * s, 2.60 * s - 0.40 * c) - p(0.45, -1.85)).norm()
    };
    assert!((r.stroke_at_min_angle - at(-5.0)).abs() < 1e-14);
    assert!((r.stroke_at_max_angle - at(90.0)).abs() < 1e-14);
    assert!((r.stroke_at_max_angle - 4.450280890011326).abs() < 1e-12);
    assert_round_trip(&k);
}

#[test]
fn six_bar_boom2_stroke_of_angle_of_stroke_is_the_stroke_over_the_range() {
    let k = boom2();
    let r = k.range();
    assert_eq!(
        (r.min_angle_end, r.max_angle_end),
        (RangeEnd::Limit, RangeEnd::Limit)
    );
    assert!(r.stroke_at_min_angle < r.stroke_at_max_angle);
    assert_round_trip(&k);
}

#[test]
fn dl_dangle_matches_a_central_difference() {
    let step = 1e-5;
    for k in [boom1(), boom2()] {
        let r = k.range().clone();
        for theta in spaced(r.min_angle + step, r.max_angle - step, 400) {
            let analytic = k.dl_dangle(theta).unwrap();
            let numeric =
                (k.stroke(theta + step).unwrap() - k.stroke(theta - step).unwrap()) / (2.0 * step);
            let rel = (analytic - numeric).abs() / analytic.abs();
            assert!(
                rel < 1e-6,
                "{} at {theta}: {analytic} vs {numeric}",
                k.joint()
            );
        }
    }
}

/// Unsigned angle at `q` of the triangle p–q–r.
fn angle_at(p: P, q: P, r: P) -> f64 {
    let (a, b) = (p - q, r - q);
    (a.dot(&b) / (a.norm() * b.norm())).acos()
}

/// Law of cosines: the side opposite the angle `gamma` between sides `a` and `b`.
fn side(a: f64, b: f64, gamma: f64) -> f64 {
    (a * a + b * b - 2.0 * a * b * gamma.cos()).sqrt()
}

/// Law of cosines: the angle between sides `a` and `b` opposite side `c`.
fn angle(a: f64, b: f64, c: f64) -> f64 {
    ((a * a + b * b - c * c) / (2.0 * a * b)).acos()
}

/// The paper's chain of triangles, written as the paper writes it. B lies on the parent's axis
/// behind E and A on the child's axis ahead of it; the structural angles and lengths are read
/// off the reference points.
struct PaperChain {
    bef: f64,
    gea: f64,
    def: f64,
    igh: f64,
    ef: f64,
    eg: f64,
    gi: f64,
    fi: f64,
    hg: f64,
    de: f64,
}

/// The angles of one configuration: (∠FEG, ∠HEG, L_HE).
struct ChainState {
    feg: f64,
    heg: f64,
    he: f64,
}

impl PaperChain {
    fn new(s: &SixBarPoints) -> Self {
        let (b, a) = (s.e + p(-1.0, 0.0), s.e + p(1.0, 0.0));
        PaperChain {
            bef: angle_at(b, s.e, s.f),
            gea: angle_at(s.g, s.e, a),
            def: angle_at(s.d, s.e, s.f),
            igh: angle_at(s.i, s.g, s.h),
            ef: (s.f - s.e).norm(),
            eg: (s.g - s.e).norm(),
            gi: (s.i - s.g).norm(),
            fi: (s.i - s.f).norm(),
            hg: (s.h - s.g).norm(),
            de: (s.e - s.d).norm(),
        }
    }

    /// Equations 1–8 for φ₁ = θ (eq. 1: φ = π + φ₁ is the angle ∠BEA itself).
    fn state(&self, phi1: f64) -> ChainState {
        let feg = PI - phi1 - self.bef - self.gea; // (2)
        let fg = side(self.ef, self.eg, feg); // (3)
        let egf = angle(fg, self.eg, self.ef); // (4)
        let igf = angle(fg, self.gi, self.fi); // (5)
        let egh = igf - egf + self.igh; // (6)
        let he = side(self.hg, self.eg, egh); // (7)
        let heg = angle(he, self.eg, self.hg); // (8)
        ChainState { feg, heg, he }
    }

    /// L_DH at φ₁: ∠DEH from the angle sum (10), then the law of cosines in D–E–H (eq. 9
    /// solved for L_DH).
    fn stroke(&self, phi1: f64) -> f64 {
        let s = self.state(phi1);
        let deh = 2.0 * PI - s.feg - self.def - s.heg; // (10)
        side(self.de, s.he, deh)
    }

    /// The paper's own direction: with L_DH known, ∠DEH from (9); the residual of (10) at φ₁.
    fn closure_residual(&self, phi1: f64, l_dh: f64) -> f64 {
        let s = self.state(phi1);
        let deh = angle(self.de, s.he, l_dh); // (9)
        2.0 * PI - s.feg - (self.def + deh + s.heg) // (10)
    }
}

#[test]
fn six_bar_matches_the_papers_chain_of_triangles_eq_1_to_10() {
    let k = boom2();
    let chain = PaperChain::new(&BOOM2);
    let r = k.range();
    let mut worst = 0.0_f64;
    for theta in spaced(r.min_angle, r.max_angle, 340) {
        worst = worst.max((k.stroke(theta).unwrap() - chain.stroke(theta)).abs());
    }
    assert!(worst < 1e-12, "θ → L differs from the chain by {worst:e} m");
    let mut worst = 0.0_f64;
    for stroke in spaced(r.min_stroke(), r.max_stroke(), 340) {
        let phi1 = k.angle(stroke).unwrap();
        worst = worst.max(chain.closure_residual(phi1, stroke).abs());
    }
    assert!(
        worst < 1e-9,
        "equation (10) residual at the solved angles: {worst:e} rad"
    );
}

fn assert_names_joint_and_range(err: &LinkageError, range: &str) {
    let text = err.to_string();
    assert!(text.starts_with("joint `boom2`: "), "{text}");
    assert!(text.contains(range), "{text}");
}

#[test]
fn an_angle_or_stroke_outside_the_range_names_the_joint_and_the_range() {
    let k = boom2();
    let err = k.stroke(166.0 * DEG).unwrap_err();
    assert!(
        matches!(&err, LinkageError::AngleOutOfRange { joint, range, .. }
        if joint == "boom2" && range == k.range())
    );
    assert_names_joint_and_range(
        &err,
        "valid range: angle -5.000° (angle limit) to 165.000° (angle limit), stroke 2.83",
    );
    assert!(k.dl_dangle(-5.5 * DEG).is_err());
    let too_long = k.range().max_stroke() + 1e-6;
    let err = k.angle(too_long).unwrap_err();
    assert!(matches!(&err, LinkageError::StrokeOutOfRange { stroke, .. } if *stroke == too_long));
    assert_names_joint_and_range(
        &err,
        "angle -5.000° (angle limit) to 165.000° (angle limit)",
    );
    // The ends themselves are in the range.
    let r = k.range();
    assert_eq!(k.angle(r.stroke_at_max_angle).unwrap(), r.max_angle);
    assert_eq!(k.angle(r.stroke_at_min_angle).unwrap(), r.min_angle);
}

/// θ at which |FG| = |FI| − |GI|, by the law of cosines in E–F–G: beyond it boom2's link and
/// rocker cannot meet.
fn boom2_closure_angle() -> f64 {
    let c = PaperChain::new(&BOOM2);
    let fg = c.fi - c.gi;
    PI - c.bef - c.gea - angle(c.ef, c.eg, fg)
}

#[test]
fn a_linkage_that_stops_closing_ends_its_range_there_and_says_so() {
    let k = Linkage::new("boom2", boom2_points(), -5.0 * DEG, 175.0 * DEG).unwrap();
    let r = k.range();
    assert_eq!(r.max_angle_end, RangeEnd::Closure);
    let expected = boom2_closure_angle();
    assert!(
        (r.max_angle - expected).abs() < 1e-9,
        "{} vs {expected}",
        r.max_angle
    );
    assert!((expected / DEG - 170.99).abs() < 0.01);
    let err = k.stroke(172.0 * DEG).unwrap_err();
    assert_names_joint_and_range(&err, "(linkage stops closing)");
    assert_round_trip(&k);
}

#[test]
fn a_linkage_that_cannot_close_in_its_limits_is_an_error_naming_the_joint() {
    // The limits leave out the reference, and on the way there the link and rocker part.
    let err = Linkage::new("boom2", boom2_points(), 172.0 * DEG, 175.0 * DEG).unwrap_err();
    let LinkageError::CannotClose {
        joint, angle_deg, ..
    } = &err
    else {
        panic!("{err}")
    };
    assert_eq!(joint, "boom2");
    assert!((angle_deg * DEG - boom2_closure_angle()).abs() < 1e-9);
    let text = err.to_string();
    assert!(
        text.starts_with("joint `boom2`: the linkage cannot close at 170."),
        "{text}"
    );
    assert!(text.contains("angle limits 172° to 175°"), "{text}");
}

#[test]
fn a_dead_point_ends_the_range_of_a_direct_linkage() {
    let k = Linkage::new("boom1", boom1_points(), -5.0 * DEG, 150.0 * DEG).unwrap();
    let r = k.range();
    assert_eq!(r.max_angle_end, RangeEnd::DeadPoint);
    // D, E and H collinear with E between them: H's direction is D's turned by 180°.
    let dead = (-1.85_f64).atan2(0.45) + PI - (-0.40_f64).atan2(2.60);
    assert!(
        (r.max_angle - dead).abs() < 1e-7,
        "{} vs {dead}",
        r.max_angle
    );
    assert!((dead / DEG - 112.42).abs() < 0.01);
    let err = k.stroke(120.0 * DEG).unwrap_err();
    assert!(err.to_string().contains("(dead point)"), "{err}");
}

#[test]
fn cylinder_force_is_torque_over_lever_by_virtual_work() {
    let k = boom2();
    let (theta, torque, dtheta) = (60.0 * DEG, 4.0e5, 1e-6);
    let force = k.cylinder_force(theta, torque).unwrap();
    let dl = k.stroke(theta + dtheta).unwrap() - k.stroke(theta - dtheta).unwrap();
    let work = force * dl;
    assert!((work - torque * 2.0 * dtheta).abs() < 1e-6 * torque * dtheta);
    // 400 kN·m over a lever of 0.598 m/rad at 60°: about 669 kN.
    assert!((force / 1e3 - 669.0).abs() < 1.0, "{force}");
}

#[test]
fn oil_column_stiffness_matches_a_hand_calculation() {
    // notes/domain.md §1.4 example: bore 200 mm, rod 140 mm, cap column 1 m, rod column 0.5 m,
    // 2 L dead volume per side, β = 1.4 GPa → k_oil ≈ 7.7e7 N/m.
    let c = Cylinder {
        bore: 0.200,
        rod: 0.140,
        retracted_length: 2.1,
        stroke: 1.5,
        dead_volume_cap: 0.002,
        dead_volume_rod: 0.002,
        bulk_modulus: 1.4e9,
        rod_modulus: 2.1e11,
        rod_length_retracted: 1.2,
    };
    let k = c.stiffness(2.1 + 1.0).unwrap();
    // By hand: A₁ = π/4·0.2² = 0.0314159 m², A₂ = π/4·(0.2² − 0.14²) = 0.0160221 m²;
    // V₁ = 0.0314159·1.0 + 0.002 = 0.0334159 m³, V₂ = 0.0160221·0.5 + 0.002 = 0.0100111 m³;
    // k_oil = 1.4e9·(0.0314159²/0.0334159 + 0.0160221²/0.0100111) = 7.72494e7 N/m.
    // Rod: 2.1e11·π/4·0.14²/(1.2 + 1.0) = 1.46941e9 N/m; in series: 7.33911e7 N/m.
    assert!((k.oil / 7.72494e7 - 1.0).abs() < 1e-5, "{}", k.oil);
    assert!((k.rod / 1.46941e9 - 1.0).abs() < 1e-5, "{}", k.rod);
    assert!((k.total / 7.33911e7 - 1.0).abs() < 1e-5, "{}", k.total);
    // Stiffest near the ends of stroke, where one column is short.
    let mid = c.stiffness(2.1 + 0.75).unwrap().oil;
    assert!(c.stiffness(2.1 + 0.05).unwrap().oil > mid);
    assert!(c.stiffness(2.1 + 1.45).unwrap().oil > mid);
    let err = c.stiffness(3.7).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cylinder: length 3.7 is outside its stroke, 2.1 to 3.6 pin to pin"
    );
}

// ---- the script functions -------------------------------------------------------------------

fn engine() -> rhai::Engine {
    boomdyn::script::new_engine(Arc::new(AtomicBool::new(false)))
}

const BOOM2_SCRIPT: &str = r#"let k = linkage(#{ kind: "six_bar", joint: "boom2",
    E: [0.0, 0.0], D: [-3.29, -1.156], F: [-1.10, 0.064], G: [0.49, 0.023],
    I: [0.015, -0.241], H: [-0.466, -0.723], min_deg: -5, max_deg: 165.0 });
"#;

#[test]
fn script_linkage_gives_the_library_values_in_degrees() {
    let k = boom2();
    let script = format!(
        "{BOOM2_SCRIPT}let r = k.range();
         [k.stroke(30.0), k.angle(3.5), k.dl_dangle(30.0), r.min_deg, r.max_deg,
          r.min_stroke, r.max_stroke, r.max_deg_end]"
    );
    let out: rhai::Array = engine().eval(&script).unwrap();
    let f = |i: usize| out[i].as_float().unwrap();
    assert_eq!(f(0), k.stroke(30.0 * DEG).unwrap());
    assert_eq!(f(1), k.angle(3.5).unwrap().to_degrees());
    assert_eq!(f(2), k.dl_dangle(30.0 * DEG).unwrap());
    assert!((f(3) + 5.0).abs() < 1e-12 && (f(4) - 165.0).abs() < 1e-12);
    assert_eq!(
        (f(5), f(6)),
        (k.range().min_stroke(), k.range().max_stroke())
    );
    assert_eq!(out[7].to_string(), "limit");
    let direct: f64 = engine()
        .eval(
            r#"let k = linkage(#{ kind: "direct", E: [0.0, 0.0], D: [0.45, -1.85],
                H: [2.60, -0.40], min_deg: -5.0, max_deg: 90.0 }); k.stroke(90.0)"#,
        )
        .unwrap();
    assert_eq!(direct, boom1().stroke(90.0 * DEG).unwrap());
}

fn script_error(script: &str) -> String {
    engine().run(script).unwrap_err().to_string()
}

#[test]
fn script_errors_name_the_function_argument_joint_and_range() {
    let missing = script_error(
        r#"linkage(#{ kind: "six_bar", E: [0.0, 0.0], D: [-3.29, -1.156], G: [0.49, 0.023],
            I: [0.015, -0.241], H: [-0.466, -0.723], min_deg: -5.0, max_deg: 165.0 })"#,
    );
    assert!(
        missing.contains(
            "linkage: argument `F` must be a point [x, z] (numbers; a six_bar linkage needs \
             E, D, F, G, I, H), got nothing"
        ),
        "{missing}"
    );
    let short = script_error(
        r#"linkage(#{ kind: "direct", E: [0.0, 0.0], D: [0.45], H: [2.6, -0.4],
            min_deg: -5.0, max_deg: 90.0 })"#,
    );
    assert!(
        short.contains("linkage: argument `D` must be a point [x, z]")
            && short.contains("got an array of 1 numbers"),
        "{short}"
    );
    let typo = script_error(
        r#"linkage(#{ kind: "direct", E: [0.0, 0.0], D: [0.45, -1.85], H: [2.6, -0.4],
            min_deg: -5.0, max_degs: 90.0 })"#,
    );
    assert!(typo.contains("linkage: unknown key `max_degs`"), "{typo}");
    let kind = script_error(r#"linkage(#{ kind: "four_bar" })"#);
    assert!(
        kind.contains(r#"argument `kind` must be "direct" or "six_bar", got "four_bar""#),
        "{kind}"
    );
    let out = script_error(&format!("{BOOM2_SCRIPT}k.stroke(170.0)"));
    assert!(
        out.contains(
            "stroke: joint `boom2`: angle 170° is outside the valid range: angle -5.000° \
             (angle limit) to 165.000° (angle limit)"
        ),
        "{out}"
    );
    let out = script_error(&format!("{BOOM2_SCRIPT}k.angle(5.0)"));
    assert!(
        out.contains("angle: joint `boom2`: stroke 5 is outside the valid range"),
        "{out}"
    );
}

#[test]
fn range_display_lists_both_ends_and_their_reasons() {
    let r: Range = boom1().range().clone();
    assert_eq!(
        r.to_string(),
        format!(
            "angle -5.000° (angle limit) to 90.000° (angle limit), stroke {:.6} to {:.6}",
            r.stroke_at_min_angle, r.stroke_at_max_angle
        )
    );
}
