//! Verification of the normal-modes chain (bulk data → elements → assembly → constraints →
//! eigen-solution) against textbook closed forms.
//!
//! Every model is written as a small free-field deck and read with `io::bdf::read_text`, so the
//! reader, the element library, the constraint elimination and the solver are all exercised.
//! The references are closed forms (or characteristic equations solved here, independently of
//! the code under test); no number from boomdyn itself is used as a reference, except in the
//! pretwisted plate, which checks an invariant instead: warped quadrilaterals and flat
//! triangles, two independent element families, must give the same frequencies.

use boomdyn::fe::assembly::{assemble, AssemblyOptions};
use boomdyn::generate::box_girder::BoxGirder;
use boomdyn::io::bdf::read_text;
use boomdyn::model::Model;
use boomdyn::solve::normal_modes::{normal_modes, Modes, ModesError, ModesRequest};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

// ---------------------------------------------------------------------------------------------
// Deck helpers
// ---------------------------------------------------------------------------------------------

/// Steel, SI units.
const E: f64 = 2.1e11;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;

/// A real with every digit (always with a decimal point, so it is never read as an integer).
fn r(x: f64) -> String {
    format!("{x:.17e}")
}

/// One free-field card on one long line: the reader takes eight data fields per line and skips
/// the ninth token (the continuation field), so one is inserted after every eight fields.
/// Note: the reader drops a continuation whose eight fields are all blank, so callers fill
/// optional fields that precede used ones (PBAR C1..F2) with explicit values.
fn card(name: &str, fields: &[String]) -> String {
    let mut s = name.to_string();
    for (i, f) in fields.iter().enumerate() {
        if i > 0 && i % 8 == 0 {
            s.push(',');
        }
        s.push(',');
        s.push_str(f);
    }
    s.push('\n');
    s
}

fn read(deck: &str) -> Model {
    read_text(Path::new("test.bdf"), deck)
        .unwrap_or_else(|e| panic!("deck does not read: {e}\n{deck}"))
        .model
}

fn modes(model: &Model, count: usize) -> Modes {
    normal_modes(
        model,
        &ModesRequest {
            count: Some(count),
            ..Default::default()
        },
        &|_| {},
    )
    .unwrap_or_else(|e| panic!("normal modes failed: {e}"))
}

fn mat1() -> String {
    card("MAT1", &["1".into(), r(E), String::new(), r(NU), r(RHO)])
}

/// PBAR 1 with shear factors K1 = K2 = `k` (blank: Euler–Bernoulli). C1..F2 are given as
/// zeros so that the K1/K2 continuation is not an all-blank one.
fn pbar(area: f64, i1: f64, i2: f64, j: f64, k: Option<f64>) -> String {
    let mut f = vec![
        "1".into(),
        "1".into(),
        r(area),
        r(i1),
        r(i2),
        r(j),
        r(0.0),
        String::new(),
    ];
    f.extend((0..8).map(|_| r(0.0)));
    let k = k.map(r).unwrap_or_default();
    f.extend([k.clone(), k]);
    card("PBAR", &f)
}

/// |φ_i|ᵀ |K| |φ_i| / φ_iᵀ M φ_i for every mode: the scale of the cancellation in the Rayleigh
/// quotient, i.e. the floating-point floor of λ_i (an eigenvalue computed from K assembled in
/// floating point is uncertain by a few ε times this).
fn abs_rayleigh(model: &Model, m: &Modes) -> Vec<f64> {
    let a = assemble(model, &AssemblyOptions::default()).expect("assembles");
    let k = a.k.as_ref();
    (0..m.eigenvalues.len())
        .map(|i| {
            let phi = m.solution.vectors.col(i);
            let mut sum = 0.0;
            for j in 0..k.ncols() {
                for (&r, &v) in k.row_idx_of_col_raw(j).iter().zip(k.val_of_col(j)) {
                    sum += (v * phi[r] * phi[j]).abs();
                }
            }
            sum / m.generalized_mass[i]
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

// ---------------------------------------------------------------------------------------------
// Closed forms and characteristic equations (independent of the code under test)
// ---------------------------------------------------------------------------------------------

/// Root of `f` in [a, b] by bisection (f(a), f(b) of opposite sign), to machine precision.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    assert!(fa * f(b) <= 0.0, "no sign change in [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if fa * fm < 0.0 {
            b = m;
        } else {
            a = m;
            fa = fm;
        }
    }
    0.5 * (a + b)
}

/// β_n L of the clamped-free Euler–Bernoulli beam: cos x cosh x + 1 = 0, written
/// cos x + 1/cosh x = 0 to stay well scaled; root n lies near (n − ½)π.
fn beta_clamped_free(n: usize) -> f64 {
    let c = (n as f64 - 0.5) * PI;
    bisect(|x| x.cos() + 1.0 / x.cosh(), c - 0.5, c + 0.5)
}

/// β_n L of the free-free Euler–Bernoulli beam: cos x cosh x − 1 = 0 (x > 0), root n near
/// (n + ½)π.
fn beta_free_free(n: usize) -> f64 {
    let c = (n as f64 + 0.5) * PI;
    bisect(|x| x.cos() - 1.0 / x.cosh(), c - 0.5, c + 0.5)
}

/// Clamped-free Euler–Bernoulli mode W(ξ), ξ = x/L, and dW/dξ (Blevins table 8-1).
fn clamped_free_shape(bl: f64) -> impl Fn(f64) -> (f64, f64) {
    let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    move |xi: f64| {
        let z = bl * xi;
        (
            z.cosh() - z.cos() - sigma * (z.sinh() - z.sin()),
            bl * (z.sinh() + z.sin() - sigma * (z.cosh() - z.cos())),
        )
    }
}

/// Free-free Euler–Bernoulli mode W(ξ) and dW/dξ (Blevins table 8-1).
fn free_free_shape(bl: f64) -> impl Fn(f64) -> (f64, f64) {
    let sigma = (bl.cosh() - bl.cos()) / (bl.sinh() - bl.sin());
    move |xi: f64| {
        let z = bl * xi;
        (
            z.cosh() + z.cos() - sigma * (z.sinh() + z.sin()),
            bl * (z.sinh() - z.sin() - sigma * (z.cosh() + z.cos())),
        )
    }
}

/// Leading frequency error of a lumped (trapezoidal-rule) mass on a uniform mesh of spacing
/// h: the kinetic energy is overestimated by (h²/12)[(W²)']₀¹ relative to ∫₀¹ W² dξ (Euler–
/// Maclaurin), so δω/ω ≈ −(h/L)²/24 · [(W²)_ξ]₀¹ / ∫₀¹ W² dξ.
fn lumped_mass_error_estimate(shape: impl Fn(f64) -> (f64, f64), h_over_l: f64) -> f64 {
    // composite Simpson, 2000 intervals (the integrand is smooth: error ≪ 1e-10)
    let n = 2000;
    let mut integral = 0.0;
    for i in 0..=n {
        let wgt = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        integral += wgt * shape(i as f64 / n as f64).0.powi(2);
    }
    integral /= 3.0 * n as f64;
    let d = |xi: f64| {
        let (w, dw) = shape(xi);
        2.0 * w * dw
    };
    -(h_over_l * h_over_l) / 24.0 * (d(1.0) - d(0.0)) / integral
}

/// ω = (βL)²/L² · √(EI/(ρA)) in Hz.
fn euler_bernoulli_hz(beta_l: f64, len: f64, ei: f64, rho_a: f64) -> f64 {
    beta_l * beta_l / (len * len) * (ei / rho_a).sqrt() / (2.0 * PI)
}

/// Timoshenko beam, clamped at x = 0, free at x = L (Timoshenko 1921; Huang, J. Appl. Mech.
/// 28 (1961) 579–584; Han, Benaroya & Wei, J. Sound Vib. 225 (1999) 935–988):
///
///   κGA (w'' − ψ') + ρA ω² w = 0,
///   EI ψ'' + κGA (w' − ψ) + r ρI ω² ψ = 0,      r = 1 with rotary inertia, 0 without;
///
/// w(0) = ψ(0) = 0, EI ψ'(L) = 0, κGA (w'(L) − ψ(L)) = 0. With w = e^{sx}, ψ = w''/s + q w/s
/// (q = ρAω²/κGA), S = s² solves
///   EI·κGA S² + (EI ρA + r ρI κGA) ω² S + ρAω² (r ρI ω² − κGA) = 0,
/// one root α² > 0 and one −β² < 0 below the cut-off frequency. The frequency determinant of
/// the basis {cosh αx, sinh αx, cos βx, sin βx} is returned (rows 3–4 scaled by 1/cosh αL).
fn timoshenko_cf_det(omega: f64, len: f64, ei: f64, kga: f64, rho_a: f64, rho_i: f64) -> f64 {
    timoshenko_cf_matrix(omega, len, ei, kga, rho_a, rho_i)
        .0
        .determinant()
}

/// The frequency matrix of [`timoshenko_cf_det`] and the wave numbers (α, β).
fn timoshenko_cf_matrix(
    omega: f64,
    len: f64,
    ei: f64,
    kga: f64,
    rho_a: f64,
    rho_i: f64,
) -> (nalgebra::Matrix4<f64>, f64, f64) {
    let w2 = omega * omega;
    let qa = ei * kga;
    let qb = (ei * rho_a + rho_i * kga) * w2;
    let qc = rho_a * w2 * (rho_i * w2 - kga);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let s_plus = (-qb + disc) / (2.0 * qa);
    let s_minus = (-qb - disc) / (2.0 * qa);
    assert!(s_plus > 0.0 && s_minus < 0.0, "above the cut-off frequency");
    let (al, be) = (s_plus.sqrt(), (-s_minus).sqrt());
    let q = rho_a * w2 / kga;
    let a1 = (al * al + q) / al;
    let b1 = (q - be * be) / be;
    let (ch, sh) = ((al * len).cosh(), (al * len).sinh());
    let (c, s) = ((be * len).cos(), (be * len).sin());
    #[rustfmt::skip]
    let m = nalgebra::Matrix4::new(
        1.0, 0.0, 1.0, 0.0,
        0.0, a1, 0.0, -b1,
        a1 * al, a1 * al * sh / ch, b1 * be * c / ch, b1 * be * s / ch,
        (al - a1) * sh / ch, al - a1, -(be + b1) * s / ch, (be + b1) * c / ch,
    );
    (m, al, be)
}

