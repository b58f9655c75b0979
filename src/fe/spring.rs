//! Springs: CELAS1..4 (scalar) and CBUSH (six-component generalized spring).
//!
//! Why: boomdyn models pins, bearings and cylinder mounts of the boom with these, and
//! a CBUSH between non-coincident grids must behave as in Nastran or the joint
//! rotational stiffness picks up a spurious lever arm.
//!
//! * CELAS: a scalar spring between two scalar dofs, f = k(u₁ − u₂), or between one dof
//!   and ground (QRG CELAS1/CELAS2). The matrix is returned over the scalar dofs; the
//!   assembly maps each (grid, component) to its global dof.
//! * CBUSH (QRG CBUSH / PBUSH, Nastran Reference Manual "CBUSH element"): the spring
//!   sits at a point P on the line GA→GB at fraction S (default 0.5) from GA, and is
//!   joined to both grids by rigid links. With r_A = P − GA and r_B = P − GB,
//!   u_P = u + θ × r (the same rigid-link transformation as the bar offsets,
//!   Przemieniecki ch. 5 / the bar's `rigid_link`), θ_P = θ. The element
//!   deformation is d = R₆ (q_P(B) − q_P(A)) in the element axes (R₆ = blockdiag(R,R)),
//!   the strain energy ½ dᵀ diag(K1..K6) d, so the 12×12 stiffness is Cᵀ diag(k) C with
//!   C = R₆ [−W_A  W_B]. It is free of stress under every rigid motion, which a spring
//!   located at either grid would not be when its rotational stiffness acts across a
//!   finite gap. For coincident grids the arms vanish and S is irrelevant; for a
//!   grounded bush (no GB) the spring acts at GA.
//! * Element axes: given by the caller as the rows of `frame` (from CID, or for
//!   non-coincident grids without CID from GA→GB and the orientation vector through
//!   [`super::beam::line_frame`], exactly as for the CBAR).
//!
//! CBUSH mass (PBUSH M) and damping are not part of this stiffness routine; the
//! returned mass is zero.

use super::beam::{rigid_link, symmetric_dmatrix};
use super::{ElementError, ElementMatrices, Vec3};
use nalgebra::{DMatrix, Matrix3, SMatrix};

/// Scalar spring matrix over its scalar dofs: 2×2 `[k −k; −k k]` between two dofs,
/// 1×1 `[k]` when the second terminal is grounded.
pub fn scalar_spring(k: f64, has_second: bool) -> DMatrix<f64> {
    if has_second {
        DMatrix::from_row_slice(2, 2, &[k, -k, -k, k])
    } else {
        DMatrix::from_element(1, 1, k)
    }
}

