//! Two-node 3-D beam for CBAR / CBEAM with a constant section (PBAR / PBARL meaning).
//!
//! Why this element looks the way it does: boomdyn must reproduce Nastran's natural
//! frequencies, so every choice below follows what Nastran does, not what a textbook
//! would pick by default. The Nastran reference used is the public COSMIC NASTRAN
//! source (NASA NASTRAN-95, `mis/bars.f`, the BAR stiffness and mass generator, from
//! which MSC/NX Nastran descend) together with the MSC/NX Quick Reference Guide
//! (QRG) entries CBAR, PBAR and PBARL.
//!
//! * Element frame (QRG CBAR, `bars.f`): x from end A to end B *after* the offsets,
//!   z = x × v normalised, y = z × x. Plane 1 is the x–y plane, so `i1` (= ∫y² dA)
//!   resists bending in plane 1 (displacement along y, rotation about z); plane 2 is
//!   x–z and `i2` (= ∫z² dA) resists it. `i12` = ∫yz dA.
//! * Stiffness: the uniform beam with shear deformation of Przemieniecki, *Theory of
//!   Matrix Structural Analysis*, ch. 5 (beam element including shear deformation,
//!   Φ = 12EI/(κAG L²)), which reduces to Euler–Bernoulli for Φ = 0 and is exactly the
//!   matrix of `bars.f` (R = 12EI/(L³(1+Φ)), SK1 = (4+Φ)EI/(L(1+Φ)), SK3 =
//!   (2−Φ)EI/(L(1+Φ))). K1/K2 blank or 0 mean infinite shear stiffness (QRG PBAR
//!   remark 4). Exactly as Nastran, K1 and K2 are ignored when I12 ≠ 0 (QRG PBAR
//!   remark 4; `bars.f` tests `I12.NE.0` before using K). The I12 coupling is the
//!   energy term E·I12·∫v''w'' dx with cubic Hermite interpolation (`bars.f` BETA terms).
//! * Pin flags: each released component is removed by static condensation in the
//!   element frame, one component at a time in the order end A 1..6, end B 1..6, as
//!   `bars.f` does; a component whose condensed diagonal has vanished (e.g. the second
//!   torsion release) simply has its row and column zeroed. The coupled mass is
//!   transformed with the same condensation map, P = I + e_i tᵀ (`bars.f`, "ALTER THE
//!   ELEMENT MASS MATRIX DUE TO PIN FLAGS"); the lumped mass is not affected.
//! * Offsets: rigid links, u_end = u_grid + θ × offset, θ_end = θ_grid, applied to both
//!   stiffness and mass (`bars.f` forms the same D matrix for K, the coupled mass and
//!   the lumped mass).
//! * Lumped mass (Nastran default, COUPMASS off): half of (ρA + NSM)·L as translational
//!   mass at each beam end, no rotary or torsional inertia (`bars.f` label 800). CBEAM's
//!   lumped mass carries in addition half of the torsional (polar) inertia ρ(I1 + I2)·L at
//!   each end, about the element axis ([`LineCard::Beam`]). This is taken from Nastran's own
//!   output, not from a manual: in the corpus case `beam_modes_cbar_cbeam_conm2` (Simcenter
//!   2019.2; 9 CBAR + 1 CBEAM, tip CONM2), the torsion mode (3554.923 Hz) and its generalized
//!   mass under NORM=MAX (0.003668) match the two-inertia system 'tip CONM2 + CBEAM ends'
//!   (3554.8 Hz, 0.00365). They do not match CBEAM ends without inertia (4226.5 Hz), nor
//!   CBAR ends that also carry it (about 2.6 kHz). A solid ROD has J = I1 + I2, so this case
//!   cannot tell the two apart; the polar moment I1 + I2 is the physical rotary inertia of
//!   the section, and Nastran's NSI (nonstructural inertia) is not read.
//! * Coupled mass (PARAM,COUPMASS,1): `bars.f` label 600 —
//!   (ρA + NSM)L/420 × [axial 175/35, cubic Hermite bending 156/54/22L/13L/4L²/3L²],
//!   no torsional inertia and no rotary inertia, shear deformation not included in the
//!   mass. Note the axial block is [5/12 1/12; 1/12 5/12]·mL, the mean of the lumped and
//!   the linear-consistent matrices, *not* the linear-consistent [1/3 1/6; 1/6 1/3]. The
//!   bending block is the consistent mass of Przemieniecki ch. 11 / Cook et al.,
//!   *Concepts and Applications of Finite Element Analysis*, ch. 11.
//!
//! The element works for CBEAM data with a constant section too. Nastran's CBEAM coupled mass
//! differs from CBAR's (linear axial mass, polar torsional inertia); that difference is not
//! modelled, and a CBEAM gets the CBAR coupled mass above.

use super::{ElementError, ElementMatrices, Isotropic, MassKind, Vec3};
use nalgebra::{DMatrix, Matrix3, SMatrix};

type Mat12 = SMatrix<f64, 12, 12>;
type Mat6 = SMatrix<f64, 6, 6>;

/// Section properties with Nastran PBAR meaning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    /// Cross-section area A.
    pub area: f64,
    /// I1 = ∫y² dA: bending in plane 1 (element x–y plane, rotation about element z).
    pub i1: f64,
    /// I2 = ∫z² dA: bending in plane 2 (element x–z plane, rotation about element y).
    pub i2: f64,
    /// I12 = ∫yz dA (product of inertia).
    pub i12: f64,
    /// Torsion constant J.
    pub j: f64,
    /// Shear area factor for plane 1 (shear area K1·A). `None` or 0: rigid in shear.
    pub k1: Option<f64>,
    /// Shear area factor for plane 2 (shear area K2·A). `None` or 0: rigid in shear.
    pub k2: Option<f64>,
    /// Nonstructural mass per unit length.
    pub nsm: f64,
}

/// The Nastran card the element comes from; only the lumped mass depends on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineCard {
    /// CBAR: no rotary or torsional inertia in the lumped mass.
    Bar,
    /// CBEAM: the lumped mass carries the torsional inertia ρ(I1 + I2)·L/2 at each end.
    Beam,
}

