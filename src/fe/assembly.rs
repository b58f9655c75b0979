//! Sparse assembly of the reduced stiffness and mass matrices.
//!
//! Each element's matrices are mapped through the constraint transformation of its
//! components (CD rotation, SPC, rigid-element elimination): K_red += Tₑᵀ Kₑ Tₑ. The sparsity
//! pattern is built per pair of points that share an element (after elimination), so building
//! it costs per element the square of its node count, not of its unknown count.

use super::dofs::{selected_spc_set, AssemblyError, DofMap};
use super::element_data::{contribution, Contribution};
use super::MassKind;
use crate::model::{Model, Value};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use nalgebra::DMatrix;
use rayon::prelude::*;

/// What to assemble.
#[derive(Debug, Clone, Default)]
pub struct AssemblyOptions {
    /// SPC set; `None` takes the case control's (or the only set defined).
    pub spc_set: Option<u32>,
    /// Mass formulation; `None` follows PARAM,COUPMASS.
    pub mass: Option<MassKind>,
}

/// Reduced K and M (both triangles stored) with the map back to the model.
#[derive(Debug, Clone)]
pub struct Assembled {
    pub k: SparseColMat<usize, f64>,
    pub m: SparseColMat<usize, f64>,
    pub dofs: DofMap,
    pub mass_kind: MassKind,
    /// Mass (translational, per direction, after WTMASS) dropped with AUTOSPC'd components.
    pub dropped_mass: f64,
}

/// An element mapped onto reduced unknowns: Tᵀ K T and Tᵀ M T over `unknowns` (sorted), as
/// their lower triangles ([`PackedLower`]): every element is held until the pattern is known,
/// and half the storage is half the memory (and the page faults) of a million-element assembly.
struct Reduced {
    unknowns: Vec<usize>,
    k: Option<PackedLower>,
    m: PackedLower,
}

/// The lower triangle of a symmetric matrix, column by column: (b, b), (b + 1, b), …, (n − 1, b).
/// Element matrices are symmetric; keeping one triangle also makes the assembled K and M exactly
/// symmetric.
struct PackedLower(Vec<f64>);

/// The (row, column) positions within the element of the entries of a [`PackedLower`], in its
/// order: (b, b), (b + 1, b), …, (n − 1, b).
fn lower_pairs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |b| (b..n).map(move |a| (a, b)))
}

impl PackedLower {
    fn new(a: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let mut v = Vec::with_capacity(n * (n + 1) / 2);
        for b in 0..n {
            v.extend_from_slice(&a.column(b).as_slice()[b..]);
        }
        Self(v)
    }

    /// `scale ·` Tᵀ A T for a selection Tₑ, packed directly: unknown `c` is element
    /// component `component_of[c]`, so entry (a, b) is A's (component_of[a], component_of[b]).
    fn selected(a: &DMatrix<f64>, component_of: &[usize], scale: f64) -> Self {
        let n = component_of.len();
        let mut v = Vec::with_capacity(n * (n + 1) / 2);
        for (b, &jb) in component_of.iter().enumerate() {
            let column = a.column(jb);
            let column = column.as_slice();
            v.extend(component_of[b..].iter().map(|&ia| scale * column[ia]));
        }
        Self(v)
    }
}

/// Tₑ for an element, row i (element component) → free unknowns with coefficients: either a
/// selection (each free unknown is one element component with coefficient 1, the others
/// fixed) — the common case, applied by indexing — or a dense matrix.
enum Transformation {
    /// The element component of each unknown.
    Selection(Vec<usize>),
    Dense(DMatrix<f64>),
}

