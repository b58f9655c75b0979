//! Forward and backward substitution with a supernodal LDLᵀ factor for a
//! block of right-hand sides.
//!
//! The shift-invert Lanczos spends most of its time here: every block step
//! solves with the whole factor, whose entries (23 M at 100k solid DOFs)
//! are read once forward and once backward. faer's supernodal solve runs
//! each supernode's off-diagonal update as a general matrix product on a
//! gathered copy of the right-hand sides, which for the few columns of a
//! Lanczos block packs the factor block first and so reads it twice. Here
//! the right-hand sides are kept in row-major order, so each factor entry
//! multiplies one contiguous row of the block in place: one pass over the
//! factor per substitution, no gather or scatter copies.
//!
//! Layout of faer's supernodal factor (`SymbolicSupernodalCholesky`):
//! supernode `s` owns the columns `begin[s]..end[s]`; its values are a
//! column-major block of `size + pattern.len()` rows — the dense unit lower
//! triangle (D on its diagonal) over the rows of its `pattern`.

use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::MatMut;

use super::block_product::PanelScratch;
use super::panels::{row, row_mut, run, PanelKernel, PANEL};

/// `rhs ← S·(P L D Lᵀ Pᵀ)⁻¹·S·rhs` for the factor of the scaled, permuted
/// matrix: `perm` maps elimination order to original DOFs (x_perm[i] =
/// rhs[fwd[i]]), `scale` is the diagonal S in original order. The panel is
/// one of `scratch`'s.
pub(crate) fn solve_scaled(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    perm: Option<PermRef<'_, u32>>,
    scale: &[f64],
    mut rhs: MatMut<'_, f64>,
    scratch: &mut PanelScratch,
) {
    let (n, k) = (rhs.nrows(), rhs.ncols());
    let identity: Vec<u32>;
    let fwd: &[u32] = match perm {
        Some(p) => p.arrays().0,
        None => {
            identity = (0..n as u32).collect();
            &identity
        }
    };
    let mut start = 0;
    while start < k {
        let w = PANEL.min(k - start);
        let x = scratch.panel(n * w);
        for c in 0..w {
            let col = rhs.as_ref().col(start + c);
            for (i, &f) in fwd.iter().enumerate() {
                let f = f as usize;
                x[i * w + c] = scale[f] * col[f];
            }
        }
        run(&Substitution { symbolic, values }, w, x);
        for c in 0..w {
            let mut col = rhs.as_mut().col_mut(start + c);
            for (i, &f) in fwd.iter().enumerate() {
                let f = f as usize;
                col[f] = scale[f] * x[i * w + c];
            }
        }
        start += w;
    }
}

/// One supernode's block: its first column, width, row pattern below the
/// diagonal block and column-major values.
struct Supernode<'a> {
    start: usize,
    size: usize,
    pattern: &'a [u32],
    values: &'a [f64],
}

impl Supernode<'_> {
    /// Entry (r, c) of the block, r counting the diagonal block's rows first.
    #[inline(always)]
    fn at(&self, r: usize, c: usize) -> f64 {
        self.values[c * (self.size + self.pattern.len()) + r]
    }

    /// The unknowns of the block's rows from `r` on: the rest of the
    /// diagonal block, then the pattern.
    #[inline(always)]
    fn rows_below(&self, r: usize) -> impl Iterator<Item = usize> + '_ {
        (self.start + r..self.start + self.size).chain(self.pattern.iter().map(|&i| i as usize))
    }
}

fn supernodes<'a>(
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    values: &'a [f64],
) -> impl DoubleEndedIterator<Item = Supernode<'a>> {
    let (begin, end) = (symbolic.supernode_begin(), symbolic.supernode_end());
    let val_ptr = symbolic.col_ptr_for_val();
    (0..symbolic.n_supernodes()).map(move |s| {
        let node = symbolic.supernode(s);
        Supernode {
            start: begin[s] as usize,
            size: (end[s] - begin[s]) as usize,
            pattern: node.pattern(),
            values: &values[val_ptr[s] as usize..val_ptr[s + 1] as usize],
        }
    })
}

