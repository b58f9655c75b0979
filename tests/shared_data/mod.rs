//! Where the shared reference data lives: `../shared` beside the checkout (as the design
//! documents it), or the workplace's /work/shared when the checkout sits elsewhere.

use std::path::PathBuf;

/// The Nastran validation corpus folder.
pub fn validation_dir() -> PathBuf {
    let candidates = [
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/validation/nastran"),
        PathBuf::from("/work/shared/validation/nastran"),
    ];
    candidates
        .iter()
        .find(|p| p.join("manifest.json").is_file())
        .cloned()
        .unwrap_or_else(|| panic!("validation corpus not found; looked in {candidates:?}"))
}
