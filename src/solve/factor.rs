//! Shifted sparse LDLᵀ factorizations `K − σM` with one reusable symbolic
//! analysis.
//!
//! Every factorization of a modal solve (the shift-invert operator, the
//! Sturm counts at the range bounds and at the cut) has the pattern of
//! `K + M`, so [`SymbolicPencil`] computes the union pattern, the
//! fill-reducing ordering and faer's symbolic Cholesky once. A later posture
//! change of the boom that keeps the sparsity pattern reuses it and only
//! refactors numerically.
//!
//! Each numeric factorization is an LDLᵀ without pivoting of the
//! Jacobi-scaled matrix `S(K − σM)S`, `S = diag(2^e)` with `e` chosen so the
//! scaled diagonal is in [½, 2): the scaling is exact (powers of two), it
//! leaves the inertia unchanged (congruence) and it makes pivots comparable
//! with one, which is what the singularity test needs on badly scaled beam
//! models (translational vs rotational DOFs). LDLᵀ rather than LLᵀ because
//! the same code serves the positive definite operator shift and the
//! indefinite Sturm shifts, whose inertia is read from D (Sylvester's law of
//! inertia; notes §1.4).
//!
//! The factorizations see the lower triangle of the pencil only, with 32-bit
//! indices ([`FactorIndex`]): faer reads no other entry, and the symbolic
//! factor's row indices (and their row-major copy) at 32 bits are half the
//! memory — 1 GB of the 3M-DOF shell benchmark's, whose shifted copy of the
//! pencil also halves (1.3 → 0.65 GB).

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::{LdltError, LdltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::FaerError;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::block_product::PanelScratch;
use super::error::ModalError;
use super::options::OrderingChoice;
use super::ordering::{OrderingKind, Permutation, PointGraph};
use super::supernodal_solve::solve_scaled;

/// Index type of the factorizations: the lower triangle of the pencil and
/// the factor must have fewer than 2³² entries (1.1·10⁹ at 3M shell DOFs).
type FactorIndex = u32;

/// Symbolic analysis of the pencil `(K, M)`, reusable for any shift and for
/// new values with the same patterns.
#[derive(Debug)]
pub struct SymbolicPencil {
    n: usize,
    pattern: Union,
    k_embedding: Embedding,
    m_embedding: Embedding,
    /// Union position of each column's diagonal; the column's lower
    /// triangle is the union's entries from there on (rows are sorted).
    diag: Vec<usize>,
    /// The union's lower triangle, the pattern the factorizations see.
    lower: SymbolicSparseColMat<FactorIndex>,
    symbolic: SymbolicCholesky<FactorIndex>,
    ordering: OrderingKind,
    seconds: f64,
}

impl SymbolicPencil {
    /// Analyses the union pattern of `k` and `m` (both stored with both
    /// triangles) and computes the ordering and the symbolic factor.
    ///
    /// `metis_min_dofs` is the size from which [`OrderingChoice::Auto`]
    /// considers METIS.
    pub fn new(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        ordering: OrderingChoice,
        metis_min_dofs: usize,
    ) -> Result<Self, ModalError> {
        let pencil = Self::build(k, m, ordering, metis_min_dofs, SupernodalThreshold::AUTO);
        // the ordering graphs and the analyses not chosen are free now
        crate::heap::release_free_memory();
        pencil
    }

    fn build(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        ordering: OrderingChoice,
        metis_min_dofs: usize,
        supernodal: SupernodalThreshold,
    ) -> Result<Self, ModalError> {
        let t0 = Instant::now();
        let n = k.nrows();
        if k.ncols() != n || m.nrows() != n || m.ncols() != n {
            return Err(ModalError::InvalidInput(format!(
                "K is {}x{} and M is {}x{}; both must be n x n",
                k.nrows(),
                k.ncols(),
                m.nrows(),
                m.ncols()
            )));
        }
        let (pattern, diag) = match diagonal_in_k(k.symbolic(), m.symbolic()) {
            Some(diag) => (Union::of_k(k.symbolic()), diag),
            None => {
                let (own, diag) = union_pattern(k.symbolic(), m.symbolic());
                (Union::Own(own), diag)
            }
        };
        let union = pattern.of(k.symbolic());
        let k_embedding = Embedding::new(k.symbolic(), union)?;
        let m_embedding = Embedding::new(m.symbolic(), union)?;
        let lower = lower_triangle(union, &diag)?;
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: supernodal,
            ..Default::default()
        };
        let use_metis = match ordering {
            OrderingChoice::Amd => false,
            OrderingChoice::Metis => true,
            OrderingChoice::Auto => n >= metis_min_dofs,
        };
        let analyse = |ord: SymmetricOrdering<'_, FactorIndex>| {
            factorize_symbolic_cholesky(lower.as_ref(), Side::Lower, ord, params).map_err(|e| {
                ModalError::Ordering(match e {
                    FaerError::IndexOverflow => {
                        "the factor would exceed 2^32 entries, the limit of the factorization's \
                         32-bit indices"
                            .into()
                    }
                    e => format!("{e:?}"),
                })
            })
        };
        let on_points = |(fwd, inv): Permutation| {
            // n fits: lower_triangle checked it
            let narrow = |p: Vec<usize>| -> Vec<FactorIndex> {
                p.into_iter().map(|i| i as FactorIndex).collect()
            };
            let (fwd, inv) = (narrow(fwd), narrow(inv));
            analyse(SymmetricOrdering::Custom(PermRef::new_checked(
                &fwd, &inv, n,
            )))
        };
        let (symbolic, kind) = if use_metis {
            let points = PointGraph::new(union);
            let metis = on_points(points.metis()?)?;
            if ordering == OrderingChoice::Auto {
                match on_points(points.amd()?) {
                    Ok(amd) if amd.len_val() < metis.len_val() => (amd, OrderingKind::Amd),
                    // larger, or too large for the 32-bit indices (AMD's factor at 3M shell
                    // DOFs): no candidate
                    _ => (metis, OrderingKind::Metis),
                }
            } else {
                (metis, OrderingKind::Metis)
            }
        } else {
            (analyse(SymmetricOrdering::Amd)?, OrderingKind::Amd)
        };
        Ok(Self {
            n,
            pattern,
            k_embedding,
            m_embedding,
            diag,
            lower,
            symbolic,
            ordering: kind,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Number of DOFs.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Ordering that was chosen.
    pub fn ordering(&self) -> OrderingKind {
        self.ordering
    }

    /// Stored entries of the factor (faer's `len_val`: for a supernodal
    /// factor this counts the dense supernode blocks, explicit zeros included).
    pub fn factor_entries(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Wall time of the ordering and symbolic analysis.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }

    /// Checks that `k` and `m` have the patterns this analysis was built for.
    pub fn check_patterns(
        &self,
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), ModalError> {
        if !self.pattern.matches(k.symbolic()) {
            return Err(ModalError::InvalidInput(
                "K or M has a different sparsity pattern than the symbolic analysis".into(),
            ));
        }
        let union = self.pattern.of(k.symbolic());
        if !self.k_embedding.matches(k.symbolic(), union)
            || !self.m_embedding.matches(m.symbolic(), union)
        {
            return Err(ModalError::InvalidInput(
                "K or M has a different sparsity pattern than the symbolic analysis".into(),
            ));
        }
        Ok(())
    }

    /// Numeric LDLᵀ of the Jacobi-scaled `K − σM`.
    ///
    /// An exactly zero (or non-finite) pivot is reported as
    /// [`ModalError::Singular`]; judging small pivots is left to the caller,
    /// who knows whether the shift should give a definite matrix.
    /// The patterns must have been checked with [`Self::check_patterns`].
    pub(crate) fn factor(
        &self,
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        shift: f64,
        par: Par,
    ) -> Result<ShiftedFactor<'_>, ModalError> {
        self.factor_into(k, m, shift, par, Vec::new())
    }

    /// [`Self::factor`] writing the factor into `buffer`, typically the
    /// values of a factor no longer needed ([`ShiftedFactor::into_values`]):
    /// memory the process has already touched costs no page faults, and the
    /// two factors are never alive together.
    pub(crate) fn factor_into(
        &self,
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        shift: f64,
        par: Par,
        buffer: Vec<f64>,
    ) -> Result<ShiftedFactor<'_>, ModalError> {
        let n = self.n();
        let lower = self.lower.as_ref();
        let lower_ptr = lower.col_ptr();
        let mut c = vec![0.0f64; lower.compute_nnz()];
        // a union position p of column j is lower entry p − diag[j] of it, if p ≥ diag[j]
        let mut add = |j: usize, p: usize, v: f64| {
            if let Some(offset) = p.checked_sub(self.diag[j]) {
                c[lower_ptr[j] as usize + offset] += v;
            }
        };
        // iterate by column ranges: faer allows gaps between columns (col_nnz)
        for j in 0..n {
            for pos in k.col_range(j) {
                add(j, self.k_embedding.position(pos), k.val()[pos]);
            }
            for pos in m.col_range(j) {
                add(j, self.m_embedding.position(pos), -shift * m.val()[pos]);
            }
        }
        // the diagonal leads each lower column
        let scale: Vec<f64> = (0..n)
            .map(|j| {
                let d = c[lower_ptr[j] as usize].abs();
                if d > 0.0 && d.is_finite() {
                    2f64.powi(-((d.log2() / 2.0).round() as i32))
                } else {
                    1.0
                }
            })
            .collect();
        for j in 0..n {
            let range = lower.col_range(j);
            for (&i, v) in lower.row_idx_of_col_raw(j).iter().zip(&mut c[range]) {
                *v *= scale[i as usize] * scale[j];
            }
        }
        let matrix = SparseColMatRef::new(lower, &c);
        let mut values = buffer;
        values.clear();
        values.resize(self.symbolic.len_val(), 0.0);
        let mut mem = MemBuffer::new(
            self.symbolic
                .factorize_numeric_ldlt_scratch::<f64>(par, Default::default()),
        );
        let result = self.symbolic.factorize_numeric_ldlt(
            &mut values,
            matrix,
            Side::Lower,
            // off: dynamic regularization would silently change the inertia
            LdltRegularization::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LdltError::ZeroPivot { index }) = result {
            // faer 0.24.4 reports the failing column 1-based from the
            // simplicial kernel and 0-based from the supernodal one
            let index = match self.symbolic.raw() {
                SymbolicCholeskyRaw::Simplicial(_) => index.saturating_sub(1),
                SymbolicCholeskyRaw::Supernodal(_) => index,
            };
            return Err(ModalError::Singular {
                dof: self.original_dof(index),
                shift,
                pivot: 0.0,
            });
        }
        let pivots = read_pivots(&self.symbolic, &values);
        Ok(ShiftedFactor {
            pencil: self,
            shift,
            values,
            scale,
            pivots,
        })
    }

    fn original_dof(&self, permuted: usize) -> usize {
        self.symbolic
            .perm()
            .map_or(permuted, |p| p.arrays().0[permuted] as usize)
    }
}

