//! Component modes of one flexible body of the floating-frame multibody model (docs/theory.md,
//! "Flexible multibody"): the body's mesh clamped at its frame's origin (its proximal hinge grid,
//! all six components) and reduced to a Ritz basis Ψ of
//!
//! - fixed-interface normal modes (Craig–Bampton's), and
//! - static shapes K⁻¹F: unit in-plane forces at the interface grids (the pins of the joints and
//!   cylinders the body carries; Craig–Bampton's constraint modes of a statically determinate
//!   interface) and the body's own inertia loads M·T of unit in-plane frame accelerations and
//!   M·e_θ of unit angular acceleration, which carry gravity,
//!
//! orthonormalised with M and diagonalised with K (ΨᵀMΨ = I, ΨᵀKΨ = diag ω²). The static
//! shapes make the static deflection under pin forces and gravity exact within the basis.
//!
//! The floating frame's inertia is carried by the Gram matrix G = SᵀMS of
//! S = [T₁ T₂ T₃, e_θ, e_c, Ψ, ZΨ, Z²Ψ]: unit translations T, the unit rotation about the pin
//! axis n through the origin e_θ (translations n × (x − o), rotations n), the centripetal field
//! e_c (translations n × (n × (x − o)), rotations 0), and Z, which applies n× to every grid's
//! translation and rotation (the frame's rotation carried through the deformation).

use super::factor::SymbolicPencil;
use super::{solve_modes_with, ModalError, ModalOptions};
use crate::fe::assembly::{assemble, AssemblyOptions};
use crate::fe::dofs::{AssemblyError, DofMap};
use crate::model::{Components, Model, SpcCard};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::{Accum, Mat, Par};
use nalgebra::{DMatrix, Matrix3xX, SymmetricEigen, Vector3};

/// What stops a component-mode reduction.
#[derive(Debug, thiserror::Error)]
pub enum ComponentError {
    #[error(transparent)]
    Assembly(#[from] AssemblyError),
    #[error(transparent)]
    Solver(#[from] ModalError),
    #[error(
        "held at {support}, the body is still free to move at grid {node} component \
         {component} (a part not connected to its hinge or supports?)"
    )]
    Mechanism {
        support: String,
        node: u32,
        component: u8,
    },
    #[error("grid {0} is not a grid of the body")]
    UnknownGrid(u32),
}

/// How the body is held while its modes are computed.
#[derive(Debug, Clone, PartialEq)]
pub enum Clamp {
    /// One grid in all six components, the frame's origin (a boom's proximal hinge).
    Grid(u32),
    /// The body's own SPCs (set `spc_set`, None: the case control's) — the fixed ground, whose
    /// frame does not move; `origin` is the grid the frame is measured from.
    Supports { spc_set: Option<u32>, origin: u32 },
}

impl Clamp {
    fn origin(&self) -> u32 {
        match self {
            Clamp::Grid(g) | Clamp::Supports { origin: g, .. } => *g,
        }
    }

    fn describe(&self) -> String {
        match self {
            Clamp::Grid(g) => format!("grid {g}"),
            Clamp::Supports { .. } => "its SPCs".into(),
        }
    }
}

/// What to reduce.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentRequest {
    pub clamp: Clamp,
    /// Unit normal of the motion plane (the pin axis).
    pub axis: Vector3<f64>,
    /// Grids loaded by joints and cylinders.
    pub interface: Vec<u32>,
    /// Fixed-interface normal modes kept.
    pub modes: usize,
    /// No Ritz vectors at all: the body stays rigid (its mass and inertia only).
    pub rigid: bool,
}

/// The reduced body: its Ritz basis and the inertia invariants of its floating frame.
#[derive(Debug, Clone)]
pub struct ComponentModes {
    /// Position of the clamped grid (the frame's origin), basic.
    pub origin: Vector3<f64>,
    /// ω² of the Ritz vectors, ascending.
    pub eigenvalues: Vec<f64>,
    /// G = SᵀMS, S = [T₁ T₂ T₃, e_θ, e_c, Ψ, ZΨ, Z²Ψ] (see the module documentation).
    pub gram: DMatrix<f64>,
    /// Frequencies (Hz) of the fixed-interface normal modes computed for the basis.
    pub normal_mode_hz: Vec<f64>,
    dofs: DofMap,
    vectors: Mat<f64>,
}

