//! Helpers of the element unit tests: small dense systems assembled in the test.

use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;

/// Solves K u = f with the dofs in `fixed` prescribed to the given values (dense Cholesky).
pub fn solve_prescribed(
    k: &DMatrix<f64>,
    f: &DVector<f64>,
    fixed: &HashMap<usize, f64>,
) -> DVector<f64> {
    let n = k.nrows();
    let free: Vec<usize> = (0..n).filter(|i| !fixed.contains_key(i)).collect();
    let mut u = DVector::zeros(n);
    for (&i, &v) in fixed {
        u[i] = v;
    }
    let kff = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    // in DOF order: a HashMap's order changed the rounding of this sum from run to run, and
    // the patch tests' conditioning turned that into errors of 3e-10 to 1e-9
    let mut prescribed: Vec<(usize, f64)> = fixed.iter().map(|(&j, &v)| (j, v)).collect();
    prescribed.sort_unstable_by_key(|&(j, _)| j);
    let rhs = DVector::from_fn(free.len(), |i, _| {
        f[free[i]]
            - prescribed
                .iter()
                .map(|&(j, v)| k[(free[i], j)] * v)
                .sum::<f64>()
    });
    let uf = kff
        .cholesky()
        .expect("stiffness not positive definite")
        .solve(&rhs);
    for (i, &d) in free.iter().enumerate() {
        u[d] = uf[i];
    }
    u
}
