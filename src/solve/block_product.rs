//! Products of a symmetric sparse matrix with a block of vectors.
//!
//! The Lanczos iteration multiplies M by blocks of a few columns twice per
//! step, and the verification multiplies K and M by all returned modes.
//! A column-by-column sparse × dense product reads the matrix once per
//! column; on the 100k-DOF solid benchmark that made the M products a
//! quarter of the whole solve. Here the block is copied to row-major order
//! so that every matrix entry multiplies one contiguous row of the block:
//! the matrix is read once per panel of up to six columns (see
//! [`panels`](super::panels)).
//!
//! The matrix must be symmetric and stored with both triangles (as the
//! assembly stores K and M): column j is then row j, and the product is a
//! gather `y_j = Σ_i a_ij x_i` that writes each output row once.

use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, MatRef, Par};
use rayon::prelude::*;

use super::panels::{madd, row, run, PanelKernel, PANEL};

/// Output rows per parallel task (enough work to amortise scheduling).
const ROWS_PER_TASK: usize = 4096;

/// `A·X` for a symmetric `A` stored with both triangles.
pub(crate) fn symmetric_times(
    a: SparseColMatRef<'_, usize, f64>,
    x: MatRef<'_, f64>,
    par: Par,
) -> faer::Mat<f64> {
    let mut y = faer::Mat::zeros(x.nrows(), x.ncols());
    symmetric_times_into(a, x, y.as_mut(), par, &mut PanelScratch::default());
    y
}

/// Row-major copies of a panel's input and output, kept from product to
/// product (see [`Workspace`](super::workspace::Workspace)).
#[derive(Debug, Default)]
pub(crate) struct PanelScratch {
    input: Vec<f64>,
    output: Vec<f64>,
}

impl PanelScratch {
    /// The two panels of `len` entries, contents arbitrary.
    pub(crate) fn panels(&mut self, len: usize) -> (&mut [f64], &mut [f64]) {
        for p in [&mut self.input, &mut self.output] {
            if p.len() < len {
                p.resize(len, 0.0);
            }
        }
        (&mut self.input[..len], &mut self.output[..len])
    }
}

/// [`symmetric_times`] into `y` (every entry overwritten).
pub(crate) fn symmetric_times_into(
    a: SparseColMatRef<'_, usize, f64>,
    x: MatRef<'_, f64>,
    mut y: MatMut<'_, f64>,
    par: Par,
    scratch: &mut PanelScratch,
) {
    let (n, k) = (x.nrows(), x.ncols());
    debug_assert_eq!(a.nrows(), n);
    debug_assert_eq!((y.nrows(), y.ncols()), (n, k));
    let mut start = 0;
    while start < k {
        let w = PANEL.min(k - start);
        let (input, output) = scratch.panels(n * w);
        for c in 0..w {
            for (i, v) in x.col(start + c).iter().enumerate() {
                input[i * w + c] = *v;
            }
        }
        let mut gather = Gather { a, input, first: 0 };
        match par {
            Par::Seq => run(&mut gather, w, output),
            Par::Rayon(_) => output
                .par_chunks_mut(ROWS_PER_TASK * w)
                .enumerate()
                .for_each(|(t, chunk)| {
                    let mut part = Gather {
                        first: t * ROWS_PER_TASK,
                        ..gather
                    };
                    run(&mut part, w, chunk)
                }),
        }
        for c in 0..w {
            for (i, v) in y.as_mut().col_mut(start + c).iter_mut().enumerate() {
                *v = output[i * w + c];
            }
        }
        start += w;
    }
}

/// `y_j = Σ_i a_ij x_i` for the output rows `first..` of a panel.
#[derive(Clone, Copy)]
struct Gather<'a> {
    a: SparseColMatRef<'a, usize, f64>,
    input: &'a [f64],
    first: usize,
}

