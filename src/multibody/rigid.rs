//! The rigid boom under prescribed cylinder strokes: kinematics through the linkage solver of
//! the postures, cylinder forces by inverse dynamics of the planar chain.
//!
//! Each driven cylinder's pin-to-pin length is s_j(t) = s_j(0) + d_j(t) (d: its [`Drive`]);
//! the joint angle follows from the inverse linkage, θ_j = L_j⁻¹(s_j), and its rates from
//! ṡ = L′θ̇ and s̈ = L′θ̈ + L″θ̇² (L′ = dL/dθ closed form, L″ by a central difference of L′).
//! Joints without a drive keep their angle. The booms turn about parallel pin axes n (the
//! raise axis, x toward z), so body b, the child of joint k, has ω_b = Σ_{i≤k} θ̇_i and
//! α_b = Σ_{i≤k} θ̈_i about n; points of b move as a(x) = a(h_k) + α_b n × r − ω_b² r⊥ with
//! r = x − h_k (r⊥: r without its component along n). Newton–Euler backward: the actuator
//! torque about joint j's hinge is
//!
//!   τ_j = Σ_{bodies b after j} n·[(c_b − h_j) × m_b (a_b − g)] + I_b,n α_b,
//!
//! with m_b, c_b and I_b,n (about the axis through c_b along n) from the element mass matrices
//! of the body's mesh. The cylinder force is F_j = τ_j / L′_j (virtual work; positive pushes D
//! and H apart). Links, rockers and cylinders are taken massless, as in the linkage's force
//! relation; the turntable and chassis do not move.

use super::drive::Drive;
use super::flexible::FlexibleHistory;
use crate::fe::mass_properties::mass_properties_of;
use crate::kinematics::{Kinematics, Linkage, LinkageError};
use crate::model::Model;
use nalgebra::{Isometry3, Point3, Vector3};

/// Settings of a motion run.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionOptions {
    /// One entry per joint (boom.toml order): its cylinder's stroke change, or None (held).
    pub drives: Vec<Option<Drive>>,
    pub duration: f64,
    pub dt: f64,
    /// Grid ids whose positions are recorded.
    pub outputs: Vec<u32>,
    /// Gravitational acceleration (basic frame, model units).
    pub gravity: Vector3<f64>,
}

/// Time histories of a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    pub times: Vec<f64>,
    pub joints: Vec<String>,
    /// `angles[joint][time]`: relative joint angles (radians).
    pub angles: Vec<Vec<f64>>,
    /// `strokes[joint][time]`: cylinder pin-to-pin lengths (NaN for a joint without linkage).
    pub strokes: Vec<Vec<f64>>,
    /// `forces[joint][time]`: cylinder forces (NaN for a joint without linkage).
    pub forces: Vec<Vec<f64>>,
    /// Recorded grids, with the names the user gave them.
    pub points: Vec<u32>,
    pub names: Vec<String>,
    /// `positions[point][direction][time]` in basic.
    pub positions: Vec<[Vec<f64>; 3]>,
    /// The flexible model's deflections and energy (None for the rigid model).
    pub flexible: Option<FlexibleHistory>,
}

/// What stops a motion run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    #[error("{given} drives given for {expected} joints (give () for a joint that is held)")]
    DriveCount { given: usize, expected: usize },
    #[error("joint `{joint}` is driven but has no linkage to turn its stroke into an angle")]
    NoLinkage { joint: String },
    #[error("at t = {time} s: {source}")]
    Stroke {
        time: f64,
        #[source]
        source: LinkageError,
    },
    #[error(
        "joint `{joint}`: its pin axis is not parallel to the first joint's (the motion is planar)"
    )]
    NotPlanar { joint: String },
    #[error("output {0} is not a grid of a body of the mechanism")]
    UnknownOutput(u32),
    #[error("flexible model: {0}")]
    Flexible(String),
    #[error("`{name}` = {value}: expected {expected}")]
    BadParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// A body's mass, centre of gravity (reference configuration) and inertia about the axis
/// through its centre of gravity along n.
#[derive(Debug, Clone, Copy)]
struct BodyMass {
    mass: f64,
    cg: Vector3<f64>,
    inertia: f64,
}

/// Angle, rate and acceleration of one joint at one time.
#[derive(Debug, Clone, Copy)]
struct JointMotion {
    angle: f64,
    rate: f64,
    accel: f64,
    stroke: f64,
    dl: f64,
}

/// Step of the central difference for L″ (radians).
const CURVATURE_STEP: f64 = 1e-6;

