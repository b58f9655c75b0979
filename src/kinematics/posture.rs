//! Postures: moving the mesh of the reference configuration to a slew angle and joint angles.
//!
//! A [`Kinematics`] is built once from a model and its boom.toml; it stores the reference
//! configuration (node positions, coordinate systems, element orientations), so that every
//! [`Kinematics::set_posture`] starts from the reference and repeated postures never accumulate
//! error.
//!
//! Chain (design.md, "Units and frames"): the slew body (the first joint's parent, the turntable)
//! turns by ψ − ψ_ref about the slew axis through its centre; the child of joint j turns with its
//! parent and about the reference hinge by θ_j − θ_j,ref. Positive θ raises the child: it turns
//! the boom x axis toward z, a right-handed rotation by θ about x × z = −(pin axis). Bodies
//! outside the chain (the chassis) stay where they are. θ_j,ref is measured in the mesh: a body's
//! x axis runs from its root hinge to the next joint's hinge (the last body: to `[points] tip`,
//! else to its node farthest from the hinge), the turntable's is pin axis × slew axis.
//!
//! What moves with a body: node positions (written in the basic system: CP becomes 0), the
//! displacement (CD) systems of its nodes, CBAR/CBEAM and CBUSH orientation vectors, bar offsets
//! of nodes with CD = 0, CONM2 offsets and inertia given in the basic system. CD systems: each
//! body gets its own copy of every CD system its nodes use (a system shared by nodes of two
//! bodies, as at a pin, is split when the [`Kinematics`] is built, the copy taking the next free
//! id), and a posture rewrites the copies as CORD2R/C/S in the basic system (RID 0) through the
//! moved frame. The cylinder CBUSH is re-oriented along D–H (orientation vector: the moved pin
//! axis, CID cleared) and its PBUSH K1 set to the oil-column stiffness at the new length.
//! Not moved: shell material systems (MCID) and CBUSH/CONM2 systems other than basic.

use super::{Cylinder, Linkage, LinkageError, LinkagePoints};
use crate::io::boom_toml::{BoomToml, BoomTomlError, ResolvedBodies};
use crate::model::element::Orientation;
use crate::model::{
    CoordDef, CoordSys, Element, ElementKind, ElementTable, Frame, IdMap, Model, Node, PropertyKind,
};
use nalgebra::{Isometry3, Matrix3, Point3, Unit, UnitQuaternion, Vector2, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How the joints of a posture are given. Angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub enum JointInput {
    /// Absolute boom angles above the horizontal.
    Absolute(Vec<f64>),
    /// Relative joint angles θ_j.
    Relative(Vec<f64>),
    /// Cylinder pin-to-pin lengths, through each joint's linkage.
    Strokes(Vec<f64>),
    /// Each joint its own kind.
    Mixed(Vec<JointValue>),
}

/// One joint of a posture. Angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointValue {
    /// The boom's angle above the horizontal.
    Absolute(f64),
    /// The joint's relative angle θ.
    Relative(f64),
    /// The cylinder's pin-to-pin length.
    Stroke(f64),
}

impl JointInput {
    /// What is given, for messages, and the joints one by one.
    fn values(&self) -> (&'static str, Vec<JointValue>) {
        let each = |v: &[f64], f: fn(f64) -> JointValue| v.iter().map(|&x| f(x)).collect();
        match self {
            JointInput::Absolute(v) => ("absolute angles", each(v, JointValue::Absolute)),
            JointInput::Relative(v) => ("relative angles", each(v, JointValue::Relative)),
            JointInput::Strokes(v) => ("strokes", each(v, JointValue::Stroke)),
            JointInput::Mixed(v) => ("joint values", v.clone()),
        }
    }
}

/// A posture: slew angle ψ (radians) and the joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    pub slew: f64,
    pub joints: JointInput,
}

/// What goes wrong with a posture. Nothing of the model has changed when one is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PostureError {
    #[error("unknown posture `{name}`; boom.toml defines: {known}")]
    UnknownPosture { name: String, known: String },
    #[error("{given} {what} given for {expected} joints")]
    WrongCount {
        what: &'static str,
        given: usize,
        expected: usize,
    },
    #[error(
        "joint `{joint}`: angle {angle_deg}° is outside the valid range {min_deg}° to {max_deg}°"
    )]
    AngleOutOfRange {
        joint: String,
        angle_deg: f64,
        min_deg: f64,
        max_deg: f64,
    },
    #[error("slew {angle_deg}° is outside the valid range {min_deg}° to {max_deg}°")]
    SlewOutOfRange {
        angle_deg: f64,
        min_deg: f64,
        max_deg: f64,
    },
    #[error("joint `{joint}` has no linkage, so its stroke is not defined")]
    NoLinkage { joint: String },
    #[error(transparent)]
    Linkage(#[from] LinkageError),
    #[error("joint `{joint}`: cylinder: {problem}")]
    Cylinder { joint: String, problem: String },
}

