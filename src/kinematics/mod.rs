//! Boom kinematics: the hydraulic-cylinder linkages that relate a joint's relative angle to its
//! cylinder stroke ([`linkage`]) and the oil-column stiffness of the cylinders ([`cylinder`]).
//!
//! Conventions (docs/theory.md, "Linkage"): a joint is described in its own plane, 2-D, x along
//! the parent boom and z up, by its points in the assembled reference configuration where the
//! relative angle θ = 0 (child collinear with parent). Positive θ raises the child (turns x
//! toward z). Angles are radians and lengths are model units (SI for the bundled models); the
//! script layer converts degrees.

pub mod cylinder;
pub mod linkage;
pub mod picture;
pub mod posture;

pub use cylinder::{Cylinder, CylinderError, CylinderStiffness};
pub use linkage::{
    Forward, Linkage, LinkageError, LinkageKind, LinkagePoints, Range, RangeEnd, SixBarPose,
};
pub use posture::{JointInput, JointValue, Kinematics, Posture, PostureError, PostureState};
