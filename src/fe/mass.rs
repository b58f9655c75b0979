//! Concentrated masses: CONM2, CONM1 and scalar CMASS1..4.
//!
//! Why: the boom's hydraulic cylinders, pipes, valves and tip hose are modelled as lumped
//! masses; their offset and rotary inertia change the boom's low modes, so the 6×6 grid
//! matrix must include the coupling terms exactly as Nastran forms them.
//!
//! * CONM2 (QRG CONM2): mass m with its centre of gravity at offset X from the grid and
//!   inertia about the c.g.
//!   J = [I11 −I21 −I31; −I21 I22 −I32; −I31 −I32 I33] (QRG CONM2 remark: the products
//!   are entered with the sign that makes them appear negated in the matrix). The
//!   velocity of the c.g. is v_cg = v + ω × X = v − skew(X) ω (rigid link, the same
//!   transformation as the bar offsets), so the grid matrix is
//!   Wᵀ diag(m I, J) W = [[m I, −m skew(X)], [m skew(X), J + m skew(X)ᵀ skew(X)]], i.e. the
//!   parallel-axis theorem J_grid = J + m (|X|² I − X Xᵀ) (Przemieniecki ch. 11,
//!   concentrated masses; any dynamics text). X and J are taken in the global frame:
//!   the caller rotates them from CID (J_basic = T J Tᵀ) or computes X for CID = −1.
//! * CONM1 (QRG CONM1): the symmetric 6×6 given by its lower triangle row by row,
//!   M11, M21, M22, M31, M32, M33, …, M66, used as is (the caller rotates it from CID).
//! * CMASS (QRG CMASS1/CMASS2): a scalar mass between two scalar dofs acts on their
//!   relative acceleration, giving `[m −m; −m m]`, or `[m]` when one terminal is grounded.

use super::beam::{rigid_link, symmetric_dmatrix};
use super::{ElementMatrices, Vec3};
use nalgebra::{DMatrix, Matrix3, SMatrix};

/// CONM2 at one grid: `mass`, c.g. `offset` from the grid (global), `inertia` =
/// [I11, I21, I22, I31, I32, I33] about the c.g. in the global frame, in card order.
/// Returns a zero stiffness and the 6×6 grid mass.
pub fn conm2(mass: f64, offset: Vec3, inertia: [f64; 6]) -> ElementMatrices {
    let [i11, i21, i22, i31, i32, i33] = inertia;
    let j = Matrix3::new(i11, -i21, -i31, -i21, i22, -i32, -i31, -i32, i33);
    let mut cg = SMatrix::<f64, 6, 6>::zeros();
    cg.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    cg.fixed_view_mut::<3, 3>(3, 3).copy_from(&j);
    let w = rigid_link(&offset);
    let m = w.transpose() * cg * w;
    ElementMatrices {
        dofs: ElementMatrices::six_per_node(1),
        k: DMatrix::zeros(6, 6),
        m: symmetric_dmatrix(&m),
    }
}

/// CONM1 at one grid from the 21 lower-triangle terms M11, M21, M22, M31, …, M66.
pub fn conm1(lower: &[f64; 21]) -> ElementMatrices {
    let mut m = DMatrix::zeros(6, 6);
    let mut idx = 0;
    for i in 0..6 {
        for j in 0..=i {
            m[(i, j)] = lower[idx];
            m[(j, i)] = lower[idx];
            idx += 1;
        }
    }
    ElementMatrices {
        dofs: ElementMatrices::six_per_node(1),
        k: DMatrix::zeros(6, 6),
        m,
    }
}

