//! Normal modes of a model (SOL 103): assembly, the EIGRL/EIGR selection, the sparse
//! eigen-solution, and the results mapped back to grids.

use super::block_product::symmetric_times;
use super::{solve_modes, ModalError, ModalOptions, ModalProgress, ModalSolution};
use crate::fe::assembly::{assemble, Assembled, AssemblyOptions};
use crate::fe::dofs::{AssemblyError, DofMap};
use crate::model::Model;
use faer::sparse::SparseColMat;
use faer::Par;
use std::f64::consts::PI;

#[derive(Debug, thiserror::Error)]
pub enum ModesError {
    #[error(transparent)]
    Assembly(#[from] AssemblyError),
    #[error("METHOD = {0} selects no EIGRL or EIGR card")]
    MissingMethod(u32),
    #[error("no mode count given and the deck selects no EIGRL/EIGR: pass a count")]
    NoSelection,
    #[error("the model is singular: grid {node} component {component} is unrestrained (a mechanism, or a missing support with a positive shift); {detail}")]
    Mechanism {
        node: u32,
        component: u8,
        detail: String,
    },
    #[error(transparent)]
    Solver(ModalError),
}

/// What the user asks for; unset fields come from the deck's EIGRL/EIGR.
#[derive(Debug, Clone, Default)]
pub struct ModesRequest {
    pub count: Option<usize>,
    /// Frequency range in Hz.
    pub range_hz: (Option<f64>, Option<f64>),
    pub assembly: AssemblyOptions,
    /// Set by the caller to stop the solve (Ctrl-C in the REPL).
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// Modes of a model, unit generalised mass.
#[derive(Debug, Clone)]
pub struct Modes {
    pub eigenvalues: Vec<f64>,
    pub frequencies_hz: Vec<f64>,
    pub generalized_mass: Vec<f64>,
    /// Effective mass of each mode per basic direction (Tx, Ty, Tz, Rx, Ry, Rz about the origin).
    pub effective_mass: Vec<[f64; 6]>,
    /// Reduced eigenvectors (one column per mode).
    pub solution: ModalSolution,
    pub dofs: DofMap,
    /// Free unknowns of the eigenproblem.
    pub n_dof: usize,
    pub dropped_mass: f64,
    /// Leading modes identified as geometric rigid-body motions (λ = 0; see
    /// `deflate_rigid_body_modes`).
    pub rigid_body_modes: usize,
}

impl Modes {
    /// Mode `i` (0-based) at every grid in basic: [ux, uy, uz, rx, ry, rz].
    pub fn shape(&self, i: usize) -> Vec<[f64; 6]> {
        self.dofs.grid_displacements(&self.vector(i))
    }

    /// Mode `i` (0-based) at grid `node` in basic, `None` for an unknown grid.
    pub fn shape_at(&self, i: usize, node: u32) -> Option<[f64; 6]> {
        let p = self
            .dofs
            .point_of(node)
            .filter(|&p| p < self.dofs.n_grids)?;
        Some(self.dofs.grid_displacement(p, &self.vector(i)))
    }

    fn vector(&self, i: usize) -> Vec<f64> {
        self.solution.vectors.col(i).iter().copied().collect()
    }

