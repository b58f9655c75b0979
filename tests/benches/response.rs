//! Benchmark: modal transient with 50 modes, 12,000 steps, 10 load points and 10 outputs
//! (issue 6: at most 20 ms), and a 200-step frequency response with 50 modes (at most 5 ms).
//!
//! The modes are those of a free-standing CBAR cantilever of 100 elements (600 unknowns, the
//! lowest 50 modes); the loads a table at 10 grids with 12,001 rows (the excitation's own
//! interpolation is part of the timing). `cargo bench --bench response`.

use boomdyn::excitation::route::LoadPoint;
use boomdyn::excitation::{Excitation, LoadTable};
use boomdyn::io::bdf::read_text;
use boomdyn::solve::frf::{frf, FrfOptions, HarmonicLoad};
use boomdyn::solve::normal_modes::{normal_modes, ModesRequest};
use boomdyn::solve::transient::{run_transient, Damping, Start, TransientOptions};
use nalgebra::{Complex, Vector3};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

const ELEMENTS: u32 = 100;

/// CPU time of this thread in ms (CLOCK_THREAD_CPUTIME_ID): less disturbed than wall time on a
/// shared machine.
fn cpu_ms() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through the valid pointer.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 * 1e-6
    } else {
        f64::NAN
    }
}

/// Best and median wall time and best CPU time of `runs` runs of `f`, in ms.
fn time(runs: usize, mut f: impl FnMut()) -> (f64, f64, f64) {
    let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) = (0..runs)
        .map(|_| {
            let (s, c) = (Instant::now(), cpu_ms());
            f();
            (s.elapsed().as_secs_f64() * 1e3, cpu_ms() - c)
        })
        .unzip();
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[0], wall[runs / 2], cpu[0])
}

fn main() {
    let mut deck = String::from(
        "SOL 103\nCEND\nBEGIN BULK\nMAT1,1,2.1e11,,0.3,7850.\nPBAR,1,1,0.01,1e-5,2e-5,3e-5\n",
    );
    for g in 1..=ELEMENTS + 1 {
        let ps = if g == 1 { "123456" } else { "" };
        let _ = writeln!(deck, "GRID,{g},,{},0.,0.,,{ps}", 0.2 * f64::from(g - 1));
    }
    for e in 1..=ELEMENTS {
        let _ = writeln!(deck, "CBAR,{e},1,{e},{},0.,1.,0.", e + 1);
    }
    deck.push_str("ENDDATA\n");
    let model = read_text(Path::new("bench.bdf"), &deck)
        .expect("deck")
        .model;
    let request = ModesRequest {
        count: Some(50),
        ..Default::default()
    };
    let modes = normal_modes(&model, &request, &|_| {}).expect("modes");
    let grids: Vec<u32> = (1..=10).map(|i| 10 * i + 1).collect();
    let (steps, dt) = (12_000usize, 0.01);
    let times: Vec<f64> = (0..=steps).map(|j| j as f64 * dt).collect();
    let forces = times
        .iter()
        .map(|&t| {
            (0..30)
                .map(|c| 100.0 * (1.7 * t + c as f64).sin())
                .collect()
        })
        .collect();
    let exc = Excitation::Table(LoadTable {
        points: grids.iter().map(|&g| LoadPoint::node(g)).collect(),
        times,
        forces,
    });
    let options = TransientOptions {
        modes: None,
        dt,
        duration: dt * steps as f64,
        damping: Damping::Ratio(0.02),
        outputs: grids.clone(),
        start: Start::Rest,
        statics: None,
    };
    let (best, median, cpu) = time(9, || {
        let r = run_transient(&modes, &exc, &options).expect("transient");
        assert_eq!(r.times.len(), steps + 1);
    });
    println!(
        "run_transient: 50 modes, {steps} steps, 10 load points, 10 outputs: best {best:.2} ms, \
         median {median:.2} ms, best CPU {cpu:.2} ms"
    );
    let loads: Vec<HarmonicLoad> = grids
        .iter()
        .map(|&node| HarmonicLoad {
            node,
            force: Vector3::new(
                Complex::new(0.0, 0.0),
                Complex::new(1.0, 0.0),
                Complex::new(0.5, 0.2),
            ),
        })
        .collect();
    let frf_options = FrfOptions {
        modes: None,
        damping: Damping::Ratio(0.02),
        from_hz: 0.0,
        to_hz: 20.0,
        steps: 199,
        outputs: grids,
        statics: None,
    };
    let (best, median, cpu) = time(21, || {
        let h = frf(&modes, &loads, &frf_options).expect("frf");
        assert_eq!(h.frequencies_hz.len(), 200);
    });
    println!(
        "frf: 50 modes, 200 frequencies, 10 loads, 10 outputs: best {best:.3} ms, median \
         {median:.3} ms, best CPU {cpu:.3} ms"
    );
}