fn transformation(dofs: &DofMap, c: &Contribution) -> (Vec<usize>, Transformation) {
    let points: Vec<usize> = c
        .nodes
        .iter()
        .map(|&id| dofs.point_of(id).expect("element points exist"))
        .collect();
    // row i's terms are terms[starts[i]..starts[i + 1]]
    let mut terms: Vec<(usize, f64)> = Vec::with_capacity(c.matrices.dofs.len());
    let mut starts = Vec::with_capacity(c.matrices.dofs.len() + 1);
    starts.push(0);
    for &(local, comp) in &c.matrices.dofs {
        let p = points[local];
        if c.cd_components || p >= dofs.n_grids {
            dofs.expand_cd(p, comp as usize, 1.0, &mut terms);
        } else {
            dofs.expand_basic(p, comp as usize, &mut terms);
        }
        starts.push(terms.len());
    }
    let mut unknowns: Vec<usize> = terms.iter().map(|t| t.0).collect();
    unknowns.sort_unstable();
    unknowns.dedup();
    let column = |r: usize| unknowns.binary_search(&r).expect("collected");
    let rows = starts.windows(2).map(|w| &terms[w[0]..w[1]]);
    let selection = terms.len() == unknowns.len()
        && rows
            .clone()
            .all(|t| t.len() <= 1 && t.iter().all(|e| e.1 == 1.0));
    if selection {
        let mut component_of = vec![0; unknowns.len()];
        for (i, t) in rows.enumerate() {
            if let Some(&(r, _)) = t.first() {
                component_of[column(r)] = i;
            }
        }
        return (unknowns, Transformation::Selection(component_of));
    }
    let mut t = DMatrix::zeros(c.matrices.dofs.len(), unknowns.len());
    for (i, terms) in rows.enumerate() {
        for &(r, a) in terms {
            t[(i, column(r))] += a;
        }
    }
    (unknowns, Transformation::Dense(t))
}

fn reduce(dofs: &DofMap, c: Contribution, wtmass: f64) -> Result<Reduced, AssemblyError> {
    let (unknowns, t) = transformation(dofs, &c);
    let (k, m) = match t {
        Transformation::Selection(component_of) => (
            (!c.mass_only).then(|| PackedLower::selected(&c.matrices.k, &component_of, 1.0)),
            PackedLower::selected(&c.matrices.m, &component_of, wtmass),
        ),
        Transformation::Dense(t) => {
            let tt = t.transpose();
            (
                (!c.mass_only).then(|| PackedLower::new(&(&tt * &c.matrices.k * &t))),
                PackedLower::new(&(&tt * (&c.matrices.m * wtmass) * &t)),
            )
        }
    };
    Ok(Reduced { unknowns, k, m })
}

/// Sorted neighbour points of every point (itself included) and the column layout.
struct Pattern {
    neighbours: Vec<Vec<u32>>,
    /// Offset of neighbour block `i` of point `p` inside each of p's columns.
    block_offset: Vec<Vec<usize>>,
    col_ptr: Vec<usize>,
}

impl Pattern {
    fn build(dofs: &DofMap, element_points: &[Vec<u32>]) -> Pattern {
        let np = dofs.points.len();
        let mut neighbours: Vec<Vec<u32>> = (0..np as u32).map(|p| vec![p]).collect();
        for pts in element_points {
            for &a in pts {
                neighbours[a as usize].extend_from_slice(pts);
            }
        }
        let mut block_offset = Vec::with_capacity(np);
        let mut col_ptr = Vec::with_capacity(dofs.len() + 1);
        col_ptr.push(0);
        for (p, list) in neighbours.iter_mut().enumerate() {
            list.sort_unstable();
            list.dedup();
            list.retain(|&q| !dofs.free_range(q as usize).is_empty());
            let mut offsets = Vec::with_capacity(list.len());
            let mut len = 0;
            for &q in list.iter() {
                offsets.push(len);
                len += dofs.free_range(q as usize).len();
            }
            block_offset.push(offsets);
            for _ in dofs.free_range(p) {
                col_ptr.push(col_ptr.last().expect("non-empty") + len);
            }
        }
        Pattern {
            neighbours,
            block_offset,
            col_ptr,
        }
    }

    fn nnz(&self) -> usize {
        *self.col_ptr.last().expect("non-empty")
    }