/// One numeric factorization `K − σM = S⁻¹ P L D Lᵀ Pᵀ S⁻¹`.
#[derive(Debug)]
pub(crate) struct ShiftedFactor<'a> {
    pencil: &'a SymbolicPencil,
    shift: f64,
    values: Vec<f64>,
    scale: Vec<f64>,
    /// D in elimination (permuted) order.
    pivots: Vec<f64>,
}

impl ShiftedFactor<'_> {
    /// The shift σ.
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The factor's storage, for [`SymbolicPencil::factor_into`].
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// Number of negative pivots = number of eigenvalues below σ.
    pub fn negative_pivots(&self) -> usize {
        self.pivots.iter().filter(|&&d| d < 0.0).count()
    }

    /// Algebraically smallest pivot and its (original) DOF: the test for
    /// shifts that must give a positive definite matrix.
    pub fn min_pivot(&self) -> (f64, usize) {
        self.extreme(|d| d)
    }

    /// Pivot of smallest magnitude and its (original) DOF: the test for
    /// indefinite shifts.
    pub fn min_abs_pivot(&self) -> (f64, usize) {
        self.extreme(f64::abs)
    }

    fn extreme(&self, key: impl Fn(f64) -> f64) -> (f64, usize) {
        let (idx, &d) = self
            .pivots
            .iter()
            .enumerate()
            .min_by(|a, b| key(*a.1).total_cmp(&key(*b.1)))
            .unwrap_or((0, &f64::INFINITY));
        (d, self.pencil.original_dof(idx))
    }

    /// `rhs ← (K − σM)⁻¹ rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>, par: Par) {
        self.solve_in_place_with(rhs, par, &mut PanelScratch::default());
    }

    /// [`Self::solve_in_place`] with the panel storage of a supernodal
    /// factor's substitutions kept in `scratch` from solve to solve.
    pub fn solve_in_place_with(
        &self,
        mut rhs: MatMut<'_, f64>,
        par: Par,
        scratch: &mut PanelScratch,
    ) {
        let symbolic = &self.pencil.symbolic;
        if let SymbolicCholeskyRaw::Supernodal(supernodal) = symbolic.raw() {
            let perm = symbolic.perm();
            solve_scaled(supernodal, &self.values, perm, &self.scale, rhs, scratch);
            return;
        }
        let scale_rows = |rhs: &mut MatMut<'_, f64>| {
            for j in 0..rhs.ncols() {
                for (i, s) in self.scale.iter().enumerate() {
                    rhs[(i, j)] *= s;
                }
            }
        };
        scale_rows(&mut rhs);
        let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par));
        LdltRef::new(symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut mem),
        );
        scale_rows(&mut rhs);
    }
}