fn joint_motion(
    linkage: Option<&Linkage>,
    drive: Option<&Drive>,
    held: f64,
    s0: f64,
    t: f64,
) -> Result<JointMotion, LinkageError> {
    let (Some(l), Some(d)) = (linkage, drive) else {
        let fw = linkage.map(|l| l.forward(held)).transpose()?;
        return Ok(JointMotion {
            angle: held,
            rate: 0.0,
            accel: 0.0,
            stroke: fw.map_or(f64::NAN, |f| f.stroke),
            dl: fw.map_or(f64::NAN, |f| f.dl_dangle),
        });
    };
    let [change, rate, accel] = d.eval(t);
    let stroke = s0 + change;
    let angle = l.angle(stroke)?;
    let dl = l.dl_dangle(angle)?;
    // L″ by a central difference, one-sided at the ends of the range.
    let r = l.range();
    let (a, b) = (
        (angle - CURVATURE_STEP).max(r.min_angle),
        (angle + CURVATURE_STEP).min(r.max_angle),
    );
    let d2l = (l.dl_dangle(b)? - l.dl_dangle(a)?) / (b - a);
    let theta_rate = rate / dl;
    Ok(JointMotion {
        angle,
        rate: theta_rate,
        accel: (accel - d2l * theta_rate * theta_rate) / dl,
        stroke,
        dl,
    })
}

/// The rigid motion of `model` (in the posture `kin` last set) under `options.drives`.
pub fn rigid_motion(
    model: &Model,
    kin: &Kinematics,
    options: &MotionOptions,
) -> Result<Motion, MotionError> {
    let nj = kin.joint_count();
    if options.drives.len() != nj {
        return Err(MotionError::DriveCount {
            given: options.drives.len(),
            expected: nj,
        });
    }
    for (name, value) in [("dt", options.dt), ("duration", options.duration)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(MotionError::BadParameter {
                name,
                value,
                expected: "a positive number of seconds",
            });
        }
    }
    let steps = (options.duration / options.dt).round();
    if steps > 1e7 {
        return Err(MotionError::BadParameter {
            name: "dt",
            value: options.dt,
            expected: "at most 10 million steps over the duration",
        });
    }
    let names = kin.joint_names();
    for (j, d) in options.drives.iter().enumerate() {
        if d.is_some() && kin.linkage(j).is_none() {
            return Err(MotionError::NoLinkage {
                joint: names[j].to_string(),
            });
        }
    }
    let state = kin.state().clone();
    let start = kin.transforms(state.slew, &state.relative);
    let back = |b: usize, p: Vector3<f64>| start[b].inverse_transform_point(&Point3::from(p));
    // The raise axis n, in the current slew: −(pin axis) turned with the first parent.
    let raise = |j: usize| -> Vector3<f64> {
        let (parent, _) = kin.joint_bodies(j).unwrap_or_default();
        let (_, axis) = kin.joint_axis(j).unwrap_or_default();
        -(start[parent].rotation * axis)
    };
    let n = raise(0);
    for (j, name) in names.iter().enumerate() {
        if raise(j).cross(&n).norm() > 1e-9 {
            return Err(MotionError::NotPlanar {
                joint: name.to_string(),
            });
        }
    }
    // Mass properties per body, measured in the current posture, stored in the reference.
    let bodies: Vec<BodyMass> = (0..kin.body_count())
        .map(|b| {
            let p = mass_properties_of(model, |e| {
                e.nodes().first().and_then(|&node| kin.body_of(node)) == Some(b)
            });
            let mass = p.rigid_body[(0, 0)];
            if mass <= 0.0 {
                return BodyMass {
                    mass: 0.0,
                    cg: Vector3::zeros(),
                    inertia: 0.0,
                };
            }
            let c = Vector3::from(p.cg);
            let about_origin = (n.transpose() * p.rigid_body.fixed_view::<3, 3>(3, 3) * n)[0];
            BodyMass {
                mass,
                cg: back(b, c).coords,
                inertia: about_origin - mass * n.cross(&c).norm_squared(),
            }
        })
        .collect();
    let hinges: Vec<Vector3<f64>> = (0..nj)
        .map(|j| kin.joint_axis(j).map_or(Vector3::zeros(), |(h, _)| h))
        .collect();
    let chain: Vec<(usize, usize)> = (0..nj)
        .map(|j| kin.joint_bodies(j).unwrap_or_default())
        .collect();
    let outputs: Vec<(usize, Vector3<f64>)> = options
        .outputs
        .iter()
        .map(|&id| {
            let b = kin.body_of(id).ok_or(MotionError::UnknownOutput(id))?;
            let p = model.nodes.get(id).ok_or(MotionError::UnknownOutput(id))?;
            Ok((b, back(b, p.position).coords))
        })
        .collect::<Result<_, _>>()?;
    let s0: Vec<f64> = (0..nj)
        .map(|j| {
            kin.linkage(j)
                .and_then(|l| l.stroke(state.relative[j]).ok())
                .unwrap_or(f64::NAN)
        })
        .collect();

    let samples = steps as usize + 1;
    let mut motion = Motion {
        times: Vec::with_capacity(samples),
        joints: names.iter().map(|s| s.to_string()).collect(),
        angles: vec![Vec::with_capacity(samples); nj],
        strokes: vec![Vec::with_capacity(samples); nj],
        forces: vec![Vec::with_capacity(samples); nj],
        points: options.outputs.clone(),
        names: options.outputs.iter().map(u32::to_string).collect(),
        positions: vec![std::array::from_fn(|_| Vec::with_capacity(samples)); outputs.len()],
        flexible: None,
    };
    let g = options.gravity;
    for k in 0..samples {
        let t = k as f64 * options.dt;
        let joints: Vec<JointMotion> = (0..nj)
            .map(|j| {
                joint_motion(
                    kin.linkage(j),
                    options.drives[j].as_ref(),
                    state.relative[j],
                    s0[j],
                    t,
                )
                .map_err(|source| MotionError::Stroke { time: t, source })
            })
            .collect::<Result<_, _>>()?;
        let angles: Vec<f64> = joints.iter().map(|m| m.angle).collect();
        let transforms: Vec<Isometry3<f64>> = kin.transforms(state.slew, &angles);
        let at = |b: usize, p: &Vector3<f64>| (transforms[b] * Point3::from(*p)).coords;
        // Forward pass along the chain: hinge, body rates and centre-of-gravity accelerations.
        let (mut omega, mut alpha) = (0.0, 0.0);
        let mut hinge_accel = Vector3::zeros();
        let mut hinge_now: Vec<Vector3<f64>> = Vec::with_capacity(nj);
        let mut cg: Vec<(Vector3<f64>, Vector3<f64>, f64)> = Vec::with_capacity(nj);
        for j in 0..nj {
            let (parent, child) = chain[j];
            let h = at(parent, &hinges[j]);
            if j > 0 {
                // This hinge is a point of the previous child, which turns about the last one.
                let r = h - hinge_now[j - 1];
                hinge_accel += alpha * n.cross(&r) - omega * omega * (r - n * n.dot(&r));
            }
            omega += joints[j].rate;
            alpha += joints[j].accel;
            let c = at(child, &bodies[child].cg);
            let r = c - h;
            let a = hinge_accel + alpha * n.cross(&r) - omega * omega * (r - n * n.dot(&r));
            hinge_now.push(h);
            cg.push((c, a, alpha));
        }
        // Backward pass: the torque each actuator transmits to everything after it.
        for j in 0..nj {
            let tau: f64 = (j..nj)
                .map(|i| {
                    let body = &bodies[chain[i].1];
                    let (c, a, alpha) = cg[i];
                    n.dot(&(c - hinge_now[j]).cross(&(body.mass * (a - g)))) + body.inertia * alpha
                })
                .sum();
            motion.forces[j].push(tau / joints[j].dl);
            motion.angles[j].push(joints[j].angle);
            motion.strokes[j].push(joints[j].stroke);
        }
        for ((b, p), store) in outputs.iter().zip(&mut motion.positions) {
            let x = at(*b, p);
            for d in 0..3 {
                store[d].push(x[d]);
            }
        }
        motion.times.push(t);
    }
    Ok(motion)
}

