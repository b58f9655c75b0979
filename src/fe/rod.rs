//! CROD / CONROD: axial and torsional two-node element.
//!
//! Why: the rod carries only an axial force and a torque, so boomdyn uses it for
//! pinned struts and hydraulic cylinders. Its matrices follow the COSMIC NASTRAN rod
//! generator (NASA NASTRAN-95, `mis/rods.f`), the ancestor of MSC/NX Nastran:
//!
//! * Stiffness (Przemieniecki, *Theory of Matrix Structural Analysis*, ch. 5, pin-jointed
//!   bar and torsion member): EA/L · e eᵀ on the translations and GJ/L · e eᵀ on the
//!   rotations, e the unit axis, with the usual ± pattern between the ends. The bending
//!   rotations carry nothing.
//! * Lumped mass (COUPMASS off): (ρA + NSM)L/2 on each of the three translations at
//!   each end, no rotational inertia (`rods.f`, "CONVENTIONAL MASS").
//! * Coupled mass (COUPMASS on): the linear consistent mass (ρA + NSM)L/6 · [2 1; 1 2]
//!   applied to *every* translation direction, not just the axial one (`rods.f`,
//!   "CONSISTENT MASS": ME/3, ME/6 on the diagonal of each 3×3 block; Cook et al.,
//!   *Concepts and Applications of FEA*, ch. 11, two-node bar). Being a multiple of the
//!   identity in each block it is frame independent, so it is the same in the global
//!   frame. No torsional inertia.

use super::beam::symmetric_dmatrix;
use super::{ElementError, ElementMatrices, Isotropic, MassKind, Vec3};
use nalgebra::SMatrix;

