//! Every deck of the Nastran validation corpus reads, and survives read → write → read
//! unchanged in both output formats.

mod shared_data;

use boomdyn::io::bdf::{self, Format};
use std::path::PathBuf;

/// The main deck of each case in ../shared/validation/nastran (from its manifest).
pub fn validation_decks() -> Vec<PathBuf> {
    let root = shared_data::validation_dir();
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("manifest.json")).expect("manifest"),
    )
    .expect("json");
    manifest["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| {
            let name = c["name"].as_str().expect("name");
            let deck = c["files"]
                .as_array()
                .expect("files")
                .iter()
                .find(|f| f["role"] == "deck")
                .and_then(|f| f["file"].as_str())
                .expect("deck file");
            root.join(name).join(deck)
        })
        .collect()
}

#[test]
fn every_validation_deck_reads_and_round_trips() {
    let decks = validation_decks();
    assert!(decks.len() >= 16, "validation corpus not found");
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for deck in decks {
        let first = match bdf::read(&deck) {
            Ok(d) => d,
            Err(e) => {
                failures.push(format!("{}: {e}", deck.display()));
                continue;
            }
        };
        assert!(!first.model.nodes.is_empty(), "{}", deck.display());
        for format in [Format::Large, Format::Free] {
            let out = dir.path().join(format!(
                "{}.{format:?}.bdf",
                deck.file_stem().unwrap().to_string_lossy()
            ));
            bdf::write(&first.model, &out, format).unwrap();
            match bdf::read(&out) {
                Ok(second) if second.model == first.model => {}
                Ok(_) => failures.push(format!(
                    "{} changed in a {format:?} round trip",
                    deck.display()
                )),
                Err(e) => failures.push(format!("{} rewritten as {format:?}: {e}", deck.display())),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
