//! Fill-reducing orderings: faer's AMD and METIS nested dissection.
//!
//! Nested dissection (George 1973; Karypis & Kumar 1998, METIS) is the
//! ordering of choice for solid-like 3D models: on a 100k-DOF Q1 cube it
//! halved the factor and tripled factorization speed against AMD (notes
//! §1.5). For beam/shell-like models AMD is as good and cheaper, so `Auto`
//! lets the symbolic analysis decide.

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

/// `METIS_NodeND` on the graph of a structurally symmetric pattern.
///
/// Returns faer's (forward, inverse) permutation arrays: METIS's `perm[i]`
/// is the original index of the `i`-th eliminated vertex, which is exactly
/// faer's forward array (`x'[i] = x[fwd[i]]`).
pub(crate) fn metis_nested_dissection(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<(Vec<usize>, Vec<usize>), ModalError> {
    let n = pattern.ncols();
    let too_big = |what: &str| ModalError::Ordering(format!("{what} exceeds METIS's 32-bit index"));
    let mut xadj: Vec<i32> = Vec::with_capacity(n + 1);
    let mut adjncy: Vec<i32> = Vec::with_capacity(pattern.compute_nnz());
    xadj.push(0);
    for j in 0..n {
        for &i in pattern.row_idx_of_col_raw(j) {
            if i != j {
                adjncy.push(i32::try_from(i).map_err(|_| too_big("dof count"))?);
            }
        }
        xadj.push(i32::try_from(adjncy.len()).map_err(|_| too_big("graph size"))?);
    }
    let mut nvtxs = i32::try_from(n).map_err(|_| too_big("dof count"))?;
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    let mut perm = vec![0i32; n];
    let mut iperm = vec![0i32; n];
    // SAFETY: all arrays have the sizes METIS_NodeND documents (xadj: n+1,
    // adjncy: xadj[n], perm/iperm: n, options: METIS_NOPTIONS); vwgt may be null.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
        metis_sys::METIS_NodeND(
            &mut nvtxs,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            std::ptr::null_mut(),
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
    let to_usize = |v: Vec<i32>| v.into_iter().map(|x| x as usize).collect::<Vec<_>>();
    Ok((to_usize(perm), to_usize(iperm)))
}
