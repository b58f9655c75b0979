//! Boom motion under cylinder drives ([`drive`]): the rigid model ([`rigid`]), with the
//! kinematics of the postures and cylinder forces by inverse dynamics, and the flexible model
//! ([`flexible`]): floating-frame booms with component modes on oil-spring cylinders.

pub mod drive;
pub mod flexible;
pub mod rigid;

pub use drive::{Drive, DriveError, Step};
pub use flexible::{
    flexible_motion, FlexibleHistory, FlexibleOptions, FlexibleStart, IntegrationStats,
};
pub use rigid::{rigid_motion, Motion, MotionError, MotionOptions};