impl PanelKernel for Gather<'_> {
    #[inline(always)]
    fn run<const W: usize, const FUSED: bool>(&mut self, output: &mut [f64]) {
        let (rows, vals) = (self.a.row_idx(), self.a.val());
        for (r, out) in output.chunks_exact_mut(W).enumerate() {
            let range = self.a.col_range(self.first + r);
            let mut acc = [0.0; W];
            for (&i, &v) in rows[range.clone()].iter().zip(&vals[range]) {
                let xi = row::<W>(self.input, i);
                for j in 0..W {
                    acc[j] = madd::<FUSED>(v, xi[j], acc[j]);
                }
            }
            out.copy_from_slice(&acc);
        }
    }
}

/// A copy of `a` without its stored zeros, or `None` when fewer than a
/// quarter of its entries are zero (the copy would cost more memory than it
/// saves reading). The assembly stores element matrices with their full DOF
/// pattern, and a consistent solid mass couples only equal components: two
/// thirds of M's stored entries are zero, and a product reads every stored
/// entry.
pub(crate) fn without_zeros(
    a: SparseColMatRef<'_, usize, f64>,
) -> Option<SparseColMat<usize, f64>> {
    let zeros = a.val().iter().filter(|&&v| v == 0.0).count();
    if 4 * zeros < a.val().len() {
        return None;
    }
    let mut col_ptr = Vec::with_capacity(a.ncols() + 1);
    let (mut rows, mut vals) = (vec![], vec![]);
    col_ptr.push(0);
    for j in 0..a.ncols() {
        let range = a.col_range(j);
        for (&i, &v) in a.row_idx()[range.clone()].iter().zip(&a.val()[range]) {
            if v != 0.0 {
                rows.push(i);
                vals.push(v);
            }
        }
        col_ptr.push(rows.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(a.nrows(), a.ncols(), col_ptr, None, rows);
    Some(SparseColMat::new(symbolic, vals))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::linalg::matmul::sparse_dense_matmul;
    use faer::sparse::{SparseColMat, Triplet};
    use faer::{Accum, Mat};

    /// A symmetric band matrix with an irregular pattern and both triangles stored.
    fn symmetric(n: usize) -> SparseColMat<usize, f64> {
        let mut t = vec![];
        for i in 0..n {
            t.push(Triplet::new(i, i, 4.0 + i as f64 * 0.01));
            if i + 2 < n {
                // stored zeros, as the assembly leaves them
                t.push(Triplet::new(i, i + 2, 0.0));
                t.push(Triplet::new(i + 2, i, 0.0));
            }
            for d in [1usize, 3, 7] {
                if i + d < n && (i * d) % 5 != 0 {
                    let v = 1.0 / (1.0 + (i + d) as f64);
                    t.push(Triplet::new(i, i + d, v));
                    t.push(Triplet::new(i + d, i, v));
                }
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    #[test]
    fn equals_the_column_by_column_product_for_every_block_width_and_parallelism() {
        let n = 10_000;
        let a = symmetric(n);
        let mut stale = PanelScratch::default();
        stale.panels(n * PANEL).0.fill(f64::NAN);
        for p in [1, 3, 8] {
            let x = Mat::from_fn(n, p, |i, c| ((i * 7 + c * 13) % 17) as f64 - 8.0);
            let mut reference = Mat::zeros(n, p);
            sparse_dense_matmul(
                reference.as_mut(),
                Accum::Replace,
                a.as_ref(),
                x.as_ref(),
                1.0,
                Par::Seq,
            );
            let pruned = without_zeros(a.as_ref()).expect("a third of the entries are zero");
            for (matrix, par) in [
                (a.as_ref(), Par::Seq),
                (a.as_ref(), Par::rayon(2)),
                (pruned.as_ref(), Par::Seq),
            ] {
                let y = symmetric_times(matrix, x.as_ref(), par);
                let err = (&y - &reference).norm_max() / reference.norm_max();
                assert!(err < 1e-15, "p = {p}, {par:?}: {err:e}");
                // into stale storage: a scratch used for a wider block, y full of NaN
                let mut y = Mat::full(n, p, f64::NAN);
                symmetric_times_into(matrix, x.as_ref(), y.as_mut(), par, &mut stale);
                let err = (&y - &reference).norm_max() / reference.norm_max();
                assert!(err < 1e-15, "into, p = {p}, {par:?}: {err:e}");
            }
        }
    }
}
