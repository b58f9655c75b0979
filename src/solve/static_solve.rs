//! Linear static solution K u = F of the constrained model (SOL 101 without loads from the deck),
//! and the static flexibility between load points and output points that the dynamic response
//! uses for its static start check and its residual-flexibility correction (docs/theory.md,
//! "Static solution and residual flexibility").
//!
//! K is assembled and reduced exactly as for the modes (same SPC set, same AUTOSPC), then factored
//! once with the modal solver's LDLᵀ ([`SymbolicPencil`] at shift σ = 0); every load case is one
//! right-hand side of the same factor.

use super::factor::{ShiftedFactor, SymbolicPencil};
use super::normal_modes::{rigid_body_vectors, Modes};
use super::{ModalError, ModalOptions};
use crate::fe::assembly::{assemble, Assembled, AssemblyOptions};
use crate::fe::dofs::{AssemblyError, DofMap};
use crate::model::Model;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::{Accum, Mat, MatRef, Par};
use nalgebra::Vector3;

/// What goes wrong in a static solution.
#[derive(Debug, thiserror::Error)]
pub enum StaticError {
    #[error(transparent)]
    Assembly(#[from] AssemblyError),
    #[error("load or output point {0} is not a grid of the model")]
    UnknownGrid(u32),
    #[error(
        "the stiffness is singular at grid {node} component {component}: the model is not \
         supported against rigid-body motion (a static solution needs SPCs)"
    )]
    Singular { node: u32, component: u8 },
    #[error("the modes do not belong to this model in its current state: {0}")]
    ModesMismatch(String),
    #[error(transparent)]
    Solver(#[from] ModalError),
}

/// A force at a grid, basic frame (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodalForce {
    pub node: u32,
    pub force: Vector3<f64>,
}

/// Static displacements of several load cases: reduced unknowns, one column per case.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    pub dofs: DofMap,
    pub columns: Mat<f64>,
}

impl StaticSolution {
    /// Displacement of load case `case` at grid `node`, basic frame [ux, uy, uz, rx, ry, rz].
    pub fn at(&self, case: usize, node: u32) -> Option<[f64; 6]> {
        grid_value(&self.dofs, self.columns.as_ref(), case, node)
    }
}

/// Column `case` of reduced values at grid `node`, basic frame.
fn grid_value(dofs: &DofMap, columns: MatRef<'_, f64>, case: usize, node: u32) -> Option<[f64; 6]> {
    let p = dofs.point_of(node).filter(|&p| p < dofs.n_grids)?;
    let col = columns
        .col(case)
        .try_as_col_major()
        .expect("owned matrices are column-major")
        .as_slice();
    Some(dofs.grid_displacement(p, col))
}

/// Solves K u = F for each load case (a set of nodal forces) of `model` under SPC set `spc_set`
/// (`None`: the case control's).
pub fn solve_static(
    model: &Model,
    spc_set: Option<u32>,
    cases: &[Vec<NodalForce>],
) -> Result<StaticSolution, StaticError> {
    let mut columns = Mat::<f64>::zeros(0, 0);
    let dofs = solve_cases(
        model,
        spc_set,
        cases,
        None,
        cases.len().max(1),
        &mut |_, _, u| {
            columns = u.to_owned();
            Ok(())
        },
    )?;
    Ok(StaticSolution { dofs, columns })
}

/// Receives a block of solutions: first case index, DOF map, reduced solutions (one column per
/// case).
type Visit<'a> = dyn FnMut(usize, &DofMap, MatRef<'_, f64>) -> Result<(), StaticError> + 'a;

/// Right-hand sides solved together: bounds the memory of many load cases on a large model.
const BLOCK: usize = 24;

/// Factors K once and hands the solutions of the cases to `visit` in blocks of `block` columns
/// (first case index, DOF map, reduced solutions); returns the DOF map.
fn solve_cases(
    model: &Model,
    spc_set: Option<u32>,
    cases: &[Vec<NodalForce>],
    modes: Option<&Modes>,
    block: usize,
    visit: &mut Visit<'_>,
) -> Result<DofMap, StaticError> {
    let assembled = assemble_supported(model, spc_set)?;
    let (k, m, dofs) = (&assembled.k, &assembled.m, assembled.dofs);
    let n = dofs.len();
    if let Some(modes) = modes {
        check_modes(modes, &dofs, k)?;
    }
    let pencil = stiffness_pencil(k, m)?;
    let factor = factor_stiffness(&pencil, k, m, &dofs)?;
    let mut terms = Vec::new();
    for (b, chunk) in cases.chunks(block).enumerate() {
        // Generalised forces: the work of f through the basic translations of the grid.
        let mut rhs = Mat::<f64>::zeros(n, chunk.len());
        for (c, case) in chunk.iter().enumerate() {
            for load in case {
                let p = dofs
                    .point_of(load.node)
                    .filter(|&p| p < dofs.n_grids)
                    .ok_or(StaticError::UnknownGrid(load.node))?;
                for e in 0..3 {
                    terms.clear();
                    dofs.expand_basic(p, e, &mut terms);
                    for &(r, a) in &terms {
                        rhs[(r, c)] += a * load.force[e];
                    }
                }
            }
        }
        factor.solve_in_place(rhs.as_mut(), Par::Seq);
        visit(b * block, &dofs, rhs.as_ref())?;
    }
    Ok(dofs)
}

