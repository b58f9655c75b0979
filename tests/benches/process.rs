//! What the benchmarks read about their own process.

/// Peak resident memory (VmHWM) of this process in MB.
pub fn peak_memory_mb() -> f64 {
    status_mb("VmHWM:")
}

/// Resident memory now (VmRSS) of this process in MB.
#[allow(dead_code)] // not every benchmark traces its phases
pub fn resident_memory_mb() -> f64 {
    status_mb("VmRSS:")
}

fn status_mb(field: &str) -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}