/// One joint resolved against the model.
#[derive(Debug, Clone)]
struct Joint {
    name: String,
    parent: usize,
    child: usize,
    hinge: Vector3<f64>,
    /// Unit pin axis, reference configuration.
    axis: Unit<Vector3<f64>>,
    linkage: Option<Linkage>,
    cylinder: Option<(u32, Cylinder)>,
    /// Six-bar link and rocker bodies, moved by the closure.
    link: Option<usize>,
    rocker: Option<usize>,
    /// Cylinder barrel and rod bodies, turned along D–H about D and H.
    barrel: Option<usize>,
    rod: Option<usize>,
    /// The joint plane in the parent's reference frame: unit x along the parent boom and z up
    /// (z = x × pin axis), which map the linkage's 2-D points to the mesh.
    plane_x: Vector3<f64>,
    plane_z: Vector3<f64>,
    min: f64,
    max: f64,
    reference: f64,
    /// The child's x axis (root hinge to tip) in the reference configuration.
    reference_x: Vector3<f64>,
}

impl Joint {
    /// A point of the joint plane (parent frame, reference configuration) in the mesh.
    fn in_mesh(&self, linkage: &Linkage, p: Vector2<f64>) -> Vector3<f64> {
        let d = p - linkage.hinge();
        self.hinge + self.plane_x * d.x + self.plane_z * d.y
    }

    /// A rotation by `angle` in the joint plane (x toward z) about mesh point `centre`.
    fn turn(&self, angle: f64, centre: Vector3<f64>) -> Isometry3<f64> {
        let raise = Unit::new_unchecked(-self.axis.into_inner());
        Isometry3::rotation_wrt_point(
            UnitQuaternion::from_axis_angle(&raise, angle),
            Point3::from(centre),
        )
    }

    /// The transforms, relative to the parent's, of the link and the rocker bodies at θ.
    fn six_bar_transforms(&self, theta: f64) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
        let l = self.linkage.as_ref()?;
        let (now, then) = (l.six_bar_pose(theta)?, l.six_bar_pose(self.reference)?);
        let link = self.turn(
            signed_angle(then.i - then.f, now.i - now.f),
            self.in_mesh(l, now.f),
        );
        let g_then = self.in_mesh(l, then.g);
        let shift = self.in_mesh(l, now.g) - g_then;
        let rocker = Isometry3::translation(shift.x, shift.y, shift.z)
            * self.turn(signed_angle(then.i - then.g, now.i - now.g), g_then);
        Some((link, rocker))
    }
}

impl Joint {
    /// The transforms, relative to the parent's, of the cylinder barrel (about D) and rod
    /// (about H) at θ: both turn in the joint plane by the change of the D–H direction, the rod
    /// also follows H.
    fn cylinder_transforms(&self, theta: f64) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
        let l = self.linkage.as_ref()?;
        let d = l.base();
        let (now, then) = (l.head(theta)?, l.head(self.reference)?);
        let turn = signed_angle(then - d, now - d);
        let barrel = self.turn(turn, self.in_mesh(l, d));
        let (h_then, h_now) = (self.in_mesh(l, then), self.in_mesh(l, now));
        let shift = h_now - h_then;
        let rod = Isometry3::translation(shift.x, shift.y, shift.z) * self.turn(turn, h_then);
        Some((barrel, rod))
    }
}

/// The angle that turns 2-D vector `a` onto the direction of `b` (x toward z positive).
fn signed_angle(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (a.x * b.y - a.y * b.x).atan2(a.dot(&b))
}

#[derive(Debug, Clone)]
struct Slew {
    axis: Unit<Vector3<f64>>,
    centre: Vector3<f64>,
    min: f64,
    max: f64,
    reference: f64,
    body: usize,
}

/// The current posture: slew and relative angles, radians.
#[derive(Debug, Clone, PartialEq)]
pub struct PostureState {
    pub slew: f64,
    pub relative: Vec<f64>,
}

impl PostureState {
    /// Absolute boom angles: running sums of the relative ones (abs_0 = 0 for the turntable).
    pub fn absolute(&self) -> Vec<f64> {
        self.relative
            .iter()
            .scan(0.0, |acc, t| {
                *acc += t;
                Some(*acc)
            })
            .collect()
    }
}