/// Placement of a CBAR/CBEAM, everything in the global (basic) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamGeometry {
    /// CBAR or CBEAM.
    pub card: LineCard,
    /// Position of grid A.
    pub a: Vec3,
    /// Position of grid B.
    pub b: Vec3,
    /// Orientation vector v (from end A); it defines plane 1 together with the axis.
    pub v: Vec3,
    /// Offset from grid A to beam end A.
    pub offset_a: Vec3,
    /// Offset from grid B to beam end B.
    pub offset_b: Vec3,
    /// PA pin flags: bit c−1 set means element-frame component c (1..6) is released at end A.
    pub pin_a: u8,
    /// PB pin flags: bit c−1 set means element-frame component c (1..6) is released at end B.
    pub pin_b: u8,
}

/// Skew matrix: `skew(r) * w == r × w`.
pub(crate) fn skew(r: &Vec3) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// 6×6 rigid link from a grid to a point at `r` from it: q_point = W q_grid with
/// u_point = u + θ × r = u − skew(r) θ and θ_point = θ.
pub(crate) fn rigid_link(r: &Vec3) -> Mat6 {
    let mut w = Mat6::identity();
    w.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    w
}

/// Element axes of a two-node line element, as rows of the returned matrix:
/// x along a→b, z = x × v, y = z × x (CBAR/CBEAM/CBUSH convention, QRG CBAR).
pub fn line_frame(a: Vec3, b: Vec3, v: Vec3) -> Result<Matrix3<f64>, ElementError> {
    let d = b - a;
    let len = d.norm();
    let scale = a.norm().max(b.norm()).max(1.0);
    if !len.is_finite() || len <= 1e-12 * scale {
        return Err(ElementError::BadGeometry(
            "line element has zero length".into(),
        ));
    }
    let vn = v.norm();
    if !vn.is_finite() || vn == 0.0 {
        return Err(ElementError::BadGeometry(
            "orientation vector is zero".into(),
        ));
    }
    let x = d / len;
    let z = x.cross(&(v / vn));
    let zn = z.norm();
    if zn < 1e-8 {
        return Err(ElementError::BadGeometry(
            "orientation vector is parallel to the element axis".into(),
        ));
    }
    let z = z / zn;
    let y = z.cross(&x);
    Ok(Matrix3::from_rows(&[
        x.transpose(),
        y.transpose(),
        z.transpose(),
    ]))
}

/// Stiffness and mass of a CBAR-type beam in the global frame, dofs (node 0 = A,
/// node 1 = B) × six components. See the module documentation for the formulation.
pub fn beam_matrices(
    geom: &BeamGeometry,
    section: &BeamSection,
    mat: &Isotropic,
    mass: MassKind,
) -> Result<ElementMatrices, ElementError> {
    check_section(section, mat)?;
    let end_a = geom.a + geom.offset_a;
    let end_b = geom.b + geom.offset_b;
    let frame = line_frame(end_a, end_b, geom.v)?;
    let len = (end_b - end_a).norm();

    let mut k = local_stiffness(section, mat, len);
    let mut m = match mass {
        MassKind::Lumped => local_lumped_mass(section, mat, len, geom.card),
        MassKind::Coupled => local_coupled_mass(section, mat, len),
    };
    let released: Vec<usize> = (0..6)
        .filter(|c| geom.pin_a & (1 << c) != 0)
        .chain((0..6).filter(|c| geom.pin_b & (1 << c) != 0).map(|c| c + 6))
        .collect();
    let mass_for_pins = match mass {
        MassKind::Coupled => Some(&mut m),
        MassKind::Lumped => None,
    };
    condense_pins(&mut k, mass_for_pins, &released);

    let t = transformation(&frame, &geom.offset_a, &geom.offset_b);
    let kg = t.transpose() * k * t;
    let mg = t.transpose() * m * t;
    Ok(ElementMatrices {
        dofs: ElementMatrices::six_per_node(2),
        k: symmetric_dmatrix(&kg),
        m: symmetric_dmatrix(&mg),
    })
}

fn check_section(s: &BeamSection, mat: &Isotropic) -> Result<(), ElementError> {
    let vals = [s.area, s.i1, s.i2, s.i12, s.j, s.nsm, mat.e, mat.g, mat.rho];
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(ElementError::BadProperty("non-finite beam property".into()));
    }
    if s.area < 0.0 || s.i1 < 0.0 || s.i2 < 0.0 || s.j < 0.0 {
        return Err(ElementError::BadProperty("negative A, I1, I2 or J".into()));
    }
    if s.i12 != 0.0 && s.i1 * s.i2 <= s.i12 * s.i12 {
        return Err(ElementError::BadProperty("I1*I2 must exceed I12^2".into()));
    }
    for kf in [s.k1, s.k2].into_iter().flatten() {
        if !kf.is_finite() || kf < 0.0 {
            return Err(ElementError::BadProperty(
                "shear factor must be >= 0".into(),
            ));
        }
        if kf > 0.0 && s.i12 == 0.0 && s.area * mat.g <= 0.0 {
            return Err(ElementError::BadProperty(
                "shear factor given but A*G is not positive".into(),
            ));
        }
    }
    Ok(())
}

/// Shear parameter Φ = 12EI/(K·A·G·L²); 0 (Euler–Bernoulli) when K is blank/0 or,
/// as in Nastran, when I12 ≠ 0.
fn shear_phi(k: Option<f64>, ei: f64, s: &BeamSection, mat: &Isotropic, len: f64) -> f64 {
    match k {
        Some(kf) if kf > 0.0 && s.i12 == 0.0 => 12.0 * ei / (kf * s.area * mat.g * len * len),
        _ => 0.0,
    }
}

/// Plane-1 bending block over (v1, θz1, v2, θz2), Przemieniecki ch. 5 with shear.
fn bending_block(ei: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / (l * l * l * (1.0 + phi));
    let l2 = l * l;
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [
            6.0 * l * c,
            (4.0 + phi) * l2 * c,
            -6.0 * l * c,
            (2.0 - phi) * l2 * c,
        ],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [
            6.0 * l * c,
            (2.0 - phi) * l2 * c,
            -6.0 * l * c,
            (4.0 + phi) * l2 * c,
        ],
    ]
}

/// Plane-1 dofs (v, θz) and plane-2 dofs (w, θy) in the local 12-vector.
const PLANE1: [usize; 4] = [1, 5, 7, 11];
const PLANE2: [usize; 4] = [2, 4, 8, 10];
/// In plane 2 the Hermite slope dof is w' = −θy.
const PLANE2_SIGN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

