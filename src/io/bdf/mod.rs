//! Nastran / OptiStruct bulk data: reader and writer for the subset in docs/bulk-data.md.
// Errors carry file, line, card and field for the user; they are rare, so their size does not
// matter on the hot path (measured: see docs/performance.md).
#![allow(clippy::result_large_err)]

mod card;
mod error;
mod lexer;
pub mod number;
mod read;
mod write;

pub use error::BdfError;
pub use read::{read, read_text, section_dimension_count, Deck, SUPPORTED_CARDS};
pub use write::{write, write_string, Format};
