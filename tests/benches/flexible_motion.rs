//! Benchmark: the flexible model on rig4 (issue 9) — component modes of the four booms, static
//! equilibrium, and Table 4's horizontal lift (cylinder 1 out by 10 mm in 1 s) followed for 12 s
//! at the default tolerance and a tenth of it. `cargo bench --bench flexible_motion`.

#[path = "process.rs"]
mod process;

use boomdyn::io::bdf;
use boomdyn::io::boom_toml::BoomToml;
use boomdyn::kinematics::Kinematics;
use boomdyn::multibody::{flexible_motion, Drive, FlexibleOptions, MotionOptions, Step};
use nalgebra::Vector3;
use std::path::Path;
use std::time::Instant;

fn main() {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/rig4/rig4.bdf");
    let mut model = bdf::read(&deck).expect("deck").model;
    let file = BoomToml::beside(&deck).expect("boom.toml");
    let spec = BoomToml::read(&file).expect("boom.toml reads");
    let mut kin = Kinematics::new(&file, spec, &mut model).expect("kinematics");
    let p = kin.named("horizontal").expect("posture");
    kin.set_posture(&mut model, &p).expect("posture");
    let lift = Drive::Steps(vec![Step::new(0.0, 0.0, 1.0, 0.010).expect("step")]);
    let tip = kin.spec.points["tip"];
    for (duration, tolerance) in [(0.01, 1e-6), (12.0, 1e-5), (12.0, 1e-6)] {
        let options = MotionOptions {
            drives: vec![Some(lift.clone()), None, None, None],
            duration,
            dt: 0.01,
            outputs: vec![tip],
            gravity: Vector3::new(0.0, 0.0, -9.80665),
        };
        let flex = FlexibleOptions {
            tolerance,
            ..Default::default()
        };
        let t = Instant::now();
        let m = flexible_motion(&model, &kin, &options, &flex).expect("flexible motion");
        let h = m.flexible.as_ref().expect("flexible");
        println!(
            "{duration} s at tolerance {tolerance:e} m: {:.2} s wall, {} steps, {} rejected, {} Jacobians, {} coordinates",
            t.elapsed().as_secs_f64(),
            h.stats.steps,
            h.stats.rejected,
            h.stats.jacobians,
            4 + h.body_frequencies.iter().map(Vec::len).sum::<usize>()
        );
    }
    println!("peak memory {:.0} MB", process::peak_memory_mb());
}