fn local_stiffness(s: &BeamSection, mat: &Isotropic, l: f64) -> Mat12 {
    let mut k = Mat12::zeros();
    let ea = mat.e * s.area / l;
    let gj = mat.g * s.j / l;
    for (i, j, sign) in [(0, 0, 1.0), (0, 6, -1.0), (6, 0, -1.0), (6, 6, 1.0)] {
        k[(i, j)] = sign * ea;
        k[(i + 3, j + 3)] = sign * gj;
    }
    let ei1 = mat.e * s.i1;
    let ei2 = mat.e * s.i2;
    let b1 = bending_block(ei1, shear_phi(s.k1, ei1, s, mat, l), l);
    let b2 = bending_block(ei2, shear_phi(s.k2, ei2, s, mat, l), l);
    for r in 0..4 {
        for c in 0..4 {
            k[(PLANE1[r], PLANE1[c])] = b1[r][c];
            k[(PLANE2[r], PLANE2[c])] = PLANE2_SIGN[r] * PLANE2_SIGN[c] * b2[r][c];
        }
    }
    if s.i12 != 0.0 {
        // E·I12 ∫ v'' w'' dx with Hermite shape functions (bars.f BETA terms).
        let h = bending_block(mat.e * s.i12, 0.0, l);
        for r in 0..4 {
            for c in 0..4 {
                let val = h[r][c] * PLANE2_SIGN[c];
                k[(PLANE1[r], PLANE2[c])] = val;
                k[(PLANE2[c], PLANE1[r])] = val;
            }
        }
    }
    k
}

fn local_lumped_mass(s: &BeamSection, mat: &Isotropic, l: f64, card: LineCard) -> Mat12 {
    let half = 0.5 * (mat.rho * s.area + s.nsm) * l;
    let mut m = Mat12::zeros();
    for i in [0, 1, 2, 6, 7, 8] {
        m[(i, i)] = half;
    }
    if card == LineCard::Beam {
        let half_polar = 0.5 * mat.rho * (s.i1 + s.i2) * l;
        m[(3, 3)] = half_polar;
        m[(9, 9)] = half_polar;
    }
    m
}

fn local_coupled_mass(s: &BeamSection, mat: &Isotropic, l: f64) -> Mat12 {
    let c = (mat.rho * s.area + s.nsm) * l / 420.0;
    let mut m = Mat12::zeros();
    m[(0, 0)] = 175.0 * c;
    m[(6, 6)] = 175.0 * c;
    m[(0, 6)] = 35.0 * c;
    m[(6, 0)] = 35.0 * c;
    let l2 = l * l;
    let h = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l2, 13.0 * l, -3.0 * l2],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l2, -22.0 * l, 4.0 * l2],
    ];
    for r in 0..4 {
        for cc in 0..4 {
            m[(PLANE1[r], PLANE1[cc])] = c * h[r][cc];
            m[(PLANE2[r], PLANE2[cc])] = c * PLANE2_SIGN[r] * PLANE2_SIGN[cc] * h[r][cc];
        }
    }
    m
}

/// Sequential static condensation of the released local dofs (Nastran `bars.f`).
fn condense_pins(k: &mut Mat12, mut m: Option<&mut Mat12>, released: &[usize]) {
    let original_diag = k.diagonal();
    for &i in released {
        let kii = k[(i, i)];
        let mut p = Mat12::identity();
        p[(i, i)] = 0.0;
        if original_diag[i] > 0.0 && kii > 1e-9 * original_diag[i] {
            // u_i = −Σ_j k_ij/k_ii u_j: row i of the map P holds that combination.
            for j in 0..12 {
                if j != i {
                    p[(i, j)] = -k[(i, j)] / kii;
                }
            }
        }
        *k = p.transpose() * *k * p;
        if let Some(mm) = m.as_deref_mut() {
            *mm = p.transpose() * *mm * p;
        }
    }
}

/// Global grid dofs → local end dofs: blockdiag(R,R,R,R) · blockdiag(W_A, W_B).
fn transformation(frame: &Matrix3<f64>, off_a: &Vec3, off_b: &Vec3) -> Mat12 {
    let mut rot = Mat12::zeros();
    for blk in 0..4 {
        rot.fixed_view_mut::<3, 3>(3 * blk, 3 * blk)
            .copy_from(frame);
    }
    let mut w = Mat12::zeros();
    w.fixed_view_mut::<6, 6>(0, 0).copy_from(&rigid_link(off_a));
    w.fixed_view_mut::<6, 6>(6, 6).copy_from(&rigid_link(off_b));
    rot * w
}

