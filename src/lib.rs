//! boomdyn: vibration analysis of truck-mounted concrete pump booms.
//!
//! Layers, bottom up: [`model`] (pure data), [`io`] (bulk data, boom.toml, VTK), `fe` (element
//! matrices and assembly), `solve` (modal and response solvers), [`kinematics`] (cylinder
//! linkages, postures), [`excitation`] (pumping loads of the pipe), `generate` (parametric
//! models), [`script`] (the Rhai engine), [`repl`] (the interactive session).

pub mod excitation;
pub mod fe;
pub mod generate;
mod heap;
pub mod io;
pub mod kinematics;
pub mod model;
pub mod multibody;
pub mod post;
pub mod repl;
pub mod script;
pub mod solve;