    /// The pattern with its values as a CSC matrix.
    fn into_csc(self, dofs: &DofMap, values: Vec<f64>) -> Csc {
        let rows = self.row_indices(dofs);
        (self.col_ptr, rows, values)
    }

    fn row_indices(&self, dofs: &DofMap) -> Vec<usize> {
        let mut rows = Vec::with_capacity(self.nnz());
        for p in 0..dofs.points.len() {
            let columns = dofs.free_range(p).len();
            if columns == 0 {
                continue;
            }
            // every column of a point has the same rows: the first is built, the others copied
            let first = rows.len();
            for &q in &self.neighbours[p] {
                rows.extend(dofs.free_range(q as usize));
            }
            let last = rows.len();
            for _ in 1..columns {
                rows.extend_from_within(first..last);
            }
        }
        rows
    }

    /// Position of entry (row `i`, column `j`) in the value array.
    fn position(&self, dofs: &DofMap, i: usize, j: usize) -> usize {
        let (pi, pj) = (dofs.owner_point(i), dofs.owner_point(j));
        let k = self.neighbours[pj]
            .binary_search(&(pi as u32))
            .expect("pattern covers every element pair");
        self.col_ptr[j] + self.block_offset[pj][k] + (i - dofs.free_range(pi).start)
    }

    /// Adds an element's lower triangle over `unknowns` (and its mirror) to `values`. The
    /// offsets of its point blocks are looked up once per element, not searched per entry.
    fn add_element(
        &self,
        dofs: &DofMap,
        unknowns: &[usize],
        lower: &[f64],
        values: &mut [f64],
        scratch: &mut ElementScratch,
    ) {
        let ElementScratch {
            points,
            point_of,
            row_in_point,
            block,
        } = scratch;
        points.clear();
        point_of.clear();
        row_in_point.clear();
        for &u in unknowns {
            let p = dofs.owner_point(u);
            if points.last() != Some(&p) {
                points.push(p);
            }
            point_of.push(points.len() - 1);
            row_in_point.push(u - dofs.free_range(p).start);
        }
        let np = points.len();
        // block[c·np + r]: offset of point r's rows in the columns of point c (None: not
        // joined in this pattern, where only zero entries may fall)
        block.clear();
        for &pc in points.iter() {
            block.extend(points.iter().map(|&pr| {
                self.neighbours[pc]
                    .binary_search(&(pr as u32))
                    .ok()
                    .map(|k| self.block_offset[pc][k])
            }));
        }
        let at = |row: usize, col: usize| {
            let offset = block[point_of[col] * np + point_of[row]]
                .expect("pattern covers every element pair");
            self.col_ptr[unknowns[col]] + offset + row_in_point[row]
        };
        for ((a, b), &v) in lower_pairs(unknowns.len()).zip(lower) {
            if v != 0.0 {
                values[at(a, b)] += v;
                if a != b {
                    values[at(b, a)] += v;
                }
            }
        }
    }
}

/// Buffers of [`Pattern::add_element`], kept from one element to the next.
#[derive(Default)]
struct ElementScratch {
    points: Vec<usize>,
    point_of: Vec<usize>,
    row_in_point: Vec<usize>,
    block: Vec<Option<usize>>,
}

/// Assembles the reduced K and M of a model (geometry resolved).
pub fn assemble(model: &Model, options: &AssemblyOptions) -> Result<Assembled, AssemblyError> {
    let assembled = assemble_matrices(model, options);
    // the element matrices were many small blocks, now all free
    crate::heap::release_free_memory();
    assembled
}

