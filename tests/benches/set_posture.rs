//! Benchmark: `set_posture` on a model of 1.5 million nodes (issue 4: at most 0.5 s).
//!
//! The three-body boom of the posture tests with a 750,000-node CQUAD4 plate added to each of
//! its two booms. `cargo bench --bench set_posture`.

#[path = "process.rs"]
mod process;
#[path = "../fixtures/three_body.rs"]
mod three_body;

use boomdyn::io::bdf;
use boomdyn::io::boom_toml::BoomToml;
use boomdyn::kinematics::{JointInput, Kinematics, Posture};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Appends an `nx × ny` plate of CQUAD4 (property `pid`) at height `z`, x from `x0` to `x1`.
fn plate(
    deck: &mut String,
    pid: u32,
    first_id: u32,
    (x0, x1): (f64, f64),
    z: f64,
    nx: u32,
    ny: u32,
) {
    let id = |i: u32, j: u32| first_id + j * nx + i;
    for j in 0..ny {
        for i in 0..nx {
            let x = x0 + (x1 - x0) * f64::from(i) / f64::from(nx - 1);
            let y = -0.2 + 0.4 * f64::from(j) / f64::from(ny - 1);
            let _ = writeln!(deck, "GRID,{},,{x},{y},{z}", id(i, j));
        }
    }
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let _ = writeln!(
                deck,
                "CQUAD4,{},{pid},{},{},{},{}",
                id(i, j),
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            );
        }
    }
}

fn main() {
    let (nx, ny) = (1500, 500);
    let mut deck = three_body::DECK.replace("ENDDATA\n", "");
    deck.push_str("PSHELL,5,1,0.01,1\nPSHELL,6,1,0.01,1\n");
    plate(&mut deck, 5, 1_000_001, (0.1, 2.9), 1.05, nx, ny);
    plate(&mut deck, 6, 3_000_001, (3.1, 5.9), 1.05, nx, ny);
    deck.push_str("ENDDATA\n");
    let toml = three_body::BOOM_TOML
        .replace(
            "name = \"boom1\"\nproperties = [3]",
            "name = \"boom1\"\nproperties = [3, 5]",
        )
        .replace(
            "element_ranges = [[31, 32]]",
            "element_ranges = [[31, 32]]\nproperties = [6]",
        );
    let t = Instant::now();
    let mut model = bdf::read_text(Path::new("posture_bench.bdf"), &deck)
        .expect("deck")
        .model;
    let spec = BoomToml::parse(Path::new("boom.toml"), &toml).expect("boom.toml");
    let mut kin = Kinematics::new(Path::new("boom.toml"), spec, &mut model).expect("kinematics");
    println!(
        "set_posture: {} nodes, model built in {:.2} s",
        model.nodes.len(),
        t.elapsed().as_secs_f64()
    );
    let postures = [
        kin.named("raised").expect("posture"),
        Posture {
            slew: 87f64.to_radians(),
            joints: JointInput::Absolute(vec![40f64.to_radians(), 20f64.to_radians()]),
        },
        Posture {
            slew: 0.0,
            joints: JointInput::Strokes(vec![1.9, 1.6]),
        },
    ];
    for (i, p) in postures.iter().enumerate() {
        let t = Instant::now();
        kin.set_posture(&mut model, p).expect("set_posture");
        println!("set_posture {}: {:.3} s", i + 1, t.elapsed().as_secs_f64());
    }
    println!("peak memory {:.0} MB", process::peak_memory_mb());
}
