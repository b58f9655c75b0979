//! Recycled storage for the block temporaries of the Lanczos iteration.
//!
//! A block step makes about ten n × p temporaries (the solve's right-hand
//! sides, the M-images of the orthogonalisation passes, the new block and
//! its image) and the row-major panels of each product with M. At a million
//! DOFs and p = 6 each is 48 MB, above the size from which the allocator
//! maps fresh pages from the kernel, so allocating them afresh every step
//! made the kernel zero and map some 10 GB over a solve of 20 modes: a
//! third of the Lanczos time (shell1m, `perf record -e page-faults`). Taken
//! from and given back to a [`Workspace`], the same few blocks serve every
//! step.

use faer::Mat;

use super::block_product::PanelScratch;

/// Free n-row blocks and the panel scratch of the products.
#[derive(Debug)]
pub(crate) struct Workspace {
    rows: usize,
    free: Vec<Mat<f64>>,
    /// Row-major panels for [`symmetric_times_into`](super::block_product::symmetric_times_into).
    pub panels: PanelScratch,
}

impl Workspace {
    pub fn new(rows: usize) -> Self {
        Self {
            rows,
            free: Vec::new(),
            panels: PanelScratch::default(),
        }
    }

    /// An n × `cols` block with arbitrary contents: the caller overwrites
    /// every entry (a copy, a product with `Accum::Replace`, a solve of a
    /// copy). Reuses a free block when one is there.
    pub fn block(&mut self, cols: usize) -> Mat<f64> {
        if cols == 0 {
            return Mat::zeros(self.rows, 0);
        }
        let mut b = self
            .free
            .pop()
            .unwrap_or_else(|| Mat::with_capacity(self.rows, cols));
        if b.ncols() >= cols {
            b.truncate(self.rows, cols);
        } else {
            // only the added columns are written (and, when new, faulted in)
            b.resize_with(self.rows, cols, |_, _| 0.0);
        }
        b
    }

    /// Drops the free blocks (before a phase that needs the memory).
    pub fn clear(&mut self) {
        self.free.clear();
        self.panels = PanelScratch::default();
    }

    /// Returns `b` for reuse (blocks of another row count, and empty ones,
    /// are dropped).
    pub fn give(&mut self, b: Mat<f64>) {
        if b.nrows() == self.rows && b.ncols() > 0 {
            self.free.push(b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_returned_block_is_reused_in_place_whatever_width_is_asked() {
        let mut ws = Workspace::new(1000);
        let a = ws.block(6);
        assert_eq!((a.nrows(), a.ncols()), (1000, 6));
        let ptr = a.as_ptr();
        ws.give(a);
        let b = ws.block(4);
        assert_eq!((b.nrows(), b.ncols(), b.as_ptr()), (1000, 4, ptr));
        ws.give(b);
        // wider than the block's columns: grows (in place while within capacity)
        let c = ws.block(6);
        assert_eq!((c.nrows(), c.ncols(), c.as_ptr()), (1000, 6, ptr));
        ws.give(Mat::zeros(10, 3));
        assert_eq!(ws.free.len(), 0, "a block of another row count is not kept");
        assert_eq!(ws.block(0).ncols(), 0);
        ws.give(c);
        ws.clear();
        assert_eq!(ws.free.len(), 0);
    }
}
