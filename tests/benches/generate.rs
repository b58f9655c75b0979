//! Benchmark: generating models/cpt56 from its spec at a sequence of mesh sizes, down to the
//! 0.02 m of a production model (issue 7: under a minute). `cargo bench --bench generate`;
//! `BENCH_MESH="0.15 0.05 0.02"` chooses the sizes.

#[path = "process.rs"]
mod process;

use boomdyn::generate::generate_from_file;
use std::path::Path;
use std::time::Instant;

fn main() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/cpt56/spec.toml");
    let sizes = std::env::var("BENCH_MESH").unwrap_or_else(|_| "0.15 0.05 0.02".into());
    for size in sizes.split_whitespace() {
        let h: f64 = size.parse().expect("BENCH_MESH: mesh sizes in m");
        let t = Instant::now();
        let g = generate_from_file(&spec, Some(h)).expect("cpt56 generates");
        let build = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let text = boomdyn::io::bdf::write_string(&g.model, boomdyn::io::bdf::Format::Free);
        let write = t.elapsed().as_secs_f64();
        println!(
            "cpt56 mesh {h} m: {} nodes, {} elements, build {build:.2} s, deck text {write:.2} s ({:.0} MB)",
            g.model.nodes.len(),
            g.model.elements.len(),
            text.len() as f64 / 1e6
        );
    }
    println!("peak memory {:.0} MB", process::peak_memory_mb());
}
