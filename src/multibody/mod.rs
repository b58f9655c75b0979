//! Boom motion under cylinder drives ([`drive`]): the rigid model ([`rigid`]), with the
//! kinematics of the postures and cylinder forces by inverse dynamics.

pub mod drive;
pub mod rigid;

pub use drive::{Drive, DriveError, Step};
pub use rigid::{rigid_motion, Motion, MotionError, MotionOptions};