/// D of a faer LDLᵀ factor, in elimination order (notes §1.4): simplicial
/// columns start with their diagonal; supernodal blocks hold D on theirs.
fn read_pivots(symbolic: &SymbolicCholesky<FactorIndex>, values: &[f64]) -> Vec<f64> {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            let cp = s.col_ptr();
            (0..s.ncols()).map(|j| values[cp[j] as usize]).collect()
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let f = SupernodalLdltRef::new(s, values);
            let mut d = Vec::with_capacity(s.nrows());
            for k in 0..s.n_supernodes() {
                let block = f.supernode(k).val();
                d.extend((0..block.ncols()).map(|i| block[(i, i)]));
            }
            d
        }
    }
}

/// The union pattern of K and M.
#[derive(Debug)]
enum Union {
    /// K's own pattern, which holds M's entries and the diagonal (the assembly's K and M). No
    /// copy is kept (it would cost as much memory as K's pattern): later K's are checked against
    /// its size and a hash of its arrays.
    OfK { nnz: usize, hash: u64 },
    /// A pattern of its own.
    Own(SymbolicSparseColMat<usize>),
}

impl Union {
    fn of_k(k: SymbolicSparseColMatRef<'_, usize>) -> Self {
        Union::OfK {
            nnz: k.compute_nnz(),
            hash: pattern_hash(k),
        }
    }

