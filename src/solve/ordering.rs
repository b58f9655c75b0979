//! Fill-reducing orderings: faer's AMD and METIS nested dissection.
//!
//! Nested dissection (George 1973; Karypis & Kumar 1998, METIS) is the
//! ordering of choice for solid-like 3D models: on a 100k-DOF Q1 cube it
//! halved the factor and tripled factorization speed against AMD (notes
//! §1.5). For beam/shell-like models AMD is as good and cheaper, so `Auto`
//! lets the symbolic analysis decide.
//!
//! METIS runs on the graph of grid points. The DOFs of a grid point are
//! consecutive and coupled to the same DOFs, so their columns of the pattern
//! are identical: one supervariable. METIS orders the quotient graph of
//! supervariables, weighted by their sizes, and each supervariable's DOFs
//! are eliminated together (graph compression, Ashcraft 1995): a 3-DOF solid
//! graph has 9 times, a 6-DOF shell graph 36 times fewer edges. AMD alone
//! (below `metis_min_dofs`, or when asked for) runs on the DOF graph: on a
//! slender cantilever (tests/solve_analytic.rs) AMD on the point graph moved
//! λ₁ by 1.4e-10 against 3e-12, as the elimination order inside a point
//! changes the rounding of the factor. The AMD candidate that `Auto` weighs
//! against METIS on larger models is ordered on the point graph too: on the
//! DOF graph it cost 2.6 s of a 1M-DOF shell's 4.6 s analysis.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

use super::error::ModalError;

/// The ordering actually used (reported in the statistics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrderingKind {
    /// Approximate minimum degree (faer).
    Amd,
    /// METIS nested dissection.
    Metis,
}

/// faer's (forward, inverse) permutation arrays: `fwd[i]` is the original
/// index of the `i`-th eliminated DOF.
pub(crate) type Permutation = (Vec<usize>, Vec<usize>);

/// The graph of grid points: the quotient graph of a structurally symmetric
/// pattern whose runs of consecutive identical columns (supervariables) are
/// merged.
pub(crate) struct PointGraph {
    /// Supervariable `s` holds the DOFs `start[s]..start[s + 1]`.
    start: Vec<usize>,
    /// Adjacency of the supervariables, without self loops, sorted.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl PointGraph {
    pub fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Self {
        let n = pattern.ncols();
        let mut start = vec![0];
        let mut group = vec![0usize; n];
        for (j, g) in group.iter_mut().enumerate().skip(1) {
            if pattern.row_idx_of_col_raw(j) != pattern.row_idx_of_col_raw(j - 1) {
                start.push(j);
            }
            *g = start.len() - 1;
        }
        start.push(n);
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for (s, &first) in start[..start.len() - 1].iter().enumerate() {
            let mut last = usize::MAX;
            for &i in pattern.row_idx_of_col_raw(first) {
                // rows are sorted and supervariables are runs: groups come sorted
                let g = group[i];
                if g != s && g != last {
                    row_idx.push(g);
                    last = g;
                }
            }
            col_ptr.push(row_idx.len());
        }
        Self {
            start,
            col_ptr,
            row_idx,
        }
    }

    fn len(&self) -> usize {
        self.start.len() - 1
    }

    fn size(&self, s: usize) -> usize {
        self.start[s + 1] - self.start[s]
    }

    /// The DOF permutation that eliminates the supervariables in `order`
    /// (forward: the `i`-th eliminated supervariable), each one's DOFs
    /// together and in their own order.
    fn expand(&self, order: &[usize]) -> Permutation {
        let n = *self.start.last().expect("start has n at its end");
        let mut fwd = Vec::with_capacity(n);
        for &s in order {
            fwd.extend(self.start[s]..self.start[s + 1]);
        }
        let mut inv = vec![0; n];
        for (i, &f) in fwd.iter().enumerate() {
            inv[f] = i;
        }
        (fwd, inv)
    }

