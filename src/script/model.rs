//! The `Model` type of the scripts and the functions that read, describe and write it.

use super::error::{bad_argument, failed};
use super::Registry;
use crate::io::bdf;
use crate::io::boom_toml::BoomToml;
use crate::kinematics::Kinematics;
use crate::model::Model;
use rhai::plugin::*;
use std::path::{Path, PathBuf};
use std::sync::{Arc, PoisonError, RwLock, RwLockReadGuard, RwLockWriteGuard};

/// A model as scripts hold it. Rhai copies values on assignment and when passing arguments, so
/// the model sits behind a shared handle: `let a = m; set_posture(a, …)` moves the mesh that `m`
/// sees too, and a 100 000-node model is never copied by accident.
#[derive(Debug, Clone)]
pub struct ModelHandle(Arc<RwLock<LoadedModel>>);

/// The model with where it came from.
#[derive(Debug)]
pub struct LoadedModel {
    pub model: Model,
    /// The deck it was read from (canonical path), so that `save_model` can refuse to overwrite it.
    pub source: Option<PathBuf>,
    /// Every file the deck was read from (main deck and INCLUDEs, canonical paths).
    pub inputs: Vec<PathBuf>,
    /// What the reader noticed; `summary()` repeats them.
    pub warnings: Vec<String>,
    /// The mechanism from the boom.toml beside the deck, for postures.
    pub kinematics: Option<Kinematics>,
}

impl ModelHandle {
    pub fn new(loaded: LoadedModel) -> Self {
        ModelHandle(Arc::new(RwLock::new(loaded)))
    }

    /// Shared access. A panic in another holder cannot leave the model half-changed in a way a
    /// reader must not see (functions validate before they write), so poisoning is ignored.
    pub fn read(&self) -> RwLockReadGuard<'_, LoadedModel> {
        self.0.read().unwrap_or_else(PoisonError::into_inner)
    }

    /// Exclusive access, for the functions that change the model in place (postures).
    pub fn write(&self) -> RwLockWriteGuard<'_, LoadedModel> {
        self.0.write().unwrap_or_else(PoisonError::into_inner)
    }

    /// The one line `print(m)` shows.
    pub fn describe(&self) -> String {
        let m = self.read();
        let name = m
            .source
            .as_deref()
            .and_then(Path::file_name)
            .map_or("generated".into(), |n| n.to_string_lossy());
        format!(
            "Model({name}: {} nodes, {} elements, {} masses, {} rigid elements)",
            m.model.nodes.len(),
            m.model.elements.len(),
            m.model.masses.len(),
            m.model.rigids.len()
        )
    }
}

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<ModelHandle>("Model");
    registry.add_topic(
        "model",
        "read, describe and write finite element models (Nastran bulk data)",
        exported_module!(api),
    );
}

/// Is `target` the file `source` names (through symlinks, `..`, or a different spelling)?
fn is_same_file(source: &Path, target: &Path) -> bool {
    std::fs::canonicalize(target).is_ok_and(|t| t == source)
}

#[export_module]
mod api {
    use super::*;

    /// Reads a Nastran/OptiStruct bulk-data deck, with its INCLUDEs, into a Model.
    ///
    /// A `boom.toml` beside the deck is read too: its bodies, joints and postures make
    /// `set_posture`, `posture` and `solve_linkage` available for the model.
    ///
    /// `path` is relative to the current directory. Every cross-reference is checked; an error
    /// names the file, line, card and field. Warnings (for example an SPC set chosen without an
    /// `SPC =` selection) are kept and shown by `m.summary()`.
    ///
    /// ```rhai
    /// let m = load_model("models/cpt56/cpt56.bdf");
    /// print(m.summary());
    /// ```
    #[rhai_fn(return_raw)]
    pub fn load_model(path: &str) -> Result<ModelHandle, Box<EvalAltResult>> {
        let path = Path::new(path);
        let mut deck = bdf::read(path).map_err(|e| failed("load_model", e))?;
        let source = std::fs::canonicalize(path).map_err(|e| failed("load_model", e))?;
        let kinematics = match BoomToml::beside(&source) {
            Some(file) => {
                let spec = BoomToml::read(&file).map_err(|e| failed("load_model", e))?;
                Some(
                    Kinematics::new(&file, spec, &mut deck.model)
                        .map_err(|e| failed("load_model", e))?,
                )
            }
            None => None,
        };
        Ok(ModelHandle::new(LoadedModel {
            model: deck.model,
            source: Some(source),
            inputs: deck.files,
            warnings: deck.warnings,
            kinematics,
        }))
    }