/// Cards read verbatim but not solved that carry stiffness, mass or constraints (second-order
/// and other shells, scalar springs and masses on scalar points, gaps, welds and fasteners,
/// general elements, pyramids, the other rigid elements): leaving them out would give a wrong
/// answer with only a warning, so the solver refuses them. Damping-only (CDAMP, CVISC),
/// plotting (PLOTEL) and analysis-control cards stay warnings.
const UNSOLVED_STRUCTURE: &[&str] = &[
    "CQUAD8", "CQUADR", "CQUAD", "CTRIA6", "CTRIAR", "CSHEAR", "CTUBE", "CBEND", "CBEAM3",
    "CELAS3", "CELAS4", "CMASS3", "CMASS4", "CGAP", "CWELD", "CFAST", "CSEAM", "CBUSH1D",
    "CBUSH2D", "GENEL", "CPYRAM", "RBE1", "RSPLINE", "RROD", "RTRPLT", "RTRPLT1", "RJOINT",
    "RBAR1", "RSSCON",
];

/// The first card of `model` that boomdyn cannot leave out of a solution (see
/// [`UNSOLVED_STRUCTURE`]; MPC and MPCADD when the case control selects an MPC set).
fn refuse_unsolved_cards(model: &Model) -> Result<(), AssemblyError> {
    let mpc = model.mpc_set().is_some();
    let unsolved = |name: &str| {
        UNSOLVED_STRUCTURE.contains(&name) || (mpc && matches!(name, "MPC" | "MPCADD"))
    };
    let Some(first) = model.unsupported.iter().find(|c| unsolved(&c.name)) else {
        return Ok(());
    };
    let id = match first.fields.first() {
        Some(Value::Int(i)) => i.to_string(),
        Some(Value::Real(r)) => r.to_string(),
        Some(Value::Text(t)) => t.clone(),
        Some(Value::Blank) | None => String::new(),
    };
    Err(AssemblyError::UnsupportedCard {
        card: first.name.clone(),
        id,
        count: model
            .unsupported
            .iter()
            .filter(|c| c.name == first.name)
            .count(),
    })
}

fn assemble_matrices(model: &Model, options: &AssemblyOptions) -> Result<Assembled, AssemblyError> {
    refuse_unsolved_cards(model)?;
    let mut warnings = Vec::new();
    let spc = options
        .spc_set
        .or_else(|| selected_spc_set(model, &mut warnings));
    let mut dofs = DofMap::build(model, spc)?;
    dofs.report.warnings.extend(warnings);
    let mass_kind = options.mass.unwrap_or(if model.coupled_mass() {
        MassKind::Coupled
    } else {
        MassKind::Lumped
    });
    let wtmass = model.wtmass();
    let elements: Vec<_> = model.elements.iter().chain(&model.masses).collect();
    let mut reduced: Vec<Reduced> = elements
        .par_iter()
        .filter_map(|e| match contribution(model, e, mass_kind) {
            Ok(Some(c)) => Some(reduce(&dofs, c, wtmass)),
            Ok(None) => None,
            Err(x) => Some(Err(x)),
        })
        .collect::<Result<_, _>>()?;
    fix_untouched(&mut dofs, &mut reduced);

    let points = |r: &Reduced| {
        let mut pts: Vec<u32> = r
            .unknowns
            .iter()
            .map(|&u| dofs.owner_point(u) as u32)
            .collect();
        pts.dedup();
        pts
    };
    let element_points: Vec<Vec<u32>> = reduced.iter().map(points).collect();
    // M has its own pattern: only the elements whose mass couples different points (consistent
    // masses) join their points in it; a lumped mass is node-block diagonal in every posture,
    // and storing it on K's pattern held a full matrix of zeros (and a copy of the pattern).
    let mass_points: Vec<Vec<u32>> = reduced
        .iter()
        .filter(|r| couples_points(r, &dofs))
        .map(points)
        .collect();
    let k_pattern = Pattern::build(&dofs, &element_points);
    let m_pattern = Pattern::build(&dofs, &mass_points);
    let mut kv = vec![0.0; k_pattern.nnz()];
    let mut mv = vec![0.0; m_pattern.nnz()];
    let mut scratch = ElementScratch::default();
    for r in &reduced {
        if let Some(k) = &r.k {
            k_pattern.add_element(&dofs, &r.unknowns, &k.0, &mut kv, &mut scratch);
        }
        m_pattern.add_element(&dofs, &r.unknowns, &r.m.0, &mut mv, &mut scratch);
    }
    let n = dofs.len();

    // AUTOSPC: free components without stiffness are fixed (Nastran's AUTOSPC for the
    // directions no element stiffens: lone masses, released pins; the components no element
    // reaches at all, such as solid-element rotations, went before the patterns).
    let diag: Vec<f64> = (0..n)
        .map(|j| kv[k_pattern.position(&dofs, j, j)])
        .collect();
    let scale = diag.iter().fold(0.0f64, |a, &d| a.max(d.abs()));
    let singular: Vec<usize> = (0..n).filter(|&j| diag[j].abs() <= 1e-14 * scale).collect();
    let mut dropped_mass = 0.0;
    for &j in &singular {
        let (_, c) = dofs.describe(j);
        if (1..=3).contains(&c) || c == 0 {
            dropped_mass += mv[m_pattern.position(&dofs, j, j)];
        }
    }
    let k_csc = k_pattern.into_csc(&dofs, kv);
    let m_csc = m_pattern.into_csc(&dofs, mv);
    let (k, m) = if singular.is_empty() {
        (k_csc, m_csc)
    } else {
        let remap = dofs.fix(&singular);
        (
            filter(k_csc, &remap, dofs.len()),
            filter(m_csc, &remap, dofs.len()),
        )
    };
    let n = dofs.len();
    if n == 0 {
        return Err(AssemblyError::NoFreedoms);
    }
    let matrix = |(col_ptr, rows, values): Csc| {
        SparseColMat::new(
            SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows),
            values,
        )
    };
    let (k, m) = (matrix(k), matrix(m));
    Ok(Assembled {
        k,
        m,
        dofs,
        mass_kind,
        dropped_mass,
    })
}