    /// The pattern, given the K it was built for.
    fn of<'a>(
        &'a self,
        k: SymbolicSparseColMatRef<'a, usize>,
    ) -> SymbolicSparseColMatRef<'a, usize> {
        match self {
            Union::OfK { .. } => k,
            Union::Own(own) => own.as_ref(),
        }
    }

    /// Whether `k` can be the K of this union (an own union is checked through the embeddings).
    fn matches(&self, k: SymbolicSparseColMatRef<'_, usize>) -> bool {
        match self {
            Union::OfK { nnz, hash } => k.compute_nnz() == *nnz && pattern_hash(k) == *hash,
            Union::Own(_) => true,
        }
    }
}

/// A 64-bit multiply–rotate hash of a pattern's column pointers and row indices: it tells an
/// accidental pattern change, at about a nanosecond per entry.
fn pattern_hash(a: SymbolicSparseColMatRef<'_, usize>) -> u64 {
    let mix = |h: u64, x: usize| (h.rotate_left(5) ^ x as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
    let h = a.col_ptr().iter().fold(a.nrows() as u64, |h, &x| mix(h, x));
    let h = a.col_nnz().into_iter().flatten().fold(h, |h, &x| mix(h, x));
    a.row_idx().iter().fold(h, |h, &x| mix(h, x))
}

/// Where the diagonal of each column of `k` is stored, if `k` is stored without gaps with
/// sorted rows and holds the diagonal and every stored entry of `m`: then K's pattern is the
/// union.
fn diagonal_in_k(
    k: SymbolicSparseColMatRef<'_, usize>,
    m: SymbolicSparseColMatRef<'_, usize>,
) -> Option<Vec<usize>> {
    if k.col_nnz().is_some() {
        return None;
    }
    (0..k.ncols())
        .map(|j| {
            let (rows, m_rows) = (k.row_idx_of_col_raw(j), m.row_idx_of_col_raw(j));
            // the assembly's consistent M is stored on K's pattern: equal columns need no search
            if !rows.is_sorted_by(|x, y| x < y)
                || (m_rows != rows && !m_rows.iter().all(|i| rows.binary_search(i).is_ok()))
            {
                return None;
            }
            rows.binary_search(&j)
                .ok()
                .map(|d| k.col_range(j).start + d)
        })
        .collect()
}

/// The lower triangle of `union` (sorted rows, diagonal at `diag`) with
/// 32-bit indices; an error if it does not fit them.
fn lower_triangle(
    union: SymbolicSparseColMatRef<'_, usize>,
    diag: &[usize],
) -> Result<SymbolicSparseColMat<FactorIndex>, ModalError> {
    let n = union.ncols();
    let too_big = || {
        ModalError::Ordering(format!(
            "the pencil's lower triangle ({n} DOFs) exceeds the factorization's 32-bit indices"
        ))
    };
    // rows are below n: once n fits, each fits
    FactorIndex::try_from(n).map_err(|_| too_big())?;
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut rows = Vec::new();
    col_ptr.push(0);
    for (j, &d) in diag.iter().enumerate() {
        let end = union.col_range(j).end;
        let below = &union.row_idx()[d..end];
        rows.extend(below.iter().map(|&i| i as FactorIndex));
        col_ptr.push(FactorIndex::try_from(rows.len()).map_err(|_| too_big())?);
    }
    Ok(SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows))
}

