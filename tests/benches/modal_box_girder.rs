//! Benchmark: the first 20 modes of clamped box girders (10 m, 0.4 × 0.6 m, 20 mm walls), as
//! issue 3 specifies: CHEXA (PSOLID ISOP=FULL, COUPMASS 1) at about 10k, 100k, 500k and 1.5M DOF
//! and CQUAD4 shells at about 100k, 1M and 3M DOF.
//!
//! `cargo bench --bench modal_box_girder` runs the cases named in BENCH_CASES (comma separated,
//! default "hex10k,hex100k,shell100k"); each case runs in its own process so that the peak memory
//! (VmHWM) is its own. Figures go to docs/performance.md. BENCH_TRACE=1 prints the resident and
//! peak memory at each phase change; BENCH_ORDERING (amd, metis), BENCH_BLOCK and BENCH_TOL
//! override the ordering, the Lanczos block size and its tolerance.

#[path = "process.rs"]
mod process;
use process::{peak_memory_mb, resident_memory_mb};

use boomdyn::fe::assembly::{assemble, AssemblyOptions};
use boomdyn::generate::box_girder::BoxGirder;
use boomdyn::solve::{solve_modes, ModalOptions, ModalPhase, OrderingChoice};
use std::cell::Cell;
use std::process::Command;
use std::time::Instant;

/// (name, element, mesh size): DOF ≈ 115.2 / h² for both element kinds on this section.
const CASES: &[(&str, &str, f64)] = &[
    ("hex10k", "hex8", 0.107),
    ("hex100k", "hex8", 0.034),
    ("hex500k", "hex8", 0.0152),
    ("hex1500k", "hex8", 0.00876),
    ("shell100k", "quad4", 0.034),
    ("shell1m", "quad4", 0.0107),
    ("shell3m", "quad4", 0.0062),
];

fn run_case(name: &str) {
    let &(_, element, h) = CASES.iter().find(|c| c.0 == name).expect("known case");
    let spec = BoxGirder {
        length: 10.0,
        width: 0.4,
        height: 0.6,
        wall: 0.02,
        mesh_size: h,
        element: element.into(),
        through_thickness: 1,
        e: 2.1e11,
        nu: 0.3,
        rho: 7850.0,
        modes: 20,
        coupled_mass: element == "hex8",
        full_integration: element == "hex8",
    };
    let t0 = Instant::now();
    let model = spec.build().expect("model");
    let t_gen = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let a = assemble(&model, &AssemblyOptions::default()).expect("assembly");
    let t_asm = t1.elapsed().as_secs_f64();
    let defaults = ModalOptions::default();
    let opts = ModalOptions {
        count: Some(20),
        // BENCH_BLOCK overrides the Lanczos block size, to compare block sizes
        block_size: std::env::var("BENCH_BLOCK")
            .ok()
            .and_then(|b| b.parse().ok())
            .unwrap_or(defaults.block_size),
        tolerance: std::env::var("BENCH_TOL")
            .ok()
            .and_then(|b| b.parse().ok())
            .unwrap_or(defaults.tolerance),
        // BENCH_ORDERING=amd|metis forces an ordering (default: the solver's choice)
        ordering: match std::env::var("BENCH_ORDERING").as_deref() {
            Ok("amd") => OrderingChoice::Amd,
            Ok("metis") => OrderingChoice::Metis,
            _ => defaults.ordering,
        },
        ..defaults
    };
    // BENCH_TRACE=1: memory at every phase change (resident now, peak so far), to see which
    // phase sets the peak
    let trace = std::env::var_os("BENCH_TRACE").is_some();
    let last_phase = Cell::new(None::<ModalPhase>);
    let mark = |what: &str| {
        if trace {
            eprintln!(
                "{:8.2} s  {what:<14} resident {:7.0} MB  peak {:7.0} MB",
                t0.elapsed().as_secs_f64(),
                resident_memory_mb(),
                peak_memory_mb()
            );
        }
    };
    mark("assembled");
    let t2 = Instant::now();
    let s = solve_modes(&a.k, &a.m, &opts, &|p| {
        if last_phase.replace(Some(p.phase)) != Some(p.phase) {
            mark(&format!("{:?}", p.phase));
        }
    })
    .expect("modes");
    mark("solved");
    let t_solve = t2.elapsed().as_secs_f64();
    let st = &s.stats;
    let f1 = s.eigenvalues[0].sqrt() / (2.0 * std::f64::consts::PI);
    let f20 = s.eigenvalues[19].sqrt() / (2.0 * std::f64::consts::PI);
    println!(
        "{name}: {} DOF, generate {t_gen:.2} s, assemble {t_asm:.2} s, modes {t_solve:.2} s \
         (analysis {:.2}, factor {:.2}, lanczos {:.2}, sturm {:.2}, verify {:.2}), total {:.2} s, \
         peak {:.0} MB, factor entries {}, {:?}, {} operator applications, f1 {f1:.5} Hz, f20 {f20:.5} Hz, sturm {}/{}",
        a.dofs.len(),
        st.seconds.analysis,
        st.seconds.factorization,
        st.seconds.lanczos,
        st.seconds.sturm,
        st.seconds.verification,
        t0.elapsed().as_secs_f64(),
        peak_memory_mb(),
        st.factor_nnz,
        st.ordering,
        st.operator_applications,
        s.sturm.expected,
        s.sturm.found,
    );
}

fn main() {
    if let Ok(case) = std::env::var("BOOMDYN_BENCH_CASE") {
        run_case(&case);
        return;
    }
    let cases = std::env::var("BENCH_CASES").unwrap_or_else(|_| "hex10k,hex100k,shell100k".into());
    for name in cases.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let out = Command::new(std::env::current_exe().expect("exe"))
            .env("BOOMDYN_BENCH_CASE", name)
            .output()
            .expect("child");
        print!("{}", String::from_utf8_lossy(&out.stdout));
        if !out.status.success() {
            println!(
                "{name}: failed: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
        }
    }
}