/// Transverse displacement of the Timoshenko mode at ω (a root): W(ξ) = w(ξL) and dW/dξ, from
/// the null vector of the frequency matrix.
fn timoshenko_cf_shape(
    omega: f64,
    len: f64,
    ei: f64,
    kga: f64,
    rho_a: f64,
    rho_i: f64,
) -> impl Fn(f64) -> (f64, f64) {
    let (m, al, be) = timoshenko_cf_matrix(omega, len, ei, kga, rho_a, rho_i);
    let svd = m.svd(false, true);
    let v_t = svd.v_t.expect("computed");
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .fold(
            (0, f64::MAX),
            |acc, (i, &x)| if x < acc.1 { (i, x) } else { acc },
        );
    let c: Vec<f64> = v_t.row(imin).iter().copied().collect();
    move |xi: f64| {
        let x = xi * len;
        let (ch, sh) = ((al * x).cosh(), (al * x).sinh());
        let (cs, sn) = ((be * x).cos(), (be * x).sin());
        (
            c[0] * ch + c[1] * sh + c[2] * cs + c[3] * sn,
            len * (c[0] * al * sh + c[1] * al * ch - c[2] * be * sn + c[3] * be * cs),
        )
    }
}

/// Lowest root of [`timoshenko_cf_det`] in Hz: scanned upwards from a small fraction of the
/// Euler–Bernoulli value (Timoshenko frequencies lie below it), then bisected.
fn timoshenko_cf_first_hz(len: f64, ei: f64, kga: f64, rho_a: f64, rho_i: f64) -> f64 {
    let eb = 2.0 * PI * euler_bernoulli_hz(beta_clamped_free(1), len, ei, rho_a);
    let f = |w: f64| timoshenko_cf_det(w, len, ei, kga, rho_a, rho_i);
    let steps = 2000;
    let mut lo = 0.05 * eb;
    let mut flo = f(lo);
    for i in 1..=steps {
        let hi = eb * (0.05 + 0.96 * i as f64 / steps as f64);
        let fhi = f(hi);
        if flo * fhi <= 0.0 {
            return bisect(f, lo, hi) / (2.0 * PI);
        }
        lo = hi;
        flo = fhi;
    }
    panic!("no Timoshenko root below the Euler–Bernoulli frequency");
}

/// Observed order of convergence from errors at h and h/2.
fn order(e_coarse: f64, e_fine: f64) -> f64 {
    (e_coarse.abs() / e_fine.abs()).log2()
}

// ---------------------------------------------------------------------------------------------
// Beam models
// ---------------------------------------------------------------------------------------------

/// Straight CBAR beam along x from 0 to `len`, `n` elements, v = (0, 1, 0) so plane 1 (I1) is
/// the x–y plane. `ps` goes on every GRID (e.g. "1345": only uy and rz free, plane-1 bending);
/// `clamp` adds SPC1 123456 at grid 1.
struct BeamDeck {
    n: usize,
    len: f64,
    area: f64,
    i1: f64,
    i2: f64,
    j: f64,
    k: Option<f64>,
    ps: &'static str,
    clamp: bool,
    coupled: bool,
    /// CONM2 torsional inertia per unit length (I11), lumped to the grids.
    torsional_inertia: Option<f64>,
}

impl BeamDeck {
    fn deck(&self) -> String {
        let mut d = String::new();
        let h = self.len / self.n as f64;
        for i in 0..=self.n {
            d += &card(
                "GRID",
                &[
                    (i + 1).to_string(),
                    String::new(),
                    r(h * i as f64),
                    r(0.0),
                    r(0.0),
                    String::new(),
                    self.ps.into(),
                ],
            );
        }
        for i in 0..self.n {
            d += &card(
                "CBAR",
                &[
                    (i + 1).to_string(),
                    "1".into(),
                    (i + 1).to_string(),
                    (i + 2).to_string(),
                    r(0.0),
                    r(1.0),
                    r(0.0),
                ],
            );
        }
        if let Some(ip) = self.torsional_inertia {
            for i in 0..=self.n {
                let trib = if i == 0 || i == self.n { 0.5 * h } else { h };
                let mut f = vec![
                    (i + 1).to_string(),
                    (i + 1).to_string(),
                    "0".into(),
                    r(0.0),
                    r(0.0),
                    r(0.0),
                    r(0.0),
                    String::new(),
                ];
                f.extend([r(ip * trib), r(0.0), r(0.0), r(0.0), r(0.0), r(0.0)]);
                d += &card("CONM2", &f);
            }
        }
        d += &pbar(self.area, self.i1, self.i2, self.j, self.k);
        d += &mat1();
        if self.clamp {
            d += &card("SPC1", &["1".into(), "123456".into(), "1".into()]);
        }
        if self.coupled {
            d += &card("PARAM", &["COUPMASS".into(), "1".into()]);
        }
        d
    }

    fn model(&self) -> Model {
        read(&self.deck())
    }
}