impl Motion {
    /// Gives the outputs the names the user used for them.
    pub fn with_names(mut self, names: Vec<String>) -> Self {
        debug_assert_eq!(names.len(), self.points.len());
        self.names = names;
        self
    }

    /// The CSV text: `t`, then per joint `<joint>.angle_deg,<joint>.stroke,<joint>.force`, then
    /// per output `<p>.x,<p>.y,<p>.z` (basic), and for the flexible model per output
    /// `<p>.dx,<p>.dy,<p>.dz` (deflection from the rigid path) and `energy`; one row per time.
    pub fn csv_text(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::from("t");
        for j in &self.joints {
            let _ = write!(out, ",{j}.angle_deg,{j}.stroke,{j}.force");
        }
        for p in &self.names {
            let _ = write!(out, ",{p}.x,{p}.y,{p}.z");
        }
        if self.flexible.is_some() {
            for p in &self.names {
                let _ = write!(out, ",{p}.dx,{p}.dy,{p}.dz");
            }
            out.push_str(",energy");
        }
        out.push('\n');
        for (k, t) in self.times.iter().enumerate() {
            let _ = write!(out, "{t}");
            for j in 0..self.joints.len() {
                let _ = write!(
                    out,
                    ",{:e},{:e},{:e}",
                    self.angles[j][k].to_degrees(),
                    self.strokes[j][k],
                    self.forces[j][k]
                );
            }
            for p in &self.positions {
                let _ = write!(out, ",{:e},{:e},{:e}", p[0][k], p[1][k], p[2][k]);
            }
            if let Some(f) = &self.flexible {
                for d in &f.deflections {
                    let _ = write!(out, ",{:e},{:e},{:e}", d[0][k], d[1][k], d[2][k]);
                }
                let _ = write!(out, ",{:e}", f.energy[k]);
            }
            out.push('\n');
        }
        out
    }
}