/// Columns of S in [`ComponentModes::gram`].
pub mod gram_index {
    /// First of the three unit translations.
    pub const TRANSLATION: usize = 0;
    pub const ROTATION: usize = 3;
    pub const CENTRIPETAL: usize = 4;
    /// First Ritz vector; then Ψ (n), ZΨ (n), Z²Ψ (n).
    pub const MODES: usize = 5;
}

impl ComponentModes {
    /// Number of Ritz vectors.
    pub fn count(&self) -> usize {
        self.eigenvalues.len()
    }

    /// Translations (basic) of every Ritz vector at `node`: 3 × count.
    pub fn translation_at(&self, node: u32) -> Result<Matrix3xX<f64>, ComponentError> {
        self.grid_rows(node, 0)
    }

    /// Rotations (basic) of every Ritz vector at `node`: 3 × count.
    pub fn rotation_at(&self, node: u32) -> Result<Matrix3xX<f64>, ComponentError> {
        self.grid_rows(node, 3)
    }

    fn grid_rows(&self, node: u32, first: usize) -> Result<Matrix3xX<f64>, ComponentError> {
        let p = self
            .dofs
            .point_of(node)
            .filter(|&p| p < self.dofs.n_grids)
            .ok_or(ComponentError::UnknownGrid(node))?;
        let mut out = Matrix3xX::zeros(self.count());
        for i in 0..self.count() {
            let col = self
                .vectors
                .col(i)
                .try_as_col_major()
                .expect("column-major");
            let u = self.dofs.grid_displacement(p, col.as_slice());
            for d in 0..3 {
                out[(d, i)] = u[first + d];
            }
        }
        Ok(out)
    }

    /// Mass of the body (kg, after WTMASS) as the basis sees it.
    pub fn mass(&self) -> f64 {
        self.gram[(0, 0)]
    }
}

/// Per free unknown: the unit vector (basic) of its component and whether it is a rotation.
fn unknown_directions(model: &Model, dofs: &DofMap) -> Vec<(usize, Vector3<f64>, bool)> {
    (0..dofs.len())
        .map(|r| {
            let p = dofs.owner_point(r);
            let (id, comp) = dofs.describe(r);
            let slot = comp as usize - 1;
            let axes = model
                .displacement_axes(id)
                .unwrap_or_else(nalgebra::Matrix3::identity);
            (p, axes.column(slot % 3).into_owned(), slot >= 3)
        })
        .collect()
}

/// The reduced vector of a field given per grid as (translation, rotation) in basic.
fn field(
    dirs: &[(usize, Vector3<f64>, bool)],
    dofs: &DofMap,
    value: impl Fn(usize) -> (Vector3<f64>, Vector3<f64>),
) -> Vec<f64> {
    dirs.iter()
        .map(|&(p, dir, rotation)| {
            if p >= dofs.n_grids {
                return 0.0;
            }
            let (t, r) = value(p);
            dir.dot(if rotation { &r } else { &t })
        })
        .collect()
}

/// Z x: n× applied to every grid's translation and rotation of the reduced vector x.
fn turn(
    dirs: &[(usize, Vector3<f64>, bool)],
    dofs: &DofMap,
    n: &Vector3<f64>,
    x: &[f64],
) -> Vec<f64> {
    let grids = dofs.grid_displacements(x);
    field(dirs, dofs, |p| {
        let u = grids[p];
        (
            n.cross(&Vector3::new(u[0], u[1], u[2])),
            n.cross(&Vector3::new(u[3], u[4], u[5])),
        )
    })
}

