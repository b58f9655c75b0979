//! Result files a script composes itself (summary tables, notes): `write_text`.

use super::error::failed;
use super::Registry;
use rhai::plugin::*;
use std::path::Path;

pub(super) fn register(registry: &mut Registry) {
    registry.add_topic(
        "files",
        "result files a script composes itself (tables, notes)",
        exported_module!(api),
    );
}

/// Extensions of boomdyn's inputs: a script never writes over a deck, a boom.toml or a script.
const INPUT_EXTENSIONS: [&str; 6] = ["bdf", "dat", "nas", "blk", "toml", "rhai"];

#[export_module]
mod api {
    use super::*;

    /// Writes `text` to `path` (parent directories created), replacing the file atomically.
    /// Input files (decks, boom.toml, specs, scripts) are refused.
    ///
    /// ```rhai
    /// write_text("out/summary.md", "| posture | f1 |\n|---|---|\n| horizontal | 0.16 |\n");
    /// ```
    #[rhai_fn(return_raw)]
    pub fn write_text(path: &str, text: &str) -> Result<(), Box<EvalAltResult>> {
        let p = Path::new(path);
        let ext = p
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        if INPUT_EXTENSIONS.contains(&ext.as_str()) {
            return Err(failed(
                "write_text",
                format!("{path}: .{ext} files are inputs (decks, boom.toml, specs, scripts); write results under another name"),
            ));
        }
        crate::io::atomic_write(p, text.as_bytes())
            .map_err(|e| failed("write_text", format!("{path}: {e}")))
    }
}