    /// Modal assurance criterion between these modes and `other` (same grids by id), on the
    /// grid translations in basic: MAC_ij = (φᵢ·ψⱼ)² / ((φᵢ·φᵢ)(ψⱼ·ψⱼ)).
    pub fn mac(&self, other: &Modes) -> Vec<Vec<f64>> {
        let common: Vec<(usize, usize)> = self.dofs.points[..self.dofs.n_grids]
            .iter()
            .enumerate()
            .filter_map(|(p, id)| {
                other
                    .dofs
                    .point_of(*id)
                    .filter(|&q| q < other.dofs.n_grids)
                    .map(|q| (p, q))
            })
            .collect();
        let translations =
            |m: &Modes, i: usize, pick: &dyn Fn(&(usize, usize)) -> usize| -> Vec<f64> {
                let v = m.vector(i);
                common
                    .iter()
                    .flat_map(|c| {
                        let d = m.dofs.grid_displacement(pick(c), &v);
                        [d[0], d[1], d[2]]
                    })
                    .collect()
            };
        let a: Vec<Vec<f64>> = (0..self.eigenvalues.len())
            .map(|i| translations(self, i, &|c| c.0))
            .collect();
        let b: Vec<Vec<f64>> = (0..other.eigenvalues.len())
            .map(|j| translations(other, j, &|c| c.1))
            .collect();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
        a.iter()
            .map(|x| {
                b.iter()
                    .map(|y| {
                        let d = dot(x, x) * dot(y, y);
                        if d > 0.0 {
                            dot(x, y).powi(2) / d
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// EIGR with one of the tridiagonal methods (GIV, MGIV, HOU, MHOU, AGIV, AHOU). These compute
/// all eigenvalues, and when ND is given (> 0) the lowest ND eigenvectors, F1 and F2 being
/// ignored (MSC QRG, EIGR: field table "GIV, MGIV, HOU, or MHOU — F1, F2: If ND is not blank,
/// F1 and F2 are ignored"; remark 10: "All tridiagonal methods compute all eigenvalues, and
/// the number of eigenvectors specified by the Fi and Nd fields"; remark 13 for AGIV/AHOU).
fn eigr_is_tridiagonal(e: &crate::model::Eigr) -> bool {
    e.method.as_deref().is_some_and(|m| {
        ["GIV", "MGIV", "HOU", "MHOU", "AGIV", "AHOU"]
            .iter()
            .any(|t| m.trim().eq_ignore_ascii_case(t))
    })
}

/// Mode count and frequency range (Hz) from the deck's EIGRL/EIGR.
type DeckSelection = (Option<usize>, (Option<f64>, Option<f64>));

/// The eigenvalue method the deck selects (METHOD = n, or the only EIGRL/EIGR).
fn deck_selection(model: &Model) -> Result<DeckSelection, ModesError> {
    let from_eigrl = |e: &crate::model::Eigrl| (e.nd.map(|n| n as usize), (e.v1, e.v2));
    let from_eigr = |e: &crate::model::Eigr| {
        let nd = e.nd.filter(|&n| n > 0).map(|n| n as usize);
        if nd.is_some() && eigr_is_tridiagonal(e) {
            (nd, (None, None))
        } else {
            (nd, (e.f1, e.f2))
        }
    };
    match model.method_selection() {
        Some(id) => {
            if let Some(e) = model.eigrls.get(id) {
                Ok(from_eigrl(e))
            } else if let Some(e) = model.eigrs.get(id) {
                Ok(from_eigr(e))
            } else {
                Err(ModesError::MissingMethod(id))
            }
        }
        None => match (model.eigrls.as_slice(), model.eigrs.as_slice()) {
            ([e], []) => Ok(from_eigrl(e)),
            ([], [e]) => Ok(from_eigr(e)),
            _ => Ok((None, (None, None))),
        },
    }
}

/// Rigid-body motions of the reduced unknowns: six columns (Tx … Rz about the basic origin).
pub(crate) fn rigid_body_vectors(model: &Model, dofs: &DofMap) -> Vec<[f64; 6]> {
    let mut out = vec![[0.0; 6]; dofs.len()];
    for (r, row) in out.iter_mut().enumerate() {
        let p = dofs.owner_point(r);
        if p >= dofs.n_grids {
            continue;
        }
        let node = &model.nodes.as_slice()[p];
        let x = node.position;
        let t = model.displacement_axes(node.id).expect("resolved");
        let (_, comp) = dofs.describe(r);
        let slot = comp as usize - 1;
        // CD direction of this component in basic.
        let dir = t.column(slot % 3).into_owned();
        for (j, v) in row.iter_mut().enumerate() {
            // Rigid motion j at x: translation e_j, or rotation e_(j-3) × x (rotations: e_(j-3)).
            let motion_t = if j < 3 {
                nalgebra::Vector3::ith(j, 1.0)
            } else {
                nalgebra::Vector3::<f64>::ith(j - 3, 1.0).cross(&x)
            };
            let motion_r = if j < 3 {
                nalgebra::Vector3::zeros()
            } else {
                nalgebra::Vector3::ith(j - 3, 1.0)
            };
            *v = if slot < 3 {
                dir.dot(&motion_t)
            } else {
                dir.dot(&motion_r)
            };
        }
    }
    out
}

/// Normal modes of `model`: the deck's EIGRL/EIGR unless `request` says otherwise.
pub fn normal_modes(
    model: &Model,
    request: &ModesRequest,
    progress: &dyn Fn(ModalProgress),
) -> Result<Modes, ModesError> {
    let (deck_count, deck_range) = deck_selection(model)?;
    let count = request.count.or(deck_count);
    let range_hz = (
        request.range_hz.0.or(deck_range.0),
        request.range_hz.1.or(deck_range.1),
    );
    if count.is_none() && range_hz.1.is_none() {
        return Err(ModesError::NoSelection);
    }
    let to_lambda = |f: Option<f64>| f.map(|f| (2.0 * PI * f).powi(2));
    let Assembled {
        k,
        m,
        dofs,
        dropped_mass,
        ..
    } = assemble(model, &request.assembly)?;
    let opts = ModalOptions {
        count,
        range: (
            to_lambda(range_hz.0.filter(|&f| f > 0.0)),
            to_lambda(range_hz.1),
        ),
        cancel: request.cancel.clone(),
        ..Default::default()
    };
    let mut solution = solve_modes(&k, &m, &opts, progress).map_err(|e| match e {
        ModalError::Singular { dof, shift, pivot } => {
            let (node, component) = dofs.describe(dof);
            ModesError::Mechanism {
                node,
                component,
                detail: format!("zero pivot {pivot:e} of K − σM at σ = {shift:e}"),
            }
        }
        other => ModesError::Solver(other),
    })?;
    let n_modes = solution.eigenvalues.len();
    let rigid = rigid_body_vectors(model, &dofs);
    let rigid_body_modes = deflate_rigid_body_modes(&k, &m, &rigid, &mut solution);
    // M·Φ in one pass over M per panel of modes (a column at a time read M once per mode)
    let mphi = symmetric_times(m.as_ref(), solution.vectors.as_ref(), Par::Seq);
    let generalized_mass: Vec<f64> = (0..n_modes)
        .map(|i| solution.vectors.col(i).transpose() * mphi.col(i))
        .collect();
    let effective_mass: Vec<[f64; 6]> = (0..n_modes)
        .map(|i| {
            let mut gamma = [0.0; 6];
            for (row, &mp) in rigid.iter().zip(mphi.col(i).iter()) {
                for j in 0..6 {
                    gamma[j] += mp * row[j];
                }
            }
            gamma.map(|g| g * g)
        })
        .collect();
    Ok(Modes {
        frequencies_hz: solution
            .eigenvalues
            .iter()
            .map(|&l| l.signum() * l.abs().sqrt() / (2.0 * PI))
            .collect(),
        eigenvalues: solution.eigenvalues.clone(),
        generalized_mass,
        effective_mass,
        n_dof: dofs.len(),
        solution,
        dofs,
        dropped_mass,
        rigid_body_modes,
    })
}

/// Rigid-body deflation. A K assembled in floating point annihilates the rigid motions only to
/// its rounding, so computed rigid-body modes come out at |λ| ≈ ε|φ|ᵀ|K||φ|, not 0 (1.6e-6 of
/// f₇ on an unsupported box girder). The geometric rigid motions R (translations, rotations
/// about the origin) that K annihilates to that rounding, column by column, are exact null
/// vectors of the exact K; a computed mode lying in their span (M-norm of the remainder below
/// 1e-6) is replaced by its projection there, M-orthonormalised, with λ = 0. Returns how many.
/// A mechanism or a supported model has no such columns (or its modes lie outside their span)
/// and is left as computed.
fn deflate_rigid_body_modes(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    rigid: &[[f64; 6]],
    solution: &mut ModalSolution,
) -> usize {
    let n = rigid.len();
    // K·R and |K|·|R| for the six motions in one pass over K (K symmetric, both
    // triangles stored: column j gives row j)
    let (mut kr, mut kr_abs) = (vec![[0.0; 6]; n], vec![[0.0; 6]; n]);
    let ka = k.as_ref();
    for j in 0..n {
        let (out, out_abs) = (&mut kr[j], &mut kr_abs[j]);
        for (&i, &v) in ka.row_idx_of_col_raw(j).iter().zip(ka.val_of_col(j)) {
            for c in 0..6 {
                out[c] += v * rigid[i][c];
                out_abs[c] += (v * rigid[i][c]).abs();
            }
        }
    }
    let inf = |v: &[f64]| v.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let column = |rows: &[[f64; 6]], c: usize| rows.iter().map(|row| row[c]).collect::<Vec<f64>>();
    let null: Vec<Vec<f64>> = (0..6)
        .filter(|&c| {
            let scale = inf(&column(&kr_abs, c));
            inf(&column(rigid, c)) > 0.0 && inf(&column(&kr, c)) <= 1e3 * f64::EPSILON * scale
        })
        .map(|c| column(rigid, c))
        .collect();
    if null.is_empty() {
        return 0;
    }
    // An M-orthonormal basis Q of their span (massless directions dropped).
    let r = faer::Mat::from_fn(n, null.len(), |i, c| null[c][i]);
    let mr_block = symmetric_times(m.as_ref(), r.as_ref(), Par::Seq);
    let mr: Vec<Vec<f64>> = (0..null.len())
        .map(|c| mr_block.col(c).iter().copied().collect())
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let p = null.len();
    let gram = nalgebra::DMatrix::from_fn(p, p, |i, j| dot(&null[i], &mr[j]));
    let eig = nalgebra::SymmetricEigen::new(gram);
    let largest = eig.eigenvalues.max();
    let keep: Vec<usize> = (0..p)
        .filter(|&i| eig.eigenvalues[i] > 1e-12 * largest)
        .collect();
    let basis = |cols: &[Vec<f64>]| -> Vec<Vec<f64>> {
        keep.iter()
            .map(|&c| {
                let w = eig.eigenvalues[c].sqrt();
                (0..n)
                    .map(|r| {
                        (0..p)
                            .map(|i| cols[i][r] * eig.eigenvectors[(i, c)])
                            .sum::<f64>()
                            / w
                    })
                    .collect()
            })
            .collect()
    };
    let (q, mq) = (basis(&null), basis(&mr));
    // The leading computed modes that lie in span(Q): their coordinates C = QᵀMφ.
    let mut coordinates: Vec<Vec<f64>> = Vec::new();
    for i in 0..solution.eigenvalues.len().min(q.len()) {
        let phi: Vec<f64> = (0..n).map(|r| solution.vectors[(r, i)]).collect();
        let c: Vec<f64> = mq.iter().map(|col| dot(col, &phi)).collect();
        let outside = 1.0 - c.iter().map(|x| x * x).sum::<f64>();
        if outside > 1e-12 {
            break;
        }
        coordinates.push(c);
    }
    let count = coordinates.len();
    if count == 0 {
        return 0;
    }
    // Φ = Q C (CᵀC)^(-1/2): the projections, M-orthonormal.
    let c = nalgebra::DMatrix::from_fn(q.len(), count, |a, b| coordinates[b][a]);
    let ctc = c.transpose() * &c;
    let e = nalgebra::SymmetricEigen::new(ctc);
    let inv_sqrt = &e.eigenvectors
        * nalgebra::DMatrix::from_diagonal(&e.eigenvalues.map(|l| 1.0 / l.sqrt()))
        * e.eigenvectors.transpose();
    let c = c * inv_sqrt;
    for i in 0..count {
        for r in 0..n {
            solution.vectors[(r, i)] = (0..q.len()).map(|a| q[a][r] * c[(a, i)]).sum();
        }
        solution.eigenvalues[i] = 0.0;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::bdf::read_text;
    use std::path::Path;

    fn selection(eigen: &str) -> DeckSelection {
        let deck = format!("SOL 103\nCEND\nMETHOD = 10\nBEGIN BULK\n{eigen}\nENDDATA\n");
        let model = read_text(Path::new("eigr.bdf"), &deck).unwrap().model;
        deck_selection(&model).unwrap()
    }

    #[test]
    fn tridiagonal_eigr_takes_nd_and_ignores_the_range() {
        // PT145's card: GIV, F1 = 0, F2 = 0.1 Hz, ND = 6 -> the lowest 6 modes, any frequency.
        for m in ["GIV", "MGIV", "HOU", "MHOU", "AGIV", "AHOU"] {
            let card = format!("EIGR,10,{m},0.,0.1,,6");
            assert_eq!(selection(&card), (Some(6), (None, None)), "{m}");
        }
        // ND blank or 0: eigenvectors in F1..F2.
        assert_eq!(
            selection("EIGR,10,GIV,0.,100."),
            (None, (Some(0.0), Some(100.0)))
        );
        assert_eq!(
            selection("EIGR,10,MHOU,1.,100.,,0"),
            (None, (Some(1.0), Some(100.0)))
        );
        // Other methods keep both.
        assert_eq!(
            selection("EIGR,10,SINV,0.,100.,,6"),
            (Some(6), (Some(0.0), Some(100.0)))
        );
        assert_eq!(
            selection("EIGRL,10,0.,100.,6"),
            (Some(6), (Some(0.0), Some(100.0)))
        );
    }
}