/// Grid positions relative to `origin`, in the order of `dofs`' grids.
fn grid_offsets(model: &Model, dofs: &DofMap, origin: &Vector3<f64>) -> Vec<Vector3<f64>> {
    dofs.points[..dofs.n_grids]
        .iter()
        .map(|&id| model.nodes.get(id).map_or(Vector3::zeros(), |g| g.position) - origin)
        .collect()
}

/// e_θ: the unit rotation about the axis through `origin` (translations n × (x − o), rotations n).
fn rotation_field(
    model: &Model,
    dofs: &DofMap,
    dirs: &[(usize, Vector3<f64>, bool)],
    origin: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Vec<f64> {
    let positions = grid_offsets(model, dofs, origin);
    field(dirs, dofs, |p| (axis.cross(&positions[p]), *axis))
}

fn to_faer(cols: &[Vec<f64>], n: usize) -> Mat<f64> {
    Mat::from_fn(n, cols.len(), |i, j| cols[j][i])
}

/// AᵀB of two dense matrices, as nalgebra.
fn gram_of(a: &Mat<f64>, b: &Mat<f64>) -> DMatrix<f64> {
    let mut g = Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(
        g.as_mut(),
        Accum::Replace,
        a.transpose(),
        b.as_ref(),
        1.0,
        Par::Seq,
    );
    DMatrix::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)])
}

fn sparse_times(a: &faer::sparse::SparseColMat<usize, f64>, x: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), x.ncols());
    sparse_dense_matmul(
        out.as_mut(),
        Accum::Replace,
        a.as_ref(),
        x.as_ref(),
        1.0,
        Par::Seq,
    );
    out
}

/// Reduces `body` (the mesh of one body alone; with [`Clamp::Grid`] its own SPCs are replaced
/// by the clamp).
pub fn component_modes(
    mut body: Model,
    request: &ComponentRequest,
) -> Result<ComponentModes, ComponentError> {
    let origin_grid = request.clamp.origin();
    let origin = body
        .nodes
        .get(origin_grid)
        .ok_or(ComponentError::UnknownGrid(origin_grid))?
        .position;
    // The free body's mass matrix carries the inertia: the clamped grid and whatever rigid
    // elements hang on it move with the frame, and their mass must not be lost with the clamp.
    // The ground's frame does not move: its supported mass matrix will do.
    let free = match &request.clamp {
        Clamp::Grid(_) => {
            let mut unsupported = body.clone();
            unsupported.spcs.clear();
            unsupported.case_control.clear();
            assemble(&unsupported, &AssemblyOptions::default())?
        }
        Clamp::Supports { spc_set, .. } => assemble(
            &body,
            &AssemblyOptions {
                spc_set: *spc_set,
                mass: None,
            },
        )?,
    };
    let (vectors, eigenvalues, normal_mode_hz, dofs) = if request.rigid {
        (
            Mat::zeros(free.dofs.len(), 0),
            Vec::new(),
            Vec::new(),
            free.dofs.clone(),
        )
    } else {
        ritz_basis(&mut body, request, &origin)?
    };
    let axis = request.axis.normalize();
    let zero = Vector3::zeros();
    let n = dofs.len();
    // S in the free body's unknowns: Ψ is zero on the clamped grid and whatever hangs on it.
    let fdofs = &free.dofs;
    let clamped_index: std::collections::HashMap<(u32, u8), usize> =
        (0..n).map(|r| (dofs.describe(r), r)).collect();
    let fdirs = unknown_directions(&body, fdofs);
    let positions = grid_offsets(&body, fdofs, &origin);
    let psi: Vec<Vec<f64>> = (0..vectors.ncols())
        .map(|j| {
            (0..fdofs.len())
                .map(|r| {
                    clamped_index
                        .get(&fdofs.describe(r))
                        .map_or(0.0, |&i| vectors[(i, j)])
                })
                .collect()
        })
        .collect();
    let turned: Vec<Vec<f64>> = psi.iter().map(|x| turn(&fdirs, fdofs, &axis, x)).collect();
    let twice: Vec<Vec<f64>> = turned
        .iter()
        .map(|x| turn(&fdirs, fdofs, &axis, x))
        .collect();
    let mut s_cols: Vec<Vec<f64>> = (0..3)
        .map(|d| field(&fdirs, fdofs, |_| (Vector3::ith(d, 1.0), zero)))
        .collect();
    s_cols.push(rotation_field(&body, fdofs, &fdirs, &origin, &axis));
    s_cols.push(field(&fdirs, fdofs, |p| {
        (axis.cross(&axis.cross(&positions[p])), zero)
    }));
    s_cols.extend(psi);
    s_cols.extend(turned);
    s_cols.extend(twice);
    let s = to_faer(&s_cols, fdofs.len());
    let gram = gram_of(&s, &sparse_times(&free.m, &s));
    Ok(ComponentModes {
        origin,
        eigenvalues,
        gram,
        normal_mode_hz,
        dofs,
        vectors,
    })
}