/// Stiffness and mass of a CROD/CONROD between grids at `a` and `b` (global frame),
/// six components per node (node 0 = A, node 1 = B).
pub fn rod_matrices(
    a: Vec3,
    b: Vec3,
    area: f64,
    j: f64,
    nsm: f64,
    mat: &Isotropic,
    mass: MassKind,
) -> Result<ElementMatrices, ElementError> {
    if [area, j, nsm, mat.e, mat.g, mat.rho]
        .iter()
        .any(|v| !v.is_finite())
    {
        return Err(ElementError::BadProperty("non-finite rod property".into()));
    }
    if area < 0.0 || j < 0.0 {
        return Err(ElementError::BadProperty(
            "rod area and J must be >= 0".into(),
        ));
    }
    let d = b - a;
    let len = d.norm();
    if !len.is_finite() || len <= 1e-12 * a.norm().max(b.norm()).max(1.0) {
        return Err(ElementError::BadGeometry("rod has zero length".into()));
    }
    let e = d / len;
    let eet = e * e.transpose();
    let mut k = SMatrix::<f64, 12, 12>::zeros();
    let ka = mat.e * area / len;
    let kt = mat.g * j / len;
    for (ra, cb, sign) in [(0, 0, 1.0), (0, 6, -1.0), (6, 0, -1.0), (6, 6, 1.0)] {
        k.fixed_view_mut::<3, 3>(ra, cb)
            .copy_from(&(eet * (sign * ka)));
        k.fixed_view_mut::<3, 3>(ra + 3, cb + 3)
            .copy_from(&(eet * (sign * kt)));
    }
    let total = (mat.rho * area + nsm) * len;
    let mut m = SMatrix::<f64, 12, 12>::zeros();
    let (diag, off) = match mass {
        MassKind::Lumped => (total / 2.0, 0.0),
        MassKind::Coupled => (total / 3.0, total / 6.0),
    };
    for c in 0..3 {
        m[(c, c)] = diag;
        m[(6 + c, 6 + c)] = diag;
        m[(c, 6 + c)] = off;
        m[(6 + c, c)] = off;
    }
    Ok(ElementMatrices {
        dofs: ElementMatrices::six_per_node(2),
        k: symmetric_dmatrix(&k),
        m: symmetric_dmatrix(&m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector, SymmetricEigen};

    fn alu() -> Isotropic {
        Isotropic {
            e: 70e9,
            g: 26e9,
            nu: 0.33,
            rho: 2700.0,
        }
    }

    #[test]
    fn axial_and_torsion_stiffness_any_direction() {
        let (a, b) = (Vec3::new(1.0, 2.0, -1.0), Vec3::new(2.5, 0.5, 0.7));
        let (area, j, mat) = (3e-4, 2e-8, alu());
        let r = rod_matrices(a, b, area, j, 0.0, &mat, MassKind::Lumped).unwrap();
        let l = (b - a).norm();
        let e = (b - a) / l;
        let mut u = DVector::zeros(12);
        u.fixed_rows_mut::<3>(6).copy_from(&e);
        let f = &r.k * &u;
        assert_relative_eq!(
            Vec3::new(f[6], f[7], f[8]),
            e * (mat.e * area / l),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            Vec3::new(f[0], f[1], f[2]),
            -e * (mat.e * area / l),
            max_relative = 1e-12
        );
        let mut u = DVector::zeros(12);
        u.fixed_rows_mut::<3>(9).copy_from(&e);
        let f = &r.k * &u;
        assert_relative_eq!(
            Vec3::new(f[9], f[10], f[11]),
            e * (mat.g * j / l),
            max_relative = 1e-12
        );
        // Transverse motion and bending rotations are free: rank 2.
        let ev = SymmetricEigen::new(r.k.clone()).eigenvalues;
        let max = ev.amax();
        assert_eq!(ev.iter().filter(|v| v.abs() < 1e-10 * max).count(), 10);
    }

    #[test]
    fn mass_lumped_and_coupled() {
        let (a, b) = (Vec3::zeros(), Vec3::new(0.0, 3.0, 4.0));
        let (area, nsm, mat) = (1e-3, 0.5, alu());
        let total = (mat.rho * area + nsm) * 5.0;
        let lm = rod_matrices(a, b, area, 0.0, nsm, &mat, MassKind::Lumped).unwrap();
        let cm = rod_matrices(a, b, area, 0.0, nsm, &mat, MassKind::Coupled).unwrap();
        let expect_l = DMatrix::from_fn(12, 12, |i, j| {
            if i == j && i % 6 < 3 {
                total / 2.0
            } else {
                0.0
            }
        });
        assert_relative_eq!(lm.m, expect_l, max_relative = 1e-14);
        for c in 0..3 {
            assert_relative_eq!(cm.m[(c, c)], total / 3.0, max_relative = 1e-14);
            assert_relative_eq!(cm.m[(c, c + 6)], total / 6.0, max_relative = 1e-14);
            assert_eq!(cm.m[(c + 3, c + 3)], 0.0);
        }
        // Rigid translation in any direction carries the full mass.
        for mm in [&lm.m, &cm.m] {
            let mut t = DVector::zeros(12);
            let d = Vec3::new(0.3, -0.5, 0.8).normalize();
            t.fixed_rows_mut::<3>(0).copy_from(&d);
            t.fixed_rows_mut::<3>(6).copy_from(&d);
            assert_relative_eq!((t.transpose() * mm * &t)[0], total, max_relative = 1e-13);
        }
    }

    #[test]
    fn fixed_free_axial_frequency() {
        // ω₁ = (π/2L)√(E/ρ) for a fixed-free bar; with n coupled (consistent) elements the
        // Rayleigh–Ritz estimate is above it and converges as 1/n².
        let (len, n, mat, area) = (3.0, 40usize, alu(), 2e-4);
        let exact = std::f64::consts::PI / (2.0 * len) * (mat.e / mat.rho).sqrt();
        let mut k = DMatrix::<f64>::zeros(n, n);
        let mut m = DMatrix::<f64>::zeros(n, n);
        for el in 0..n {
            let x0 = len * el as f64 / n as f64;
            let x1 = len * (el + 1) as f64 / n as f64;
            let r = rod_matrices(
                Vec3::new(x0, 0.0, 0.0),
                Vec3::new(x1, 0.0, 0.0),
                area,
                0.0,
                0.0,
                &mat,
                MassKind::Coupled,
            )
            .unwrap();
            // axial dof of node i is its ux; node 0 is clamped.
            let idx = [el.checked_sub(1), Some(el)];
            for (p, ip) in idx.iter().enumerate() {
                for (q, iq) in idx.iter().enumerate() {
                    if let (Some(i), Some(j)) = (ip, iq) {
                        k[(*i, *j)] += r.k[(6 * p, 6 * q)];
                        m[(*i, *j)] += r.m[(6 * p, 6 * q)];
                    }
                }
            }
        }
        let ch = m.cholesky().unwrap();
        let li = ch.l().try_inverse().unwrap();
        let a = &li * k * li.transpose();
        let ev = SymmetricEigen::new(0.5 * (&a + a.transpose())).eigenvalues;
        let w = ev.min().sqrt();
        assert!(w >= exact * (1.0 - 1e-12));
        assert_relative_eq!(w, exact, max_relative = 5e-4);
    }

    #[test]
    fn rejects_bad_input() {
        let mat = alu();
        assert!(rod_matrices(
            Vec3::zeros(),
            Vec3::zeros(),
            1.0,
            0.0,
            0.0,
            &mat,
            MassKind::Lumped
        )
        .is_err());
        assert!(rod_matrices(
            Vec3::zeros(),
            Vec3::x(),
            -1.0,
            0.0,
            0.0,
            &mat,
            MassKind::Lumped
        )
        .is_err());
    }
}