/// K and M reduced as for the modes (same SPC set, same AUTOSPC; mass as PARAM,COUPMASS says).
fn assemble_supported(model: &Model, spc_set: Option<u32>) -> Result<Assembled, StaticError> {
    Ok(assemble(
        model,
        &AssemblyOptions {
            spc_set,
            mass: None,
        },
    )?)
}

/// The symbolic analysis of K (and M's pattern) with the modal solver's default ordering.
fn stiffness_pencil(
    k: &faer::sparse::SparseColMat<usize, f64>,
    m: &faer::sparse::SparseColMat<usize, f64>,
) -> Result<SymbolicPencil, StaticError> {
    let defaults = ModalOptions::default();
    Ok(SymbolicPencil::new(
        k.as_ref(),
        m.as_ref(),
        defaults.ordering,
        defaults.metis_min_dofs,
    )?)
}

/// LDLᵀ of K (shift 0); a zero or negative pivot names the unsupported component.
fn factor_stiffness<'a>(
    pencil: &'a SymbolicPencil,
    k: &faer::sparse::SparseColMat<usize, f64>,
    m: &faer::sparse::SparseColMat<usize, f64>,
    dofs: &DofMap,
) -> Result<ShiftedFactor<'a>, StaticError> {
    let singular = |dof: usize| {
        let (node, component) = dofs.describe(dof);
        StaticError::Singular { node, component }
    };
    let factor = match pencil.factor(k.as_ref(), m.as_ref(), 0.0, Par::Seq) {
        Ok(f) => f,
        Err(ModalError::Singular { dof, .. }) => return Err(singular(dof)),
        Err(e) => return Err(e.into()),
    };
    let (pivot, dof) = factor.min_pivot();
    if pivot <= ModalOptions::default().pivot_tolerance {
        return Err(singular(dof));
    }
    Ok(factor)
}

/// Static deflection of `model` under SPC set `spc_set` (`None`: the case control's) under its
/// own weight in gravity `g` (basic, m/s²): K u = M T g with T the rigid translations, the
/// consistent (or lumped, as PARAM,COUPMASS says) gravity load of a GRAV card.
pub fn solve_gravity(
    model: &Model,
    spc_set: Option<u32>,
    g: Vector3<f64>,
) -> Result<StaticSolution, StaticError> {
    let assembled = assemble_supported(model, spc_set)?;
    let (k, m, dofs) = (&assembled.k, &assembled.m, assembled.dofs);
    let pencil = stiffness_pencil(k, m)?;
    let factor = factor_stiffness(&pencil, k, m, &dofs)?;
    let rigid = rigid_body_vectors(model, &dofs);
    let field = Mat::from_fn(dofs.len(), 1, |r, _| {
        (0..3).map(|d| rigid[r][d] * g[d]).sum::<f64>()
    });
    let mut columns = Mat::<f64>::zeros(dofs.len(), 1);
    sparse_dense_matmul(
        columns.as_mut(),
        Accum::Replace,
        m.as_ref(),
        field.as_ref(),
        1.0,
        Par::Seq,
    );
    factor.solve_in_place(columns.as_mut(), Par::Seq);
    Ok(StaticSolution { dofs, columns })
}

/// The modes must have been computed on the same reduced unknowns and stiffness: same DOF count
/// and grids, and the lowest elastic mode's φᵀKφ equal to its eigenvalue (unit generalised mass),
/// which fails when the posture changed after `run_modal`.
fn check_modes(
    modes: &Modes,
    dofs: &DofMap,
    k: &faer::sparse::SparseColMat<usize, f64>,
) -> Result<(), StaticError> {
    if modes.n_dof != dofs.len() || modes.dofs.points != dofs.points {
        return Err(StaticError::ModesMismatch(format!(
            "{} unknowns in the modes, {} in the model",
            modes.n_dof,
            dofs.len()
        )));
    }
    let Some(i) = modes.eigenvalues.iter().position(|&l| l > 0.0) else {
        return Ok(());
    };
    let phi = modes.solution.vectors.col(i).as_mat();
    let mut kphi = Mat::<f64>::zeros(dofs.len(), 1);
    sparse_dense_matmul(
        kphi.as_mut(),
        Accum::Replace,
        k.as_ref(),
        phi,
        1.0,
        Par::Seq,
    );
    let rayleigh: f64 = (0..dofs.len()).map(|r| phi[(r, 0)] * kphi[(r, 0)]).sum();
    let lambda = modes.eigenvalues[i];
    if (rayleigh / lambda - 1.0).abs() > 1e-6 {
        return Err(StaticError::ModesMismatch(format!(
            "mode {}: φᵀKφ = {rayleigh:e} but λ = {lambda:e} (posture or properties changed \
             since run_modal?)",
            i + 1
        )));
    }
    Ok(())
}