/// Ritz vectors (in the clamped body's unknowns), their ω², the normal modes' frequencies (Hz)
/// and the clamped DOF map.
type RitzBasis = (Mat<f64>, Vec<f64>, Vec<f64>, DofMap);

/// The Ritz basis of the body held by `request.clamp`.
fn ritz_basis(
    body: &mut Model,
    request: &ComponentRequest,
    origin: &Vector3<f64>,
) -> Result<RitzBasis, ComponentError> {
    const CLAMP_SET: u32 = 1;
    let spc_set = match &request.clamp {
        Clamp::Grid(g) => {
            body.spcs = vec![SpcCard::Spc1 {
                sid: CLAMP_SET,
                components: Components::ALL,
                nodes: vec![*g],
            }];
            body.case_control.clear();
            Some(CLAMP_SET)
        }
        Clamp::Supports { spc_set, .. } => *spc_set,
    };
    let assembled = assemble(
        body,
        &AssemblyOptions {
            spc_set,
            mass: None,
        },
    )?;
    let (k, m, dofs) = (&assembled.k, &assembled.m, assembled.dofs);
    let n = dofs.len();
    let defaults = ModalOptions::default();
    let pencil = SymbolicPencil::new(
        k.as_ref(),
        m.as_ref(),
        defaults.ordering,
        defaults.metis_min_dofs,
    )?;
    let mechanism = |dof: usize| {
        let (node, component) = dofs.describe(dof);
        ComponentError::Mechanism {
            support: request.clamp.describe(),
            node,
            component,
        }
    };
    let factor = match pencil.factor(k.as_ref(), m.as_ref(), 0.0, Par::Seq) {
        Ok(f) => f,
        Err(ModalError::Singular { dof, .. }) => return Err(mechanism(dof)),
        Err(e) => return Err(e.into()),
    };
    let (pivot, dof) = factor.min_pivot();
    if pivot <= defaults.pivot_tolerance {
        return Err(mechanism(dof));
    }

    let axis = request.axis.normalize();
    let zero = Vector3::zeros();
    let dirs = unknown_directions(body, &dofs);
    let rotation = rotation_field(body, &dofs, &dirs, origin, &axis);

    // Static shapes: inertia loads of in-plane frame accelerations, then unit pin forces.
    let in_plane: Vec<Vector3<f64>> = {
        let a = if axis.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let u1 = (a - axis * axis.dot(&a)).normalize();
        vec![u1, axis.cross(&u1)]
    };
    let rigid = to_faer(
        &[
            field(&dirs, &dofs, |_| (in_plane[0], zero)),
            field(&dirs, &dofs, |_| (in_plane[1], zero)),
            rotation,
        ],
        n,
    );
    let inertia_loads = sparse_times(m, &rigid);
    let mut loads = Mat::<f64>::zeros(n, 3 + 2 * request.interface.len());
    for j in 0..3 {
        for i in 0..n {
            loads[(i, j)] = inertia_loads[(i, j)];
        }
    }
    let mut terms = Vec::new();
    for (g, &node) in request.interface.iter().enumerate() {
        let p = dofs
            .point_of(node)
            .filter(|&p| p < dofs.n_grids)
            .ok_or(ComponentError::UnknownGrid(node))?;
        for (d, dir) in in_plane.iter().enumerate() {
            for e in 0..3 {
                terms.clear();
                dofs.expand_basic(p, e, &mut terms);
                for &(r, a) in &terms {
                    loads[(r, 3 + 2 * g + d)] += a * dir[e];
                }
            }
        }
    }
    factor.solve_in_place(loads.as_mut(), Par::Seq);

    let mut normal_mode_hz = Vec::new();
    let mut basis_cols: Vec<Vec<f64>> = Vec::new();
    if request.modes > 0 {
        let opts = ModalOptions {
            count: Some(request.modes.min(n)),
            ..Default::default()
        };
        let sol = solve_modes_with(&pencil, k, m, &opts, &|_| {})?;
        normal_mode_hz = sol
            .eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        for j in 0..sol.vectors.ncols() {
            basis_cols.push((0..n).map(|i| sol.vectors[(i, j)]).collect());
        }
    }
    for j in 0..loads.ncols() {
        basis_cols.push((0..n).map(|i| loads[(i, j)]).collect());
    }
    let basis = to_faer(&basis_cols, n);
    let (vectors, eigenvalues) = rayleigh_ritz(k, m, &basis);

    Ok((vectors, eigenvalues, normal_mode_hz, dofs))
}

