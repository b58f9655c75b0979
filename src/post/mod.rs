//! Post-processing of a [`Response`](crate::solve::transient::Response) (design.md, "Dynamic
//! response"; docs/theory.md, "Post-processing"): the steady window ([`steady`]), amplitude
//! spectra ([`spectrum`]), spectral peaks attributed to pumping harmonics and natural
//! frequencies ([`peaks`]), peak and rms values and the summary ([`stats`]), the comparison with
//! a measured spectrum ([`measured`]), tables for printing and CSV ([`table`]), and the SVG of
//! time histories beside their spectra ([`plot`]).

pub mod lines;
pub mod measured;
pub mod peaks;
pub mod plot;
pub mod spectrum;
pub mod stats;
pub mod steady;
pub mod table;

/// What goes wrong post-processing a response.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PostError {
    #[error("the response has no output {point} (or no direction {direction})")]
    NoSeries { point: u32, direction: usize },
    #[error("the steady window has {0} samples: a spectrum needs at least 4")]
    TooShort(usize),
    #[error(
        "the samples are not uniformly spaced: step {index} is {step} s, the mean step is {mean} s \
         (a spectrum needs uniform sampling)"
    )]
    NonUniform { index: usize, step: f64, mean: f64 },
    #[error("`{name}` must be {expected}, got {value}")]
    BadParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("{file}:{line}: {message}")]
    Measured {
        file: String,
        line: u64,
        message: String,
    },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("drawing the plot failed: {0}")]
    Plot(String),
}

impl PostError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        PostError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// Writes `text` to `path` atomically.
pub(crate) fn write_text(path: &std::path::Path, text: &str) -> Result<(), PostError> {
    crate::io::atomic_write(path, text.as_bytes()).map_err(|e| PostError::io(path, e))
}