/// Dense copy of a square matrix, made exactly symmetric by averaging with its transpose.
pub(crate) fn symmetric_dmatrix<const N: usize>(a: &SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// PBARL / PBEAML cross-section types handled by [`pbarl_section`].
///
/// Dimension conventions follow the QRG PBARL figure, in which the element y axis is
/// drawn vertical and z horizontal ("height" is along y, so it governs I1):
/// * `ROD`  DIM1 = radius.
/// * `TUBE` DIM1 = outer radius, DIM2 = inner radius.
/// * `BAR`  DIM1 = width (along z), DIM2 = height (along y).
/// * `BOX`  DIM1 = width (z), DIM2 = height (y), DIM3 = thickness of the two walls
///   normal to y (top/bottom), DIM4 = thickness of the two walls normal to z (sides).
/// * `I`    DIM1 = overall depth (y), DIM2 = width of flange "a", DIM3 = width of
///   flange "b", DIM4 = web thickness, DIM5 = thickness of flange "a", DIM6 =
///   thickness of flange "b".
///
/// I1, I2 are about the centroid (for an unsymmetric I section the centroid is not at
/// mid-depth). Torsion constants:
/// * ROD/TUBE: polar moment, exact for circular sections.
/// * BAR: Roark's series approximation for a solid rectangle (Roark's Formulas for
///   Stress and Strain, torsion table, solid rectangle), with a ≥ b the sides:
///   J = a b³ [1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴))]; this is the formula quoted for PBARL
///   BAR in the NX Nastran element library.
/// * BOX: Bredt–Batho thin-walled closed section on the wall centre line,
///   J = 2 t₁ t₂ (b−t₂)² (h−t₁)² / (b t₂ + h t₁ − t₁² − t₂²), t₁ = DIM3, t₂ = DIM4.
/// * I: thin-walled open section, J = ⅓ Σ bᵢ tᵢ³ over both flanges (full width) and the
///   web taken along its centre line, length DIM1 − (DIM5 + DIM6)/2.
///
/// Shear factors K1 = K2 (shear area K·A; QRG PBARL remark: "the cross-sectional properties,
/// shear flexibility factors, and stress recovery points are computed using the TYPE and
/// DIMi"):
/// * ROD: 0.9. Nastran prints it in the equivalent PBAR/PBEAM it derives from a PBARL/PBEAML
///   ROD (user information message 4379, "THE USER SUPPLIED PBARL BULK DATA ENTRIES ARE
///   REPLACED BY THE FOLLOWING PBAR ENTRIES": K1 = K2 = 9.0000E-01, Simcenter Nastran 2019.2,
///   corpus case `beam_modes_cbar_cbeam_conm2`, f06 lines 218-227, for ν = 0.29; it is a
///   constant, not Cowper's 6(1+ν)/(7+6ν) = 0.886). The CoFE code (Ricciardi, NASTRAN_CoFE,
///   `@pbeaml/makePBEAM.m`) reports 0.85716 from an MSC run of a PBEAML ROD; that version
///   difference has not been checked against an MSC f06 here.
/// * BAR: 5/6, the rectangle's shear coefficient, which CoFE (same file) takes as the value
///   Nastran uses for PBARL/PBEAML BAR; no f06 of this corpus shows it.
/// * TUBE, BOX, I: no Nastran value could be established (no f06 echo, no public source
///   found), so these are returned as `None`, rigid in shear. For stocky members this makes
///   the bending modes too stiff.
///
/// I12 = 0 and NSM = 0; the caller fills NSM from the PBARL entry.
pub fn pbarl_section(kind: &str, dims: &[f64]) -> Result<BeamSection, ElementError> {
    let kind = kind.trim().to_ascii_uppercase();
    let need = match kind.as_str() {
        "ROD" => 1,
        "TUBE" | "BAR" => 2,
        "BOX" => 4,
        "I" => 6,
        _ => {
            return Err(ElementError::BadProperty(format!(
                "PBARL type {kind} not supported"
            )))
        }
    };
    if dims.len() < need {
        return Err(ElementError::BadProperty(format!(
            "PBARL {kind} needs {need} dimensions, got {}",
            dims.len()
        )));
    }
    let d = &dims[..need];
    if d.iter().any(|x| !x.is_finite() || *x <= 0.0) {
        return Err(ElementError::BadProperty(format!(
            "PBARL {kind} dimensions must be > 0"
        )));
    }
    let bad = |msg: &str| Err(ElementError::BadProperty(format!("PBARL {kind}: {msg}")));
    let pi = std::f64::consts::PI;
    let shear = match kind.as_str() {
        "ROD" => Some(0.9),
        "BAR" => Some(5.0 / 6.0),
        _ => None,
    };
    let (area, i1, i2, j) = match kind.as_str() {
        "ROD" => {
            let r = d[0];
            let i = pi * r.powi(4) / 4.0;
            (pi * r * r, i, i, 2.0 * i)
        }
        "TUBE" => {
            let (ro, ri) = (d[0], d[1]);
            if ri >= ro {
                return bad("inner radius must be below outer radius");
            }
            let i = pi * (ro.powi(4) - ri.powi(4)) / 4.0;
            (pi * (ro * ro - ri * ri), i, i, 2.0 * i)
        }
        "BAR" => {
            let (wz, hy) = (d[0], d[1]);
            let (a, b) = if wz >= hy { (wz, hy) } else { (hy, wz) };
            let j = a
                * b.powi(3)
                * (1.0 / 3.0 - 0.21 * (b / a) * (1.0 - b.powi(4) / (12.0 * a.powi(4))));
            (wz * hy, wz * hy.powi(3) / 12.0, hy * wz.powi(3) / 12.0, j)
        }
        "BOX" => {
            let (b, h, t1, t2) = (d[0], d[1], d[2], d[3]);
            if b <= 2.0 * t2 || h <= 2.0 * t1 {
                return bad("walls thicker than half the box");
            }
            let (bi, hi) = (b - 2.0 * t2, h - 2.0 * t1);
            let j = 2.0 * t1 * t2 * (b - t2).powi(2) * (h - t1).powi(2)
                / (b * t2 + h * t1 - t1 * t1 - t2 * t2);
            (
                b * h - bi * hi,
                (b * h.powi(3) - bi * hi.powi(3)) / 12.0,
                (h * b.powi(3) - hi * bi.powi(3)) / 12.0,
                j,
            )
        }
        _ => {
            // "I"
            let (h, wa, wb, tw, ta, tb) = (d[0], d[1], d[2], d[3], d[4], d[5]);
            let hw = h - ta - tb;
            if hw <= 0.0 || tw > wa || tw > wb {
                return bad("inconsistent flange/web dimensions");
            }
            // (width along z, height along y, centroid y measured from flange a's outer face)
            let rects = [
                (wa, ta, 0.5 * ta),
                (tw, hw, ta + 0.5 * hw),
                (wb, tb, h - 0.5 * tb),
            ];
            let area: f64 = rects.iter().map(|(w, t, _)| w * t).sum();
            let yc = rects.iter().map(|(w, t, y)| w * t * y).sum::<f64>() / area;
            let i1 = rects
                .iter()
                .map(|(w, t, y)| w * t.powi(3) / 12.0 + w * t * (y - yc).powi(2))
                .sum();
            let i2 = rects.iter().map(|(w, t, _)| t * w.powi(3) / 12.0).sum();
            let j = (wa * ta.powi(3) + wb * tb.powi(3) + (h - 0.5 * (ta + tb)) * tw.powi(3)) / 3.0;
            (area, i1, i2, j)
        }
    };
    Ok(BeamSection {
        area,
        i1,
        i2,
        i12: 0.0,
        j,
        k1: shear,
        k2: shear,
        nsm: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, SymmetricEigen};

    fn steel() -> Isotropic {
        let e = 210e9;
        let nu = 0.3;
        Isotropic {
            e,
            g: e / (2.0 * (1.0 + nu)),
            nu,
            rho: 7850.0,
        }
    }

    fn section() -> BeamSection {
        BeamSection {
            area: 0.01,
            i1: 8.0e-6,
            i2: 3.0e-6,
            i12: 0.0,
            j: 5.0e-6,
            k1: None,
            k2: None,
            nsm: 2.0,
        }
    }

    fn geom(a: Vec3, b: Vec3, v: Vec3) -> BeamGeometry {
        BeamGeometry {
            card: LineCard::Bar,
            a,
            b,
            v,
            offset_a: Vec3::zeros(),
            offset_b: Vec3::zeros(),
            pin_a: 0,
            pin_b: 0,
        }
    }

    /// Solve K_ff u_f = f_f with node 0 (dofs 0..6) clamped; returns full-length u.
    fn solve_clamped_a(k: &DMatrix<f64>, load: &[(usize, f64)]) -> Vec<f64> {
        let kff = k.view((6, 6), (6, 6)).into_owned();
        let mut f = nalgebra::DVector::zeros(6);
        for &(i, v) in load {
            f[i - 6] = v;
        }
        let u = kff.lu().solve(&f).expect("singular");
        let mut out = vec![0.0; 12];
        out[6..12].copy_from_slice(u.as_slice());
        out
    }

    fn sorted_eigs(a: &DMatrix<f64>) -> Vec<f64> {
        let mut e: Vec<f64> = SymmetricEigen::new(a.clone())
            .eigenvalues
            .iter()
            .copied()
            .collect();
        e.sort_by(|x, y| x.partial_cmp(y).unwrap());
        e
    }

    fn count_zero_eigs(a: &DMatrix<f64>) -> usize {
        let e = sorted_eigs(a);
        let max = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        e.iter().filter(|v| v.abs() < 1e-9 * max).count()
    }

    #[test]
    fn cantilever_tip_euler_bernoulli_exact() {
        // δ = PL³/(3EI), θ = PL²/(2EI) (elementary beam theory), one element.
        let (l, p) = (2.5, 1000.0);
        let m = steel();
        let s = section();
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        assert_relative_eq!(
            u[7],
            p * l.powi(3) / (3.0 * m.e * s.i1),
            max_relative = 1e-10
        );
        assert_relative_eq!(u[11], p * l * l / (2.0 * m.e * s.i1), max_relative = 1e-10);
        // Plane 2: load along z bends about y with I2, θy = −PL²/(2EI2).
        let u = solve_clamped_a(&e.k, &[(8, p)]);
        assert_relative_eq!(
            u[8],
            p * l.powi(3) / (3.0 * m.e * s.i2),
            max_relative = 1e-10
        );
        assert_relative_eq!(u[10], -p * l * l / (2.0 * m.e * s.i2), max_relative = 1e-10);
    }

    #[test]
    fn cantilever_tip_timoshenko_exact() {
        // δ = PL³/(3EI) + PL/(K A G) (Timoshenko beam, exact for this element).
        let (l, p) = (0.8, 1000.0);
        let m = steel();
        let s = BeamSection {
            k1: Some(5.0 / 6.0),
            k2: Some(0.9),
            ..section()
        };
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        let want1 = p * l.powi(3) / (3.0 * m.e * s.i1) + p * l / (5.0 / 6.0 * s.area * m.g);
        assert_relative_eq!(u[7], want1, max_relative = 1e-10);
        let u = solve_clamped_a(&e.k, &[(8, p)]);
        let want2 = p * l.powi(3) / (3.0 * m.e * s.i2) + p * l / (0.9 * s.area * m.g);
        assert_relative_eq!(u[8], want2, max_relative = 1e-10);
        // K = 0 means Euler–Bernoulli.
        let s0 = BeamSection {
            k1: Some(0.0),
            ..section()
        };
        let e0 = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s0,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e0.k, &[(7, p)]);
        assert_relative_eq!(
            u[7],
            p * l.powi(3) / (3.0 * m.e * s.i1),
            max_relative = 1e-10
        );
    }

    fn skewed_geom() -> BeamGeometry {
        BeamGeometry {
            card: LineCard::Bar,
            a: Vec3::new(0.3, -1.2, 2.0),
            b: Vec3::new(2.1, 0.4, 3.1),
            v: Vec3::new(0.2, 0.1, 1.0),
            offset_a: Vec3::zeros(),
            offset_b: Vec3::zeros(),
            pin_a: 0,
            pin_b: 0,
        }
    }

    #[test]
    fn six_rigid_body_modes_with_and_without_offsets() {
        let m = steel();
        let sections = [
            section(),
            BeamSection {
                k1: Some(0.85),
                k2: Some(0.6),
                ..section()
            },
            BeamSection {
                i12: 2.0e-6,
                ..section()
            },
        ];
        let mut g = skewed_geom();
        for s in &sections {
            for offsets in [false, true] {
                if offsets {
                    g.offset_a = Vec3::new(0.05, 0.2, -0.1);
                    g.offset_b = Vec3::new(-0.1, 0.15, 0.3);
                }
                let e = beam_matrices(&g, s, &m, MassKind::Coupled).unwrap();
                assert_eq!(count_zero_eigs(&e.k), 6);
                // Explicit rigid motion about an arbitrary point: zero forces.
                let (t, w, o) = (
                    Vec3::new(0.3, -0.2, 0.5),
                    Vec3::new(0.7, 0.1, -0.4),
                    Vec3::new(1.0, 2.0, 3.0),
                );
                let mut u = nalgebra::DVector::zeros(12);
                for (n, x) in [g.a, g.b].iter().enumerate() {
                    let d = t + w.cross(&(x - o));
                    u.fixed_rows_mut::<3>(6 * n).copy_from(&d);
                    u.fixed_rows_mut::<3>(6 * n + 3).copy_from(&w);
                }
                let f = &e.k * &u;
                assert!(
                    f.amax() < 1e-9 * e.k.amax(),
                    "rigid motion loads the element"
                );
            }
        }
    }

    #[test]
    fn axial_and_torsional_stiffness_arbitrary_orientation() {
        let m = steel();
        let s = section();
        let g = skewed_geom();
        let l = (g.b - g.a).norm();
        let x = (g.b - g.a) / l;
        let e = beam_matrices(&g, &s, &m, MassKind::Lumped).unwrap();
        let mut u = nalgebra::DVector::zeros(12);
        u.fixed_rows_mut::<3>(6).copy_from(&(x * 1e-3));
        let f = &e.k * &u;
        let fb = Vec3::new(f[6], f[7], f[8]);
        assert_relative_eq!(fb, x * (m.e * s.area / l * 1e-3), max_relative = 1e-9);
        let mut u = nalgebra::DVector::zeros(12);
        u.fixed_rows_mut::<3>(9).copy_from(&(x * 1e-3));
        let f = &e.k * &u;
        let mb = Vec3::new(f[9], f[10], f[11]);
        assert_relative_eq!(mb, x * (m.g * s.j / l * 1e-3), max_relative = 1e-9);
    }

    #[test]
    fn eigenvalues_invariant_under_rotation() {
        let m = steel();
        let s = BeamSection {
            i12: 1.5e-6,
            k1: Some(0.8),
            ..section()
        };
        let mut g = skewed_geom();
        g.offset_a = Vec3::new(0.0, 0.1, 0.05);
        g.offset_b = Vec3::new(0.02, -0.1, 0.0);
        let q = Rotation3::from_euler_angles(0.4, -1.1, 2.3);
        let gr = BeamGeometry {
            a: q * g.a,
            b: q * g.b,
            v: q * g.v,
            offset_a: q * g.offset_a,
            offset_b: q * g.offset_b,
            ..g
        };
        for kind in [MassKind::Lumped, MassKind::Coupled] {
            let e1 = beam_matrices(&g, &s, &m, kind).unwrap();
            let e2 = beam_matrices(&gr, &s, &m, kind).unwrap();
            for (a, b) in [(&e1.k, &e2.k), (&e1.m, &e2.m)] {
                let (x, y) = (sorted_eigs(a), sorted_eigs(b));
                let scale = x.last().unwrap().abs();
                for (p, q) in x.iter().zip(&y) {
                    assert!((p - q).abs() < 1e-10 * scale);
                }
            }
        }
    }

    #[test]
    fn pin_releases_moment() {
        // Pin θz (component 6) at end A; fix A translations and B rotation; push B in y.
        // Propped-cantilever stiffness 3EI/L³ instead of 12EI/L³ (the hinge carries no moment).
        let (l, m, s) = (2.0, steel(), section());
        let mut g = geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y());
        g.pin_a = 1 << 5;
        let e = beam_matrices(&g, &s, &m, MassKind::Coupled).unwrap();
        let mut u = nalgebra::DVector::zeros(12);
        u[7] = 1e-3;
        let f = &e.k * &u;
        assert_relative_eq!(
            f[7],
            3.0 * m.e * s.i1 / l.powi(3) * 1e-3,
            max_relative = 1e-10
        );
        assert_relative_eq!(
            f[11],
            -3.0 * m.e * s.i1 / (l * l) * 1e-3,
            max_relative = 1e-10
        );
        // The released end takes no moment whatever it does.
        for i in 0..12 {
            assert_eq!(e.k[(5, i)], 0.0);
            assert_eq!(e.m[(5, i)], 0.0);
        }
        // Plane 2 is untouched: cantilever stiffness along z is still 12EI2/L³ when θy is fixed.
        let mut u = nalgebra::DVector::zeros(12);
        u[8] = 1.0;
        assert_relative_eq!(
            (&e.k * &u)[8],
            12.0 * m.e * s.i2 / l.powi(3),
            max_relative = 1e-10
        );
        // Condensation keeps rigid translation mass.
        let mut t = nalgebra::DVector::zeros(12);
        t[1] = 1.0;
        t[7] = 1.0;
        let mt = (t.transpose() * &e.m * &t)[0];
        assert_relative_eq!(mt, (m.rho * s.area + s.nsm) * l, max_relative = 1e-12);
        // Torsion released at both ends: no torsional stiffness left, still symmetric.
        g.pin_a = 1 << 3;
        g.pin_b = 1 << 3;
        let e = beam_matrices(&g, &s, &m, MassKind::Lumped).unwrap();
        assert!(e.k[(3, 3)].abs() < 1e-6 && e.k[(9, 9)].abs() < 1e-6);
        assert_eq!(count_zero_eigs(&e.k), 7);
    }

    #[test]
    fn orientation_vector_selects_plane() {
        // Beam along x, load along global y: with v = y, plane 1 (I1) resists;
        // with v = z the element y axis is global z and plane 2 (I2) resists.
        let (l, p, m, s) = (1.5, 100.0, steel(), section());
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        assert_relative_eq!(
            u[7],
            p * l.powi(3) / (3.0 * m.e * s.i1),
            max_relative = 1e-10
        );
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::z()),
            &s,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        assert_relative_eq!(
            u[7],
            p * l.powi(3) / (3.0 * m.e * s.i2),
            max_relative = 1e-10
        );
        let u = solve_clamped_a(&e.k, &[(8, p)]);
        assert_relative_eq!(
            u[8],
            p * l.powi(3) / (3.0 * m.e * s.i1),
            max_relative = 1e-10
        );
        // v parallel to the axis is rejected.
        assert!(beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::x()),
            &s,
            &m,
            MassKind::Lumped
        )
        .is_err());
    }

    #[test]
    fn product_of_inertia_couples_planes() {
        // Tip load P along y with I12: [δy; δz] = PL³/(3E) · inv([[I1, I12],[I12, I2]]) · [1; 0].
        let (l, p, m) = (1.0, 10.0, steel());
        let s = BeamSection {
            i12: 2.0e-6,
            k1: Some(0.8),
            ..section()
        };
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s,
            &m,
            MassKind::Lumped,
        )
        .unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        let det = s.i1 * s.i2 - s.i12 * s.i12;
        let c = p * l.powi(3) / (3.0 * m.e);
        assert_relative_eq!(u[7], c * s.i2 / det, max_relative = 1e-9);
        assert_relative_eq!(u[8], -c * s.i12 / det, max_relative = 1e-9);
    }

    #[test]
    fn offsets_rigid_link_tip() {
        // Beam from 0 to L; grid B sits at L−e with offset (e,0,0). A y-load P at grid B
        // acts at the beam end with moment −eP, giving δ_grid = P/(EI)·(L³/3 − eL² + e²L).
        let (l, ecc, p, m, s) = (2.0, 0.3, 50.0, steel(), section());
        let mut g = geom(Vec3::zeros(), Vec3::new(l - ecc, 0.0, 0.0), Vec3::y());
        g.offset_b = Vec3::new(ecc, 0.0, 0.0);
        let e = beam_matrices(&g, &s, &m, MassKind::Lumped).unwrap();
        let u = solve_clamped_a(&e.k, &[(7, p)]);
        let want = p / (m.e * s.i1) * (l.powi(3) / 3.0 - ecc * l * l + ecc * ecc * l);
        assert_relative_eq!(u[7], want, max_relative = 1e-10);
        // Lumped mass moves to the offset point: rotational inertia m/2·e² about z at grid B.
        let half = 0.5 * (m.rho * s.area + s.nsm) * l;
        assert_relative_eq!(e.m[(11, 11)], half * ecc * ecc, max_relative = 1e-12);
        assert_relative_eq!(e.m[(7, 11)], half * ecc, max_relative = 1e-12);
    }

    #[test]
    fn mass_totals_and_nastran_coefficients() {
        let (m, s) = (steel(), section());
        let g = skewed_geom();
        let l = (g.b - g.a).norm();
        let total = (m.rho * s.area + s.nsm) * l;
        for kind in [MassKind::Lumped, MassKind::Coupled] {
            let e = beam_matrices(&g, &s, &m, kind).unwrap();
            for dir in 0..3 {
                let mut t = nalgebra::DVector::zeros(12);
                t[dir] = 1.0;
                t[6 + dir] = 1.0;
                assert_relative_eq!((t.transpose() * &e.m * &t)[0], total, max_relative = 1e-12);
            }
        }
        // Local-frame coefficients of Nastran's coupled BAR mass (bars.f): beam on x, v = y.
        let l = 2.0;
        let e = beam_matrices(
            &geom(Vec3::zeros(), Vec3::new(l, 0.0, 0.0), Vec3::y()),
            &s,
            &m,
            MassKind::Coupled,
        )
        .unwrap();
        let c = (m.rho * s.area + s.nsm) * l / 420.0;
        assert_relative_eq!(e.m[(0, 0)], 175.0 * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(0, 6)], 35.0 * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(1, 1)], 156.0 * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(1, 5)], 22.0 * l * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(2, 4)], -22.0 * l * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(1, 11)], -13.0 * l * c, max_relative = 1e-12);
        assert_relative_eq!(e.m[(5, 11)], -3.0 * l * l * c, max_relative = 1e-12);
        assert_eq!(e.m[(3, 3)], 0.0); // no torsional inertia in the CBAR coupled mass
    }

    #[test]
    fn cbeam_lumped_mass_carries_torsional_inertia() {
        let (m, s) = (steel(), section());
        let g = skewed_geom();
        let l = (g.b - g.a).norm();
        let axis = (g.b - g.a) / l;
        let polar = 0.5 * m.rho * (s.i1 + s.i2) * l;
        let half = 0.5 * (m.rho * s.area + s.nsm) * l;
        for (card, rotary) in [(LineCard::Bar, 0.0), (LineCard::Beam, polar)] {
            let e = beam_matrices(&BeamGeometry { card, ..g }, &s, &m, MassKind::Lumped).unwrap();
            let mut spin = nalgebra::DVector::zeros(12);
            spin.rows_mut(9, 3).copy_from(&axis);
            assert_relative_eq!(
                (spin.transpose() * &e.m * &spin)[0],
                rotary,
                max_relative = 1e-12
            );
            // No inertia about the transverse axes, translations unchanged.
            let mut bend = nalgebra::DVector::zeros(12);
            bend.rows_mut(9, 3).copy_from(&g.v.cross(&axis).normalize());
            assert!((bend.transpose() * &e.m * &bend)[0].abs() < 1e-12 * half);
            let mut t = nalgebra::DVector::zeros(12);
            t[6] = 1.0;
            assert_relative_eq!((t.transpose() * &e.m * &t)[0], half, max_relative = 1e-12);
            if card == LineCard::Beam {
                // Clamped at A, free end B twisting: ω² = (GJ/L) / (ρ(I1+I2)L/2).
                let kt = (spin.transpose() * &e.k * &spin)[0];
                assert_relative_eq!(kt, m.g * s.j / l, max_relative = 1e-12);
                let w2 = kt / rotary;
                assert_relative_eq!(
                    w2,
                    2.0 * m.g * s.j / (m.rho * (s.i1 + s.i2) * l * l),
                    max_relative = 1e-12
                );
            }
        }
    }

    /// Lowest eigenvalue of K x = λ M x; massless dofs condensed out statically first.
    fn lowest_omega2(k: &DMatrix<f64>, m: &DMatrix<f64>) -> f64 {
        let n = k.nrows();
        let massive: Vec<usize> = (0..n).filter(|&i| m[(i, i)] > 0.0).collect();
        let massless: Vec<usize> = (0..n).filter(|&i| m[(i, i)] <= 0.0).collect();
        let pick = |a: &DMatrix<f64>, r: &[usize], c: &[usize]| {
            DMatrix::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
        };
        let mut kr = pick(k, &massive, &massive);
        if !massless.is_empty() {
            let kbb = pick(k, &massless, &massless);
            let kba = pick(k, &massless, &massive);
            kr -= kba.transpose() * kbb.lu().solve(&kba).unwrap();
        }
        let mr = pick(m, &massive, &massive);
        let ch = mr.cholesky().unwrap();
        let linv = ch.l().try_inverse().unwrap();
        let a = &linv * kr * linv.transpose();
        sorted_eigs(&(0.5 * (&a + a.transpose())))[0]
    }

    #[test]
    fn cantilever_first_frequency_matches_beam_theory() {
        // ω₁ = (β₁L)² √(EI/(m L⁴)), β₁L = 1.875104 (Euler–Bernoulli cantilever).
        let (len, n, mat) = (4.0f64, 20usize, steel());
        let s = BeamSection {
            nsm: 0.0,
            ..section()
        };
        let exact = 1.875_104_068_711_961f64.powi(2)
            * (mat.e * s.i1 / (mat.rho * s.area * len.powi(4))).sqrt();
        for (kind, tol) in [(MassKind::Coupled, 1e-4), (MassKind::Lumped, 5e-3)] {
            let ndof = 6 * (n + 1);
            let mut k = DMatrix::zeros(ndof, ndof);
            let mut m = DMatrix::zeros(ndof, ndof);
            for el in 0..n {
                let x0 = len * el as f64 / n as f64;
                let x1 = len * (el + 1) as f64 / n as f64;
                let e = beam_matrices(
                    &geom(Vec3::new(x0, 0.0, 0.0), Vec3::new(x1, 0.0, 0.0), Vec3::y()),
                    &s,
                    &mat,
                    kind,
                )
                .unwrap();
                for i in 0..12 {
                    for j in 0..12 {
                        k[(6 * el + i, 6 * el + j)] += e.k[(i, j)];
                        m[(6 * el + i, 6 * el + j)] += e.m[(i, j)];
                    }
                }
            }
            // Plane-1 dofs (uy, θz) of the free nodes.
            let dofs: Vec<usize> = (1..=n).flat_map(|nd| [6 * nd + 1, 6 * nd + 5]).collect();
            let kp = DMatrix::from_fn(dofs.len(), dofs.len(), |i, j| k[(dofs[i], dofs[j])]);
            let mp = DMatrix::from_fn(dofs.len(), dofs.len(), |i, j| m[(dofs[i], dofs[j])]);
            let w = lowest_omega2(&kp, &mp).sqrt();
            assert_relative_eq!(w, exact, max_relative = tol);
        }
    }

    #[test]
    fn pbarl_sections_against_hand_values() {
        let pi = std::f64::consts::PI;
        let r = pbarl_section("ROD", &[0.05]).unwrap();
        assert_relative_eq!(r.area, pi * 0.0025, max_relative = 1e-14);
        // Nastran's equivalent PBAR for a ROD prints K1 = K2 = 0.9; BAR takes 5/6.
        assert_eq!((r.k1, r.k2), (Some(0.9), Some(0.9)));
        let bar = pbarl_section("BAR", &[0.1, 0.2]).unwrap();
        assert_eq!((bar.k1, bar.k2), (Some(5.0 / 6.0), Some(5.0 / 6.0)));
        assert_eq!(pbarl_section("TUBE", &[0.1, 0.08]).unwrap().k1, None);
        assert_relative_eq!(r.i1, pi * 0.05f64.powi(4) / 4.0, max_relative = 1e-14);
        assert_relative_eq!(r.j, pi * 0.05f64.powi(4) / 2.0, max_relative = 1e-14);

        let t = pbarl_section("tube", &[0.1, 0.08]).unwrap();
        assert_relative_eq!(t.area, 0.011309733552923255, max_relative = 1e-12);
        assert_relative_eq!(t.i2, 4.636990756698536e-5, max_relative = 1e-12);
        assert_relative_eq!(t.j, 9.273981513397072e-5, max_relative = 1e-12);

        // BAR 0.1 wide (z) × 0.2 high (y); Roark's table gives β = 0.229 for a/b = 2.
        let b = pbarl_section("BAR", &[0.1, 0.2]).unwrap();
        assert_relative_eq!(b.area, 0.02, max_relative = 1e-14);
        assert_relative_eq!(b.i1, 0.1 * 0.008 / 12.0, max_relative = 1e-14);
        assert_relative_eq!(b.i2, 0.2 * 0.001 / 12.0, max_relative = 1e-14);
        assert_relative_eq!(b.j, 0.229 * 0.2 * 0.001, max_relative = 1e-3);
        assert_relative_eq!(b.j, 4.5776042e-5, max_relative = 1e-7);

        // BOX 0.3 wide, 0.5 high, flanges 0.02, webs 0.01; J by Bredt 4A²/∮ds/t.
        let x = pbarl_section("BOX", &[0.3, 0.5, 0.02, 0.01]).unwrap();
        assert_relative_eq!(x.area, 0.0212, max_relative = 1e-12);
        assert_relative_eq!(x.i1, 8.538266666666667e-4, max_relative = 1e-10);
        assert_relative_eq!(x.i2, 2.835066666666667e-4, max_relative = 1e-10);
        let am = 0.29 * 0.48;
        assert_relative_eq!(
            x.j,
            4.0 * am * am / (2.0 * 0.29 / 0.02 + 2.0 * 0.48 / 0.01),
            max_relative = 1e-12
        );

        // Symmetric I: depth 0.4, flanges 0.2 × 0.02, web 0.01.
        let i = pbarl_section("I", &[0.4, 0.2, 0.2, 0.01, 0.02, 0.02]).unwrap();
        assert_relative_eq!(i.area, 2.0 * 0.004 + 0.36 * 0.01, max_relative = 1e-12);
        let i1 = (0.2 * 0.4f64.powi(3) - 0.19 * 0.36f64.powi(3)) / 12.0;
        assert_relative_eq!(i.i1, i1, max_relative = 1e-12);
        assert_relative_eq!(
            i.i2,
            (2.0 * 0.02 * 0.008 + 0.36 * 1e-6) / 12.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            i.j,
            (2.0 * 0.2 * 8e-6 + 0.38 * 1e-6) / 3.0,
            max_relative = 1e-12
        );
        // Unsymmetric I: centroid shift (parallel-axis theorem done by hand).
        let u = pbarl_section("I", &[0.3, 0.2, 0.1, 0.01, 0.02, 0.01]).unwrap();
        // parts: (0.2×0.02 at y=0.01), (0.01×0.27 at y=0.155), (0.1×0.01 at y=0.295)
        let a: f64 = 0.004 + 0.0027 + 0.001;
        let yc: f64 = (0.004 * 0.01 + 0.0027 * 0.155 + 0.001 * 0.295) / a;
        let i1 = 0.2 * 0.02f64.powi(3) / 12.0
            + 0.004 * (0.01 - yc).powi(2)
            + 0.01 * 0.27f64.powi(3) / 12.0
            + 0.0027 * (0.155 - yc).powi(2)
            + 0.1 * 0.01f64.powi(3) / 12.0
            + 0.001 * (0.295 - yc).powi(2);
        assert_relative_eq!(u.i1, i1, max_relative = 1e-12);

        assert!(pbarl_section("TUBE", &[0.1, 0.2]).is_err());
        assert!(pbarl_section("BOX", &[0.1, 0.2, 0.2, 0.01]).is_err());
        assert!(pbarl_section("HAT", &[1.0, 1.0, 1.0, 1.0]).is_err());
        assert!(pbarl_section("BAR", &[1.0]).is_err());
    }
}
