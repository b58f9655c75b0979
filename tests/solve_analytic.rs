//! Modal solver against closed-form spectra.

mod common;

use boomdyn::solve::{
    solve_modes, solve_modes_with, ModalError, ModalOptions, OrderingChoice, SymbolicPencil,
};
use common::*;
use faer::Mat;

fn report(name: &str, s: &boomdyn::solve::ModalSolution, err: f64) {
    let rmax = s.residuals.iter().cloned().fold(0.0, f64::max);
    println!(
        "{name}: {} modes, max rel err {err:.2e}, max residual {rmax:.2e}, sturm {:?}, {} factorizations, {} op. applications, {} steps, {} restarts",
        s.eigenvalues.len(),
        s.sturm,
        s.stats.factorizations,
        s.stats.operator_applications,
        s.stats.lanczos_steps,
        s.stats.restarts
    );
}

#[test]
fn chain_fixed_free_dense_and_lanczos() {
    let (n, k, m) = (1000, 3.0e4, 2.5);
    let (kk, mm) = chain(n, k, |_| m, true);
    let exact = chain_fixed_free_exact(n, k, m);
    let s = solve_modes(&kk, &mm, &lanczos_opts(12), &quiet).unwrap();
    let err = max_rel_err(&s.eigenvalues, &exact[..12]);
    report("chain fixed-free (Lanczos, n=1000)", &s, err);
    assert!(err < 1e-10);
    assert!(m_orthonormality(&mm, &s) < 1e-12);
    assert_eq!((s.sturm.expected, s.sturm.found), (12, 12));

    let (kk, mm) = chain(150, k, |_| m, true);
    let exact = chain_fixed_free_exact(150, k, m);
    let s = solve_modes(
        &kk,
        &mm,
        &ModalOptions {
            count: Some(150),
            ..Default::default()
        },
        &quiet,
    )
    .unwrap();
    assert!(s.stats.dense);
    let err = max_rel_err(&s.eigenvalues, &exact);
    report("chain fixed-free (dense, all 150)", &s, err);
    assert!(err < 1e-11);
}

/// Many modes spread over a wide range lock in batches at thick restarts,
/// and the basis capacity shrinks as modes are locked, so two restarts can
/// follow one another without a block step in between. The Ritz residuals
/// must then come from the kept vectors' coupling to the next block (a
/// restart used to leave them at zero, so the second restart locked
/// unconverged vectors and the final residual check failed).
#[test]
fn many_modes_with_successive_restarts() {
    let (n, k, m) = (4000, 3.0e4, 2.5);
    let (kk, mm) = chain(n, k, |_| m, true);
    let exact = chain_fixed_free_exact(n, k, m);
    for count in [60, 120] {
        let s = solve_modes(&kk, &mm, &lanczos_opts(count), &quiet).unwrap();
        let err = max_rel_err(&s.eigenvalues, &exact[..count]);
        report(&format!("chain fixed-free n={n}, {count} modes"), &s, err);
        assert!(err < 1e-10);
        assert!(m_orthonormality(&mm, &s) < 1e-12);
        assert_eq!((s.sturm.expected, s.sturm.found), (count, count));
    }
}

#[test]
fn chain_free_free_has_one_zero_mode() {
    let (n, k, m) = (2000, 1.0e3, 1.0);
    let (kk, mm) = chain(n, k, |_| m, false);
    let exact = chain_free_free_exact(n, k, m);
    let s = solve_modes(&kk, &mm, &lanczos_opts(8), &quiet).unwrap();
    assert!(
        s.eigenvalues[0].abs() < 1e-9 * exact[1],
        "rigid mode {}",
        s.eigenvalues[0]
    );
    let err = max_rel_err(&s.eigenvalues[1..], &exact[1..8]);
    report("chain free-free (Lanczos, n=2000)", &s, err);
    assert!(err < 1e-9);
    assert!(s.stats.shift < 0.0);
    // rigid mode is a uniform translation
    let v = s.vectors.col(0);
    let spread =
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 1e-8 * v[0].abs());
}

#[test]
fn q1_2d_pairs() {
    let n1 = 40;
    let (kk, mm) = q1(2, n1);
    let exact = q1_exact(2, n1, 17);
    let s = solve_modes(&kk, &mm, &lanczos_opts(15), &quiet).unwrap();
    let err = max_rel_err(&s.eigenvalues, &exact[..15]);
    report("Q1 2D n=1600, 15 modes (pairs)", &s, err);
    assert!(err < 1e-10);
    assert!(m_orthonormality(&mm, &s) < 1e-12);
    assert_eq!(s.sturm.expected, s.sturm.found);
    // asking for 16 splits the pair 16/17: the whole cluster is returned
    let s = solve_modes(&kk, &mm, &lanczos_opts(16), &quiet).unwrap();
    assert!(max_rel_err(&s.eigenvalues, &exact) < 1e-10);
    assert_eq!((s.sturm.expected, s.sturm.found), (17, 17));
}