/// Plane-1 cantilever (uy, rz free) for the Euler–Bernoulli checks: L = 2 m, 50 × 100 mm
/// section with the 100 mm depth in the bending plane.
fn eb_cantilever(n: usize, coupled: bool) -> BeamDeck {
    let (b, h) = (0.05, 0.1);
    BeamDeck {
        n,
        len: 2.0,
        area: b * h,
        i1: b * h * h * h / 12.0,
        i2: h * b * b * b / 12.0,
        j: 1e-6,
        k: None,
        ps: "1345",
        clamp: true,
        coupled,
        torsional_inertia: None,
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Cantilever beam, Euler–Bernoulli
// ---------------------------------------------------------------------------------------------

/// Reference: Euler–Bernoulli cantilever, ω_n = (β_n L)² √(EI/(ρAL⁴)), cos βL cosh βL = −1,
/// β_n L = 1.8751, 4.6941, 7.8548, 10.9955 (Blevins, *Formulas for Natural Frequency and Mode
/// Shape*, table 8-1; Meirovitch, *Elements of Vibration Analysis*, §5.10). The roots are
/// solved here to machine precision (the four-digit table values would limit the comparison
/// to 1e-5) and checked against the table.
///
/// Goal: first four bending frequencies of CBAR/PBAR (K1, K2 blank) with lumped mass (default)
/// and PARAM,COUPMASS,1, their accuracy on 20 and 40 elements and the rate of convergence.
///
/// Discretisation error (derived, not fitted):
/// * Consistent mass (Rayleigh–Ritz with cubic Hermite functions): an upper bound; a wave
///   e^{ikx} on a uniform mesh gives λ_h/λ = 1 + (kh)⁴/720 + O((kh)⁶), so the frequency error is
///   ≈ e_est = +(β_n h)⁴/1440 and the rate is h⁴. Asserted: error ≥ 0, |e/e_est − 1| < 0.1 on 20
///   and 40 elements (the O(h⁶) terms and the boundary), observed order 20→40 within 4 ± 0.3.
/// * Lumped mass: condensing the massless rotations leaves the exact nodal statics, and the
///   interior dispersion 12(1 − cos kh)²/((2 + cos kh)(kh)⁴) = 1 − (kh)⁴/720 is fourth order;
///   but the lumped kinetic energy Σ ρA h w_j² (half at the ends) is the trapezoidal rule for
///   ∫ ρA w² dx, whose error (h²/12)[(w²)']₀ᴸ does not vanish at the free end. To first order
///   the frequency error is therefore  e ≈ −(h²/12) w(L) w'(L) / ∫₀ᴸ w² dx  (w the exact mode,
///   computed here): rate h². Asserted: |e/e_est − 1| < 0.1 on 20 and 40 elements, error
///   negative, observed order 20→40 within 2 ± 0.1.
///
/// ```text
///   y
///   |   1     2     3          n+1        CBAR 1..n, v = (0,1,0): plane 1 = x–y (I1)
///   ##o-----o-----o-- ... --o          all grids PS=1345 (only uy, rz free)
///   ##                       x         SPC1 123456 at grid 1 (clamped)
///   |<-------- L = 2 m ------->|       b × h = 0.05 × 0.1 m, steel
/// ```
#[test]
fn cantilever_euler_bernoulli_blevins_table_8_1() {
    let t0 = Instant::now();
    let table = [1.8751, 4.6941, 7.8548, 10.9955];
    let beta: Vec<f64> = (1..=4).map(beta_clamped_free).collect();
    for (b, t) in beta.iter().zip(table) {
        assert!((b - t).abs() < 5e-5, "β L = {b} does not round to {t}");
    }
    for coupled in [false, true] {
        let label = if coupled { "coupled" } else { "lumped" };
        let mut errors: Vec<Vec<f64>> = Vec::new();
        for n in [10, 20, 40] {
            let d = eb_cantilever(n, coupled);
            let m = modes(&d.model(), 4);
            assert_eq!(
                m.rigid_body_modes, 0,
                "a clamped beam has no rigid-body mode"
            );
            let (ei, rho_a) = (E * d.i1, RHO * d.area);
            let h = 1.0 / n as f64;
            let mut errs = Vec::new();
            for (i, &b) in beta.iter().enumerate() {
                let exact = euler_bernoulli_hz(b, d.len, ei, rho_a);
                let e = rel(m.frequencies_hz[i], exact);
                let estimate = if coupled {
                    (b * h).powi(4) / 1440.0
                } else {
                    lumped_mass_error_estimate(clamped_free_shape(b), h)
                };
                println!(
                    "cantilever {label} n={n} mode {}: f = {:.9} Hz, exact {exact:.9}, rel err {e:+.3e} (estimate {estimate:+.3e})",
                    i + 1,
                    m.frequencies_hz[i]
                );
                if coupled {
                    assert!(e > -1e-10, "consistent mass is an upper bound: {e:e}");
                } else {
                    assert!(e < 0.0, "lumped mass is below the exact value: {e:e}");
                }
                if n >= 20 {
                    assert!(
                        (e / estimate - 1.0).abs() < 0.1,
                        "{label} n={n} mode {}: error {e:e}, estimate {estimate:e}",
                        i + 1
                    );
                }
                errs.push(e);
            }
            errors.push(errs);
        }
        let expected = if coupled { 4.0 } else { 2.0 };
        let margin = if coupled { 0.3 } else { 0.1 };
        let (e10, e20, e40) = (&errors[0], &errors[1], &errors[2]);
        for (mode, ((a, b), c)) in e10.iter().zip(e20).zip(e40).enumerate() {
            let p1 = order(*a, *b);
            let p2 = order(*b, *c);
            println!(
                "cantilever {label} mode {}: observed order 10→20 {p1:.3}, 20→40 {p2:.3}",
                mode + 1
            );
            assert!(
                (p2 - expected).abs() < margin,
                "{label} mode {}: observed order {p2}, expected {expected}",
                mode + 1
            );
        }
    }
    println!("cantilever: {:.2} s", t0.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------
// 2. Free-free beam
// ---------------------------------------------------------------------------------------------

/// Reference: free-free Euler–Bernoulli beam, cos βL cosh βL = 1, β_n L = 4.7300, 7.8532,
/// 10.9956 (Blevins table 8-1), six rigid-body modes of the unsupported 3-D beam.
///
/// Goal: the full 3-D CBAR beam without any support has exactly six zero-frequency modes and
/// then the plane-1 bending frequencies, with
/// the accuracy of the cantilever test (same a-priori error estimates, the lumped one now
/// with two free ends): |e/e_est − 1| < 0.1 on 40 elements, lumped and coupled.
///
/// The CBAR mass (lumped and coupled, as Nastran's) has no torsional inertia, so a straight
/// bar alone has a massless zero-energy twist — a singular pencil, see test 7. Here each grid
/// carries a CONM2 with the torsional inertia ρ(I1 + I2) of its tributary length only (I11;
/// it does not couple with bending). I2 = 100 I1 and the torsion and axial modes lie above
/// the third plane-1 mode, so modes 7–9 are plane-1 bending.
///
/// Zero frequency, quantified: |λ_i| ≤ ε·|φ_i|ᵀ|K||φ_i| for i = 1..6, the floating-point floor
/// of an eigenvalue of a K assembled in double precision, and λ₇ ≥ 1e6 × that floor. The
/// stricter |f| < 1e-6 f₇ (|λ| < 1e-12 λ₇) lies below the floor for this model and is met by
/// the rigid-body deflation (`free_free_beam_rigid_modes_below_1e_6_of_f7`).
///
/// ```text
///      1     2     3          41       CBAR 1..40, v = (0,1,0); no SPC, no PS
///      o-----o-----o-- ... --o  --> x  CONM2 at every grid: I11 = ρ(I1+I2)·tributary length
///      |<------ L = 1 m ------>|       A = 1e-3, I1 = 1e-7, I2 = 1e-5, J = 1e-5 m⁴, steel
/// ```
fn free_free_beam(coupled: bool) -> BeamDeck {
    let (i1, i2) = (1e-7, 1e-5);
    BeamDeck {
        n: 40,
        len: 1.0,
        area: 1e-3,
        i1,
        i2,
        j: 1e-5,
        k: None,
        ps: "",
        clamp: false,
        coupled,
        torsional_inertia: Some(RHO * (i1 + i2)),
    }
}

/// Rigid-body check shared by tests 2 and 5: modes 1–6 against the floating-point floor
/// ε·|φ|ᵀ|K||φ| (an eigenvalue computed from a K assembled in floating point cannot be resolved
/// below it: K annihilates the rigid motions only to ε|K|), returning max |f_i|/f₇.
fn rigid_modes_at_floor(label: &str, model: &Model, m: &Modes) -> f64 {
    let f7 = m.frequencies_hz[6];
    let kappa = abs_rayleigh(model, m);
    let mut worst: f64 = 0.0;
    for (i, &kap) in kappa.iter().enumerate().take(6) {
        let ratio = m.frequencies_hz[i].abs() / f7;
        let floor = f64::EPSILON * kap;
        println!(
            "{label}: rigid mode {}: |f|/f7 = {ratio:.3e}, |λ| = {:.3e}, floor ε|φ|ᵀ|K||φ| = {floor:.3e}",
            i + 1,
            m.eigenvalues[i].abs()
        );
        assert!(
            m.eigenvalues[i].abs() <= floor,
            "{label}: rigid mode {}: |λ| = {:e} above the floating-point floor {floor:e}",
            i + 1,
            m.eigenvalues[i].abs()
        );
        worst = worst.max(ratio);
    }
    assert!(
        m.eigenvalues[6] > 1e6 * kappa[..6].iter().fold(0.0f64, |a, &b| a.max(b)) * f64::EPSILON,
        "{label}: mode 7 is not separated from the rigid-body modes"
    );
    worst
}

#[test]
fn free_free_beam_blevins_table_8_1() {
    let t0 = Instant::now();
    let table = [4.7300, 7.8532, 10.9956];
    let beta: Vec<f64> = (1..=3).map(beta_free_free).collect();
    for (b, t) in beta.iter().zip(table) {
        assert!((b - t).abs() < 5e-5, "β L = {b} does not round to {t}");
    }
    for coupled in [false, true] {
        let label = if coupled { "coupled" } else { "lumped" };
        let d = free_free_beam(coupled);
        let model = d.model();
        let m = modes(&model, 9);
        assert_eq!(m.n_dof, 6 * (d.n + 1));
        let f = &m.frequencies_hz;
        println!("free-free {label}: frequencies {f:?}");
        let worst = rigid_modes_at_floor(&format!("free-free {label}"), &model, &m);
        println!("free-free {label}: max |f_rigid|/f7 = {worst:.3e}");
        for (i, &b) in beta.iter().enumerate() {
            let exact = euler_bernoulli_hz(b, d.len, E * d.i1, RHO * d.area);
            let e = rel(f[6 + i], exact);
            let h = 1.0 / d.n as f64;
            let estimate = if coupled {
                (b * h).powi(4) / 1440.0
            } else {
                lumped_mass_error_estimate(free_free_shape(b), h)
            };
            println!(
                "free-free {label} elastic mode {}: f = {:.9} Hz, exact {exact:.9}, rel err {e:+.3e} (estimate {estimate:+.3e})",
                i + 1,
                f[6 + i]
            );
            assert!(
                (e / estimate - 1.0).abs() < 0.1,
                "{label} elastic mode {}: error {e:e}, estimate {estimate:e}",
                i + 1
            );
        }
    }
    println!("free-free: {:.2} s", t0.elapsed().as_secs_f64());
}

/// The brief's criterion |f_rigid| < 1e-6 f₇ for the free-free beam of test 2. Below the
/// floating-point floor ε|φ|ᵀ|K||φ| of this K (see [`rigid_modes_at_floor`]) the computed modes
/// stop at 1.9e-5 (lumped) and 3.6e-5 (coupled) of f₇; normal_modes' rigid-body deflation finds
/// them in the span of the geometric rigid motions and returns λ = 0 with those motions.
#[test]
fn free_free_beam_rigid_modes_below_1e_6_of_f7() {
    for coupled in [false, true] {
        let m = modes(&free_free_beam(coupled).model(), 9);
        assert_eq!(m.rigid_body_modes, 6, "coupled={coupled}");
        let f7 = m.frequencies_hz[6];
        for (i, f) in m.frequencies_hz[..6].iter().enumerate() {
            assert!(
                f.abs() < 1e-6 * f7,
                "coupled={coupled} mode {}: |f|/f7 = {:e}",
                i + 1,
                f.abs() / f7
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Timoshenko cantilever
// ---------------------------------------------------------------------------------------------

/// Reference: the clamped-free Timoshenko beam frequency equation (Timoshenko 1921; Huang,
/// J. Appl. Mech. 28 (1961); Han, Benaroya & Wei, J. Sound Vib. 225 (1999) §5), solved in
/// this file by [`timoshenko_cf_det`] — a 4×4 determinant over the exact solutions, bisected.
/// The reference solver is first checked against the Euler–Bernoulli limit (κGA → ∞, β₁L =
/// 1.8751).
///
/// What is compared: our CBAR stiffness is the exact shear-flexible beam of Przemieniecki
/// (Φ = 12EI/(K1·A·G·ℓ²)), but its mass — lumped or coupled, as Nastran's `bars.f` — has no
/// rotary inertia and no shear terms (src/fe/beam.rs). Under refinement it therefore converges
/// to the Timoshenko beam WITH shear deformation and WITHOUT rotary inertia (r = 0), and that is
/// the reference asserted. The value with rotary inertia (r = 1) is printed for information:
/// for this stocky section (L/h = 5) rotary inertia lowers f₁ by a further 0.7 %, which the
/// element does not represent (a Nastran-compatible choice, not a discretisation error).
///
/// Goal and tolerance: convergence to the r = 0 reference under refinement 20 → 40 → 80 elements,
/// lumped and coupled: observed order 2 ± 0.1 (40 → 80) and the Richardson extrapolation
/// (4 f₈₀ − f₄₀)/3 within 1e-6 of the reference. For lumped mass the error itself is predicted
/// by the trapezoidal-rule estimate of test 1 evaluated on the Timoshenko mode shape (null
/// vector of the frequency matrix): |e/e_est − 1| < 0.1 on 40 and 80 elements. (The coupled
/// mass interpolates w with the section rotation ψ in place of w' = ψ + γ, an O(h²) mass
/// error, so it too converges like h² here, unlike the h⁴ of test 1.) Shear lowers f₁ by 2.3 %
/// from Euler–Bernoulli here, so a missing or misapplied K1 fails by far.
///
/// ```text
///   y
///   |   1     2           n+1      CBAR 1..n, v = (0,1,0), PBAR K1 = K2 = 5/6
///   ##o-----o-- ... --o            all grids PS=1345 (uy, rz free); SPC1 123456 at grid 1
///   ##                 x           b × h = 0.1 × 0.2 m (h in the bending plane), L = 1 m
///   |<----- L = 1 m ---->|         L/h = 5, steel, G = E/(2(1+ν))
/// ```
#[test]
fn timoshenko_cantilever_huang_1961() {
    let t0 = Instant::now();
    let (len, b, h) = (1.0, 0.1, 0.2);
    let (area, i1) = (b * h, b * h * h * h / 12.0);
    let kappa = 5.0 / 6.0;
    let g = E / (2.0 * (1.0 + NU));
    let (ei, kga, rho_a, rho_i) = (E * i1, kappa * g * area, RHO * area, RHO * i1);

    // the reference solver against the Euler–Bernoulli limit
    let eb = euler_bernoulli_hz(beta_clamped_free(1), len, ei, rho_a);
    let limit = timoshenko_cf_first_hz(len, ei, 1e8 * kga, rho_a, 0.0);
    assert!(rel(limit, eb).abs() < 1e-7, "EB limit {limit} vs {eb}");
    let exact = timoshenko_cf_first_hz(len, ei, kga, rho_a, 0.0);
    let with_rotary = timoshenko_cf_first_hz(len, ei, kga, rho_a, rho_i);
    println!(
        "Timoshenko L/h=5: EB {eb:.6} Hz, shear only {exact:.6} Hz ({:+.3e}), shear + rotary inertia {with_rotary:.6} Hz ({:+.3e})",
        rel(exact, eb),
        rel(with_rotary, eb)
    );
    assert!(exact < eb && with_rotary < exact);

    let lumped_estimate = |n: usize| {
        let shape = timoshenko_cf_shape(2.0 * PI * exact, len, ei, kga, rho_a, 0.0);
        lumped_mass_error_estimate(shape, 1.0 / n as f64)
    };
    for coupled in [false, true] {
        let label = if coupled { "coupled" } else { "lumped" };
        let (mut errs, mut freqs) = (Vec::new(), Vec::new());
        let meshes = [20, 40, 80];
        for n in meshes {
            let d = BeamDeck {
                n,
                len,
                area,
                i1,
                i2: h * b * b * b / 12.0,
                j: 1e-5,
                k: Some(kappa),
                ps: "1345",
                clamp: true,
                coupled,
                torsional_inertia: None,
            };
            let f = modes(&d.model(), 1).frequencies_hz[0];
            let e = rel(f, exact);
            println!(
                "Timoshenko {label} n={n}: f1 = {f:.9} Hz, rel err vs shear-only {e:+.3e} (lumped-mass estimate {:+.3e}), vs shear+rotary {:+.3e}",
                lumped_estimate(n),
                rel(f, with_rotary)
            );
            errs.push(e);
            freqs.push(f);
        }
        let p = order(errs[1], errs[2]);
        // Richardson extrapolation of the h² error from 40 and 80 elements
        let extrapolated = (4.0 * freqs[2] - freqs[1]) / 3.0;
        println!(
            "Timoshenko {label}: observed order 20→40 {:.3}, 40→80 {p:.3}, Richardson (40, 80) {extrapolated:.9} Hz, rel err {:+.3e}",
            order(errs[0], errs[1]),
            rel(extrapolated, exact)
        );
        assert!((p - 2.0).abs() < 0.1, "{label}: observed order {p}");
        assert!(
            rel(extrapolated, exact).abs() < 1e-6,
            "{label}: extrapolated {extrapolated} vs {exact}"
        );
        if !coupled {
            for (k, &n) in meshes.iter().enumerate().skip(1) {
                let est = lumped_estimate(n);
                assert!(
                    (errs[k] / est - 1.0).abs() < 0.1,
                    "lumped n={n}: error {:e}, estimate {est:e}",
                    errs[k]
                );
            }
        }
    }
    println!("Timoshenko: {:.2} s", t0.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------
// 4. Simply supported square plate
// ---------------------------------------------------------------------------------------------

/// Square plate a × a of CQUAD4, PSHELL t with MID2 (bending) and MID3 blank (shear-rigid, as
/// Kirchhoff), hard simple support. Only w, θx, θy are active (PS=126: membrane and drilling
/// decouple from bending in a flat plate).
fn ss_plate(n: usize, coupled: bool, a: f64, t: f64) -> Model {
    let pshell = card("PSHELL", &["1".into(), "1".into(), r(t), "1".into()]);
    let section = format!("{pshell}{}", mat1());
    ss_plate_of(n, coupled, a, &section)
}

/// The plate of [`ss_plate`] with property 1 (and its materials) given as cards.
fn ss_plate_of(n: usize, coupled: bool, a: f64, section: &str) -> Model {
    let mut d = String::new();
    let id = |i: usize, j: usize| j * (n + 1) + i + 1;
    for j in 0..=n {
        for i in 0..=n {
            d += &card(
                "GRID",
                &[
                    id(i, j).to_string(),
                    String::new(),
                    r(a * i as f64 / n as f64),
                    r(a * j as f64 / n as f64),
                    r(0.0),
                    String::new(),
                    "126".into(),
                ],
            );
        }
    }
    let mut eid = 1;
    for j in 0..n {
        for i in 0..n {
            d += &card(
                "CQUAD4",
                &[
                    eid.to_string(),
                    "1".into(),
                    id(i, j).to_string(),
                    id(i + 1, j).to_string(),
                    id(i + 1, j + 1).to_string(),
                    id(i, j + 1).to_string(),
                ],
            );
            eid += 1;
        }
    }
    // edges x = 0, a: w and the tangential slope ∂w/∂y = θx vanish; edges y = 0, a: w and
    // ∂w/∂x (θy); corners: all three.
    let mut spc = |comps: &str, nodes: Vec<usize>| {
        let mut f = vec!["1".to_string(), comps.to_string()];
        f.extend(nodes.iter().map(|g| g.to_string()));
        d += &card("SPC1", &f);
    };
    let inner = 1..n;
    spc(
        "34",
        inner.clone().flat_map(|j| [id(0, j), id(n, j)]).collect(),
    );
    spc("35", inner.flat_map(|i| [id(i, 0), id(i, n)]).collect());
    spc("345", vec![id(0, 0), id(n, 0), id(0, n), id(n, n)]);
    d += section;
    if coupled {
        d += &card("PARAM", &["COUPMASS".into(), "1".into()]);
    }
    read(&d)
}

/// Reference: Kirchhoff plate simply supported on all edges, ω₁₁ = π² (2/a²) √(D/(ρt)),
/// D = Et³/(12(1 − ν²)) (Leissa, *Vibration of Plates*, NASA SP-160 (1969) §4.1; Timoshenko &
/// Woinowsky-Krieger §63).
///
/// Goal: the first frequency of CQUAD4 (MITC4 plate part) within 2 % on a 16 × 16 mesh, and
/// convergence under refinement 8 → 16 → 32 for lumped and coupled mass: the error must
/// decrease at each step with the observed order of a bilinear element, 2 ± 0.3 (h² for the
/// frequency of bilinear w, β interpolation). a/t = 100: the thin-plate limit, transverse
/// shear and rotary inertia corrections are O((t/a)²) ≈ 1e-4 and the shear-rigid MID3-blank
/// section removes the first.
///
/// ```text
///   y                              a = 1 m, t = 0.01 m, steel; n × n CQUAD4
///   a +--+--+--+--+                every grid PS=126 (only w, θx, θy)
///     |  |  |  |  |                edges x = 0, a: SPC 34 (w, ∂w/∂y)
///     +--+--+--+--+                edges y = 0, a: SPC 35 (w, ∂w/∂x)
///     |  |  |  |  |                corners: SPC 345
///   0 +--+--+--+--+ x
///     0           a
/// ```
#[test]
fn simply_supported_square_plate_leissa_4_1() {
    let t0 = Instant::now();
    let (a, t) = (1.0, 0.01);
    let dflex = E * t * t * t / (12.0 * (1.0 - NU * NU));
    let exact = PI * PI * (2.0 / (a * a)) * (dflex / (RHO * t)).sqrt() / (2.0 * PI);
    for coupled in [false, true] {
        let label = if coupled { "coupled" } else { "lumped" };
        let mut errs = Vec::new();
        for n in [8, 16, 32] {
            let t1 = Instant::now();
            let f = modes(&ss_plate(n, coupled, a, t), 1).frequencies_hz[0];
            let e = rel(f, exact);
            println!(
                "SS plate {label} {n}x{n}: f1 = {f:.6} Hz, exact {exact:.6}, rel err {e:+.3e} ({:.2} s)",
                t1.elapsed().as_secs_f64()
            );
            errs.push(e);
        }
        let (p1, p2) = (order(errs[0], errs[1]), order(errs[1], errs[2]));
        println!("SS plate {label}: observed order 8→16 {p1:.3}, 16→32 {p2:.3}");
        assert!(errs[1].abs() < 0.02, "{label} 16x16: {}", errs[1]);
        assert!(errs[2].abs() < errs[1].abs() && errs[1].abs() < errs[0].abs());
        assert!((p2 - 2.0).abs() < 0.3, "{label}: order {p2}");
    }
    println!("SS plate: {:.2} s", t0.elapsed().as_secs_f64());
}

/// Reference: a symmetric cross-ply [0/90]s plate (PCOMP, LAM = SYM, MAT8 plies with blank
/// G1Z/G2Z: shear rigid) is specially orthotropic (B = 0, D16 = D26 = 0), and simply supported
/// its frequencies are ω_mn = π² √((D11 (m/a)⁴ + 2(D12 + 2D66)(m/a)²(n/a)² + D22 (n/a)⁴)/(ρt))
/// (Whitney, *Structural Analysis of Laminated Anisotropic Plates* (1987) §5.2; Jones,
/// *Mechanics of Composite Materials* §5.4). D from the ply matrices written out here: the
/// outer quarters carry Q11 along x, the inner half Q22.
///
/// Goal: the five lowest frequencies on a 16 × 16 CQUAD4 mesh within 2 %, and each closer at
/// 16 × 16 than at 8 × 8. D11/D22 = 4.7, so the modes (1, 1), (1, 2), (1, 3), (2, 1)… come
/// in an order an isotropic plate does not have.
#[test]
fn simply_supported_cross_ply_plate_whitney() {
    let (a, t) = (1.0, 0.01);
    let (e1, e2, nu12, g12, rho) = (1.4e11, 1.0e10, 0.3, 5.0e9, 1600.0);
    let blank = String::new;
    let header = card(
        "PCOMP",
        &[
            "1".into(),
            blank(),
            blank(),
            blank(),
            blank(),
            blank(),
            blank(),
            "SYM".into(),
        ],
    );
    let mat8 = card(
        "MAT8",
        &[
            "2".into(),
            r(e1),
            r(e2),
            r(nu12),
            r(g12),
            blank(),
            blank(),
            r(rho),
        ],
    );
    let plies = format!(",2,{},0.,,2,{},90.\n", r(t / 4.0), r(t / 4.0));
    let section = format!("{header}{plies}{mat8}");
    let det = 1.0 - nu12 * nu12 * e2 / e1;
    let (q11, q22, q12, q66) = (e1 / det, e2 / det, nu12 * e2 / det, g12);
    // outer plies |z| in [t/4, t/2]: (z³) share 7/8 of t³/12; inner |z| < t/4: 1/8
    let i3 = t.powi(3) / 12.0;
    let (d11, d22) = (i3 * (7.0 * q11 + q22) / 8.0, i3 * (q11 + 7.0 * q22) / 8.0);
    let (d12, d66) = (i3 * q12, i3 * q66);
    let mut exact: Vec<f64> = (1..=6)
        .flat_map(|m| (1..=6).map(move |n| (m as f64 / a, n as f64 / a)))
        .map(|(p, q)| {
            let k = d11 * p.powi(4) + 2.0 * (d12 + 2.0 * d66) * p * p * q * q + d22 * q.powi(4);
            PI * PI * (k / (rho * t)).sqrt() / (2.0 * PI)
        })
        .collect();
    exact.sort_by(f64::total_cmp);
    let errors = |n: usize| -> Vec<f64> {
        let f = modes(&ss_plate_of(n, false, a, &section), 5).frequencies_hz;
        f.iter().zip(&exact).map(|(f, x)| rel(*f, *x)).collect()
    };
    let (coarse, fine) = (errors(8), errors(16));
    for (i, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        println!(
            "cross-ply SS plate mode {}: exact {:.4} Hz, error 8x8 {c:+.3e}, 16x16 {f:+.3e}",
            i + 1,
            exact[i]
        );
        assert!(
            f.abs() < 0.02 && f.abs() < c.abs(),
            "mode {}: {c} then {f}",
            i + 1
        );
    }
}

/// Shell sections that cannot be solved are refused by the solver with the element and the
/// reason: MID4 equal to MID1 (QRG PSHELL), grid-point thicknesses on a PCOMP element, and an
/// offset Z0 with LAM = BEND (Nastran's fatal).
#[test]
fn unsolvable_shell_sections_are_refused_naming_the_element() {
    let plate = |property: &str, thickness: &[&str]| {
        let mut d = String::new();
        for (i, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .enumerate()
        {
            d += &card(
                "GRID",
                &[(i + 1).to_string(), String::new(), r(*x), r(*y), r(0.0)],
            );
        }
        // EID PID G1-G4 THETA ZOFFS, then (blank) TFLAG T1-T4
        let mut quad: Vec<String> = ["7", "1", "1", "2", "3", "4", "", "", "", ""]
            .map(String::from)
            .to_vec();
        quad.extend(thickness.iter().map(|t| t.to_string()));
        d += &card("CQUAD4", &quad);
        d += &card(
            "SPC1",
            &["1".into(), "123456".into(), "1".into(), "2".into()],
        );
        d += property;
        d += &mat1();
        read(&d)
    };
    let request = ModesRequest {
        count: Some(3),
        ..Default::default()
    };
    let refused = |model: &Model| match normal_modes(model, &request, &|_| {}) {
        Ok(_) => panic!("solved"),
        Err(e) => e.to_string(),
    };
    let mid4 = card(
        "PSHELL",
        &["1", "1", ".01", "1", "", "1", "", "", "", "", "1"].map(String::from),
    );
    let e = refused(&plate(&mid4, &[]));
    assert!(
        e.contains("CQUAD4 7") && e.contains("MID4 = 1 may not be MID1 or MID2"),
        "{e}"
    );
    let pcomp = "PCOMP,1\n,1,.005,,,1,.005\n";
    let e = refused(&plate(pcomp, &[".01", ".01", ".01", ".01"]));
    assert!(
        e.contains("CQUAD4 7") && e.contains("T1..T4 with a PCOMP"),
        "{e}"
    );
    let e = refused(&plate("PCOMP,1,0.,,,,,,BEND\n,1,.01\n", &[]));
    assert!(
        e.contains("CQUAD4 7") && e.contains("cannot be combined with LAM = BEND"),
        "{e}"
    );
}

/// Square cantilever plate a × a, t, pretwisted by `twist` (rad) along its length, n × n
/// CQUAD4 (warped: each quad twists by twist/n) or 2n² CTRIA3 (flat facets), shear-rigid
/// PSHELL (MID3 blank, Kirchhoff like the DKT triangle), clamped at x = 0.
fn twisted_plate(n: usize, trias: bool, twist: f64, t: f64) -> Model {
    let mut d = String::new();
    let id = |i: usize, j: usize| j * (n + 1) + i + 1;
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64, j as f64 / n as f64 - 0.5);
            let phi = twist * x;
            let xyz = [x, y * phi.cos(), y * phi.sin()].map(r);
            d += &card(
                "GRID",
                &[
                    id(i, j).to_string(),
                    String::new(),
                    xyz[0].clone(),
                    xyz[1].clone(),
                    xyz[2].clone(),
                ],
            );
        }
    }
    let mut eid = 1;
    for j in 0..n {
        for i in 0..n {
            let c = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            let cells: Vec<(&str, Vec<usize>)> = if trias {
                vec![
                    ("CTRIA3", vec![c[0], c[1], c[2]]),
                    ("CTRIA3", vec![c[0], c[2], c[3]]),
                ]
            } else {
                vec![("CQUAD4", c.to_vec())]
            };
            for (name, nodes) in cells {
                let mut f = vec![eid.to_string(), "1".into()];
                f.extend(nodes.iter().map(|g| g.to_string()));
                d += &card(name, &f);
                eid += 1;
            }
        }
    }
    let mut f = vec!["1".to_string(), "123456".into()];
    f.extend((0..=n).map(|j| id(0, j).to_string()));
    d += &card("SPC1", &f);
    d += &card("PSHELL", &["1".into(), "1".into(), r(t), "1".into()]);
    d += &mat1();
    read(&d)
}

/// Reference: the same pretwisted plate meshed with flat DKT triangles (32 × 32 × 2), an
/// independent element family that has no warping to handle. Invariant: both families converge
/// to the same frequencies.
///
/// Goal: a 1 × 1 m plate, t = 0.05 m (b/t = 20), twisted by 45°: the first two frequencies of
/// 8 × 8 warped CQUAD4 (5.6° of twist per element) within 0.5 % of the triangles, of 16 × 16
/// within 0.3 % (measured: −0.37 %/+0.23 % and −0.11 %/+0.17 %). Before warped quads got the
/// Hughes–Brezzi drilling term they were 5.6–5.7 % and 1.5–1.7 % low: the bending leaked into
/// the weak drilling spring.
#[test]
fn pretwisted_cantilever_plate_quads_agree_with_triangles() {
    let t0 = Instant::now();
    let (twist, t) = (PI / 4.0, 0.05);
    let reference = modes(&twisted_plate(32, true, twist, t), 2).frequencies_hz;
    for (n, tolerance) in [(8, 0.005), (16, 0.003)] {
        let f = modes(&twisted_plate(n, false, twist, t), 2).frequencies_hz;
        for k in 0..2 {
            let e = rel(f[k], reference[k]);
            println!(
                "twisted plate {n}x{n} quads: f{} = {:.4} Hz, triangles 32x32 {:.4} Hz, rel {e:+.3e}",
                k + 1,
                f[k],
                reference[k]
            );
            assert!(e.abs() < tolerance, "{n}x{n} f{}: {e}", k + 1);
        }
    }
    println!("twisted plate: {:.2} s", t0.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------
// 5. Unsupported box girder
// ---------------------------------------------------------------------------------------------

/// Reference: an unsupported body has exactly six rigid-body modes (zero frequency), and their
/// span contains the three translations, so the translational effective masses of the six
/// modes add up to the total mass m = ρ·t·(perimeter of the mid-surface)·L (closed form).
///
/// Goal: the CQUAD4 box girder of `generate::box_girder` with its clamp removed (~2800 DOFs):
/// modes 1–6 at zero within the floating-point floor |λ_i| ≤ ε|φ_i|ᵀ|K||φ_i| (as in test 2),
/// mode 7 elastic (λ₇ ≥ 1e6 × the floor), Σ₁⁶ effective mass = m in x, y and z to 1e-9 and
/// the elastic modes carrying none of it. The stricter |f| < 1e-6 f₇ is the test
/// `unsupported_box_girder_rigid_modes_below_1e_6_of_f7` (met by the rigid-body deflation).
///
/// ```text
///        z                          L = 2 m along x, 0.3 (y) × 0.4 (z) m, wall 10 mm,
///        |  +---------+             mesh size 0.08 m: 26 stations × 18 perimeter grids,
///        |  |         |             CQUAD4 on the wall mid-surfaces, lumped mass
///        |  |         |             NO SPC (the generator's clamp at x = 0 is removed)
///        |  +---------+ --- y
/// ```
fn free_box_girder() -> (BoxGirder, Model) {
    let spec = shell_girder(2.0, 0.08, false);
    let mut model = spec.build().unwrap();
    model.spcs.clear();
    model
        .case_control
        .retain(|l| !l.trim().to_ascii_uppercase().starts_with("SPC"));
    (spec, model)
}

#[test]
fn unsupported_box_girder_six_rigid_body_modes() {
    let t0 = Instant::now();
    let (spec, model) = free_box_girder();
    let m = modes(&model, 8);
    println!(
        "box girder: {} DOFs, frequencies {:?}",
        m.n_dof, m.frequencies_hz
    );
    assert!(m.n_dof > 2500 && m.n_dof < 3500, "{}", m.n_dof);
    let worst = rigid_modes_at_floor("box girder", &model, &m);
    println!("box girder: max |f_rigid|/f7 = {worst:.3e}");
    let f7 = m.frequencies_hz[6];
    assert!(f7 > 1.0, "mode 7 is elastic: {f7} Hz");
    let (t, len) = (spec.wall, spec.length);
    let perimeter = 2.0 * (spec.width - t) + 2.0 * (spec.height - t);
    let mass = RHO * t * perimeter * len;
    for dir in 0..3 {
        let sum: f64 = m.effective_mass[..6].iter().map(|em| em[dir]).sum();
        println!(
            "box girder: effective mass of rigid modes, direction {}: {sum:.9} kg, m = {mass:.9} kg",
            dir + 1
        );
        assert!(
            rel(sum, mass).abs() < 1e-9,
            "direction {}: {sum} vs {mass}",
            dir + 1
        );
        let elastic: f64 = m.effective_mass[6..].iter().map(|em| em[dir]).sum();
        assert!(elastic < 1e-9 * mass, "elastic modes carry {elastic} kg");
    }
    println!("box girder: {:.2} s", t0.elapsed().as_secs_f64());
}

/// The brief's criterion |f_rigid| < 1e-6 f₇ on the free box girder of test 5: computed, the
/// rigid modes stop at 1.6e-6 of f₇ (|λ| = 1.7e-6, 0.4 × the floating-point floor 4.1e-6);
/// deflated onto the geometric rigid motions they are exact (λ = 0), and stay M-orthonormal,
/// with their effective masses (test 5) unchanged.
#[test]
fn unsupported_box_girder_rigid_modes_below_1e_6_of_f7() {
    let (_, model) = free_box_girder();
    let m = modes(&model, 8);
    assert_eq!(m.rigid_body_modes, 6);
    assert!(m.generalized_mass.iter().all(|g| (g - 1.0).abs() < 1e-12));
    let f7 = m.frequencies_hz[6];
    for (i, f) in m.frequencies_hz[..6].iter().enumerate() {
        assert!(
            f.abs() < 1e-6 * f7,
            "mode {}: |f|/f7 = {:e}",
            i + 1,
            f.abs() / f7
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Invariance under rigid motion and renumbering
// ---------------------------------------------------------------------------------------------

/// A small 3-D frame with a roof slab: four columns (CBAR, 4 elements each) clamped at the base,
/// four edge beams (CBAR) and a 4 × 4 CQUAD4 roof sharing the edge grids, one diagonal brace,
/// and a CONM2 with offset and full inertia tensor. Sections have I1 ≠ I2, so the orientation
/// vectors matter. Grid and element ids are mapped by `gid`/`eid`; positions, orientation
/// vectors, CONM2 offset and inertia by the rigid motion x → R x + c.
fn frame_deck(
    rot: &Matrix3<f64>,
    c: &Vector3<f64>,
    gid: &dyn Fn(usize) -> usize,
    eid: &dyn Fn(usize) -> usize,
    coupled: bool,
    sort_by_id: bool,
) -> String {
    let (lx, ly, hz) = (2.0, 3.0, 3.0);
    // abstract grids: index → position
    let mut grids: Vec<Vector3<f64>> = Vec::new();
    // roof (i, j), i, j in 0..=4: index j*5+i
    for j in 0..=4 {
        for i in 0..=4 {
            grids.push(Vector3::new(lx * i as f64 / 4.0, ly * j as f64 / 4.0, hz));
        }
    }
    let roof = |i: usize, j: usize| j * 5 + i;
    // columns: base + 3 intermediate grids, top = roof corner
    let corners = [(0, 0), (4, 0), (4, 4), (0, 4)];
    let mut bars: Vec<(usize, usize, usize, Vector3<f64>)> = Vec::new(); // (pid, a, b, v)
    let mut bases = Vec::new();
    for &(i, j) in &corners {
        let p = grids[roof(i, j)];
        let base = grids.len();
        bases.push(base);
        for k in 0..4 {
            grids.push(Vector3::new(p.x, p.y, hz * k as f64 / 4.0));
        }
        for k in 0..4 {
            let a = base + k;
            let b = if k == 3 { roof(i, j) } else { base + k + 1 };
            bars.push((1, a, b, Vector3::new(1.0, 0.3, 0.0)));
        }
    }
    // edge beams along the roof boundary
    for k in 0..4 {
        bars.push((2, roof(k, 0), roof(k + 1, 0), Vector3::new(0.0, 0.2, 1.0)));
        bars.push((2, roof(k, 4), roof(k + 1, 4), Vector3::new(0.0, -0.1, 1.0)));
        bars.push((2, roof(0, k), roof(0, k + 1), Vector3::new(0.3, 0.0, 1.0)));
        bars.push((2, roof(4, k), roof(4, k + 1), Vector3::new(0.0, 0.0, 1.0)));
    }
    // brace from the base of column 1 to the top of column 2
    bars.push((1, bases[0], roof(4, 0), Vector3::new(0.0, 1.0, 0.0)));
    let mut quads = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            quads.push([
                roof(i, j),
                roof(i + 1, j),
                roof(i + 1, j + 1),
                roof(i, j + 1),
            ]);
        }
    }

    // cards keyed by their (new) id, written in id order so a renumbering also reorders the
    // internal grid and element numbering
    let mut grid_cards: Vec<(usize, String)> = grids
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let y = rot * x + c;
            (
                gid(k),
                card(
                    "GRID",
                    &[gid(k).to_string(), String::new(), r(y.x), r(y.y), r(y.z)],
                ),
            )
        })
        .collect();
    if sort_by_id {
        grid_cards.sort();
    }
    let mut elem_cards: Vec<(usize, String)> = Vec::new();
    for (k, (pid, a, b, v)) in bars.iter().enumerate() {
        let w = rot * v;
        let id = eid(k);
        elem_cards.push((
            id,
            card(
                "CBAR",
                &[
                    id.to_string(),
                    pid.to_string(),
                    gid(*a).to_string(),
                    gid(*b).to_string(),
                    r(w.x),
                    r(w.y),
                    r(w.z),
                ],
            ),
        ));
    }
    for (k, q) in quads.iter().enumerate() {
        let id = eid(bars.len() + k);
        let mut f = vec![id.to_string(), "3".into()];
        f.extend(q.iter().map(|&g| gid(g).to_string()));
        elem_cards.push((id, card("CQUAD4", &f)));
    }
    if sort_by_id {
        elem_cards.sort();
    }
    let mut d = String::new();
    for (_, s) in grid_cards.iter().chain(&elem_cards) {
        d += s;
    }
    // CONM2 at the roof centre, offset and inertia in basic: X' = R X, J' = R J Rᵀ
    let x = rot * Vector3::new(0.1, 0.2, 0.3);
    let j = Matrix3::new(10.0, -1.0, -0.5, -1.0, 20.0, -2.0, -0.5, -2.0, 30.0);
    let jr = rot * j * rot.transpose();
    let mut f = vec![
        eid(1000).to_string(),
        gid(roof(2, 2)).to_string(),
        "0".into(),
        r(500.0),
        r(x.x),
        r(x.y),
        r(x.z),
        String::new(),
    ];
    f.extend([
        r(jr[(0, 0)]),
        r(-jr[(1, 0)]),
        r(jr[(1, 1)]),
        r(-jr[(2, 0)]),
        r(-jr[(2, 1)]),
        r(jr[(2, 2)]),
    ]);
    d += &card("CONM2", &f);
    let mut pbar_n = |pid: &str, a: f64, i1: f64, i2: f64, jt: f64| {
        let mut f = vec![pid.to_string(), "1".into(), r(a), r(i1), r(i2), r(jt)];
        f.truncate(6);
        d += &card("PBAR", &f);
    };
    pbar_n("1", 4e-3, 8e-6, 2e-6, 5e-6);
    pbar_n("2", 3e-3, 6e-6, 1.5e-6, 3e-6);
    d += &card("PSHELL", &["3".into(), "1".into(), r(0.02), "1".into()]);
    d += &mat1();
    let mut f = vec!["1".to_string(), "123456".into()];
    f.extend(bases.iter().map(|&b| gid(b).to_string()));
    d += &card("SPC1", &f);
    if coupled {
        d += &card("PARAM", &["COUPMASS".into(), "1".into()]);
    }
    d
}

/// Reference: the spectrum of a structure is invariant under a rigid motion of the whole model
/// (frame indifference of linear elasticity) and under any renumbering of its grids and
/// elements (a permutation similarity P K Pᵀ, P M Pᵀ). These are exact identities; the
/// tolerances are floating-point ones: 1e-9 relative after a rigid motion (coordinates carry
/// roundoff ~1e-16 × |c| ≈ 1e-15 m; element frames are recomputed), 1e-12 relative after a
/// renumbering (same arithmetic up to the order of the sums and the fill-reducing ordering).
///
/// Renumbering keeping the card order gives bit-identical arithmetic (asserted < 1e-12, measured
/// 0). Renumbering AND writing the cards in the new id order permutes the unknowns, changes the
/// summation order of the assembly and the fill-reducing ordering: a floating-point change,
/// asserted per mode against the floor ε|φ|ᵀ|K||φ|/λ of the Rayleigh quotient (measured
/// 3.4e-12 at most, 0.02–0.13 × the floor; 1e-12 is NOT met there and cannot be guaranteed).
///
/// Goal: the ten lowest frequencies of a small 3-D frame-and-slab model (CBAR with I1 ≠ I2 and
/// oblique orientation vectors, CQUAD4 roof, offset CONM2 with a full inertia tensor), lumped
/// and coupled mass, (a) after rotating by 0.7 rad about (1, 2, 3) and translating by
/// (12.5, −7.25, 3.1) — grids, CBAR vectors, CONM2 offset and inertia rotated with it; the
/// supports are clamps (SPC 123456), invariant in any frame — and (b) after renumbering
/// every grid and element id by a permutation, cards written in the new id order.
///
/// ```text
///            roof: 4×4 CQUAD4 on z = 3, edge CBARs, CONM2 (offset) at the centre grid
///        o---o---o---o---o
///       /               /|
///      o   (slab)      o |          columns: CBAR × 4, v = (1, 0.3, 0)
///     /               /  o          brace: base of column 1 → top of column 2
///    o---o---o---o---o  /|
///    |            .  | / |
///    o         .     o   o
///    |      .        |  ##
///    o   .           o              2 × 3 × 3 m
///    |.              |
///   ##               ##             SPC1 123456 at the four column bases
/// ```
#[test]
fn frame_invariance_rigid_motion_and_renumbering() {
    let t0 = Instant::now();
    let id = Matrix3::identity();
    let zero = Vector3::zeros();
    let same = |k: usize| k + 1;
    let rot = *Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)),
        0.7,
    )
    .matrix();
    let shift = Vector3::new(12.5, -7.25, 3.1);
    // permutations: k → 1 + (k + 1)·p mod q (q prime, p coprime with q): distinct ids
    let grid_perm = |k: usize| 1 + (k + 1) * 7919 % 10007;
    let elem_perm = |k: usize| 1 + (k + 1) * 4099 % 8191;
    for coupled in [false, true] {
        let label = if coupled { "coupled" } else { "lumped" };
        let base_model = read(&frame_deck(&id, &zero, &same, &same, coupled, false));
        let base = modes(&base_model, 10);
        let moved = modes(
            &read(&frame_deck(&rot, &shift, &same, &same, coupled, false)),
            10,
        );
        let renumbered = modes(
            &read(&frame_deck(
                &id, &zero, &grid_perm, &elem_perm, coupled, false,
            )),
            10,
        );
        let reordered = modes(
            &read(&frame_deck(
                &id, &zero, &grid_perm, &elem_perm, coupled, true,
            )),
            10,
        );
        println!(
            "frame {label}: {} DOFs, f = {:?}",
            base.n_dof, base.frequencies_hz
        );
        assert!(base.frequencies_hz[0] > 0.1);
        for o in [&moved, &renumbered, &reordered] {
            assert_eq!(o.frequencies_hz.len(), 10);
        }
        let diffs = |o: &Modes| -> Vec<f64> {
            base.frequencies_hz
                .iter()
                .zip(&o.frequencies_hz)
                .map(|(a, b)| rel(*b, *a).abs())
                .collect()
        };
        let dmax = |o: &Modes| diffs(o).into_iter().fold(0.0, f64::max);
        let (d_move, d_perm, d_order) = (dmax(&moved), dmax(&renumbered), dmax(&reordered));
        println!(
            "frame {label}: max rel change after rigid motion {d_move:.3e}, after renumbering {d_perm:.3e}, after renumbering with reordered cards {d_order:.3e}"
        );
        assert!(
            d_move < 1e-9,
            "{label}: rigid motion changes f by {d_move:e}"
        );
        assert!(
            d_perm < 1e-12,
            "{label}: renumbering changes f by {d_perm:e}"
        );
        // reordered unknowns: floating-point only; bound by the cancellation in φᵀKφ
        let kappa = abs_rayleigh(&base_model, &base);
        for (i, d) in diffs(&reordered).iter().enumerate() {
            let floor = f64::EPSILON * kappa[i] / base.eigenvalues[i];
            println!(
                "frame {label} mode {}: reordered rel change {d:.3e}, eps·|φ|ᵀ|K||φ|/λ = {floor:.3e}, ratio {:.3}",
                i + 1,
                d / floor
            );
            assert!(
                *d <= floor,
                "{label} mode {}: reordering changes f by {d:e} > {floor:e}",
                i + 1
            );
        }
    }
    println!("frame: {:.2} s", t0.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------
// 7. Singular model: a mechanism
// ---------------------------------------------------------------------------------------------

/// Reference: a structure with a zero-energy motion that carries no mass makes the pencil
/// (K, M) singular: K − σM is singular for every σ and no eigenvalue problem is posed (Nastran
/// stops with a singularity/"mechanism" message naming the grid and component). Zero-energy
/// motions that do carry mass are legitimate zero-frequency modes (rigid bodies).
///
/// Goal: two collinear CBAR beams joined by an RBE2 CM=123 (a spherical pin, no rotational
/// spring): beam 2 can twist about its axis through the pin, and the CBAR mass has no
/// torsional inertia, so the twist is a massless mechanism. normal_modes must refuse with
/// ModesError::Mechanism naming a grid of beam 2 and component 4 (rotation about x), not
/// return frequencies — for lumped and coupled mass. The same holds for a free-free straight
/// bar without torsional inertia (cf. test 2).
///
/// ```text
///   ##o-----o-----o-----o-----o(5)         beam 1: grids 1..5, SPC1 123456 at grid 1
///   ##                        o(6)-----o-----o-----o(9)    beam 2: grids 6..9, 6 at grid 5
///                             RBE2: GN = 5, CM = 123, GM = 6 (pin, rotations free)
///   (drawn apart; grids 5 and 6 coincide at x = 1 m)
/// ```
#[test]
fn mechanism_pinned_beams_is_reported_nastran_singularity() {
    let check = |model: &Model, grids: std::ops::RangeInclusive<u32>, what: &str| match normal_modes(
        model,
        &ModesRequest {
            count: Some(6),
            ..Default::default()
        },
        &|_| {},
    ) {
        Ok(m) => panic!(
            "{what}: a singular model returned frequencies {:?}",
            m.frequencies_hz
        ),
        Err(e) => {
            let msg = e.to_string();
            println!("{what}: {msg}");
            let ModesError::Mechanism {
                node, component, ..
            } = e
            else {
                panic!("{what}: not a mechanism error: {msg}");
            };
            assert!(grids.contains(&node), "{what}: grid {node} named");
            assert_eq!(component, 4, "{what}: {msg}");
            assert!(
                msg.contains(&format!("grid {node} component 4")) && msg.contains("unrestrained"),
                "{what}: {msg}"
            );
        }
    };
    for coupled in [false, true] {
        let mut d = String::new();
        let xs = [0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.25, 1.5, 1.75];
        for (k, x) in xs.iter().enumerate() {
            d += &card(
                "GRID",
                &[(k + 1).to_string(), String::new(), r(*x), r(0.0), r(0.0)],
            );
        }
        for (e, (a, b)) in [(1, 2), (2, 3), (3, 4), (4, 5), (6, 7), (7, 8), (8, 9)]
            .iter()
            .enumerate()
        {
            d += &card(
                "CBAR",
                &[
                    (e + 1).to_string(),
                    "1".into(),
                    a.to_string(),
                    b.to_string(),
                    r(0.0),
                    r(1.0),
                    r(0.0),
                ],
            );
        }
        d += &card(
            "RBE2",
            &["100".into(), "5".into(), "123".into(), "6".into()],
        );
        d += &pbar(1e-3, 1e-7, 2e-7, 1e-7, None);
        d += &mat1();
        d += &card("SPC1", &["1".into(), "123456".into(), "1".into()]);
        if coupled {
            d += &card("PARAM", &["COUPMASS".into(), "1".into()]);
        }
        check(
            &read(&d),
            6..=9,
            &format!("pinned beams (coupled={coupled})"),
        );

        let bar = BeamDeck {
            n: 10,
            len: 1.0,
            area: 1e-3,
            i1: 1e-7,
            i2: 2e-7,
            j: 1e-7,
            k: None,
            ps: "",
            clamp: false,
            coupled,
            torsional_inertia: None,
        };
        check(
            &bar.model(),
            1..=11,
            &format!("free-free bar (coupled={coupled})"),
        );
    }
}

/// M is stored on its own pattern: node blocks only for a lumped mass (the 24 × 24 CQUAD4 mass
/// couples no two grids), K's whole pattern for a consistent one.
#[test]
fn a_lumped_mass_is_stored_on_node_blocks_and_a_consistent_one_on_k_pattern() {
    for coupled_mass in [false, true] {
        let spec = shell_girder(1.0, 0.1, coupled_mass);
        let a = assemble(&spec.build().unwrap(), &AssemblyOptions::default()).unwrap();
        let (k, m) = (a.k.as_ref(), a.m.as_ref());
        let blocks: usize = (0..a.dofs.points.len())
            .map(|p| a.dofs.free_range(p).len().pow(2))
            .sum();
        if coupled_mass {
            assert_eq!(m.symbolic().row_idx(), k.symbolic().row_idx());
        } else {
            assert_eq!(m.compute_nnz(), blocks);
            assert!(
                k.compute_nnz() > 5 * blocks,
                "{} vs {blocks}",
                k.compute_nnz()
            );
        }
    }
}

/// A CQUAD4 box girder 0.3 × 0.4 m with 10 mm walls.
fn shell_girder(length: f64, mesh_size: f64, coupled_mass: bool) -> BoxGirder {
    BoxGirder {
        length,
        width: 0.3,
        height: 0.4,
        wall: 0.01,
        mesh_size,
        element: "quad4".into(),
        through_thickness: 1,
        e: E,
        nu: NU,
        rho: RHO,
        modes: 8,
        coupled_mass,
        full_integration: false,
    }
}

// ---------------------------------------------------------------------------------------------
// RBE3 interpolation elements
// ---------------------------------------------------------------------------------------------

/// One of the four supported grids of [`four_springs_deck`]: its CD, its CBUSH's CID and the
/// spring stiffness K1–K3 (in the CID frame).
#[derive(Clone, Copy)]
struct Support {
    cd: &'static str,
    cid: &'static str,
    k: [f64; 3],
}

const PLAIN: Support = Support {
    cd: "",
    cid: "",
    k: [1e5; 3],
};

/// A CONM2 (mass, offset, inertia) at grid 100 carried by grids 1–4 at (±a, ±a, 0), each on a
/// CBUSH to a clamped grid beside it; `link` joins grid 100 (CD `ref_cd`) to the four grids.
/// Coordinate systems 5 and 6 are two rotated rectangular frames.
fn four_springs_deck(
    link: &str,
    reference: [f64; 3],
    ref_cd: &str,
    (m, offset, inertia): (f64, [f64; 3], [f64; 6]),
    supports: [Support; 4],
) -> String {
    const A: f64 = 0.5;
    let mut d = String::new();
    let corners = [(A, A), (-A, A), (-A, -A), (A, -A)];
    for (i, (&(x, y), s)) in corners.iter().zip(supports).enumerate() {
        for (id, cd, ps) in [(i + 1, s.cd, ""), (i + 11, "", "123456")] {
            let f = [
                id.to_string(),
                String::new(),
                r(x),
                r(y),
                r(0.0),
                cd.into(),
                ps.into(),
            ];
            d += &card("GRID", &f);
        }
        let (eid, ga, gb) = (
            (i + 1).to_string(),
            (i + 1).to_string(),
            (i + 11).to_string(),
        );
        let blank = String::new();
        let f = [
            eid.clone(),
            eid,
            ga,
            gb,
            blank.clone(),
            blank.clone(),
            blank,
            s.cid.into(),
        ];
        d += &card("CBUSH", &f);
        let mut k = vec![(i + 1).to_string(), "K".into()];
        k.extend(s.k.map(r));
        k.extend([0.0; 3].map(r));
        d += &card("PBUSH", &k);
    }
    let [x, y, z] = reference;
    d += &card(
        "GRID",
        &["100".into(), String::new(), r(x), r(y), r(z), ref_cd.into()],
    );
    let mut conm2 = vec!["300".into(), "100".into(), "0".into(), r(m)];
    conm2.extend(offset.map(r));
    conm2.push(String::new());
    conm2.extend(inertia.map(r));
    d += &card("CONM2", &conm2);
    for (cid, frame) in [
        ("5", [0.0, 0.0, 0.0, 0.3, -0.5, 1.0, 1.0, 0.7, 0.2]),
        ("6", [0.0, 0.0, 0.0, -0.4, 0.2, 1.0, 0.5, 1.0, -0.1]),
    ] {
        let mut f: Vec<String> = vec![cid.into(), "0".into()];
        f.extend(frame.map(r));
        d += &card("CORD2R", &f);
    }
    d += link;
    d
}

/// The RBE3 200 from grid 100: each group (weight, components, grids).
fn rbe3_from_100(refc: &str, groups: &[(&str, &str, &[&str])]) -> String {
    let mut f: Vec<String> = vec!["200".into(), String::new(), "100".into(), refc.into()];
    for (w, c, grids) in groups {
        f.extend([w.to_string(), c.to_string()]);
        f.extend(grids.iter().map(|g| g.to_string()));
    }
    card("RBE3", &f)
}

const GRIDS_1_TO_4: [&str; 4] = ["1", "2", "3", "4"];

fn rbe2_from_100() -> String {
    let mut gm: Vec<String> = vec!["200".into(), "100".into(), "123456".into()];
    gm.extend(GRIDS_1_TO_4.map(String::from));
    card("RBE2", &gm)
}

/// Reference: an RBE3 reference whose independent grids carry nothing but springs whose
/// stiffness is proportional to the weights (K_i = c·W_i in the components the RBE3 sees) moves
/// as a rigid body on those springs: statically condensing the massless grids under
/// q = A⁻¹HᵀWu leaves the reference the stiffness c·A = Σ K_i h hᵀ. With equal weights and
/// the reference at the centroid of the square of half-side a: ω² = 4k/m in x, y and z,
/// 4ka²/I11 and 4ka²/I22 rocking, 8ka²/I33 in torsion (a rigid plate on four springs).
/// Otherwise the six frequencies must equal those of the same mass on an RBE2 (a rigid body)
/// joining the same grids: weights 1, 2, 3 on the three components of grids 1 and 2 in a
/// rotated CD frame (their CBUSHes in that frame, K = c·(1, 2, 3)), weight 4 on grids 3 and
/// 4, the reference off the centroid in another rotated frame, its CONM2 offset and with
/// products of inertia. A wrong sign of r, weights ignored or a frame mixed up each move
/// these frequencies.
#[test]
fn rbe3_carries_a_mass_on_springs_like_a_rigid_body() {
    let (m, k, a) = (10.0, 1e5, 0.5);
    let inertia = [0.8, 0.0, 1.3, 0.0, 0.0, 2.1];
    let link = rbe3_from_100("123456", &[("1.0", "123", &GRIDS_1_TO_4)]);
    let deck = four_springs_deck(&link, [0.0; 3], "", (m, [0.0; 3], inertia), [PLAIN; 4]);
    let centred = modes(&read(&deck), 6);
    let mut expected = [
        4.0 * k / m,
        4.0 * k / m,
        4.0 * k / m,
        4.0 * k * a * a / inertia[0],
        4.0 * k * a * a / inertia[2],
        8.0 * k * a * a / inertia[5],
    ];
    expected.sort_by(f64::total_cmp);
    for (i, (&got, &want)) in centred.eigenvalues.iter().zip(&expected).enumerate() {
        println!(
            "RBE3 centred: mode {}: λ {got:.9e}, closed form {want:.9e}",
            i + 1
        );
        assert!(
            rel(got, want).abs() < 1e-9,
            "mode {}: {got} vs {want}",
            i + 1
        );
    }

    let framed = Support {
        cd: "6",
        cid: "6",
        k: [1e5, 2e5, 3e5],
    };
    let heavy = Support {
        cd: "",
        cid: "",
        k: [4e5; 3],
    };
    let supports = [framed, framed, heavy, heavy];
    let mass = (m, [0.05, 0.1, -0.15], [0.8, 0.05, 1.3, -0.03, 0.07, 2.1]);
    let weighted = rbe3_from_100(
        "123456",
        &[
            ("1.0", "1", &["1", "2"]),
            ("2.0", "2", &["1", "2"]),
            ("3.0", "3", &["1", "2"]),
            ("4.0", "123", &["3", "4"]),
        ],
    );
    let reference = [0.1, -0.2, 0.4];
    let interpolated = modes(
        &read(&four_springs_deck(
            &weighted, reference, "5", mass, supports,
        )),
        6,
    );
    let rigid = modes(
        &read(&four_springs_deck(
            &rbe2_from_100(),
            reference,
            "5",
            mass,
            supports,
        )),
        6,
    );
    for i in 0..6 {
        let (got, want) = (interpolated.eigenvalues[i], rigid.eigenvalues[i]);
        println!(
            "RBE3 weighted: mode {}: λ {got:.9e}, RBE2 {want:.9e}",
            i + 1
        );
        assert!(
            rel(got, want).abs() < 1e-9,
            "mode {}: {got} vs {want}",
            i + 1
        );
    }
}

/// A free square plate (CQUAD4 6 × 6) with an RBE3 from a grid 0.2 above its centre to its
/// four corners (weight 1) and four mid-edge grids (weight 2), a CONM2 with an offset and its
/// own inertia at the reference. Invariants: the RBE3 keeps the six rigid-body modes (it
/// resists no rigid motion), and the rigid modes' effective masses grow from the bare plate's
/// by exactly the CONM2's mass in x, y and z and by its inertia about the origin (parallel-axis
/// terms included) about x, y and z: a rigid motion reaches the mass unchanged.
#[test]
fn rbe3_on_a_free_plate_keeps_six_rigid_modes_and_adds_its_mass_rigidly() {
    let (n, side, t) = (6, 1.0, 0.01);
    let plate = |extra: &str| {
        let mut d = String::new();
        let id = |i: usize, j: usize| j * (n + 1) + i + 1;
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (side * i as f64 / n as f64, side * j as f64 / n as f64);
                d += &card(
                    "GRID",
                    &[id(i, j).to_string(), String::new(), r(x), r(y), r(0.0)],
                );
            }
        }
        let mut eid = 1;
        for j in 0..n {
            for i in 0..n {
                let g = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                let mut f = vec![eid.to_string(), "1".into()];
                f.extend(g.map(|g| g.to_string()));
                d += &card("CQUAD4", &f);
                eid += 1;
            }
        }
        d += &card("PSHELL", &["1".into(), "1".into(), r(t), "1".into()]);
        d += &mat1();
        d += extra;
        read(&d)
    };
    let h = n / 2;
    let corners = [1, n + 1, n * (n + 1) + 1, (n + 1) * (n + 1)].map(|g| g.to_string());
    let mids = [
        h + 1,
        (h + 1) * (n + 1),
        h * (n + 1) + 1,
        n * (n + 1) + h + 1,
    ]
    .map(|g| g.to_string());
    let mut rbe3: Vec<String> = vec!["600".into(), String::new(), "500".into(), "123456".into()];
    rbe3.extend(["1.0".into(), "123".into()]);
    rbe3.extend(corners);
    rbe3.extend(["2.0".into(), "123".into()]);
    rbe3.extend(mids);
    let (m0, grid, offset) = (
        3.0,
        Vector3::new(0.5, 0.5, 0.2),
        Vector3::new(0.1, -0.05, 0.15),
    );
    let i_cg = Matrix3::new(0.01, 0.002, -0.001, 0.002, 0.02, 0.003, -0.001, 0.003, 0.03);
    let mut conm2 = vec!["700".into(), "500".into(), "0".into(), r(m0)];
    conm2.extend(offset.iter().map(|&v| r(v)));
    conm2.push(String::new());
    conm2.extend(
        [
            i_cg[(0, 0)],
            i_cg[(1, 0)],
            i_cg[(1, 1)],
            i_cg[(2, 0)],
            i_cg[(2, 1)],
            i_cg[(2, 2)],
        ]
        .map(r),
    );
    let reference = card(
        "GRID",
        &["500".into(), String::new(), r(grid.x), r(grid.y), r(grid.z)],
    );
    let model = plate(&format!(
        "{reference}{}{}",
        card("RBE3", &rbe3),
        card("CONM2", &conm2)
    ));
    let loaded = modes(&model, 12);
    let worst = rigid_modes_at_floor("RBE3 with CONM2", &model, &loaded);
    assert!(worst < 1e-6, "rigid-body modes at {worst:e} of f7");
    let bare = modes(&plate(""), 12);
    // the CONM2's rigid-body mass about the origin: m in translation, I_cg + m(|c|²1 − ccᵀ)
    let c = grid + offset;
    let about_origin = i_cg + m0 * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
    let added = [
        m0,
        m0,
        m0,
        about_origin[(0, 0)],
        about_origin[(1, 1)],
        about_origin[(2, 2)],
    ];
    for (d, &want) in added.iter().enumerate() {
        let sum = |m: &Modes| m.effective_mass[..6].iter().map(|e| e[d]).sum::<f64>();
        let got = sum(&loaded) - sum(&bare);
        println!("RBE3 with CONM2: rigid effective mass {d}: +{got:.12}, CONM2 {want:.12}");
        assert!(
            rel(got, want).abs() < 1e-9,
            "direction {d}: {got} vs {want}"
        );
    }
}

/// Reference: REFC 3 and C 3 (vertical only) with equal weights and the reference at the
/// centroid make u_ref = the mean of the four vertical motions; the fit cannot see u_x, u_y or
/// θ_z, but REFC does not ask for them, so the element is accepted. The mass m (its other
/// components carry no stiffness and are fixed by AUTOSPC) on four vertical springs k then has
/// ω² = 4k/m (statically condensed: 1/K = Σ (1/4)²/k); with grid 4 fixed vertically (PS = 3)
/// its term drops out of the mean and ω² = 16k/(3m).
#[test]
fn rbe3_on_vertical_components_only_averages_them() {
    let (m, k) = (10.0, 1e5);
    let mass = (m, [0.0; 3], [1.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let link = rbe3_from_100("3", &[("1.0", "3", &GRIDS_1_TO_4)]);
    let deck = four_springs_deck(&link, [0.0; 3], "", mass, [PLAIN; 4]);
    let check = |case: &str, model: &Model, want: f64| {
        let lambda = modes(model, 1).eigenvalues;
        println!(
            "RBE3 vertical, {case}: λ {:.9e}, closed form {want:.9e}",
            lambda[0]
        );
        assert!(rel(lambda[0], want).abs() < 1e-9, "{case}: {lambda:?}");
    };
    check("free", &read(&deck), 4.0 * k / m);
    let mut model = read(&deck);
    model.nodes.get_mut(4).expect("grid 4").ps = boomdyn::model::Components(0b100);
    check("grid 4 fixed", &model, 16.0 * k / (3.0 * m));
}

/// An RBE3 boomdyn cannot solve as Nastran would is refused with the element named: UM (moved
/// dependent components), rotational independent components, a weight that is not positive,
/// the reference among its own independents, independents that cannot fix a REFC component
/// (two grids on a line that misses the reference), and a REFC component already fixed.
#[test]
fn rbe3_that_cannot_be_solved_is_refused_naming_the_element() {
    let mass = (10.0, [0.0; 3], [1.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let with = |link: &str| read(&four_springs_deck(link, [0.0; 3], "", mass, [PLAIN; 4]));
    let all: &[&str] = &GRIDS_1_TO_4;
    let um = {
        let mut f: Vec<String> = vec!["200".into(), String::new(), "100".into(), "123456".into()];
        f.extend(["1.0", "123", "1", "2", "3", "4", "UM", "100", "1"].map(String::from));
        card("RBE3", &f)
    };
    let cases = [
        (um, "UM"),
        (
            rbe3_from_100("123456", &[("1.0", "123456", all)]),
            "only translations",
        ),
        (
            rbe3_from_100("123456", &[("0.0", "123", all)]),
            "must be positive",
        ),
        (
            card(
                "RBE3",
                &["200", "", "1", "123", "1.0", "123", "1", "2", "3", "4"].map(String::from),
            ),
            "both the reference",
        ),
        (
            rbe3_from_100("123456", &[("1.0", "123", &["1", "2"])]),
            "cannot determine reference component 3",
        ),
    ];
    let request = ModesRequest {
        count: Some(6),
        ..Default::default()
    };
    for (link, phrase) in cases {
        let message = match normal_modes(&with(&link), &request, &|_| {}) {
            Ok(m) => panic!("{phrase}: solved, frequencies {:?}", m.frequencies_hz),
            Err(e) => e.to_string(),
        };
        println!("{message}");
        assert!(
            message.contains("RBE3 200") && message.contains(phrase),
            "{phrase}: {message}"
        );
    }
    // grid 100 with PS=1 and REFC 123456: component 1 constrained twice
    let mut model = with(&rbe3_from_100("123456", &[("1.0", "123", all)]));
    model.nodes.get_mut(100).expect("grid 100").ps = boomdyn::model::Components(1);
    let message = normal_modes(&model, &request, &|_| {})
        .expect_err("a component fixed and dependent")
        .to_string();
    println!("{message}");
    assert!(
        message.contains("grid 100 component 1") && message.contains("RBE3 200"),
        "{message}"
    );
}

/// A card boomdyn keeps verbatim but cannot solve, and that carries stiffness, mass or
/// constraints, stops the solution naming it (leaving it out would be a wrong answer with only
/// a warning); damping-only and plotting cards, and MPCs that the case control does not
/// select, stay warnings.
#[test]
fn cards_that_would_change_the_answer_are_refused_not_ignored() {
    let mass = (10.0, [0.0; 3], [1.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let base = four_springs_deck(&rbe2_from_100(), [0.0; 3], "", mass, [PLAIN; 4]);
    let request = ModesRequest {
        count: Some(6),
        ..Default::default()
    };
    for (extra, card_name) in [
        ("CELAS4,900,1.0e6,1\n", "CELAS4 900"),
        ("CQUAD8,901,1,1,2,3,4\n", "CQUAD8 901"),
        ("RBE1,902,1,123456,,,,,\n,UM,2,123456\n", "RBE1 902"),
    ] {
        let model = read(&format!("{base}{extra}"));
        let message = normal_modes(&model, &request, &|_| {})
            .expect_err("an unsupported structural card")
            .to_string();
        println!("{message}");
        assert!(
            message.contains(card_name) && message.contains("not supported"),
            "{message}"
        );
    }
    let mpc = "MPC,1,1,1,1.0,2,1,-1.0\n";
    let harmless = format!("{base}PLOTEL,903,1,2\nCDAMP2,904,10.0,1,1\n{mpc}");
    let solved = modes(&read(&harmless), 6);
    let plain = modes(&read(&base), 6);
    assert_eq!(solved.eigenvalues, plain.eigenvalues);
    let selected = format!("MPC = 1\nBEGIN BULK\n{base}{mpc}");
    let message = normal_modes(&read(&selected), &request, &|_| {})
        .expect_err("a selected MPC")
        .to_string();
    assert!(
        message.contains("MPC 1") && message.contains("not supported"),
        "{message}"
    );
}
