//! Bulk-data errors: each names the file, the line and, where there is one, the card and field.

use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BdfError {
    #[error("{}: cannot read: {message}", file.display())]
    Io { file: PathBuf, message: String },
    #[error("{}:{line}: {message}", file.display())]
    Line {
        file: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}:{line}: {card} {id}, field {field} ({name}): {message}", file.display())]
    Field {
        file: PathBuf,
        line: usize,
        card: String,
        /// The card's id field as written (empty if the id itself is the problem).
        id: String,
        /// Position in its line, 1 = card name, 2..9 data (large field: 2..5).
        field: usize,
        name: &'static str,
        message: String,
    },
    #[error("{}:{line}: {card} {id}: {message}", file.display())]
    Card {
        file: PathBuf,
        line: usize,
        card: String,
        id: String,
        message: String,
    },
    #[error("{}: {message}", file.display())]
    Model { file: PathBuf, message: String },
}
