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

/// Best and median of `runs` timings of `f` in ms.
fn time(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[0], t[runs / 2])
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
    let (best, median) = time(9, || {
        let r = run_transient(&modes, &exc, &options).expect("transient");
        assert_eq!(r.times.len(), steps + 1);
    });
    println!(
        "run_transient: 50 modes, {steps} steps, 10 load points, 10 outputs: best {best:.2} ms, \
         median {median:.2} ms"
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
    let (best, median) = time(21, || {
        let h = frf(&modes, &loads, &frf_options).expect("frf");
        assert_eq!(h.frequencies_hz.len(), 200);
    });
    println!(
        "frf: 50 modes, 200 frequencies, 10 loads, 10 outputs: best {best:.3} ms, median \
         {median:.3} ms"
    );
}
