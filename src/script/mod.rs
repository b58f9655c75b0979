//! The Rhai engine that drives boomdyn: the registered types and functions, grouped by topic, the
//! limits that keep a runaway script from hanging a session, and the rendering of script errors.
//!
//! # Adding functions (the registration API)
//!
//! Each topic is a Rust module under `src/script/` with an `#[export_module]` plugin module and a
//! `register` function that hands it to the [`Registry`]:
//!
//! ```ignore
//! use rhai::plugin::*;
//!
//! pub(super) fn register(registry: &mut super::Registry) {
//!     registry.add_topic("modal", "Normal modes: solve, frequencies, shapes", exported_module!(api));
//! }
//!
//! #[export_module]
//! mod api {
//!     /// Natural frequencies in Hz, lowest first.
//!     ///
//!     /// ```rhai
//!     /// let f = modes.frequencies();
//!     /// ```
//!     #[rhai_fn(pure)]
//!     pub fn frequencies(modes: &mut Modes) -> rhai::Array { … }
//! }
//! ```
//!
//! and one line in [`new_engine`]. `help()` is generated from the `///` comments, so every
//! function is documented by construction; `tests/script_engine.rs` fails for a registered function
//! without a doc comment and an example. Errors are `Box<EvalAltResult>` made with
//! [`error::bad_argument`] or [`error::failed`], which name the function; Rhai adds the position.
//! Methods that only read their `&mut` receiver are marked `#[rhai_fn(pure)]` so that they also
//! work on constants (`--set` values, `const m = …`).

pub mod error;
pub mod excitation;
mod files;
mod generate;
mod help;
mod inspect;
mod json;
mod kinematics;
pub mod modal;
pub mod model;
pub mod motion;
mod options;
mod post;
mod posture;
pub mod response;
pub mod run;
pub mod sweep;

pub use error::{render, Sources};
pub use model::ModelHandle;

use rhai::{Engine, Module, Shared};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// Operations a single evaluation may perform: a few seconds of script work, far more than any
/// analysis script needs (the heavy lifting happens inside Rust functions, which count as one
/// operation each), so that an endless loop stops with a message instead of hanging CI.
pub const MAX_OPERATIONS: u64 = 50_000_000;

/// Builds the engine with every topic registered, the limits applied and `cancel` polled: setting
/// the flag (the REPL's Ctrl-C handler does) stops the running script at its next operation.
pub fn new_engine(cancel: Arc<AtomicBool>) -> Engine {
    let mut registry = Registry::new();
    model::register(&mut registry);
    generate::register(&mut registry);
    kinematics::register(&mut registry);
    posture::register(&mut registry);
    inspect::register(&mut registry);
    excitation::register(&mut registry);
    json::register(&mut registry);
    files::register(&mut registry);
    modal::register(&mut registry);
    response::register(&mut registry);
    motion::register(&mut registry);
    post::register(&mut registry);
    sweep::register(&mut registry);
    let mut engine = registry.finish();
    apply_limits(&mut engine);
    // Undefined variables fail when the script is compiled, not after an hour of solving.
    engine.set_strict_variables(true);
    // A misspelt map field (`r.ampltude`) is an error rather than a silent `()`.
    engine.set_fail_on_invalid_map_property(true);
    // Long Rust calls (sweeps) poll the same flag between their steps.
    engine.set_default_tag(rhai::Dynamic::from(sweep::SweepContext {
        cancel: cancel.clone(),
        shard: None,
    }));
    engine.on_progress(move |_| {
        cancel
            .load(Ordering::Relaxed)
            .then(|| "interrupted (Ctrl-C)".into())
    });
    engine
}

/// The resource limits. Set explicitly because Rhai's defaults differ between debug builds (call
/// depth 8) and release builds (64), and because unlimited strings or arrays let a typo exhaust
/// memory. Also applied to the REPL's parse-only engine so that both accept the same input.
pub fn apply_limits(engine: &mut Engine) {
    engine
        .set_max_operations(MAX_OPERATIONS)
        .set_max_call_levels(64)
        .set_max_expr_depths(64, 64)
        .set_max_string_size(64 << 20)
        .set_max_array_size(10_000_000)
        .set_max_map_size(100_000)
        .set_max_variables(100_000);
}

/// Collects the topics of the script API while the engine is built, so that `help()` can list
/// every function under its topic with the doc comment it was registered with.
pub struct Registry {
    engine: Engine,
    topics: Vec<help::Topic>,
    /// (Rust type name as written in signatures, name scripts see).
    type_names: Vec<(&'static str, &'static str)>,
    index: Arc<OnceLock<help::Index>>,
}

impl Registry {
    fn new() -> Self {
        Registry {
            engine: Engine::new(),
            topics: Vec::new(),
            type_names: Vec::new(),
            index: Arc::new(OnceLock::new()),
        }
    }

    /// Registers a Rust type under the name scripts and `help()` show for it (`Model`, `Modes`).
    pub fn register_type<T: rhai::Variant + Clone>(&mut self, script_name: &'static str) {
        self.engine.register_type_with_name::<T>(script_name);
        let full = std::any::type_name::<T>();
        let short = full.rsplit("::").next().unwrap_or(full);
        self.type_names.push((short, script_name));
    }

    /// Adds a topic: `functions` (normally `exported_module!(api)`) becomes callable without a
    /// prefix, and `help()` lists its functions under `name` with the one-line `about`.
    pub fn add_topic(&mut self, name: &'static str, about: &'static str, functions: Module) {
        let functions: Shared<Module> = functions.into();
        let docs = help::document(&functions);
        self.engine.register_global_module(functions);
        self.topics.push(help::Topic {
            name,
            about,
            functions: docs,
        });
    }

    /// Adds the help topic last, so that it knows every other one, and hands out the engine.
    fn finish(mut self) -> Engine {
        help::register(&mut self);
        let index = help::Index {
            topics: std::mem::take(&mut self.topics),
            type_names: std::mem::take(&mut self.type_names),
        };
        // The cell is new and only filled here.
        let _ = self.index.set(index);
        self.engine
    }
}