    /// faer's AMD on the point graph (supervariable sizes are not weighed),
    /// expanded to DOFs.
    pub fn amd(&self) -> Result<Permutation, ModalError> {
        let n = self.len();
        let graph = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let mut mem = MemBuffer::new(amd::order_maybe_unsorted_scratch::<usize>(
            n,
            self.row_idx.len(),
        ));
        amd::order_maybe_unsorted(
            &mut perm,
            &mut perm_inv,
            graph,
            amd::Control::default(),
            MemStack::new(&mut mem),
        )
        .map_err(|e| ModalError::Ordering(format!("AMD on the point graph: {e:?}")))?;
        Ok(self.expand(&perm))
    }

    /// `METIS_NodeND` on the point graph weighted by supervariable size,
    /// expanded to the DOFs.
    pub fn metis(&self) -> Result<Permutation, ModalError> {
        let too_big =
            |what: &str| ModalError::Ordering(format!("{what} exceeds METIS's 32-bit index"));
        let index = |v: usize, what: &str| i32::try_from(v).map_err(|_| too_big(what));
        let mut xadj = self
            .col_ptr
            .iter()
            .map(|&p| index(p, "graph size"))
            .collect::<Result<Vec<_>, _>>()?;
        let mut adjncy = self
            .row_idx
            .iter()
            .map(|&i| index(i, "grid count"))
            .collect::<Result<Vec<_>, _>>()?;
        let mut vwgt = (0..self.len())
            .map(|s| index(self.size(s), "supervariable size"))
            .collect::<Result<Vec<_>, _>>()?;
        let mut nvtxs = index(self.len(), "grid count")?;
        let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
        let mut perm = vec![0i32; self.len()];
        let mut iperm = vec![0i32; self.len()];
        // SAFETY: all arrays have the sizes METIS_NodeND documents (xadj: n+1,
        // adjncy: xadj[n], vwgt/perm/iperm: n, options: METIS_NOPTIONS).
        let status = unsafe {
            metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
            options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
            metis_sys::METIS_NodeND(
                &mut nvtxs,
                xadj.as_mut_ptr(),
                adjncy.as_mut_ptr(),
                vwgt.as_mut_ptr(),
                options.as_mut_ptr(),
                perm.as_mut_ptr(),
                iperm.as_mut_ptr(),
            )
        };
        if status != metis_sys::rstatus_et_METIS_OK {
            return Err(ModalError::Ordering(format!(
                "METIS_NodeND returned {status}"
            )));
        }
        // METIS's perm[i] is the i-th eliminated vertex
        let order: Vec<usize> = perm.into_iter().map(|s| s as usize).collect();
        Ok(self.expand(&order))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::SymbolicSparseColMat;

    /// The pattern of a chain of `points` grid points with `dofs` DOFs each
    /// (neighbouring points coupled), plus one lone DOF at the end.
    fn chain(points: usize, dofs: usize) -> SymbolicSparseColMat<usize> {
        let n = points * dofs + 1;
        let point = |j: usize| (j / dofs).min(points);
        let mut col_ptr = vec![0];
        let mut rows = Vec::new();
        for j in 0..n {
            rows.extend((0..n).filter(|&i| point(i).abs_diff(point(j)) <= 1));
            col_ptr.push(rows.len());
        }
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows)
    }

    fn is_permutation((fwd, inv): &Permutation, n: usize) -> bool {
        fwd.len() == n && (0..n).all(|i| inv[fwd[i]] == i)
    }

    #[test]
    fn grid_points_become_supervariables_and_stay_together() {
        let p = chain(5, 3);
        let g = PointGraph::new(p.as_ref());
        assert_eq!(g.start, vec![0, 3, 6, 9, 12, 15, 16]);
        // interior points see their two neighbours; the lone DOF is point 4's neighbour
        assert_eq!(&g.row_idx[g.col_ptr[2]..g.col_ptr[3]], &[1, 3]);
        assert_eq!(&g.row_idx[g.col_ptr[5]..g.col_ptr[6]], &[4]);
        let perm = g.metis().unwrap();
        assert!(is_permutation(&perm, 16));
        // each point's DOFs are eliminated together and in order
        for (i, &dof) in perm.0.iter().enumerate() {
            if dof < 15 && dof % 3 != 0 {
                assert_eq!(perm.0[i - 1], dof - 1);
            }
        }
    }
}
