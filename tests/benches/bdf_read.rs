//! Benchmark: reading a generated deck of 1,000,000+ GRIDs and 1,000,000 CQUAD4s, in small
//! field and free field. Run with `cargo bench --bench bdf_read`; each read runs in a child
//! process so that its peak memory (VmHWM) is its own. Results go to docs/performance.md.

#[path = "process.rs"]
mod process;
use process::peak_memory_mb;

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const N: usize = 1000; // N × N quads on (N+1)² grids

fn generate(path: &Path, free: bool) {
    let mut s = String::with_capacity(160 * (N + 1) * (N + 1));
    s.push_str("BEGIN BULK\nMAT1,1,2.1+11,,.3,7850.\nPSHELL,1,1,.01,1,,1\n");
    for j in 0..=N {
        for i in 0..=N {
            let id = j * (N + 1) + i + 1;
            let (x, y) = (i as f64 * 0.01, j as f64 * 0.01);
            if free {
                let _ = writeln!(s, "GRID,{id},,{x},{y},0.");
            } else {
                let _ = writeln!(s, "GRID    {id:<8}        {:<8.4}{:<8.4}0.", x, y);
            }
        }
    }
    for j in 0..N {
        for i in 0..N {
            let id = j * N + i + 1;
            let g1 = j * (N + 1) + i + 1;
            let (g2, g3, g4) = (g1 + 1, g1 + N + 2, g1 + N + 1);
            if free {
                let _ = writeln!(s, "CQUAD4,{id},1,{g1},{g2},{g3},{g4}");
            } else {
                let _ = writeln!(s, "CQUAD4  {id:<8}1       {g1:<8}{g2:<8}{g3:<8}{g4:<8}");
            }
        }
    }
    s.push_str("ENDDATA\n");
    std::fs::write(path, s).expect("write deck");
}

/// CPU seconds (user + system) of this process: less disturbed by other load than wall time.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0
}

fn main() {
    if let Ok(deck) = std::env::var("BOOMDYN_BENCH_READ") {
        let t = Instant::now();
        let d = boomdyn::io::bdf::read(Path::new(&deck)).expect("read");
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{:.3} s wall, {:.2} s CPU, peak {:.0} MB, {} grids, {} elements",
            secs,
            cpu_seconds(),
            peak_memory_mb(),
            d.model.nodes.len(),
            d.model.elements.len()
        );
        return;
    }
    let dir = std::env::temp_dir().join("boomdyn-bench-bdf");
    std::fs::create_dir_all(&dir).expect("temp dir");
    for (name, free) in [("small_field", false), ("free_field", true)] {
        let path = dir.join(format!("{name}.bdf"));
        if !path.exists() {
            generate(&path, free);
        }
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        for run in 1..=3 {
            let out = Command::new(std::env::current_exe().expect("exe"))
                .env("BOOMDYN_BENCH_READ", &path)
                .output()
                .expect("child");
            print!(
                "bdf_read {name} ({:.0} MB) run {run}: {}",
                size as f64 / 1e6,
                String::from_utf8_lossy(&out.stdout)
            );
        }
    }
}
