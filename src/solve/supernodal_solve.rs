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
//! factor per substitution. The rows of a wide supernode's pattern, which
//! every group of its columns updates, are copied into a contiguous block
//! first ([`GATHER_COLUMNS`]); the diagonal block's rows already are one.
//! With fused multiply-adds, this took the fastest of 15 six-column solves
//! with the 100k-DOF hex girder's factor to 0.76–0.92 of the previous
//! kernel's, both timed alternately in one process (docs/performance.md).
//!
//! Layout of faer's supernodal factor (`SymbolicSupernodalCholesky`):
//! supernode `s` owns the columns `begin[s]..end[s]`; its values are a
//! column-major block of `size + pattern.len()` rows — the dense unit lower
//! triangle (D on its diagonal) over the rows of its `pattern`.

use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::MatMut;

use super::block_product::PanelScratch;
use super::panels::{madd, row, row_mut, run, PanelKernel, PANEL};

/// `rhs ← S·(P L D Lᵀ Pᵀ)⁻¹·S·rhs` for the factor of the scaled, permuted
/// matrix: `perm` maps elimination order to original DOFs (x_perm[i] =
/// rhs[fwd[i]]), `scale` is the diagonal S in original order. The panel and
/// the gathered pattern rows are `scratch`'s two panels.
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
        let (x, gathered) = scratch.panels(n * w);
        for c in 0..w {
            let col = rhs.as_ref().col(start + c);
            for (i, &f) in fwd.iter().enumerate() {
                let f = f as usize;
                x[i * w + c] = scale[f] * col[f];
            }
        }
        let mut kernel = Substitution {
            symbolic,
            values,
            gathered,
        };
        run(&mut kernel, w, x);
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

/// Supernodes of at least this many columns copy their pattern's rows into
/// a contiguous block for the substitution: the rows are then visited once
/// per group of [`COLUMNS`] factor columns without indirection, at the cost
/// of one gather (and a scatter forward). Narrower supernodes visit them
/// once or twice and update them in place.
const GATHER_COLUMNS: usize = 32;

/// L D Lᵀ x = b in place on a row-major panel; `gathered` holds a copy of
/// the pattern rows of one wide supernode.
struct Substitution<'a> {
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    values: &'a [f64],
    gathered: &'a mut [f64],
}

impl PanelKernel for Substitution<'_> {
    #[inline(always)]
    fn run<const W: usize, const FUSED: bool>(&mut self, x: &mut [f64]) {
        substitute::<W, FUSED>(self.symbolic, self.values, x, self.gathered)
    }
}

/// Where the pattern rows of the supernode being substituted are: in the
/// panel (updated through the pattern's indices) or gathered.
enum PatternRows<'g> {
    InPlace,
    Gathered(&'g mut [f64]),
}

#[inline(always)]
fn substitute<const W: usize, const FUSED: bool>(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    x: &mut [f64],
    gathered: &mut [f64],
) {
    for s in supernodes(symbolic, values) {
        let mut rows = pattern_rows::<W>(&s, x, gathered);
        let mut c = 0;
        while c < s.size {
            if s.size - c >= COLUMNS {
                forward::<W, COLUMNS, FUSED>(&s, c, x, &mut rows);
                c += COLUMNS;
            } else {
                forward::<W, 1, FUSED>(&s, c, x, &mut rows);
                c += 1;
            }
        }
        if let PatternRows::Gathered(g) = rows {
            for (k, &i) in s.pattern.iter().enumerate() {
                *row_mut::<W>(x, i as usize) = row::<W>(g, k);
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
        let rows = pattern_rows::<W>(&s, x, gathered);
        // the same column blocks as forward, last first
        let tail = s.size % COLUMNS;
        let mut c = s.size;
        for _ in 0..tail {
            c -= 1;
            backward::<W, 1, FUSED>(&s, c, x, &rows);
        }
        while c > 0 {
            c -= COLUMNS;
            backward::<W, COLUMNS, FUSED>(&s, c, x, &rows);
        }
    }
}

/// The pattern rows of `s`: gathered into `gathered` if `s` is wide.
#[inline(always)]
fn pattern_rows<'g, const W: usize>(
    s: &Supernode<'_>,
    x: &[f64],
    gathered: &'g mut [f64],
) -> PatternRows<'g> {
    if s.size < GATHER_COLUMNS {
        return PatternRows::InPlace;
    }
    let g = &mut gathered[..s.pattern.len() * W];
    for (k, &i) in s.pattern.iter().enumerate() {
        *row_mut::<W>(g, k) = row::<W>(x, i as usize);
    }
    PatternRows::Gathered(g)
}

