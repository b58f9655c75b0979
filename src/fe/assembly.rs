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
    /// Tᵀ M T couples only equal components (of the basic frame) in every posture: the
    /// element's mass does ([`Contribution::mass_per_component`]), and each unknown is its
    /// own node's component, in a grid without a CD frame or rigid-element dependency.
    per_component: bool,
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
    let per_component = c.mass_per_component
        && match &t {
            Transformation::Selection(component_of) => {
                unknowns.iter().zip(component_of).all(|(&u, &i)| {
                    let (local, comp) = c.matrices.dofs[i];
                    let p = dofs.owner_point(u);
                    dofs.point_of(c.nodes[local]) == Some(p)
                        && dofs.slot(u) == usize::from(comp)
                        && !dofs.has_cd_frame(p)
                })
            }
            Transformation::Dense(_) => false,
        };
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
    Ok(Reduced {
        unknowns,
        k,
        m,
        per_component,
    })
}

/// A neighbour entry of [`Pattern`]: point `q` as `q << 1`, with the low bit set when the
/// block couples only equal components ([`Reduced::per_component`]).
type Neighbour = u32;
const PER_COMPONENT: Neighbour = 1;

/// Sorted neighbour points of every point (itself included) and the column layout. A block
/// of point p's columns holds every free unknown of neighbour q, or, when every element
/// joining p and q couples only equal components, the one of q in the column's component.
struct Pattern {
    neighbours: Vec<Vec<Neighbour>>,
    /// Offset of neighbour block `k` of point `p` inside p's columns: `block_offset[p][k]` when
    /// all of p's columns have the same layout (each per-component neighbour has every free
    /// component of p free too), otherwise `block_offset[p][k · c_p + c]` for column `c` of
    /// the `c_p`.
    block_offset: Vec<Vec<usize>>,
    col_ptr: Vec<usize>,
}

/// The free unknown of point `q` in component slot `slot`, if any.
fn free_in_slot(dofs: &DofMap, q: usize, slot: usize) -> Option<usize> {
    dofs.free_range(q).find(|&u| dofs.slot(u) == slot)
}