/// Fixes the free components that no element reaches (AUTOSPC would fix them later for their
/// zero stiffness) before the patterns are built: a solid mesh's rotations would otherwise take
/// three quarters of each pattern, and its page faults, only to be filtered out again.
fn fix_untouched(dofs: &mut DofMap, reduced: &mut [Reduced]) {
    let mut touched = vec![false; dofs.len()];
    for r in reduced.iter() {
        for &u in &r.unknowns {
            touched[u] = true;
        }
    }
    let untouched: Vec<usize> = (0..dofs.len()).filter(|&u| !touched[u]).collect();
    if untouched.is_empty() {
        return;
    }
    let remap = dofs.fix(&untouched);
    for r in reduced.iter_mut() {
        for u in &mut r.unknowns {
            *u = remap[*u].expect("a touched unknown stays free");
        }
    }
}

/// A compressed-column matrix: column pointers, row indices, values.
type Csc = (Vec<usize>, Vec<usize>, Vec<f64>);

/// Whether an element's mass joins different points (any nonzero entry between the unknowns of
/// two points): consistent masses do, lumped ones never.
fn couples_points(r: &Reduced, dofs: &DofMap) -> bool {
    let point = |a: usize| dofs.owner_point(r.unknowns[a]);
    lower_pairs(r.unknowns.len())
        .zip(&r.m.0)
        .any(|((a, b), &v)| v != 0.0 && point(a) != point(b))
}

/// Drops removed unknowns from a CSC matrix.
fn filter((col_ptr, rows, values): Csc, remap: &[Option<usize>], n: usize) -> Csc {
    let mut cp = Vec::with_capacity(n + 1);
    let (mut r2, mut v2) = (Vec::new(), Vec::new());
    cp.push(0);
    for j in 0..remap.len() {
        if remap[j].is_none() {
            continue;
        }
        for at in col_ptr[j]..col_ptr[j + 1] {
            if let Some(i) = remap[rows[at]] {
                r2.push(i);
                v2.push(values[at]);
            }
        }
        cp.push(r2.len());
    }
    (cp, r2, v2)
}