#[test]
fn q1_3d_multiplicities_3_and_6() {
    let n1 = 14;
    let (kk, mm) = q1(3, n1);
    // 1 + 3 + 3 + 3 + 1 + 6 + 3 = 20: ends after a 3-fold cluster, includes the 6-fold one
    let exact = q1_exact(3, n1, 20);
    for block in [1, 3, 4] {
        let opts = ModalOptions {
            block_size: block,
            ..lanczos_opts(20)
        };
        let s = solve_modes(&kk, &mm, &opts, &quiet).unwrap();
        let err = max_rel_err(&s.eigenvalues, &exact);
        report(&format!("Q1 3D n=2744, 20 modes, block {block}"), &s, err);
        assert!(err < 1e-10);
        assert!(m_orthonormality(&mm, &s) < 1e-12);
        assert_eq!((s.sturm.expected, s.sturm.found), (20, 20));
    }
}

#[test]
fn cantilever_hermite_vs_beta4() {
    let (kk, mm) = cantilever(400);
    let s = solve_modes(&kk, &mm, &lanczos_opts(8), &quiet).unwrap();
    let exact: Vec<f64> = CANTILEVER_BETA.iter().map(|b| b.powi(4)).collect();
    let err = max_rel_err(&s.eigenvalues, &exact);
    report("cantilever 400 Hermite elements, 8 modes", &s, err);
    // the discretisation error of cubic Hermite elements, O((βh)⁴), dominates
    // for the higher modes (4.8e-6 at mode 8); mode 1 is converged in h
    assert!(err < 1e-5, "{err}");
    let e1 = (s.eigenvalues[0] - exact[0]) / exact[0];
    println!(
        "cantilever mode 1: lambda {:.12} exact {:.12} rel {e1:.2e}",
        s.eigenvalues[0], exact[0]
    );
    assert!(e1.abs() < 1e-10);
    for (l, e) in s.eigenvalues.iter().zip(&exact) {
        assert!(
            *l >= e * (1.0 - 1e-12),
            "FE eigenvalues bound the exact ones from above"
        );
    }
}

#[test]
fn range_query_returns_exactly_the_modes_inside() {
    let (n, k, m) = (800, 1.0, 1.0);
    let (kk, mm) = chain(n, k, |_| m, true);
    let exact = chain_fixed_free_exact(n, k, m);
    let (lo, hi) = (0.5 * (exact[9] + exact[10]), 0.5 * (exact[29] + exact[30]));
    let opts = ModalOptions {
        count: None,
        range: (Some(lo), Some(hi)),
        ..lanczos_opts(1)
    };
    let s = solve_modes(&kk, &mm, &opts, &quiet).unwrap();
    let err = max_rel_err(&s.eigenvalues, &exact[10..30]);
    report("range query (modes 11..30 of a chain)", &s, err);
    assert!(err < 1e-10);
    assert_eq!((s.sturm.expected, s.sturm.found), (20, 20));
    assert!(
        (s.stats.shift - lo).abs() <= 1e-6 * lo,
        "operator reuses the lower-bound factor"
    );
    // count inside a range: the lowest 5 in it
    let opts = ModalOptions {
        count: Some(5),
        range: (Some(lo), Some(hi)),
        ..lanczos_opts(1)
    };
    let s = solve_modes(&kk, &mm, &opts, &quiet).unwrap();
    assert!(max_rel_err(&s.eigenvalues, &exact[10..15]) < 1e-10);
    // empty range
    let opts = ModalOptions {
        count: None,
        range: (Some(exact[3] * 1.0001), Some(exact[4] * 0.9999)),
        ..lanczos_opts(1)
    };
    let s = solve_modes(&kk, &mm, &opts, &quiet).unwrap();
    assert!(s.eigenvalues.is_empty());
    assert_eq!((s.sturm.expected, s.sturm.found), (0, 0));
}