impl Pattern {
    /// The pattern joining the points of each element (`true`: a per-component element).
    fn build<'e>(dofs: &DofMap, elements: impl Iterator<Item = (&'e [u32], bool)>) -> Pattern {
        let np = dofs.points.len();
        let mut neighbours: Vec<Vec<Neighbour>> = (0..np as u32).map(|p| vec![p << 1]).collect();
        for (pts, per_component) in elements {
            for &a in pts {
                let flag = |q: u32| Neighbour::from(per_component && q != a);
                neighbours[a as usize].extend(pts.iter().map(|&q| q << 1 | flag(q)));
            }
        }
        let mut block_offset = Vec::with_capacity(np);
        let mut col_ptr = Vec::with_capacity(dofs.len() + 1);
        col_ptr.push(0);
        for (p, list) in neighbours.iter_mut().enumerate() {
            // a full block sorts first and is kept: any element coupling all components wins
            list.sort_unstable();
            list.dedup_by_key(|e| *e >> 1);
            list.retain(|&e| !dofs.free_range((e >> 1) as usize).is_empty());
            let columns = dofs.free_range(p);
            // a per-component block has one row in each column of p, unless the neighbour
            // lacks that component (fixed there): then the columns' layouts differ
            let uniform = list.iter().all(|&e| {
                e & PER_COMPONENT == 0
                    || columns
                        .clone()
                        .all(|j| free_in_slot(dofs, (e >> 1) as usize, dofs.slot(j)).is_some())
            });
            let block_rows = |e: Neighbour, j: usize| {
                let q = (e >> 1) as usize;
                if e & PER_COMPONENT == 0 {
                    dofs.free_range(q).len()
                } else {
                    usize::from(free_in_slot(dofs, q, dofs.slot(j)).is_some())
                }
            };
            let mut offsets;
            if uniform {
                offsets = Vec::with_capacity(list.len());
                let mut len = 0;
                for &e in list.iter() {
                    offsets.push(len);
                    // `uniform`: a per-component block has one row in every column
                    len += if e & PER_COMPONENT == 0 {
                        dofs.free_range((e >> 1) as usize).len()
                    } else {
                        1
                    };
                }
                for _ in columns {
                    col_ptr.push(col_ptr.last().expect("non-empty") + len);
                }
            } else {
                offsets = vec![0; list.len() * columns.len()];
                let stride = columns.len();
                for (c, j) in columns.enumerate() {
                    let mut len = 0;
                    for (k, &e) in list.iter().enumerate() {
                        offsets[k * stride + c] = len;
                        len += block_rows(e, j);
                    }
                    col_ptr.push(col_ptr.last().expect("non-empty") + len);
                }
            }
            block_offset.push(offsets);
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
            let columns = dofs.free_range(p);
            if columns.is_empty() {
                continue;
            }
            let list = &self.neighbours[p];
            if list.iter().all(|&e| e & PER_COMPONENT == 0) {
                // every column of p has the same rows: the first is built, the others copied
                let first = rows.len();
                for &e in list {
                    rows.extend(dofs.free_range((e >> 1) as usize));
                }
                let last = rows.len();
                for _ in 1..columns.len() {
                    rows.extend_from_within(first..last);
                }
                continue;
            }
            for j in columns {
                for &e in list {
                    let q = (e >> 1) as usize;
                    if e & PER_COMPONENT == 0 {
                        rows.extend(dofs.free_range(q));
                    } else {
                        rows.extend(free_in_slot(dofs, q, dofs.slot(j)));
                    }
                }
            }
        }
        rows
    }

    /// Offset of neighbour block `k` of point `p` inside p's column `c`, where p's columns
    /// differ in layout (a uniform point's offset is [`BlockAt::offset`]).
    fn column_offset(&self, p: usize, k: usize, c: usize) -> usize {
        let stride = self.block_offset[p].len() / self.neighbours[p].len();
        self.block_offset[p][k * stride + c]
    }

    /// Where entry (row unknown `i`, column unknown `j`) is stored in the value array, if
    /// the pattern holds it.
    fn position(&self, dofs: &DofMap, i: usize, j: usize) -> Option<usize> {
        let (pi, pj) = (dofs.owner_point(i), dofs.owner_point(j));
        let b = self.block_at(pj, pi)?;
        let in_point = |u: usize, p: usize| u - dofs.free_range(p).start;
        self.locate(dofs, &b, pj, (j, in_point(j, pj)), (i, in_point(i, pi)))
    }

    /// Point `pr`'s block among the neighbours of point `pc`, if they are joined.
    fn block_at(&self, pc: usize, pr: usize) -> Option<BlockAt> {
        let k = self.neighbours[pc]
            .binary_search_by_key(&(pr as u32), |e| e >> 1)
            .ok()?;
        let offsets = &self.block_offset[pc];
        Some(BlockAt {
            k,
            offset: (offsets.len() == self.neighbours[pc].len()).then(|| offsets[k]),
            per_component: self.neighbours[pc][k] & PER_COMPONENT != 0,
        })
    }

    /// Position of the entry (row, column) in block `b` of point `pc`'s columns; each unknown
    /// comes with its index among its point's free unknowns. None where a per-component block
    /// holds no entry (different components).
    fn locate(
        &self,
        dofs: &DofMap,
        b: &BlockAt,
        pc: usize,
        (col, col_in_point): (usize, usize),
        (row, row_in_point): (usize, usize),
    ) -> Option<usize> {
        let offset = b
            .offset
            .unwrap_or_else(|| self.column_offset(pc, b.k, col_in_point));
        let start = self.col_ptr[col] + offset;
        if !b.per_component {
            Some(start + row_in_point)
        } else {
            (dofs.slot(row) == dofs.slot(col)).then_some(start)
        }
    }

    /// Adds an element's lower triangle over `unknowns` (and its mirror) to `values`. The
    /// neighbour blocks of its points are looked up once per element, not searched per entry.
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
            column_in_point,
            block,
        } = scratch;
        points.clear();
        point_of.clear();
        column_in_point.clear();
        for &u in unknowns {
            let p = dofs.owner_point(u);
            if points.last() != Some(&p) {
                points.push(p);
            }
            point_of.push(points.len() - 1);
            column_in_point.push(u - dofs.free_range(p).start);
        }
        // block[c·np + r]: point r's block among the neighbours of point c (None: not joined
        // in this pattern, where only zero entries may fall)
        let np = points.len();
        block.clear();
        for &pc in points.iter() {
            block.extend(points.iter().map(|&pr| self.block_at(pc, pr)));
        }
        let at = |row: usize, col: usize| {
            let b = block[point_of[col] * np + point_of[row]].as_ref()?;
            self.locate(
                dofs,
                b,
                points[point_of[col]],
                (unknowns[col], column_in_point[col]),
                (unknowns[row], column_in_point[row]),
            )
        };
        let held = "pattern covers every element pair";
        for ((a, b), &v) in lower_pairs(unknowns.len()).zip(lower) {
            if v != 0.0 {
                values[at(a, b).expect(held)] += v;
                if a != b {
                    values[at(b, a).expect(held)] += v;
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
    column_in_point: Vec<usize>,
    block: Vec<Option<BlockAt>>,
}

/// Where an element's point block lies in the columns of another of its points.
struct BlockAt {
    /// Index among the column point's neighbours.
    k: usize,
    /// The block's offset when every column of the point has the same layout.
    offset: Option<usize>,
    per_component: bool,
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
    // Between points that only solids join, it couples equal components only: a third of K's
    // blocks there.
    let mass_points: Vec<(&[u32], bool)> = reduced
        .iter()
        .zip(&element_points)
        .filter(|(r, _)| couples_points(r, &dofs))
        .map(|(r, pts)| (pts.as_slice(), r.per_component))
        .collect();
    let k_pattern = Pattern::build(&dofs, element_points.iter().map(|p| (p.as_slice(), false)));
    let m_pattern = Pattern::build(&dofs, mass_points.into_iter());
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
        .map(|j| kv[k_pattern.position(&dofs, j, j).expect("diagonal stored")])
        .collect();
    let scale = diag.iter().fold(0.0f64, |a, &d| a.max(d.abs()));
    let singular: Vec<usize> = (0..n).filter(|&j| diag[j].abs() <= 1e-14 * scale).collect();
    let mut dropped_mass = 0.0;
    for &j in &singular {
        let (_, c) = dofs.describe(j);
        if (1..=3).contains(&c) || c == 0 {
            dropped_mass += mv[m_pattern.position(&dofs, j, j).expect("diagonal stored")];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::bdf::read_text;
    use std::path::Path;

    /// Two CHEXAs in a row (x = 0..1 and 1..2, consistent mass); grid 12, a corner of the
    /// second, in CD frame 5, whose x axis is `cd_x` (in the basic x-y plane); grid 1 fixed in
    /// y (so grid 2's columns differ in layout: grid 1 has no y row in its y column).
    fn two_hexes(cd_x: (f64, f64)) -> Model {
        let mut deck = String::from(
            "SOL 103\nCEND\nBEGIN BULK\nPARAM,COUPMASS,1\nMAT1,1,2.1e11,,0.3,7850.\nPSOLID,1,1\n",
        );
        deck += &format!("CORD2R,5,,0.,0.,0.,0.,0.,1.\n,{},{},0.\n", cd_x.0, cd_x.1);
        for (x, layer) in [0.0, 1.0, 2.0].iter().zip(0..) {
            for (c, (y, z)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
                .iter()
                .enumerate()
            {
                let id = 4 * layer + c + 1;
                let cd = if id == 12 { "5" } else { "" };
                deck += &format!("GRID,{id},,{x},{y},{z},{cd}\n");
            }
        }
        deck +=
            "CHEXA,1,1,1,2,3,4,5,6\n,7,8\nCHEXA,2,1,5,6,7,8,9,10\n,11,12\nSPC1,1,2,1\nENDDATA\n";
        read_text(Path::new("two_hexes.bdf"), &deck).unwrap().model
    }

    fn dense(a: &SparseColMat<usize, f64>) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(a.nrows(), a.ncols());
        for j in 0..a.ncols() {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                d[(i, j)] += v;
            }
        }
        d
    }

    /// Blocks that only solid masses join hold equal components alone; a grid in a CD frame
    /// keeps full blocks (its frame turns with a posture). M equals the plain sum of the
    /// element matrices, and the pattern does not depend on where the CD frame points.
    #[test]
    fn solid_mass_blocks_hold_equal_components_only() {
        let model = two_hexes((30f64.to_radians().cos(), 30f64.to_radians().sin()));
        let a = assemble(&model, &AssemblyOptions::default()).unwrap();
        assert_eq!(a.mass_kind, MassKind::Coupled);

        // the reference: every element's Tᵀ M T added into a dense matrix
        let mut reference = DMatrix::zeros(a.dofs.len(), a.dofs.len());
        for e in &model.elements {
            let c = contribution(&model, e, MassKind::Coupled).unwrap().unwrap();
            let r = reduce(&a.dofs, c, 1.0).unwrap();
            for ((i, j), &v) in lower_pairs(r.unknowns.len()).zip(&r.m.0) {
                let (ri, rj) = (r.unknowns[i], r.unknowns[j]);
                reference[(ri, rj)] += v;
                if ri != rj {
                    reference[(rj, ri)] += v;
                }
            }
        }
        let m = dense(&a.m);
        assert!((&m - &reference).abs().max() <= 1e-15 * reference.abs().max());

        // stored entries between different grids: equal components unless grid 12's element
        let stored = |i: usize, j: usize| {
            a.m.symbolic()
                .row_idx_of_col_raw(j)
                .binary_search(&i)
                .is_ok()
        };
        let unknown = |id: u32, comp: u8| {
            (0..a.dofs.len())
                .find(|&u| a.dofs.describe(u) == (id, comp))
                .unwrap()
        };
        assert!(stored(unknown(2, 1), unknown(1, 1)));
        assert!(!stored(unknown(2, 2), unknown(1, 1)));
        // grids 5 and 6 are joined by the second element too, which holds grid 12
        assert!(stored(unknown(6, 2), unknown(5, 1)));
        assert!(stored(unknown(12, 3), unknown(9, 1)));
        assert!(a.m.compute_nnz() < a.k.compute_nnz());

        let aligned = assemble(&two_hexes((1.0, 0.0)), &AssemblyOptions::default()).unwrap();
        assert_eq!(aligned.m.symbolic().col_ptr(), a.m.symbolic().col_ptr());
        assert_eq!(aligned.m.symbolic().row_idx(), a.m.symbolic().row_idx());
    }
}