/// Factor columns handled together: each update of a right-hand-side row
/// then carries `COLUMNS·W` multiply-adds (register-resident), not `W`.
const COLUMNS: usize = 4;

/// L D Lᵀ x = b in place on a row-major panel.
struct Substitution<'a> {
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    values: &'a [f64],
}

impl PanelKernel for Substitution<'_> {
    #[inline(always)]
    fn run<const W: usize>(&self, x: &mut [f64]) {
        substitute::<W>(self.symbolic, self.values, x)
    }
}

#[inline(always)]
fn substitute<const W: usize>(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    x: &mut [f64],
) {
    for s in supernodes(symbolic, values) {
        let mut c = 0;
        while c < s.size {
            if s.size - c >= COLUMNS {
                forward::<W, COLUMNS>(&s, c, x);
                c += COLUMNS;
            } else {
                forward::<W, 1>(&s, c, x);
                c += 1;
            }
        }
    }
    for s in supernodes(symbolic, values) {
        for c in 0..s.size {
            let d = s.at(c, c);
            for v in row_mut::<W>(x, s.start + c).iter_mut() {
                *v /= d;
            }
        }
    }
    for s in supernodes(symbolic, values).rev() {
        // the same column blocks as forward, last first
        let tail = s.size % COLUMNS;
        let mut c = s.size;
        for _ in 0..tail {
            c -= 1;
            backward::<W, 1>(&s, c, x);
        }
        while c > 0 {
            c -= COLUMNS;
            backward::<W, COLUMNS>(&s, c, x);
        }
    }
}

/// Forward step for the factor columns `c..c+B` of supernode `s`: solve
/// their unit lower B×B triangle, then subtract their contribution from
/// every row below (the rest of the diagonal block, then the pattern).
#[inline(always)]
fn forward<const W: usize, const B: usize>(s: &Supernode<'_>, c: usize, x: &mut [f64]) {
    let mut xc = [[0.0; W]; B];
    for t in 0..B {
        let mut v = row::<W>(x, s.start + c + t);
        for (u, xu) in xc.iter().enumerate().take(t) {
            let l = s.at(c + t, c + u);
            for j in 0..W {
                v[j] -= l * xu[j];
            }
        }
        xc[t] = v;
        *row_mut::<W>(x, s.start + c + t) = v;
    }
    let rows = s.size + s.pattern.len();
    let cols: [&[f64]; B] =
        std::array::from_fn(|t| &s.values[(c + t) * rows + c + B..(c + t + 1) * rows]);
    for (r, i) in s.rows_below(c + B).enumerate() {
        let xi = row_mut::<W>(x, i);
        for t in 0..B {
            let l = cols[t][r];
            for j in 0..W {
                xi[j] -= l * xc[t][j];
            }
        }
    }
}

/// Backward step for the factor columns `c..c+B`: subtract the rows below
/// (already final), then solve their unit upper B×B triangle (Lᵀ).
#[inline(always)]
fn backward<const W: usize, const B: usize>(s: &Supernode<'_>, c: usize, x: &mut [f64]) {
    let rows = s.size + s.pattern.len();
    let cols: [&[f64]; B] =
        std::array::from_fn(|t| &s.values[(c + t) * rows + c + B..(c + t + 1) * rows]);
    let mut acc = [[0.0; W]; B];
    for (r, i) in s.rows_below(c + B).enumerate() {
        let xi = row::<W>(x, i);
        for t in 0..B {
            let l = cols[t][r];
            for j in 0..W {
                acc[t][j] += l * xi[j];
            }
        }
    }
    for t in (0..B).rev() {
        let mut v = row::<W>(x, s.start + c + t);
        for j in 0..W {
            v[j] -= acc[t][j];
        }
        for u in t + 1..B {
            let l = s.at(c + u, c + t);
            let xu = row::<W>(x, s.start + c + u);
            for j in 0..W {
                v[j] -= l * xu[j];
            }
        }
        *row_mut::<W>(x, s.start + c + t) = v;
    }
}
