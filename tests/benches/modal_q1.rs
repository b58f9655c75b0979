//! Benchmark of the modal solver on a 3-D Q1 Laplacian (closed-form eigenvalues with 3- and
//! 6-fold clusters): `cargo bench --bench modal_q1` (BENCH_N1=46 gives n ≈ 97k).

#[path = "../common/mod.rs"]
mod common;

use boomdyn::solve::{solve_modes, ModalOptions, ModalProgress};
use common::*;
use std::time::Instant;

fn main() {
    let n1: usize = std::env::var("BENCH_N1")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(46);
    let t = Instant::now();
    let (k, m) = q1(3, n1);
    let exact = q1_exact(3, n1, 20);
    println!(
        "3D Q1 {n1}^3: n = {}, nnz(K) = {}, assembly {:.2}s",
        k.nrows(),
        k.compute_nnz(),
        t.elapsed().as_secs_f64()
    );
    let block: usize = std::env::var("BENCH_BLOCK")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let opts = ModalOptions {
        count: Some(20),
        block_size: block,
        ..Default::default()
    };
    let progress = |p: ModalProgress| {
        if p.iteration.is_multiple_of(10) && p.phase == boomdyn::solve::ModalPhase::Lanczos {
            eprintln!(
                "  step {} converged {}/{}",
                p.iteration, p.converged, p.wanted
            );
        }
    };
    let s = solve_modes(&k, &m, &opts, &progress).unwrap();
    let st = &s.stats;
    let err = max_rel_err(&s.eigenvalues[..20], &exact);
    println!(
        "ordering {:?}, factor entries {} ({:.0} MB), shift {:e}, block {block}",
        st.ordering,
        st.factor_nnz,
        st.factor_nnz as f64 * 8e-6,
        st.shift
    );
    println!(
        "analysis {:.2}s, factorization {:.2}s, lanczos {:.2}s, sturm {:.2}s, verification {:.2}s, total {:.2}s",
        st.seconds.analysis, st.seconds.factorization, st.seconds.lanczos, st.seconds.sturm, st.seconds.verification, st.seconds.total
    );
    println!(
        "{} factorizations, {} operator applications, {} block steps, {} restarts; sturm {:?}",
        st.factorizations, st.operator_applications, st.lanczos_steps, st.restarts, s.sturm
    );
    println!(
        "max rel err vs analytic {err:.2e}, max residual {:.2e}, M-orthonormality {:.2e}",
        s.residuals.iter().cloned().fold(0.0, f64::max),
        m_orthonormality(&m, &s)
    );
    assert!(err < 1e-10);
    assert_eq!(s.sturm.expected, s.sturm.found);
}
