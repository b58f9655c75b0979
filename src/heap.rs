//! Giving freed heap memory back to the operating system.
//!
//! The assembly and the symbolic analysis make millions of small allocations (element matrices,
//! neighbour lists, ordering graphs) and free them when they finish. glibc keeps freed small
//! blocks resident for later small allocations, but the large arrays that follow (the factor, the
//! Lanczos basis) are mapped on their own and never reuse them: on the 1M-DOF shell benchmark
//! about 0.8 GB stayed resident to no purpose, an eighth of the peak.
//! `malloc_trim` hands the free pages back.

/// Returns the free pages of the heap to the operating system (glibc only; elsewhere nothing).
pub(crate) fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases memory that no allocation holds
    unsafe {
        libc::malloc_trim(0);
    }
}