/// The factor columns `c..c+B` of `s` below row `c+B`, split into the rows
/// of the diagonal block and those of the pattern.
#[inline(always)]
fn column_parts<'v, const B: usize>(
    s: &Supernode<'v>,
    c: usize,
) -> ([&'v [f64]; B], [&'v [f64]; B]) {
    let rows = s.size + s.pattern.len();
    let values = s.values;
    let diag = std::array::from_fn(|t| &values[(c + t) * rows + c + B..(c + t) * rows + s.size]);
    let pattern = std::array::from_fn(|t| &values[(c + t) * rows + s.size..(c + t + 1) * rows]);
    (diag, pattern)
}

/// `row −= Σ_t l[t]·xc[t]`.
#[inline(always)]
fn subtract_row<const W: usize, const B: usize, const FUSED: bool>(
    l: [f64; B],
    row: &mut [f64; W],
    xc: &[[f64; W]; B],
) {
    for t in 0..B {
        for j in 0..W {
            row[j] = madd::<FUSED>(-l[t], xc[t][j], row[j]);
        }
    }
}

/// `acc[t] += l[t]·row`.
#[inline(always)]
fn accumulate_row<const W: usize, const B: usize, const FUSED: bool>(
    l: [f64; B],
    row: &[f64; W],
    acc: &mut [[f64; W]; B],
) {
    for t in 0..B {
        for j in 0..W {
            acc[t][j] = madd::<FUSED>(l[t], row[j], acc[t][j]);
        }
    }
}

/// Entry `r` of each of the `B` factor columns.
#[inline(always)]
fn entries<const B: usize>(cols: &[&[f64]; B], r: usize) -> [f64; B] {
    std::array::from_fn(|t| cols[t][r])
}

/// Forward step for the factor columns `c..c+B` of supernode `s`: solve
/// their unit lower B×B triangle, then subtract their contribution from
/// every row below (the rest of the diagonal block, then the pattern).
#[inline(always)]
fn forward<const W: usize, const B: usize, const FUSED: bool>(
    s: &Supernode<'_>,
    c: usize,
    x: &mut [f64],
    pattern_rows: &mut PatternRows<'_>,
) {
    let mut xc = [[0.0; W]; B];
    for t in 0..B {
        let mut v = row::<W>(x, s.start + c + t);
        for (u, xu) in xc.iter().enumerate().take(t) {
            let l = s.at(c + t, c + u);
            for j in 0..W {
                v[j] = madd::<FUSED>(-l, xu[j], v[j]);
            }
        }
        xc[t] = v;
        *row_mut::<W>(x, s.start + c + t) = v;
    }
    let (diag, pattern) = column_parts::<B>(s, c);
    let below = &mut x[(s.start + c + B) * W..(s.start + s.size) * W];
    for (r, xi) in below.chunks_exact_mut(W).enumerate() {
        let xi: &mut [f64; W] = xi.try_into().expect("row of W values");
        subtract_row::<W, B, FUSED>(entries(&diag, r), xi, &xc);
    }
    match pattern_rows {
        PatternRows::InPlace => {
            for (r, &i) in s.pattern.iter().enumerate() {
                subtract_row::<W, B, FUSED>(entries(&pattern, r), row_mut::<W>(x, i as usize), &xc);
            }
        }
        PatternRows::Gathered(g) => {
            for (r, xi) in g.chunks_exact_mut(W).enumerate() {
                let xi: &mut [f64; W] = xi.try_into().expect("row of W values");
                subtract_row::<W, B, FUSED>(entries(&pattern, r), xi, &xc);
            }
        }
    }
}

/// Backward step for the factor columns `c..c+B`: subtract the rows below
/// (already final), then solve their unit upper B×B triangle (Lᵀ).
#[inline(always)]
fn backward<const W: usize, const B: usize, const FUSED: bool>(
    s: &Supernode<'_>,
    c: usize,
    x: &mut [f64],
    pattern_rows: &PatternRows<'_>,
) {
    let (diag, pattern) = column_parts::<B>(s, c);
    let mut acc = [[0.0; W]; B];
    let below = &x[(s.start + c + B) * W..(s.start + s.size) * W];
    for (r, xi) in below.chunks_exact(W).enumerate() {
        let xi: &[f64; W] = xi.try_into().expect("row of W values");
        accumulate_row::<W, B, FUSED>(entries(&diag, r), xi, &mut acc);
    }
    match pattern_rows {
        PatternRows::InPlace => {
            for (r, &i) in s.pattern.iter().enumerate() {
                accumulate_row::<W, B, FUSED>(
                    entries(&pattern, r),
                    &row::<W>(x, i as usize),
                    &mut acc,
                );
            }
        }
        PatternRows::Gathered(g) => {
            for (r, xi) in g.chunks_exact(W).enumerate() {
                let xi: &[f64; W] = xi.try_into().expect("row of W values");
                accumulate_row::<W, B, FUSED>(entries(&pattern, r), xi, &mut acc);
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
                v[j] = madd::<FUSED>(-l, xu[j], v[j]);
            }
        }
        *row_mut::<W>(x, s.start + c + t) = v;
    }
}