#[test]
fn singular_mass_with_massless_nodes() {
    // every even node massless: condensation gives a chain of n masses with springs k/2
    let (n, k, m) = (400, 2.0, 3.0);
    let (kk, mm) = chain(2 * n, k, |i| if i % 2 == 0 { 0.0 } else { m }, true);
    let exact = chain_fixed_free_exact(n, k / 2.0, m);
    let s = solve_modes(&kk, &mm, &lanczos_opts(10), &quiet).unwrap();
    let err = max_rel_err(&s.eigenvalues, &exact[..10]);
    report("singular M (400 massless of 800), Lanczos", &s, err);
    assert!(err < 1e-10);
    assert!(m_orthonormality(&mm, &s) < 1e-12);
    // massless DOFs follow statically: w_{2i} = (w_{2i-1} + w_{2i+1})/2
    let v = s.vectors.col(0);
    for i in (2..2 * n - 1).step_by(2) {
        assert!((v[i] - 0.5 * (v[i - 1] + v[i + 1])).abs() < 1e-9 * v.norm_max());
    }
    // dense path
    let (kk, mm) = chain(120, k, |i| if i % 2 == 0 { 0.0 } else { m }, true);
    let exact = chain_fixed_free_exact(60, k / 2.0, m);
    let s = solve_modes(
        &kk,
        &mm,
        &ModalOptions {
            count: Some(60),
            ..Default::default()
        },
        &quiet,
    )
    .unwrap();
    assert!(s.stats.dense);
    let err = max_rel_err(&s.eigenvalues, &exact);
    report("singular M, dense, all 60 finite modes", &s, err);
    assert!(err < 1e-10);
    assert_eq!((s.sturm.expected, s.sturm.found), (60, 60));
}

/// Chain with an extra DOF `d` that has no stiffness (unconnected) and mass `md`.
fn chain_with_loose_dof(n: usize, d: usize, md: f64) -> (Sp, Sp) {
    let (kc, mc) = chain(n, 1.0, |_| 1.0, true);
    let map = |i: usize| if i >= d { i + 1 } else { i };
    let lift = |a: &Sp| {
        let mut t = vec![];
        for j in 0..a.ncols() {
            for (p, &i) in a.col_range(j).zip(a.row_idx_of_col_raw(j)) {
                t.push(faer::sparse::Triplet::new(map(i), map(j), a.val()[p]));
            }
        }
        t
    };
    let tk = lift(&kc);
    let mut tm = lift(&mc);
    tm.push(faer::sparse::Triplet::new(d, d, md));
    (sparse(n + 1, &tk), sparse(n + 1, &tm))
}

#[test]
fn singular_pencil_names_the_unrestrained_dof() {
    for (n, path) in [(600, "sparse"), (100, "dense")] {
        let d = n / 3 + 1;
        let (kk, mm) = chain_with_loose_dof(n, d, 0.0);
        for ordering in [OrderingChoice::Amd, OrderingChoice::Metis] {
            let opts = ModalOptions {
                ordering,
                ..lanczos_opts(5)
            };
            let opts = ModalOptions {
                dense_threshold: if path == "dense" { 200 } else { 0 },
                ..opts
            };
            match solve_modes(&kk, &mm, &opts, &quiet) {
                Err(ModalError::Singular { dof, .. }) => assert_eq!(dof, d, "{path} {ordering:?}"),
                other => panic!("{path}: expected Singular, got {other:?}"),
            }
        }
        // positive user shift: still singular (no stiffness and no mass)
        let opts = ModalOptions {
            shift: Some(1e-3),
            ..lanczos_opts(5)
        };
        match solve_modes(&kk, &mm, &opts, &quiet) {
            Err(ModalError::Singular { dof, shift, .. }) => {
                assert_eq!(dof, d);
                assert_eq!(shift, 1e-3);
            }
            other => panic!("expected Singular, got {other:?}"),
        }
    }
    // a loose DOF *with* mass is a legitimate rigid mode at the default shift,
    // but K itself (shift 0) is singular exactly there
    let (kk, mm) = chain_with_loose_dof(600, 77, 1.0);
    let s = solve_modes(&kk, &mm, &lanczos_opts(3), &quiet).unwrap();
    assert!(s.eigenvalues[0].abs() < 1e-12);
    assert!((s.vectors[(77, 0)].abs() - 1.0).abs() < 1e-10);
    let opts = ModalOptions {
        shift: Some(0.0),
        ..lanczos_opts(3)
    };
    match solve_modes(&kk, &mm, &opts, &quiet) {
        Err(ModalError::Singular { dof, .. }) => assert_eq!(dof, 77),
        other => panic!("expected Singular, got {other:?}"),
    }
}