/// Sorted union of the patterns of `a` and `b` plus the diagonal; returns it
/// with the position of each diagonal entry. Only for a K that is not the
/// union itself ([`diagonal_in_k`]), which the assembly's always is.
fn union_pattern(
    a: SymbolicSparseColMatRef<'_, usize>,
    b: SymbolicSparseColMatRef<'_, usize>,
) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
    let n = a.ncols();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(a.compute_nnz().max(b.compute_nnz()) + n);
    let mut diag = Vec::with_capacity(n);
    let mut col = Vec::new();
    col_ptr.push(0);
    for j in 0..n {
        col.clear();
        col.extend_from_slice(a.row_idx_of_col_raw(j));
        col.extend_from_slice(b.row_idx_of_col_raw(j));
        col.push(j);
        col.sort_unstable();
        col.dedup();
        let d = col.binary_search(&j).unwrap_or_default();
        diag.push(row_idx.len() + d);
        row_idx.extend_from_slice(&col);
        col_ptr.push(row_idx.len());
    }
    (
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        diag,
    )
}

/// Where the stored entries of K (or M) go in the union pattern.
#[derive(Debug)]
enum Embedding {
    /// Stored exactly as the union pattern (same columns, no gaps): entry p
    /// is union entry p. The assembly's K and M both are; nothing is copied.
    Union,
    /// Its own pattern (kept to check later matrices) and the union position
    /// of each stored entry.
    Own {
        pattern: SymbolicSparseColMat<usize>,
        map: Vec<usize>,
    },
}