/// Scalar mass matrix over its scalar dofs: 2×2 `[m −m; −m m]` between two dofs,
/// 1×1 `[m]` when the second terminal is grounded.
pub fn scalar_mass(m: f64, has_second: bool) -> DMatrix<f64> {
    if has_second {
        DMatrix::from_row_slice(2, 2, &[m, -m, -m, m])
    } else {
        DMatrix::from_element(1, 1, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{DVector, Vector6};

    const INERTIA: [f64; 6] = [4.0, 0.3, 5.0, -0.2, 0.1, 6.0];

    #[test]
    fn conm2_total_mass_and_parallel_axis() {
        let (m, x) = (12.0, Vec3::new(0.5, -0.25, 1.5));
        let e = conm2(m, x, INERTIA);
        for i in 0..3 {
            assert_eq!(e.m[(i, i)], m);
        }
        // Hand-computed parallel-axis values about the grid.
        let (x1, x2, x3) = (x.x, x.y, x.z);
        assert_relative_eq!(
            e.m[(3, 3)],
            4.0 + m * (x2 * x2 + x3 * x3),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            e.m[(4, 4)],
            5.0 + m * (x1 * x1 + x3 * x3),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            e.m[(5, 5)],
            6.0 + m * (x1 * x1 + x2 * x2),
            max_relative = 1e-14
        );
        assert_relative_eq!(e.m[(4, 3)], -0.3 - m * x1 * x2, max_relative = 1e-14);
        assert_relative_eq!(e.m[(5, 3)], 0.2 - m * x1 * x3, max_relative = 1e-14);
        assert_relative_eq!(e.m[(5, 4)], -0.1 - m * x2 * x3, max_relative = 1e-14);
        // Static moment: force m·a_x at the c.g. gives moment X × F about the grid.
        assert_relative_eq!(e.m[(4, 0)], m * x3, max_relative = 1e-14);
        assert_relative_eq!(e.m[(5, 0)], -m * x2, max_relative = 1e-14);
        assert_relative_eq!(e.m[(3, 1)], -m * x3, max_relative = 1e-14);
        assert_eq!(e.m.transpose(), e.m);
        assert_eq!(e.k, DMatrix::zeros(6, 6));
    }

    #[test]
    fn conm2_rigid_body_kinetic_energy() {
        // 2T = m|v_cg|² + ωᵀ J ω with v_cg = v + ω × X, for any rigid motion (v, ω) of the grid.
        let (m, x) = (7.5, Vec3::new(-0.4, 0.9, 0.3));
        let e = conm2(m, x, INERTIA);
        let [i11, i21, i22, i31, i32, i33] = INERTIA;
        let j = Matrix3::new(i11, -i21, -i31, -i21, i22, -i32, -i31, -i32, i33);
        for (v, w) in [
            (Vec3::new(1.0, 0.0, 0.0), Vec3::zeros()),
            (Vec3::zeros(), Vec3::new(0.0, 0.0, 1.0)),
            (Vec3::new(0.3, -1.2, 0.7), Vec3::new(0.5, 0.8, -0.6)),
        ] {
            let q = DVector::from_row_slice(Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z).as_slice());
            let two_t = (q.transpose() * &e.m * &q)[0];
            let vcg = v + w.cross(&x);
            let want = m * vcg.norm_squared() + (w.transpose() * j * w)[0];
            assert_relative_eq!(two_t, want, max_relative = 1e-13);
        }
    }

    #[test]
    fn conm1_lower_triangle() {
        let lower: [f64; 21] = std::array::from_fn(|i| (i + 1) as f64);
        let e = conm1(&lower);
        assert_eq!(e.m[(0, 0)], 1.0);
        assert_eq!(e.m[(1, 0)], 2.0);
        assert_eq!(e.m[(0, 1)], 2.0);
        assert_eq!(e.m[(1, 1)], 3.0);
        assert_eq!(e.m[(2, 0)], 4.0);
        assert_eq!(e.m[(5, 4)], 20.0);
        assert_eq!(e.m[(5, 5)], 21.0);
        assert_eq!(e.m.transpose(), e.m);
    }

    #[test]
    fn scalar_mass_matrices() {
        assert_eq!(
            scalar_mass(2.0, true),
            DMatrix::from_row_slice(2, 2, &[2.0, -2.0, -2.0, 2.0])
        );
        assert_eq!(scalar_mass(2.0, false), DMatrix::from_element(1, 1, 2.0));
    }
}