/// Static flexibility between load points and outputs: the displacement at each output (basic
/// X Y Z) under a unit force at each load point in each basic direction.
#[derive(Debug, Clone, PartialEq)]
pub struct Flexibility {
    pub loads: Vec<u32>,
    pub outputs: Vec<u32>,
    /// 3·outputs × 3·loads, column-major: entry (3o + d, 3l + e) is u_d at output o for a unit
    /// force in direction e at load point l.
    pub values: Vec<f64>,
}

impl Flexibility {
    /// Solves the 3·loads unit cases of `model` under the SPC set the modes were computed with,
    /// after checking that `modes` belong to the model as it is.
    pub fn new(
        model: &Model,
        modes: &Modes,
        loads: &[u32],
        outputs: &[u32],
    ) -> Result<Self, StaticError> {
        let cases: Vec<Vec<NodalForce>> = loads
            .iter()
            .flat_map(|&node| {
                (0..3).map(move |e| {
                    vec![NodalForce {
                        node,
                        force: Vector3::ith(e, 1.0),
                    }]
                })
            })
            .collect();
        let rows = 3 * outputs.len();
        let mut values = vec![0.0; rows * cases.len()];
        solve_cases(
            model,
            modes.dofs.report.spc_set,
            &cases,
            Some(modes),
            BLOCK,
            &mut |first, dofs, u| {
                for c in 0..u.ncols() {
                    for (o, &id) in outputs.iter().enumerate() {
                        let v = grid_value(dofs, u, c, id).ok_or(StaticError::UnknownGrid(id))?;
                        let at = (first + c) * rows + 3 * o;
                        values[at..at + 3].copy_from_slice(&v[..3]);
                    }
                }
                Ok(())
            },
        )?;
        Ok(Flexibility {
            loads: loads.to_vec(),
            outputs: outputs.to_vec(),
            values,
        })
    }

    /// Entry (3o + d, 3l + e).
    pub fn get(&self, row: usize, col: usize) -> f64 {
        self.values[col * 3 * self.outputs.len() + row]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::bdf::read_text;
    use std::path::Path;

    /// Two springs in series, k1 to ground and k2 between grids 1 and 2, Y only: the flexibility
    /// matrix is [[1/k1, 1/k1], [1/k1, 1/k1 + 1/k2]].
    #[test]
    fn series_springs_flexibility() {
        let deck = "SOL 101\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nGRID,2,,1.,0.,0.,,13456\n\
                    CELAS2,10,400.,1,2\nCELAS2,11,100.,1,2,2,2\nCONM2,20,1,,1.\nCONM2,21,2,,1.\n\
                    ENDDATA\n";
        let model = read_text(Path::new("springs.bdf"), deck).unwrap().model;
        let cases = vec![
            vec![NodalForce {
                node: 1,
                force: Vector3::new(0.0, 1.0, 0.0),
            }],
            vec![NodalForce {
                node: 2,
                force: Vector3::new(0.0, 3.0, 0.0),
            }],
        ];
        let s = solve_static(&model, None, &cases).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-14 * b.abs();
        assert!(close(s.at(0, 1).unwrap()[1], 1.0 / 400.0));
        assert!(close(s.at(0, 2).unwrap()[1], 1.0 / 400.0));
        assert!(close(s.at(1, 1).unwrap()[1], 3.0 / 400.0));
        assert!(close(s.at(1, 2).unwrap()[1], 3.0 / 400.0 + 3.0 / 100.0));
        // Solved one case per block: the same columns, handed over with their case index.
        let mut seen = Vec::new();
        solve_cases(&model, None, &cases, None, 1, &mut |first, dofs, u| {
            seen.push((first, grid_value(dofs, u, 0, 2).unwrap()[1]));
            Ok(())
        })
        .unwrap();
        assert_eq!(
            seen,
            vec![(0, s.at(0, 2).unwrap()[1]), (1, s.at(1, 2).unwrap()[1])]
        );
        assert!(matches!(
            solve_static(
                &model,
                None,
                &[vec![NodalForce {
                    node: 9,
                    force: Vector3::zeros()
                }]]
            ),
            Err(StaticError::UnknownGrid(9))
        ));
    }

    #[test]
    fn unsupported_model_is_an_error() {
        let deck = "SOL 101\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,13456\nGRID,2,,1.,0.,0.,,13456\n\
                    CELAS2,11,100.,1,2,2,2\nCONM2,20,1,,1.\nCONM2,21,2,,1.\nENDDATA\n";
        let model = read_text(Path::new("free.bdf"), deck).unwrap().model;
        let load = vec![vec![NodalForce {
            node: 2,
            force: Vector3::new(0.0, 1.0, 0.0),
        }]];
        let e = solve_static(&model, None, &load).unwrap_err();
        assert!(
            matches!(e, StaticError::Singular { component: 2, .. }),
            "{e}"
        );
    }
}