/// The mechanism of a model and its reference configuration.
#[derive(Debug, Clone)]
pub struct Kinematics {
    pub file: PathBuf,
    pub spec: BoomToml,
    bodies: ResolvedBodies,
    joints: Vec<Joint>,
    slew: Option<Slew>,
    /// CD system id → the body whose nodes use it (after splitting).
    coord_owner: BTreeMap<u32, usize>,
    nodes: IdMap<Node>,
    coords: IdMap<CoordSys>,
    elements: IdMap<Element>,
    masses: IdMap<Element>,
    state: PostureState,
}

fn invalid(file: &Path, key: String, problem: impl ToString) -> BoomTomlError {
    BoomTomlError::Invalid {
        file: file.to_path_buf(),
        key,
        problem: problem.to_string(),
    }
}

fn unit(v: [f64; 3]) -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::from(v))
}

/// The frame as a CORD2x definition in the basic system.
fn points_of(frame: &Frame) -> CoordDef {
    let o = frame.origin;
    CoordDef::Points {
        rid: 0,
        a: o.into(),
        b: (o + frame.axes.column(2)).into(),
        c: (o + frame.axes.column(0)).into(),
    }
}

/// Signed angle from `a` to `b` about `n`, both projected on the plane normal to `n`.
fn angle_about(a: Vector3<f64>, b: Vector3<f64>, n: &Unit<Vector3<f64>>) -> f64 {
    let pa = a - n.as_ref() * a.dot(n);
    let pb = b - n.as_ref() * b.dot(n);
    pa.cross(&pb).dot(n).atan2(pa.dot(&pb))
}

/// Degrees for messages, without the last-bit noise of the radian round trip.
fn degrees(rad: f64) -> f64 {
    (rad.to_degrees() * 1e9).round() / 1e9
}

fn pt(p: [f64; 2]) -> Vector2<f64> {
    Vector2::new(p[0], p[1])
}

