//! Parametric model generators: a TOML spec in, a bulk-data model (and, for a boom, its
//! boom.toml) out.
//!
//! `[box_girder]` builds the clamped box-girder cantilever the solver benchmarks use (CQUAD4
//! mid-surface shells or CHEXA walls); `[truck]` builds a boom on a truck or on a rigid test-rig
//! base ([`truck`], docs/models.md).

pub mod assembly;
pub mod box_girder;
pub mod section;
pub mod truck;

use crate::model::Model;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("{file}: {message}")]
    Spec { file: String, message: String },
}

/// A generated model and, for a boom, the text of the boom.toml that goes beside its deck.
#[derive(Debug)]
pub struct Generated {
    pub model: Model,
    pub boom_toml: Option<String>,
}

/// Reads a spec file and builds its model; `mesh_size` replaces the spec's own.
pub fn generate_from_file(path: &Path, mesh_size: Option<f64>) -> Result<Generated, GenerateError> {
    let err = |message: String| GenerateError::Spec {
        file: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let value: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| err(e.to_string()))?;
    if let Some(spec) = value.get("box_girder") {
        let mut spec: box_girder::BoxGirder = spec
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| err(format!("[box_girder]: {e}")))?;
        spec.mesh_size = mesh_size.unwrap_or(spec.mesh_size);
        let model = spec
            .build()
            .map_err(|m| err(format!("[box_girder]: {m}")))?;
        return Ok(Generated {
            model,
            boom_toml: None,
        });
    }
    if let Some(spec) = value.get("truck") {
        let mut spec: truck::TruckSpec = spec
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| err(format!("[truck]: {e}")))?;
        spec.mesh_size = mesh_size.unwrap_or(spec.mesh_size);
        let (model, boom) = spec.build().map_err(|m| err(format!("[truck]: {m}")))?;
        return Ok(Generated {
            model,
            boom_toml: Some(boom),
        });
    }
    Err(err(
        "no known generator table ([box_girder] or [truck])".into()
    ))
}