impl Embedding {
    fn new(
        sub: SymbolicSparseColMatRef<'_, usize>,
        union: SymbolicSparseColMatRef<'_, usize>,
    ) -> Result<Self, ModalError> {
        if stored_as(sub, union) {
            return Ok(Embedding::Union);
        }
        let mut map = vec![0; sub.col_ptr()[sub.ncols()]];
        for j in 0..sub.ncols() {
            let urows = union.row_idx_of_col_raw(j);
            let ustart = union.col_range(j).start;
            for (pos, &i) in sub.col_range(j).zip(sub.row_idx_of_col_raw(j)) {
                map[pos] = ustart + urows.binary_search(&i).unwrap_or_default();
            }
        }
        let pattern = sub
            .to_owned()
            .map_err(|e| ModalError::Ordering(format!("{e:?}")))?;
        Ok(Embedding::Own { pattern, map })
    }

    /// Whether `sub` has the pattern this embedding was made for.
    fn matches(
        &self,
        sub: SymbolicSparseColMatRef<'_, usize>,
        union: SymbolicSparseColMatRef<'_, usize>,
    ) -> bool {
        match self {
            Embedding::Union => stored_as(sub, union),
            Embedding::Own { pattern, .. } => same_pattern(sub, pattern.as_ref()),
        }
    }

    /// Union position of stored entry `pos`.
    #[inline]
    fn position(&self, pos: usize) -> usize {
        match self {
            Embedding::Union => pos,
            Embedding::Own { map, .. } => map[pos],
        }
    }
}

/// Whether `a` is stored exactly as `b`: same column pointers, no gaps, same rows.
fn stored_as(a: SymbolicSparseColMatRef<'_, usize>, b: SymbolicSparseColMatRef<'_, usize>) -> bool {
    a.nrows() == b.nrows()
        && a.col_nnz().is_none()
        && b.col_nnz().is_none()
        && a.col_ptr() == b.col_ptr()
        && a.row_idx() == b.row_idx()
}