impl Kinematics {
    /// Checks `spec` (read from `file`) against `model` and stores the model's current state as
    /// the reference configuration. Splits CD systems shared by nodes of two bodies (see the
    /// module documentation), which is the only change made to `model`.
    pub fn new(
        file: &Path,
        spec: BoomToml,
        model: &mut Model,
    ) -> Result<Kinematics, BoomTomlError> {
        let bodies = spec.check(file, model)?;
        let mut joints = Vec::with_capacity(spec.joints.len());
        for (j, js) in spec.joints.iter().enumerate() {
            let key = |field: &str| format!("joints[{j}] ({}).{field}", js.name);
            let parent = spec.body_index(&js.parent).unwrap_or_default();
            let child = spec.body_index(&js.child).unwrap_or_default();
            if j > 0 && parent != joints.last().map_or(0, |p: &Joint| p.child) {
                return Err(invalid(
                    file,
                    key("parent"),
                    "joints form a chain: each joint's parent is the previous joint's child",
                ));
            }
            let (min, max) = (js.min_deg.to_radians(), js.max_deg.to_radians());
            let linkage = match &js.linkage {
                None => None,
                Some(l) => {
                    let points = match l.kind.as_str() {
                        "direct" => LinkagePoints::Direct {
                            e: pt(l.e),
                            d: pt(l.d),
                            h: pt(l.h),
                        },
                        "six_bar" => {
                            let need = |p: Option<[f64; 2]>, name: &str| {
                                p.map(pt).ok_or_else(|| {
                                    invalid(
                                        file,
                                        key(&format!("linkage.{name}")),
                                        "a six_bar linkage needs E, D, F, G, I, H",
                                    )
                                })
                            };
                            LinkagePoints::SixBar {
                                e: pt(l.e),
                                d: pt(l.d),
                                f: need(l.f, "F")?,
                                g: need(l.g, "G")?,
                                i: need(l.i, "I")?,
                                h: pt(l.h),
                            }
                        }
                        other => {
                            return Err(invalid(
                                file,
                                key("linkage.kind"),
                                format!("`{other}` is not \"direct\" or \"six_bar\""),
                            ))
                        }
                    };
                    Some(
                        Linkage::new(js.name.clone(), points, min, max)
                            .map_err(|e| invalid(file, key("linkage"), e))?,
                    )
                }
            };
            let cylinder = js.cylinder.as_ref().map(|c| {
                (
                    c.element,
                    Cylinder {
                        bore: c.bore,
                        rod: c.rod,
                        retracted_length: c.retracted_length,
                        stroke: c.stroke,
                        dead_volume_cap: c.dead_volume_cap,
                        dead_volume_rod: c.dead_volume_rod,
                        bulk_modulus: c.bulk_modulus,
                        rod_modulus: c.rod_modulus,
                        rod_length_retracted: c.rod_length_retracted.unwrap_or(c.retracted_length),
                    },
                )
            });
            if let Some((eid, _)) = &cylinder {
                if let Some(pid) = model.elements.get(*eid).and_then(Element::pid) {
                    let users = model.elements_with_property(pid);
                    if users.len() != 1
                        || !matches!(
                            model.properties.get(pid).map(|p| &p.kind),
                            Some(PropertyKind::Bush(_))
                        )
                    {
                        return Err(invalid(
                            file,
                            key("cylinder.element"),
                            format!("the PBUSH {pid} of CBUSH {eid} must exist and be used by this CBUSH only (its K1 follows the stroke)"),
                        ));
                    }
                }
            }
            let hinge = model
                .nodes
                .get(js.hinge[0])
                .map_or(Vector3::zeros(), |n| n.position);
            let body = |name: &Option<String>| name.as_deref().and_then(|n| spec.body_index(n));
            joints.push(Joint {
                name: js.name.clone(),
                parent,
                child,
                hinge,
                axis: unit(js.axis),
                linkage,
                cylinder,
                link: body(&js.link_body),
                rocker: body(&js.rocker_body),
                barrel: body(&js.barrel_body),
                rod: body(&js.rod_body),
                plane_x: Vector3::x(),
                plane_z: Vector3::z(),
                min,
                max,
                reference: 0.0,
                reference_x: Vector3::x(),
            });
        }
        let slew_axis = spec
            .slew
            .as_ref()
            .map_or(Vector3::z(), |s| Vector3::from(s.axis));
        let slew = match &spec.slew {
            None => None,
            Some(s) => {
                let body = match &s.body {
                    Some(name) => spec.body_index(name).unwrap_or_default(),
                    None => joints.first().map_or(0, |j| j.parent),
                };
                if joints.first().is_some_and(|j| j.parent != body) {
                    return Err(invalid(
                        file,
                        "slew.body".into(),
                        "the slewing body must be the first joint's parent",
                    ));
                }
                if Vector3::from(s.axis).norm() == 0.0 {
                    return Err(invalid(file, "slew.axis".into(), "the slew axis is zero"));
                }
                Some(Slew {
                    axis: unit(s.axis),
                    centre: Vector3::from(s.centre),
                    min: s.min_deg.to_radians(),
                    max: s.max_deg.to_radians(),
                    reference: s.reference_deg.to_radians(),
                    body,
                })
            }
        };
        // Reference angles from the mesh.
        let mut x_parent = joints
            .first()
            .map_or(Vector3::x(), |j| j.axis.cross(&slew_axis));
        for j in 0..joints.len() {
            let hinge = joints[j].hinge;
            let toward = match joints.get(j + 1) {
                Some(next) => Some(next.hinge),
                None => spec
                    .points
                    .get("tip")
                    .and_then(|&t| model.nodes.get(t))
                    .map(|n| n.position),
            };
            let toward = toward.unwrap_or_else(|| {
                bodies.nodes[joints[j].child]
                    .iter()
                    .filter_map(|&n| model.nodes.get(n))
                    .map(|n| n.position)
                    .max_by(|a, b| (a - hinge).norm().total_cmp(&(b - hinge).norm()))
                    .unwrap_or(hinge)
            });
            let x_child = toward - hinge;
            let joint = &mut joints[j];
            let n = Unit::new_normalize(-joint.axis.into_inner());
            joint.reference = angle_about(x_parent, x_child, &n);
            joint.reference_x = x_child;
            let y = joint.axis.into_inner();
            joint.plane_x = (x_parent - y * x_parent.dot(&y)).normalize();
            joint.plane_z = joint.plane_x.cross(&y);
            x_parent = x_child;
        }
        for (j, joint) in joints.iter().enumerate() {
            if [joint.link, joint.rocker, joint.barrel, joint.rod]
                .iter()
                .all(Option::is_none)
            {
                continue;
            }
            let key = format!("joints[{j}] ({}).linkage", joint.name);
            // The 2-D linkage must describe this mesh: its base D is the cylinder's base node.
            let (Some(l), Some((eid, _))) = (&joint.linkage, &joint.cylinder) else {
                return Err(invalid(
                    file,
                    key,
                    "link, rocker and cylinder bodies need the linkage and its cylinder",
                ));
            };
            let base = match model.elements.get(*eid).map(|e| &e.kind) {
                Some(ElementKind::Bush(b)) => model.nodes.get(b.ga).map(|n| n.position),
                _ => None,
            };
            let d = joint.in_mesh(l, l.base());
            if let Some(gap) = base
                .map(|b| (b - d).norm())
                .filter(|g| *g > 1e-6 * d.norm().max(1.0))
            {
                return Err(invalid(
                    file,
                    key,
                    format!("point D lies {gap:e} from the base node (GA) of cylinder CBUSH {eid}: the joint-plane points do not match the mesh"),
                ));
            }
            let six_bar_bodies = joint.link.is_some() || joint.rocker.is_some();
            if six_bar_bodies && joint.six_bar_transforms(joint.reference).is_none() {
                return Err(invalid(
                    file,
                    key,
                    "the six-bar does not close at the mesh's angle",
                ));
            }
        }
        // One copy of each CD system per body.
        let mut coord_owner = BTreeMap::new();
        let mut copies: BTreeMap<(u32, usize), u32> = BTreeMap::new();
        let mut next_id = model.coords.iter().map(|c| c.id).max().unwrap_or(0) + 1;
        let mut assignments = Vec::new();
        for node in model.nodes.iter() {
            if node.cd == 0 {
                continue;
            }
            let Some(&b) = bodies.body_of.get(&node.id) else {
                continue;
            };
            let owner = *coord_owner.entry(node.cd).or_insert(b);
            if owner != b {
                let id = *copies.entry((node.cd, b)).or_insert_with(|| {
                    next_id += 1;
                    next_id - 1
                });
                assignments.push((node.id, node.cd, id));
            }
        }
        for (&(cd, b), &id) in &copies {
            let Some(original) = model.coords.get(cd).cloned() else {
                continue;
            };
            let Some(frame) = original.frame else {
                return Err(invalid(
                    file,
                    "bodies".into(),
                    format!("coordinate system {cd} is not resolved"),
                ));
            };
            let copy = CoordSys {
                id,
                kind: original.kind,
                def: points_of(&frame),
                frame: Some(frame),
            };
            // The id is above every existing one.
            let _ = model.coords.insert(copy);
            coord_owner.insert(id, b);
        }
        for (node, _, id) in assignments {
            if let Some(n) = model.nodes.get_mut(node) {
                n.cd = id;
            }
        }
        let relative = joints.iter().map(|j| j.reference).collect();
        let state = PostureState {
            slew: slew.as_ref().map_or(0.0, |s| s.reference),
            relative,
        };
        Ok(Kinematics {
            file: file.to_path_buf(),
            spec,
            bodies,
            joints,
            slew,
            coord_owner,
            nodes: model.nodes.clone(),
            coords: model.coords.clone(),
            elements: model.elements.clone(),
            masses: model.masses.clone(),
            state,
        })
    }

