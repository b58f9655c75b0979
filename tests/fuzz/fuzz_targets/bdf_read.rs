//! Arbitrary bytes as a bulk data deck: the reader may refuse them, but must never panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // As `bdf::read` loads a file: UTF-8, else Latin-1. NUL bytes stay (they must be refused).
    let text = match std::str::from_utf8(data) {
        Ok(s) => s.to_owned(),
        Err(_) => data.iter().map(|&b| b as char).collect(),
    };
    // A path that does not exist: relative INCLUDEs resolve to nothing.
    let deck = Path::new("boomdyn-fuzz-nonexistent/deck.bdf");
    if let Ok(d) = boomdyn::io::bdf::read_text(deck, &text) {
        // What was accepted must also be writable (the writer walks the whole model).
        let _ = boomdyn::io::bdf::write_string(&d.model, boomdyn::io::bdf::Format::Free);
    }
});
