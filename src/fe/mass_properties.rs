//! Rigid-body mass properties (what Nastran's grid point weight generator reports): total
//! mass and centre of gravity from the element mass matrices, WTMASS applied.

use super::element_data::contribution;
use super::MassKind;
use crate::model::{Element, Model};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};

/// Mass per translational direction, centre of gravity, and the 6×6 rigid-body mass about the
/// basic origin.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Mass seen by a rigid translation along x, y, z (equal unless scalar masses act on
    /// single components).
    pub mass: [f64; 3],
    /// Centre of gravity in basic (from the x, y, z translational masses).
    pub cg: [f64; 3],
    /// Rigid-body mass matrix Dᵀ M D about the origin (D: rigid-body modes).
    pub rigid_body: Matrix6<f64>,
}

/// Rigid-body rows for a basic-frame component `k` of a grid at `x`: u = u₀ + θ × x.
fn rigid_row(x: &Vector3<f64>, k: usize) -> SMatrix<f64, 1, 6> {
    let mut d = SMatrix::<f64, 1, 6>::zeros();
    if k < 3 {
        d[k] = 1.0;
        // (θ × x)_k = Σ_j ε_kjl θ_j x_l
        let cross = [[0.0, x.z, -x.y], [-x.z, 0.0, x.x], [x.y, -x.x, 0.0]];
        for j in 0..3 {
            d[3 + j] = cross[k][j];
        }
    } else {
        d[k] = 1.0;
    }
    d
}

/// Mass properties of `model` with its own mass formulation; elements whose data is refused
/// by the element routines are skipped (the assembly reports them).
pub fn mass_properties(model: &Model) -> MassProperties {
    mass_properties_of(model, |_| true)
}

/// Mass properties of the elements (structural and mass) for which `include` holds: a body of
/// the mechanism, for instance.
pub fn mass_properties_of(model: &Model, include: impl Fn(&Element) -> bool) -> MassProperties {
    let kind = if model.coupled_mass() {
        MassKind::Coupled
    } else {
        MassKind::Lumped
    };
    let mut mr = Matrix6::zeros();
    for e in model
        .elements
        .iter()
        .chain(&model.masses)
        .filter(|e| include(e))
    {
        let Ok(Some(c)) = contribution(model, e, kind) else {
            continue;
        };
        let n = c.matrices.dofs.len();
        let mut d = nalgebra::DMatrix::zeros(n, 6);
        for (i, &(local, comp)) in c.matrices.dofs.iter().enumerate() {
            let id = c.nodes[local];
            let Some(node) = model.nodes.get(id) else {
                continue; // scalar point: no rigid-body motion
            };
            let row = if c.cd_components {
                // Component `comp` of the CD frame: its direction in basic is column comp%3.
                let t: Matrix3<f64> = model.displacement_axes(id).expect("resolved");
                let base = comp as usize / 3 * 3;
                (0..3).fold(SMatrix::<f64, 1, 6>::zeros(), |acc, r| {
                    acc + rigid_row(&node.position, base + r) * t[(r, comp as usize % 3)]
                })
            } else {
                rigid_row(&node.position, comp as usize)
            };
            d.row_mut(i).copy_from(&row);
        }
        let m = d.transpose() * &c.matrices.m * &d;
        mr += Matrix6::from_iterator(m.iter().copied());
    }
    mr *= model.wtmass();
    let mass = [mr[(0, 0)], mr[(1, 1)], mr[(2, 2)]];
    // Translation–rotation block: m·(−[c×]) per direction (the GPWG relations).
    let safe = |m: f64| if m != 0.0 { m } else { f64::NAN };
    let cg = [
        mr[(1, 5)] / safe(mass[1]),
        mr[(2, 3)] / safe(mass[2]),
        mr[(0, 4)] / safe(mass[0]),
    ];
    MassProperties {
        mass,
        cg,
        rigid_body: mr,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::element::Conm2;
    use crate::model::{ElementKind, Node};

    #[test]
    fn point_masses_give_total_and_centre_of_gravity() {
        let mut m = Model::default();
        m.nodes.insert(Node::basic(1, [1.0, 2.0, 3.0])).unwrap();
        m.nodes.insert(Node::basic(2, [3.0, -2.0, 1.0])).unwrap();
        for (id, node, mass, offset) in [(10, 1, 2.0, [0.0; 3]), (11, 2, 6.0, [1.0, 0.0, 0.0])] {
            m.masses
                .insert(Element {
                    id,
                    kind: ElementKind::Conm2(Conm2 {
                        node,
                        cid: 0,
                        mass,
                        offset,
                        inertia: [0.0; 6],
                    }),
                })
                .unwrap();
        }
        let p = mass_properties(&m);
        assert!(p.mass.iter().all(|&x| (x - 8.0).abs() < 1e-12));
        // (2·(1,2,3) + 6·(4,−2,1)) / 8
        let expect = [26.0 / 8.0, -8.0 / 8.0, 12.0 / 8.0];
        for (got, want) in p.cg.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{:?}", p.cg);
        }
    }
}
