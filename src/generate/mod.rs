//! Parametric model generators: a TOML spec in, a bulk-data model out.
//!
//! `[box_girder]` builds the clamped box-girder cantilever the solver benchmarks use (CQUAD4
//! mid-surface shells or CHEXA walls); the truck and test-rig generators join it here.

pub mod box_girder;

use crate::model::Model;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("{file}: {message}")]
    Spec { file: String, message: String },
}

/// Reads a spec file and builds its model.
pub fn generate_from_file(path: &Path) -> Result<Model, GenerateError> {
    let err = |message: String| GenerateError::Spec {
        file: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let value: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| err(e.to_string()))?;
    if let Some(spec) = value.get("box_girder") {
        let spec: box_girder::BoxGirder = spec
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| err(format!("[box_girder]: {e}")))?;
        return spec.build().map_err(|m| err(format!("[box_girder]: {m}")));
    }
    Err(err("no known generator table ([box_girder])".into()))
}