/// CBUSH stiffness in the global frame. `k` = K1..K6 along the element axes, `frame`
/// rows = element axes in the global frame, `a`/`b` grid positions (`b = None`:
/// grounded), `s` = spring location as a fraction of GA→GB (Nastran default 0.5).
/// Dofs: six components of node 0 (GA) then, if present, node 1 (GB).
pub fn bush_matrices(
    k: [f64; 6],
    frame: Matrix3<f64>,
    a: Vec3,
    b: Option<Vec3>,
    s: f64,
) -> Result<ElementMatrices, ElementError> {
    if k.iter().any(|v| !v.is_finite()) || !s.is_finite() {
        return Err(ElementError::BadProperty("non-finite CBUSH data".into()));
    }
    let orth = frame * frame.transpose() - Matrix3::identity();
    if orth.amax() > 1e-9 || frame.determinant() < 0.0 {
        return Err(ElementError::BadGeometry(
            "CBUSH frame is not a right-handed orthonormal basis".into(),
        ));
    }
    let mut r6 = SMatrix::<f64, 6, 6>::zeros();
    r6.fixed_view_mut::<3, 3>(0, 0).copy_from(&frame);
    r6.fixed_view_mut::<3, 3>(3, 3).copy_from(&frame);
    let kd = SMatrix::<f64, 6, 6>::from_diagonal(&k.into());
    match b {
        None => {
            let kg = r6.transpose() * kd * r6;
            Ok(ElementMatrices {
                dofs: ElementMatrices::six_per_node(1),
                k: symmetric_dmatrix(&kg),
                m: DMatrix::zeros(6, 6),
            })
        }
        Some(b) => {
            let p = a + (b - a) * s;
            let mut c = SMatrix::<f64, 6, 12>::zeros();
            c.fixed_view_mut::<6, 6>(0, 0)
                .copy_from(&(-(r6 * rigid_link(&(p - a)))));
            c.fixed_view_mut::<6, 6>(0, 6)
                .copy_from(&(r6 * rigid_link(&(p - b))));
            let kg = c.transpose() * kd * c;
            Ok(ElementMatrices {
                dofs: ElementMatrices::six_per_node(2),
                k: symmetric_dmatrix(&kg),
                m: DMatrix::zeros(12, 12),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::beam::line_frame;
    use approx::assert_relative_eq;
    use nalgebra::{DVector, Rotation3, SymmetricEigen};

    const K: [f64; 6] = [1.0e6, 2.0e6, 3.0e6, 4.0e3, 5.0e3, 6.0e3];

    #[test]
    fn scalar_spring_matrices() {
        assert_eq!(
            scalar_spring(5.0, true),
            DMatrix::from_row_slice(2, 2, &[5.0, -5.0, -5.0, 5.0])
        );
        assert_eq!(scalar_spring(5.0, false), DMatrix::from_element(1, 1, 5.0));
    }

    #[test]
    fn grounded_and_coincident_bush_rotate_diag_stiffness() {
        let r = *Rotation3::from_euler_angles(0.3, 0.2, -0.7).matrix();
        let kd = DMatrix::from_diagonal(&DVector::from_row_slice(&K));
        let mut r6 = DMatrix::zeros(6, 6);
        r6.view_mut((0, 0), (3, 3)).copy_from(&r);
        r6.view_mut((3, 3), (3, 3)).copy_from(&r);
        let want = r6.transpose() * kd * &r6;
        let g = bush_matrices(K, r, Vec3::new(1.0, 2.0, 3.0), None, 0.5).unwrap();
        assert_relative_eq!(g.k, want, max_relative = 1e-12, epsilon = 1e-9);
        let p = Vec3::new(1.0, 2.0, 3.0);
        let c = bush_matrices(K, r, p, Some(p), 0.5).unwrap();
        assert_relative_eq!(
            c.k.view((0, 0), (6, 6)).into_owned(),
            want,
            max_relative = 1e-12,
            epsilon = 1e-9
        );
        assert_relative_eq!(
            c.k.view((0, 6), (6, 6)).into_owned(),
            -want,
            max_relative = 1e-12,
            epsilon = 1e-9
        );
    }

    #[test]
    fn offset_bush_has_six_rigid_body_modes() {
        let (a, b) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.4, 0.1, -0.2));
        let frame = line_frame(a, b, Vec3::z()).unwrap();
        for s in [0.0, 0.5, 0.8] {
            let e = bush_matrices(K, frame, a, Some(b), s).unwrap();
            let ev = SymmetricEigen::new(e.k.clone()).eigenvalues;
            let max = ev.amax();
            assert_eq!(ev.iter().filter(|v| v.abs() < 1e-10 * max).count(), 6);
        }
    }

    #[test]
    fn offset_bush_lever_arm() {
        // GA at 0, GB at (2,0,0), spring at the midpoint, only K2 (element y) = k.
        // A rigid rotation θz of GA alone moves P by (0,1,0): restoring moment k·1² at GA.
        // A rotational spring K6 acts on θz_B − θz_A with no lever arm.
        let k = 1000.0;
        let e = bush_matrices(
            [0.0, k, 0.0, 0.0, 0.0, 0.0],
            Matrix3::identity(),
            Vec3::zeros(),
            Some(Vec3::new(2.0, 0.0, 0.0)),
            0.5,
        )
        .unwrap();
        assert_relative_eq!(e.k[(5, 5)], k, max_relative = 1e-14);
        assert_relative_eq!(e.k[(5, 11)], k, max_relative = 1e-14); // both arms 1, opposite sides
        assert_relative_eq!(e.k[(1, 5)], k, max_relative = 1e-14);
        assert_relative_eq!(e.k[(7, 11)], -k, max_relative = 1e-14);
        // S = 0: spring at GA, lever arm 2 on the GB side only.
        let e = bush_matrices(
            [0.0, k, 0.0, 0.0, 0.0, 0.0],
            Matrix3::identity(),
            Vec3::zeros(),
            Some(Vec3::new(2.0, 0.0, 0.0)),
            0.0,
        )
        .unwrap();
        assert_eq!(e.k[(5, 5)], 0.0);
        assert_relative_eq!(e.k[(11, 11)], 4.0 * k, max_relative = 1e-14);
        let e = bush_matrices(
            [0.0, 0.0, 0.0, 0.0, 0.0, k],
            Matrix3::identity(),
            Vec3::zeros(),
            Some(Vec3::new(2.0, 0.0, 0.0)),
            0.5,
        )
        .unwrap();
        assert_relative_eq!(e.k[(5, 5)], k, max_relative = 1e-14);
        assert_relative_eq!(e.k[(5, 11)], -k, max_relative = 1e-14);
        assert_eq!(e.k[(1, 1)], 0.0);
    }

    #[test]
    fn rejects_non_orthonormal_frame() {
        let bad = Matrix3::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0);
        assert!(bush_matrices(K, bad, Vec3::zeros(), None, 0.5).is_err());
        let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(bush_matrices(K, mirror, Vec3::zeros(), None, 0.5).is_err());
    }
}