fn same_pattern(
    a: SymbolicSparseColMatRef<'_, usize>,
    b: SymbolicSparseColMatRef<'_, usize>,
) -> bool {
    a.nrows() == b.nrows()
        && a.ncols() == b.ncols()
        && (0..a.ncols()).all(|j| a.row_idx_of_col_raw(j) == b.row_idx_of_col_raw(j))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};
    use faer::Mat;

    /// 7-point Laplacian on an m³ grid plus identity mass; DOF `loose` gets
    /// neither stiffness nor mass.
    fn laplacian_with_loose_dof(
        m: usize,
        loose: usize,
    ) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
        let n = m * m * m;
        let id = |x: usize, y: usize, z: usize| (z * m + y) * m + x;
        let (mut tk, mut tm) = (vec![], vec![]);
        for z in 0..m {
            for y in 0..m {
                for x in 0..m {
                    let i = id(x, y, z);
                    if i == loose {
                        continue;
                    }
                    tk.push(Triplet::new(i, i, 6.0));
                    tm.push(Triplet::new(i, i, 1.0));
                    for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        let (x2, y2, z2) = (x + dx, y + dy, z + dz);
                        if x2 < m && y2 < m && z2 < m && id(x2, y2, z2) != loose {
                            let j = id(x2, y2, z2);
                            tk.push(Triplet::new(i, j, -1.0));
                            tk.push(Triplet::new(j, i, -1.0));
                        }
                    }
                }
            }
        }
        (
            SparseColMat::try_new_from_triplets(n, n, &tk).unwrap(),
            SparseColMat::try_new_from_triplets(n, n, &tm).unwrap(),
        )
    }

    /// K with the diagonal and M's entries is its own union (no copy), and a K with one
    /// coupling more or fewer is refused. An M stored outside K's pattern gets a union of its
    /// own: with the outside entries stored as zeros the pencil is the same, and so are the
    /// inertia and the solves.
    #[test]
    fn k_is_the_union_and_changed_patterns_are_refused() {
        let (k, m) = laplacian_with_loose_dof(5, usize::MAX);
        let p = SymbolicPencil::new(k.as_ref(), m.as_ref(), OrderingChoice::Amd, 0).unwrap();
        assert!(matches!(p.pattern, Union::OfK { .. }));
        assert!(p.check_patterns(k.as_ref(), m.as_ref()).is_ok());
        let n = k.nrows();
        let triplets = |a: &SparseColMat<usize, f64>| -> Vec<Triplet<usize, usize, f64>> {
            (0..n)
                .flat_map(|j| {
                    let a = a.as_ref();
                    a.row_idx_of_col(j)
                        .zip(a.val_of_col(j))
                        .map(move |(i, &v)| Triplet::new(i, j, v))
                        .collect::<Vec<_>>()
                })
                .collect()
        };
        let mut more = triplets(&k);
        more.extend([Triplet::new(0, n - 1, -0.1), Triplet::new(n - 1, 0, -0.1)]);
        let more = SparseColMat::try_new_from_triplets(n, n, &more).unwrap();
        assert!(p.check_patterns(more.as_ref(), m.as_ref()).is_err());
        let fewer: Vec<_> = triplets(&k)
            .into_iter()
            .filter(|t| t.row != 0 || t.col != 1)
            .collect();
        let fewer = SparseColMat::try_new_from_triplets(n, n, &fewer).unwrap();
        assert!(p.check_patterns(fewer.as_ref(), m.as_ref()).is_err());
        // M storing entries K does not have (as zeros): an own union, the same pencil
        let mut outside = triplets(&m);
        outside.extend([Triplet::new(0, n - 1, 0.0), Triplet::new(n - 1, 0, 0.0)]);
        let outside = SparseColMat::try_new_from_triplets(n, n, &outside).unwrap();
        assert_eq!(outside.compute_nnz(), m.compute_nnz() + 2);
        let own =
            SymbolicPencil::new(k.as_ref(), outside.as_ref(), OrderingChoice::Amd, 0).unwrap();
        assert!(matches!(own.pattern, Union::Own(_)));
        let sigma = 4.3; // 4 itself is an eigenvalue of the 5³ Laplacian
        let a = own
            .factor(k.as_ref(), outside.as_ref(), sigma, Par::Seq)
            .unwrap();
        let b = p.factor(k.as_ref(), m.as_ref(), sigma, Par::Seq).unwrap();
        assert_eq!(a.negative_pivots(), b.negative_pivots());
        let rhs = Mat::from_fn(n, 2, |i, c| (i * (c + 2)) as f64 % 7.0 - 3.0);
        let (mut xa, mut xb) = (rhs.clone(), rhs);
        a.solve_in_place(xa.as_mut(), Par::Seq);
        b.solve_in_place(xb.as_mut(), Par::Seq);
        let diff = (&xa - &xb).norm_max();
        assert!(diff <= 1e-12 * xb.norm_max(), "{diff}");
    }

    #[test]
    fn zero_pivot_is_mapped_to_the_original_dof_for_both_factor_kinds() {
        let loose = 1234;
        let (k, m) = laplacian_with_loose_dof(14, loose);
        for (threshold, supernodal) in [
            (SupernodalThreshold::FORCE_SIMPLICIAL, false),
            (SupernodalThreshold::FORCE_SUPERNODAL, true),
        ] {
            for ordering in [OrderingChoice::Amd, OrderingChoice::Metis] {
                let p =
                    SymbolicPencil::build(k.as_ref(), m.as_ref(), ordering, 0, threshold).unwrap();
                assert_eq!(
                    matches!(p.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
                    supernodal
                );
                match p.factor(k.as_ref(), m.as_ref(), -0.5, Par::Seq) {
                    Err(ModalError::Singular { dof, .. }) => assert_eq!(dof, loose),
                    other => panic!("expected Singular, got {other:?}"),
                }
                // inertia = eigenvalue count below the shift
                let (k2, m2) = laplacian_with_loose_dof(14, usize::MAX);
                let p = SymbolicPencil::build(k2.as_ref(), m2.as_ref(), ordering, 0, threshold)
                    .unwrap();
                // eigenvalues 6 − 2(cos a + cos b + cos c), a = iπ/15
                let mu: Vec<f64> = (1..=14)
                    .map(|i| 2.0 * (i as f64 * std::f64::consts::PI / 15.0).cos())
                    .collect();
                for sigma in [0.5, 4.1, 7.3] {
                    let mut below = 0;
                    for a in &mu {
                        for b in &mu {
                            below += mu.iter().filter(|&c| 6.0 - a - b - c < sigma).count();
                        }
                    }
                    let f = p.factor(k2.as_ref(), m2.as_ref(), sigma, Par::Seq).unwrap();
                    assert_eq!(f.negative_pivots(), below, "sigma {sigma}");
                }
            }
        }
    }

    #[test]
    fn block_solves_of_both_factor_kinds_satisfy_the_shifted_system() {
        // badly scaled (weights 1 … 1e3) and indefinite (σ inside the spectrum)
        let (k, m) = laplacian_with_loose_dof(12, usize::MAX);
        let w = |i: usize| 10f64.powi((i % 4) as i32);
        let weigh = |a: &SparseColMat<usize, f64>| {
            let mut t = vec![];
            for j in 0..a.ncols() {
                for (i, &v) in a.row_idx_of_col(j).zip(a.val_of_col(j)) {
                    t.push(Triplet::new(i, j, v * w(i) * w(j)));
                }
            }
            SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
        };
        let (k, m) = (weigh(&k), weigh(&m));
        let sigma = 4.1;
        let n = k.nrows();
        let mut shifted = k.to_dense();
        shifted -= sigma * m.to_dense();
        let norm_inf = (0..n)
            .map(|i| (0..n).map(|j| shifted[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        for threshold in [
            SupernodalThreshold::FORCE_SIMPLICIAL,
            SupernodalThreshold::FORCE_SUPERNODAL,
        ] {
            let p =
                SymbolicPencil::build(k.as_ref(), m.as_ref(), OrderingChoice::Metis, 0, threshold)
                    .unwrap();
            let f = p.factor(k.as_ref(), m.as_ref(), sigma, Par::Seq).unwrap();
            for cols in [1, 3, 8, 11] {
                let b = faer::Mat::from_fn(n, cols, |i, j| ((i * 31 + j * 17) % 13) as f64 - 6.0);
                let mut x = b.clone();
                f.solve_in_place(x.as_mut(), Par::Seq);
                // backward error, which does not depend on the scaling
                let err =
                    (&shifted * &x - &b).norm_max() / (norm_inf * x.norm_max() + b.norm_max());
                assert!(
                    err < 1e-13,
                    "{threshold:?}, {cols} columns: backward error {err:e}"
                );
            }
        }
    }
}