    /// The model's overview as text. It lists the source deck, the number of each card, the
    /// HyperMesh component groups, the bounding box of the grids (model units; SI for the bundled
    /// models) and the reader's warnings.
    ///
    /// ```rhai
    /// let m = load_model("models/cpt56/cpt56.bdf");
    /// print(m.summary());
    /// ```
    #[rhai_fn(pure)]
    pub fn summary(m: &mut ModelHandle) -> String {
        let loaded = m.read();
        let mut text = match &loaded.source {
            Some(p) => format!("{}\n", p.display()),
            None => "generated model\n".to_string(),
        };
        text += &loaded.model.summary().to_string();
        for w in &loaded.warnings {
            text += &format!("warning: {w}\n");
        }
        text
    }

    /// Writes the model as a free-field bulk-data deck. Fields are comma-separated with full
    /// precision.
    ///
    /// Missing directories are created; the file is replaced atomically. The deck the model was
    /// read from is never overwritten: saving onto it is an error.
    ///
    /// ```rhai
    /// save_model(m, "out/moved.bdf");
    /// ```
    #[rhai_fn(return_raw)]
    pub fn save_model(m: ModelHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        save(&m, path, bdf::Format::Free)
    }

    /// Writes the model as a bulk-data deck in the given `format`. It is `"free"`
    /// (comma-separated, full precision) or `"large"` (16-character fields, `GRID*`).
    ///
    /// Missing directories are created; the file is replaced atomically. The deck the model was
    /// read from is never overwritten: saving onto it is an error.
    ///
    /// ```rhai
    /// save_model(m, "out/moved.bdf", "large");
    /// ```
    #[rhai_fn(name = "save_model", return_raw)]
    pub fn save_model_as(
        m: ModelHandle,
        path: &str,
        format: &str,
    ) -> Result<(), Box<EvalAltResult>> {
        let format = match format.to_ascii_lowercase().as_str() {
            "free" => bdf::Format::Free,
            "large" => bdf::Format::Large,
            _ => {
                return Err(bad_argument(
                    "save_model",
                    "format",
                    r#""free" or "large""#,
                    format!("{format:?}"),
                ))
            }
        };
        save(&m, path, format)
    }

    /// The one-line description that `print(m)` and `${m}` show. It names the source file and
    /// counts nodes, elements, masses and rigid elements.
    ///
    /// ```rhai
    /// print(m);   // Model(cpt56.bdf: 41230 nodes, 39870 elements, 12 masses, 40 rigid elements)
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(m: &mut ModelHandle) -> String {
        m.describe()
    }

    /// The same one-line description, for `debug(m)`.
    ///
    /// ```rhai
    /// debug(m);
    /// ```
    #[rhai_fn(name = "to_debug", pure)]
    pub fn to_debug(m: &mut ModelHandle) -> String {
        m.describe()
    }
}

fn save(m: &ModelHandle, path: &str, format: bdf::Format) -> Result<(), Box<EvalAltResult>> {
    let target = Path::new(path);
    let loaded = m.read();
    if let Some(input) = loaded
        .source
        .iter()
        .chain(&loaded.inputs)
        .find(|f| is_same_file(f, target))
    {
        return Err(failed(
            "save_model",
            format!(
                "refusing to overwrite the input deck {} (inputs are never overwritten; \
                 choose another path)",
                input.display()
            ),
        ));
    }
    bdf::write(&loaded.model, target, format)
        .map_err(|e| failed("save_model", format!("cannot write {path}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_of_a_handle_share_one_model() {
        let a = ModelHandle::new(LoadedModel {
            model: Model::default(),
            source: None,
            inputs: Vec::new(),
            warnings: Vec::new(),
            kinematics: None,
        });
        let b = a.clone();
        b.write().warnings.push("changed through b".into());
        assert_eq!(a.read().warnings, ["changed through b"]);
    }
}
