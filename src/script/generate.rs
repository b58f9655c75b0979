//! `generate_model`: a model built from a generator spec, loaded with its mechanism, without
//! writing any file.

use super::error::{bad_argument, failed};
use super::model::{LoadedModel, ModelHandle};
use super::options::Options;
use super::Registry;
use crate::generate::generate_from_file;
use crate::io::boom_toml::BoomToml;
use crate::kinematics::Kinematics;
use rhai::plugin::*;
use std::path::Path;

pub(super) fn register(registry: &mut Registry) {
    registry.add_topic(
        "generate",
        "build models from generator specs (trucks, test rigs, box girders)",
        exported_module!(api),
    );
}

fn generate(spec: &str, mesh_size: Option<f64>) -> Result<ModelHandle, Box<EvalAltResult>> {
    const NAME: &str = "generate_model";
    if let Some(h) = mesh_size {
        if !(h > 0.0 && h.is_finite()) {
            return Err(bad_argument(NAME, "mesh_size", "a positive length", h));
        }
    }
    let path = Path::new(spec);
    let mut generated = generate_from_file(path, mesh_size).map_err(|e| failed(NAME, e))?;
    let kinematics = match &generated.boom_toml {
        Some(text) => {
            let file = path.with_file_name("boom.toml");
            let boom = BoomToml::parse(&file, text).map_err(|e| failed(NAME, e))?;
            Some(Kinematics::new(&file, boom, &mut generated.model).map_err(|e| failed(NAME, e))?)
        }
        None => None,
    };
    Ok(ModelHandle::new(LoadedModel {
        model: generated.model,
        source: None,
        inputs: Vec::new(),
        warnings: Vec::new(),
        kinematics,
    }))
}

#[export_module]
mod api {
    use super::*;

    /// Builds the model a generator spec describes (`[truck]` or `[box_girder]`, see
    /// docs/models.md) at the spec's own mesh size, with its mechanism (the boom.toml it would
    /// write) loaded, so `set_posture` works on it. Nothing is written; `save_model` writes the
    /// deck.
    ///
    /// ```rhai
    /// let m = generate_model("models/rig4/spec.toml");
    /// set_posture(m, "roof");
    /// ```
    #[rhai_fn(return_raw)]
    pub fn generate_model(spec: &str) -> Result<ModelHandle, Box<EvalAltResult>> {
        generate(spec, None)
    }

    /// Builds the model of a generator spec with options: `mesh_size` (m) is the target edge
    /// length of every shell and solid element, from a coarse 0.15 down to the 0.02 of a
    /// production model.
    ///
    /// ```rhai
    /// let m = generate_model("models/cpt56/spec.toml", #{ mesh_size: 0.1 });
    /// print(m);
    /// ```
    #[rhai_fn(name = "generate_model", return_raw)]
    pub fn generate_model_with(
        spec: &str,
        options: rhai::Map,
    ) -> Result<ModelHandle, Box<EvalAltResult>> {
        let o = Options::new("generate_model", &options, &["mesh_size"])?;
        generate(spec, o.number("mesh_size")?)
    }
}
