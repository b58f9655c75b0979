//! Row-major panels of a few right-hand-side columns, and kernels over them
//! compiled for the processor's widest vector instructions.
//!
//! The sparse kernels of the modal solver (factor substitutions, products
//! with M and K) are memory-bound loops in which every matrix entry
//! multiplies one row of a narrow block. Stored row-major with the width a
//! compile-time constant, that row is a few registers, and one pass over
//! the matrix serves every column of the panel. The portable build assumes
//! only SSE2; [`run`] picks an AVX-512 or AVX2+FMA compilation of the same
//! kernel at run time, which doubles or quadruples its multiply-add width,
//! and there the kernels' multiply-adds are fused ([`madd`]): Rust never
//! contracts `a * b + c` itself, and a separate multiply and add doubles
//! both the instructions and the latency of every update.

/// Widest panel: the Lanczos block size, and the width up to which a panel
/// row stays in registers next to the kernels' accumulators.
pub(crate) const PANEL: usize = 6;

/// A loop over a row-major panel of `W` columns. Implementations mark `run`
/// `#[inline(always)]` so that it is compiled with the caller's features,
/// and form their multiply-adds with [`madd::<FUSED>`](madd).
pub(crate) trait PanelKernel {
    fn run<const W: usize, const FUSED: bool>(&mut self, panel: &mut [f64]);
}

/// `a·b + c`, in one rounding (an FMA instruction) when `FUSED`: kernels
/// are compiled with `FUSED` only where the processor has FMA, as
/// `f64::mul_add` is a slow library call without it.
#[inline(always)]
pub(crate) fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Runs `kernel` on a panel of `width` (1 ..= [`PANEL`]) columns.
pub(crate) fn run<K: PanelKernel>(kernel: &mut K, width: usize, panel: &mut [f64]) {
    match width {
        1 => vectorized::<K, 1>(kernel, panel),
        2 => vectorized::<K, 2>(kernel, panel),
        3 => vectorized::<K, 3>(kernel, panel),
        4 => vectorized::<K, 4>(kernel, panel),
        5 => vectorized::<K, 5>(kernel, panel),
        PANEL => vectorized::<K, PANEL>(kernel, panel),
        _ => unreachable!("panel width {width} outside 1..={PANEL}"),
    }
}

fn vectorized<K: PanelKernel, const W: usize>(kernel: &mut K, panel: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor supports the enabled features (checked above)
            return unsafe { avx512::<K, W>(kernel, panel) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: as above
            return unsafe { avx2::<K, W>(kernel, panel) };
        }
    }
    kernel.run::<W, false>(panel)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512<K: PanelKernel, const W: usize>(kernel: &mut K, panel: &mut [f64]) {
    kernel.run::<W, true>(panel)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn avx2<K: PanelKernel, const W: usize>(kernel: &mut K, panel: &mut [f64]) {
    kernel.run::<W, true>(panel)
}

/// Row `i` of a row-major panel of `W` columns.
#[inline(always)]
pub(crate) fn row<const W: usize>(panel: &[f64], i: usize) -> [f64; W] {
    panel[i * W..i * W + W].try_into().expect("row of W values")
}

/// Row `i` of a row-major panel of `W` columns, mutable.
#[inline(always)]
pub(crate) fn row_mut<const W: usize>(panel: &mut [f64], i: usize) -> &mut [f64; W] {
    (&mut panel[i * W..i * W + W])
        .try_into()
        .expect("row of W values")
}