#[test]
fn free_free_3d_has_six_rigid_modes() {
    let (kk, mm) = free_truss(6, 5, 7);
    let n = kk.nrows();
    let dense = solve_modes(
        &kk,
        &mm,
        &ModalOptions {
            count: Some(14),
            dense_threshold: n,
            ..Default::default()
        },
        &quiet,
    )
    .unwrap();
    for block in [2, 3, 6] {
        let opts = ModalOptions {
            block_size: block,
            ..lanczos_opts(14)
        };
        let s = solve_modes(&kk, &mm, &opts, &quiet).unwrap();
        let lam1 = s.eigenvalues[6];
        for l in &s.eigenvalues[..6] {
            assert!(l.abs() < 1e-10 * lam1, "rigid {l} vs first elastic {lam1}");
        }
        let err = max_rel_err(&s.eigenvalues[6..], &dense.eigenvalues[6..]);
        report(
            &format!("free-free 3D truss n={n}, 14 modes, block {block} (vs dense)"),
            &s,
            err,
        );
        assert!(err < 1e-10);
        assert_eq!(s.sturm.expected, s.sturm.found);
        // the six vectors span the rigid motions: x-translation lies in their span
        let t = Mat::from_fn(n, 1, |i, _| if i % 3 == 0 { 1.0 } else { 0.0 });
        let phi = s.vectors.get(.., ..6);
        let c = phi.transpose() * (&mm * &t);
        let rest = &t - phi * &c;
        assert!(rest.norm_l2() < 1e-8 * t.norm_l2());
    }
}

#[test]
fn lanczos_agrees_with_dense_and_symbolic_analysis_is_reusable() {
    let (kk, mm) = q1(2, 14);
    let dense = solve_modes(
        &kk,
        &mm,
        &ModalOptions {
            count: Some(30),
            dense_threshold: 1000,
            ..Default::default()
        },
        &quiet,
    )
    .unwrap();
    let pencil =
        SymbolicPencil::new(kk.as_ref(), mm.as_ref(), OrderingChoice::Auto, 10_000).unwrap();
    let s = solve_modes_with(&pencil, &kk, &mm, &lanczos_opts(30), &quiet).unwrap();
    let err = max_rel_err(&s.eigenvalues[..30], &dense.eigenvalues[..30]);
    assert!(err < 1e-11, "{err}");
    // "posture change": same patterns, new values (K scaled by 4) -> numeric refactor only
    let k4 = &kk * faer::Scale(4.0);
    let s4 = solve_modes_with(&pencil, &k4, &mm, &lanczos_opts(30), &quiet).unwrap();
    for (a, b) in s4.eigenvalues.iter().zip(&s.eigenvalues) {
        assert!((a / b - 4.0).abs() < 1e-11);
    }
    // a different pattern is refused
    let (k3, m3) = q1(2, 13);
    assert!(matches!(
        solve_modes_with(&pencil, &k3, &m3, &lanczos_opts(3), &quiet),
        Err(ModalError::InvalidInput(_))
    ));
}

#[test]
fn progress_is_reported_and_bad_options_are_rejected() {
    let (kk, mm) = q1(2, 20);
    let calls = std::cell::Cell::new(0usize);
    let last = std::cell::Cell::new(0usize);
    let cb = |p: boomdyn::solve::ModalProgress| {
        calls.set(calls.get() + 1);
        if p.phase == boomdyn::solve::ModalPhase::Lanczos {
            last.set(p.converged);
        }
    };
    let s = solve_modes(&kk, &mm, &lanczos_opts(6), &cb).unwrap();
    assert!(calls.get() > 3 && last.get() <= 6 && s.eigenvalues.len() == 6);
    let bad = ModalOptions {
        count: None,
        range: (None, None),
        ..Default::default()
    };
    assert!(matches!(
        solve_modes(&kk, &mm, &bad, &quiet),
        Err(ModalError::InvalidInput(_))
    ));
    // a shift above wanted modes is refused rather than silently skipping modes
    let opts = ModalOptions {
        shift: Some(200.0),
        ..lanczos_opts(3)
    };
    assert!(matches!(
        solve_modes(&kk, &mm, &opts, &quiet),
        Err(ModalError::InvalidInput(_))
    ));
}

#[test]
fn a_set_cancel_flag_stops_the_lanczos_after_one_step() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let (kk, mm) = chain(1000, 3.0e4, |_| 2.5, true);
    let opts = ModalOptions {
        cancel: Some(Arc::new(AtomicBool::new(true))),
        ..lanczos_opts(12)
    };
    match solve_modes(&kk, &mm, &opts, &quiet) {
        Err(ModalError::Interrupted { iterations }) => assert_eq!(iterations, 1),
        other => panic!("expected an interruption, got {other:?}"),
    }
    // The same solve with the flag clear runs to the end.
    let opts = ModalOptions {
        cancel: Some(Arc::new(AtomicBool::new(false))),
        ..lanczos_opts(12)
    };
    assert_eq!(
        solve_modes(&kk, &mm, &opts, &quiet)
            .unwrap()
            .eigenvalues
            .len(),
        12
    );
}