    /// Number of joints.
    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }

    /// Names of the joints, in chain order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// The linkage of joint `index`, if it has one.
    pub fn linkage(&self, index: usize) -> Option<&Linkage> {
        self.joints.get(index)?.linkage.as_ref()
    }

    /// The body (index in boom.toml order) node `node` belongs to.
    pub fn body_of(&self, node: u32) -> Option<usize> {
        self.bodies.body_of.get(&node).copied()
    }

    /// Number of bodies.
    pub fn body_count(&self) -> usize {
        self.bodies.nodes.len()
    }

    /// Parent and child body of joint `index`.
    pub fn joint_bodies(&self, index: usize) -> Option<(usize, usize)> {
        self.joints.get(index).map(|j| (j.parent, j.child))
    }

    /// Hinge point and unit pin axis of joint `index` in the reference configuration.
    pub fn joint_axis(&self, index: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.joints
            .get(index)
            .map(|j| (j.hinge, j.axis.into_inner()))
    }

    /// The cylinder of joint `index`: its CBUSH element id and its oil columns.
    pub fn cylinder(&self, index: usize) -> Option<(u32, &Cylinder)> {
        self.joints
            .get(index)?
            .cylinder
            .as_ref()
            .map(|(eid, c)| (*eid, c))
    }

    /// The bodies joint `index` moves besides its child: six-bar link and rocker, cylinder
    /// barrel and rod.
    pub fn linkage_bodies(&self, index: usize) -> Vec<usize> {
        self.joints.get(index).map_or_else(Vec::new, |j| {
            [j.link, j.rocker, j.barrel, j.rod]
                .into_iter()
                .flatten()
                .collect()
        })
    }

    /// The current posture.
    pub fn state(&self) -> &PostureState {
        &self.state
    }

    /// Cylinder strokes at the current posture (None for a joint without linkage).
    pub fn strokes(&self) -> Vec<Option<f64>> {
        self.joints
            .iter()
            .zip(&self.state.relative)
            .map(|(j, &t)| j.linkage.as_ref().and_then(|l| l.stroke(t).ok()))
            .collect()
    }

    /// The pins F, I, G and H of joint `index`'s six-bar at the current posture, in the mesh
    /// (for drawing the link F–I and the rocker G–I–H); None for a direct linkage.
    pub fn six_bar_pins(&self, index: usize) -> Option<[Vector3<f64>; 4]> {
        let j = self.joints.get(index)?;
        let l = j.linkage.as_ref()?;
        let theta = *self.state.relative.get(index)?;
        let pose = l.six_bar_pose(theta)?;
        let h = l.head(theta)?;
        let parent = self.transforms(self.state.slew, &self.state.relative)[j.parent];
        Some([pose.f, pose.i, pose.g, h].map(|p| (parent * Point3::from(j.in_mesh(l, p))).coords))
    }

    /// The axial stiffness (oil columns in series with the rod) of each joint's cylinder at its
    /// current length in `model`; None for a joint without a cylinder, or one whose CBUSH is
    /// outside the cylinder's stroke.
    pub fn cylinder_stiffness(&self, model: &Model) -> Vec<Option<f64>> {
        self.joints
            .iter()
            .map(|j| {
                let (eid, cyl) = j.cylinder.as_ref()?;
                let ElementKind::Bush(b) = &model.elements.get(*eid)?.kind else {
                    return None;
                };
                let at = |n: u32| model.nodes.get(n).map(|n| n.position);
                let length = (at(b.ga)? - at(b.gb?)?).norm();
                cyl.stiffness(length).ok().map(|k| k.total)
            })
            .collect()
    }

    /// The named posture of boom.toml (degrees there), in radians.
    pub fn named(&self, name: &str) -> Result<Posture, PostureError> {
        let p = self
            .spec
            .postures
            .get(name)
            .ok_or_else(|| PostureError::UnknownPosture {
                name: name.to_string(),
                known: self
                    .spec
                    .postures
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        let rad = |v: &Vec<f64>| v.iter().map(|d| d.to_radians()).collect();
        let joints = match (&p.absolute, &p.relative, &p.strokes) {
            (Some(a), _, _) => JointInput::Absolute(rad(a)),
            (_, Some(r), _) => JointInput::Relative(rad(r)),
            (_, _, Some(s)) => JointInput::Strokes(s.clone()),
            _ => match &p.joints {
                Some(v) => JointInput::Mixed(
                    v.iter()
                        .map(|j| match (j.absolute, j.relative, j.stroke) {
                            (Some(a), _, _) => JointValue::Absolute(a.to_radians()),
                            (_, Some(r), _) => JointValue::Relative(r.to_radians()),
                            (_, _, s) => JointValue::Stroke(s.unwrap_or(f64::NAN)),
                        })
                        .collect(),
                ),
                None => JointInput::Relative(self.joints.iter().map(|j| j.reference).collect()),
            },
        };
        Ok(Posture {
            slew: p.slew.to_radians(),
            joints,
        })
    }

    /// The relative angles of `posture`, checked against the joint ranges.
    pub fn relative_angles(&self, posture: &Posture) -> Result<Vec<f64>, PostureError> {
        let (what, values) = posture.joints.values();
        if values.len() != self.joints.len() {
            return Err(PostureError::WrongCount {
                what,
                given: values.len(),
                expected: self.joints.len(),
            });
        }
        let mut relative = Vec::with_capacity(values.len());
        let mut previous = 0.0;
        for (j, v) in self.joints.iter().zip(values) {
            let theta = match v {
                JointValue::Absolute(a) => a - previous,
                JointValue::Relative(t) => t,
                JointValue::Stroke(l) => j
                    .linkage
                    .as_ref()
                    .ok_or_else(|| PostureError::NoLinkage {
                        joint: j.name.clone(),
                    })?
                    .angle(l)?,
            };
            previous += theta;
            if !(theta >= j.min - 1e-12 && theta <= j.max + 1e-12) {
                return Err(PostureError::AngleOutOfRange {
                    joint: j.name.clone(),
                    angle_deg: theta.to_degrees(),
                    min_deg: degrees(j.min),
                    max_deg: degrees(j.max),
                });
            }
            if let Some(l) = &j.linkage {
                l.forward(theta)?;
            }
            relative.push(theta);
        }
        Ok(relative)
    }

    /// Moves `model` from the reference configuration to `posture`. On error the model is
    /// unchanged.
    pub fn set_posture(
        &mut self,
        model: &mut Model,
        posture: &Posture,
    ) -> Result<(), PostureError> {
        let relative = self.relative_angles(posture)?;
        // Without a [slew] section the only slew is the reference one, 0°.
        let (min, max) = self.slew.as_ref().map_or((0.0, 0.0), |s| (s.min, s.max));
        if !(posture.slew >= min - 1e-12 && posture.slew <= max + 1e-12) {
            return Err(PostureError::SlewOutOfRange {
                angle_deg: posture.slew.to_degrees(),
                min_deg: degrees(min),
                max_deg: degrees(max),
            });
        }
        let transforms = self.transforms(posture.slew, &relative);
        // Cylinder stiffness first: it is the only part that can still fail.
        let mut stiffness = Vec::new();
        for j in &self.joints {
            let Some((eid, cyl)) = &j.cylinder else {
                continue;
            };
            let Some(ElementKind::Bush(b)) = self.elements.get(*eid).map(|e| &e.kind) else {
                continue;
            };
            let at = |n: u32| {
                let node = self.nodes.get(n).map_or(Vector3::zeros(), |n| n.position);
                self.bodies
                    .body_of
                    .get(&n)
                    .map_or(node, |&bi| (transforms[bi] * Point3::from(node)).coords)
            };
            let length = (at(b.ga) - at(b.gb.unwrap_or(b.ga))).norm();
            let k = cyl.stiffness(length).map_err(|e| PostureError::Cylinder {
                joint: j.name.clone(),
                problem: e.to_string(),
            })?;
            let orient = transforms[j.parent].rotation * j.axis.into_inner();
            stiffness.push((*eid, b.pid, k.total, orient));
        }
        // Nothing fails from here on.
        let body_of = &self.bodies.body_of;
        let rot =
            |b: usize| -> Matrix3<f64> { transforms[b].rotation.to_rotation_matrix().into_inner() };
        for reference in self.nodes.iter() {
            let Some(node) = model.nodes.get_mut(reference.id) else {
                continue;
            };
            let Some(&b) = body_of.get(&reference.id) else {
                continue;
            };
            let p = (transforms[b] * Point3::from(reference.position)).coords;
            node.position = p;
            node.cd = reference.cd;
            if transforms[b] == Isometry3::identity() {
                node.cp = reference.cp;
                node.x = reference.x;
            } else {
                node.cp = 0;
                node.x = p.into();
            }
        }
        for reference in self.coords.iter() {
            let Some(c) = model.coords.get_mut(reference.id) else {
                continue;
            };
            *c = reference.clone();
            let Some(&b) = self.coord_owner.get(&reference.id) else {
                continue;
            };
            if transforms[b] == Isometry3::identity() {
                continue;
            }
            if let Some(f) = reference.frame {
                let moved = Frame {
                    origin: (transforms[b] * Point3::from(f.origin)).coords,
                    axes: rot(b) * f.axes,
                };
                c.def = points_of(&moved);
                c.frame = Some(moved);
            }
        }
        let node_cd = |n: u32| self.nodes.get(n).map_or(0, |n| n.cd);
        let tables = [
            (&self.elements, ElementTable::Structural),
            (&self.masses, ElementTable::Mass),
        ];
        for (reference, table) in tables
            .iter()
            .flat_map(|(map, table)| map.iter().map(move |e| (e, *table)))
        {
            // Only these carry directions or offsets that turn with their body; the others
            // (shells, solids, rods, springs) are fully described by their moved nodes.
            if !matches!(
                reference.kind,
                ElementKind::Line(_) | ElementKind::Bush(_) | ElementKind::Conm2(_)
            ) {
                continue;
            }
            let first = reference.nodes().first().copied().unwrap_or(0);
            let Some(&b) = body_of.get(&first) else {
                continue;
            };
            let r = rot(b);
            let turn = |v: [f64; 3]| -> [f64; 3] { (r * Vector3::from(v)).into() };
            let mut moved = reference.clone();
            match &mut moved.kind {
                ElementKind::Line(l) => {
                    if let Some(Orientation::Vector(v)) = &mut l.orientation {
                        *v = turn(*v);
                    }
                    if node_cd(l.ga) == 0 {
                        l.wa = turn(l.wa);
                    }
                    if node_cd(l.gb) == 0 {
                        l.wb = turn(l.wb);
                    }
                }
                ElementKind::Bush(bush) => {
                    if let Some(Orientation::Vector(v)) = &mut bush.orientation {
                        *v = turn(*v);
                    }
                }
                ElementKind::Conm2(c) if c.cid == 0 => {
                    c.offset = turn(c.offset);
                    let i = c.inertia;
                    let m =
                        Matrix3::new(i[0], -i[1], -i[3], -i[1], i[2], -i[4], -i[3], -i[4], i[5]);
                    let m = r * m * r.transpose();
                    c.inertia = [
                        m[(0, 0)],
                        -m[(1, 0)],
                        m[(1, 1)],
                        -m[(2, 0)],
                        -m[(2, 1)],
                        m[(2, 2)],
                    ];
                }
                ElementKind::Conm2(c) if c.cid == -1 => {
                    c.offset = (transforms[b] * Point3::from(c.offset)).coords.into();
                }
                _ => {}
            }
            if let Some(e) = model.table_mut(table).get_mut(reference.id) {
                *e = moved;
            }
        }
        for (eid, pid, k, orient) in stiffness {
            if let Some(Element {
                kind: ElementKind::Bush(b),
                ..
            }) = model.elements.get_mut(eid)
            {
                b.orientation = Some(Orientation::Vector(orient.into()));
                b.cid = None;
            }
            if let Some(PropertyKind::Bush(p)) = model.properties.get_mut(pid).map(|p| &mut p.kind)
            {
                p.k[0] = Some(k);
            }
        }
        self.state = PostureState {
            slew: posture.slew,
            relative,
        };
        Ok(())
    }

    /// Axes of body `name` at the current posture, as the columns of a matrix (basic
    /// components): x from the body's root pin to its tip (the next joint's hinge, `[points] tip`
    /// or its farthest node, as for the reference angles), y along the root pin axis, z = x × y
    /// up in the boom plane (design.md, "Units and frames"). The turntable's x is pin axis × slew
    /// axis. `None` for a body that is neither a boom arm nor the turntable.
    pub fn body_axes(&self, name: &str) -> Option<Matrix3<f64>> {
        let b = self.spec.body_index(name)?;
        let first = self.joints.first()?;
        let (x_ref, pin, body) = match self.joints.iter().find(|j| j.child == b) {
            Some(j) => (j.reference_x, j.axis.into_inner(), j.child),
            None if b == first.parent => {
                let slew = self
                    .slew
                    .as_ref()
                    .map_or(Vector3::z(), |s| s.axis.into_inner());
                (first.axis.cross(&slew), first.axis.into_inner(), b)
            }
            None => return None,
        };
        let r = self.transforms(self.state.slew, &self.state.relative)[body].rotation;
        let x = Unit::try_new(r * x_ref, 1e-12)?;
        let z = Unit::try_new(x.cross(&(r * pin)), 1e-12)?;
        let y = z.cross(&x);
        Some(Matrix3::from_columns(&[x.into_inner(), y, z.into_inner()]))
    }

    /// The rigid transform of every body from the reference configuration to the posture of
    /// slew `slew` and relative angles `relative` (radians), without checking ranges.
    pub fn transforms(&self, slew: f64, relative: &[f64]) -> Vec<Isometry3<f64>> {
        let mut t = vec![Isometry3::identity(); self.bodies.nodes.len()];
        if let Some(s) = &self.slew {
            if slew != s.reference {
                t[s.body] = Isometry3::rotation_wrt_point(
                    UnitQuaternion::from_axis_angle(&s.axis, slew - s.reference),
                    Point3::from(s.centre),
                );
            }
        }
        for (j, &theta) in self.joints.iter().zip(relative) {
            t[j.child] = t[j.parent] * j.turn(theta - j.reference, j.hinge);
            // Checked to close over the joint's range when the posture was validated.
            if let Some((link, rocker)) = j.six_bar_transforms(theta) {
                if let Some(b) = j.link {
                    t[b] = t[j.parent] * link;
                }
                if let Some(b) = j.rocker {
                    t[b] = t[j.parent] * rocker;
                }
            }
            if let Some((barrel, rod)) = j.cylinder_transforms(theta) {
                if let Some(b) = j.barrel {
                    t[b] = t[j.parent] * barrel;
                }
                if let Some(b) = j.rod {
                    t[b] = t[j.parent] * rod;
                }
            }
        }
        t
    }
}