/// M-orthonormal, K-diagonal Ritz vectors of span(`basis`), ascending; directions whose
/// M-norm is below 1e-10 of the largest (dependent columns) are dropped.
fn rayleigh_ritz(
    k: &faer::sparse::SparseColMat<usize, f64>,
    m: &faer::sparse::SparseColMat<usize, f64>,
    basis: &Mat<f64>,
) -> (Mat<f64>, Vec<f64>) {
    let n = basis.nrows();
    // Unit M-norm columns first, so the threshold below compares directions, not scales.
    let mb = sparse_times(m, basis);
    let mut scaled = basis.clone();
    for j in 0..basis.ncols() {
        let norm: f64 = (0..n)
            .map(|i| basis[(i, j)] * mb[(i, j)])
            .sum::<f64>()
            .sqrt();
        for i in 0..n {
            scaled[(i, j)] /= norm.max(f64::MIN_POSITIVE);
        }
    }
    let gm = gram_of(&scaled, &sparse_times(m, &scaled));
    let eig = SymmetricEigen::new(gm);
    let largest = eig.eigenvalues.max();
    let keep: Vec<usize> = (0..eig.eigenvalues.len())
        .filter(|&i| eig.eigenvalues[i] > 1e-10 * largest)
        .collect();
    let w = DMatrix::from_fn(basis.ncols(), keep.len(), |i, c| {
        eig.eigenvectors[(i, keep[c])] / eig.eigenvalues[keep[c]].sqrt()
    });
    let w = Mat::from_fn(w.nrows(), w.ncols(), |i, j| w[(i, j)]);
    let mut orthonormal = Mat::<f64>::zeros(n, keep.len());
    matmul(
        orthonormal.as_mut(),
        Accum::Replace,
        scaled.as_ref(),
        w.as_ref(),
        1.0,
        Par::Seq,
    );
    let kr = gram_of(&orthonormal, &sparse_times(k, &orthonormal));
    let kr = (&kr + kr.transpose()) * 0.5;
    let eig = SymmetricEigen::new(kr);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let v = Mat::from_fn(keep.len(), keep.len(), |i, j| {
        eig.eigenvectors[(i, order[j])]
    });
    let mut vectors = Mat::<f64>::zeros(n, keep.len());
    matmul(
        vectors.as_mut(),
        Accum::Replace,
        orthonormal.as_ref(),
        v.as_ref(),
        1.0,
        Par::Seq,
    );
    (vectors, order.iter().map(|&i| eig.eigenvalues[i]).collect())
}
