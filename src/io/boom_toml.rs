//! boom.toml: the kinematic description beside a deck (design.md, "boom.toml").
//!
//! The file is read into plain serde structs ([`BoomToml`]) and checked against the model it
//! describes ([`BoomToml::check`]): bodies resolve to element and node sets with every node in
//! exactly one body, joints name existing bodies and coinciding hinge nodes, points and the pipe
//! name existing nodes, postures have one value per joint. Every error names the file, the key
//! and the problem.

use crate::model::{ElementTable, Model};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Hinge node pairs farther apart than this (relative to the model's size, at least 1e-9 model
/// units) do not coincide.
pub const HINGE_TOLERANCE: f64 = 1e-9;

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoomToml {
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    pub slew: Option<SlewSpec>,
    #[serde(default)]
    pub points: BTreeMap<String, u32>,
    pub pipe: Option<PipeSpec>,
    #[serde(default)]
    pub postures: BTreeMap<String, PostureSpec>,
}

/// A rigid body of the mechanism: the elements it is made of.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    pub name: String,
    /// Property ids: every structural element with one of them.
    #[serde(default)]
    pub properties: Vec<u32>,
    /// HyperMesh component names (`$HMNAME COMP`): every member element.
    #[serde(default)]
    pub groups: Vec<String>,
    /// Inclusive element id ranges `[first, last]` of structural elements.
    #[serde(default)]
    pub element_ranges: Vec<[u32; 2]>,
}

/// A revolute joint between two bodies, driven by a cylinder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub name: String,
    pub parent: String,
    pub child: String,
    /// `[parent_node, child_node]`: the coincident pin nodes.
    pub hinge: [u32; 2],
    /// The pin axis (y = z × x of the boom frame), global, in the reference configuration.
    #[serde(default = "default_pin_axis")]
    pub axis: [f64; 3],
    pub linkage: Option<LinkageSpec>,
    pub cylinder: Option<CylinderSpec>,
    /// Six-bar only: the body of the link F–I, turned about F by the linkage's closure.
    pub link_body: Option<String>,
    /// Six-bar only: the body of the rocker G–I–H, placed by G and I of the closure.
    pub rocker_body: Option<String>,
    /// The cylinder barrel as a body of its own: pinned at D, turned along D–H.
    pub barrel_body: Option<String>,
    /// The cylinder rod as a body of its own: pinned at H, turned along D–H.
    pub rod_body: Option<String>,
    pub min_deg: f64,
    pub max_deg: f64,
}

fn default_pin_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// The linkage points in the joint plane, `[x, z]`, at θ = 0.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkageSpec {
    pub kind: String,
    #[serde(rename = "E")]
    pub e: [f64; 2],
    #[serde(rename = "D")]
    pub d: [f64; 2],
    #[serde(rename = "H")]
    pub h: [f64; 2],
    #[serde(rename = "F")]
    pub f: Option<[f64; 2]>,
    #[serde(rename = "G")]
    pub g: Option<[f64; 2]>,
    #[serde(rename = "I")]
    pub i: Option<[f64; 2]>,
}

/// The cylinder of a joint: its CBUSH and the data of its oil stiffness.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// CBUSH element id, GA at the base D, GB at the head H.
    pub element: u32,
    pub bore: f64,
    pub rod: f64,
    pub retracted_length: f64,
    pub stroke: f64,
    pub bulk_modulus: f64,
    #[serde(default)]
    pub dead_volume_cap: f64,
    #[serde(default)]
    pub dead_volume_rod: f64,
    #[serde(default = "default_rod_modulus")]
    pub rod_modulus: f64,
    /// Rod length from piston to rod eye at full retraction; default: the retracted length.
    pub rod_length_retracted: Option<f64>,
}

fn default_rod_modulus() -> f64 {
    2.1e11
}

/// The slew bearing: the turntable turns about `axis` through `centre`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlewSpec {
    #[serde(default = "default_slew_axis")]
    pub axis: [f64; 3],
    #[serde(default)]
    pub centre: [f64; 3],
    pub min_deg: f64,
    pub max_deg: f64,
    /// The body that slews (with everything after it); default: the first joint's parent.
    pub body: Option<String>,
    /// The slew angle of the reference mesh.
    #[serde(default)]
    pub reference_deg: f64,
}

fn default_slew_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// The conveying pipe's centre line.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeSpec {
    pub nodes: Vec<u32>,
    pub radius: f64,
    #[serde(default)]
    pub clamps: Vec<u32>,
}

/// A named posture: slew and one of the four ways of giving the joints.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    #[serde(default)]
    pub slew: f64,
    pub absolute: Option<Vec<f64>>,
    pub relative: Option<Vec<f64>>,
    pub strokes: Option<Vec<f64>>,
    /// One entry per joint, each its own kind: `{ absolute = 60.0 }`, `{ relative = -20.0 }`
    /// or `{ stroke = 2.1 }`.
    pub joints: Option<Vec<JointValueSpec>>,
}

/// One joint of a mixed posture: exactly one of the three.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointValueSpec {
    pub absolute: Option<f64>,
    pub relative: Option<f64>,
    pub stroke: Option<f64>,
}

/// What is wrong with a boom.toml.
#[derive(Debug, thiserror::Error)]
pub enum BoomTomlError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: {source}")]
    Parse {
        file: PathBuf,
        source: Box<toml::de::Error>,
    },
    #[error("{file}: `{key}`: {problem}")]
    Invalid {
        file: PathBuf,
        key: String,
        problem: String,
    },
}

/// The bodies resolved against the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedBodies {
    /// Per body (in file order), its nodes, sorted.
    pub nodes: Vec<Vec<u32>>,
    /// Node id → body index.
    pub body_of: crate::model::ids::IdIndex<usize>,
}

impl BoomToml {
    /// Parses the text of `file` (the name is for messages only).
    pub fn parse(file: &Path, text: &str) -> Result<BoomToml, BoomTomlError> {
        toml::from_str(text).map_err(|e| BoomTomlError::Parse {
            file: file.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Reads and parses `file`.
    pub fn read(file: &Path) -> Result<BoomToml, BoomTomlError> {
        let text = std::fs::read_to_string(file).map_err(|e| BoomTomlError::Io {
            file: file.to_path_buf(),
            source: e,
        })?;
        BoomToml::parse(file, &text)
    }

    /// The boom.toml beside `deck`, if there is one.
    pub fn beside(deck: &Path) -> Option<PathBuf> {
        let path = deck.with_file_name("boom.toml");
        path.is_file().then_some(path)
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Checks the description against `model` and resolves the bodies to node sets.
    pub fn check(&self, file: &Path, model: &Model) -> Result<ResolvedBodies, BoomTomlError> {
        let invalid = |key: String, problem: String| BoomTomlError::Invalid {
            file: file.to_path_buf(),
            key,
            problem,
        };
        let cylinders: Vec<u32> = self
            .joints
            .iter()
            .filter_map(|j| j.cylinder.as_ref().map(|c| c.element))
            .collect();
        let mut nodes = Vec::with_capacity(self.bodies.len());
        let mut body_of = crate::model::ids::IdIndex::<usize>::default();
        for (b, body) in self.bodies.iter().enumerate() {
            let key = |field: &str| format!("bodies[{b}] ({}).{field}", body.name);
            if self.bodies[..b].iter().any(|o| o.name == body.name) {
                return Err(invalid(key("name"), "a second body with this name".into()));
            }
            let mut elements: Vec<(ElementTable, u32)> = Vec::new();
            for &pid in &body.properties {
                let ids = model.elements_with_property(pid);
                if ids.is_empty() {
                    return Err(invalid(
                        key("properties"),
                        format!("no element has property {pid}"),
                    ));
                }
                elements.extend(ids.into_iter().map(|id| (ElementTable::Structural, id)));
            }
            for name in &body.groups {
                let g = model.group(name).ok_or_else(|| {
                    invalid(key("groups"), format!("no component named {name:?}"))
                })?;
                elements.extend(&g.members);
            }
            for &[first, last] in &body.element_ranges {
                let ids = model.elements_in_range(first, last);
                if ids.is_empty() {
                    return Err(invalid(
                        key("element_ranges"),
                        format!("no element in {first}..={last}"),
                    ));
                }
                elements.extend(ids.into_iter().map(|id| (ElementTable::Structural, id)));
            }
            let mut set = std::collections::BTreeSet::new();
            for (table, id) in elements {
                if table == ElementTable::Structural && cylinders.contains(&id) {
                    continue;
                }
                let e = model.table(table).get(id).ok_or_else(|| {
                    invalid(key("groups"), format!("element {id} does not exist"))
                })?;
                set.extend(e.nodes());
            }
            for &n in &set {
                if let Some(&other) = body_of.get(&n) {
                    return Err(invalid(
                        key("name"),
                        format!(
                            "node {n} is also in body `{}`: every node belongs to exactly one body",
                            self.bodies[other].name
                        ),
                    ));
                }
                body_of.insert(n, b);
            }
            nodes.push(set.into_iter().collect());
        }
        if !self.bodies.is_empty() {
            if let Some(n) = model.nodes.iter().find(|n| !body_of.contains_key(&n.id)) {
                return Err(invalid(
                    "bodies".into(),
                    format!(
                        "node {} belongs to no body: every node belongs to exactly one body",
                        n.id
                    ),
                ));
            }
        }
        let size = model
            .nodes
            .iter()
            .map(|n| n.position.norm())
            .fold(1.0, f64::max);
        for (j, joint) in self.joints.iter().enumerate() {
            let key = |field: &str| format!("joints[{j}] ({}).{field}", joint.name);
            if self.joints[..j].iter().any(|o| o.name == joint.name) {
                return Err(invalid(key("name"), "a second joint with this name".into()));
            }
            for (field, body) in [("parent", &joint.parent), ("child", &joint.child)] {
                if self.body_index(body).is_none() {
                    return Err(invalid(key(field), format!("unknown body `{body}`")));
                }
            }
            if joint.parent == joint.child {
                return Err(invalid(key("child"), "the child is the parent".into()));
            }
            let mut at = [nalgebra::Vector3::zeros(); 2];
            for (k, (&n, body)) in joint
                .hinge
                .iter()
                .zip([&joint.parent, &joint.child])
                .enumerate()
            {
                let node = model
                    .nodes
                    .get(n)
                    .ok_or_else(|| invalid(key("hinge"), format!("node {n} does not exist")))?;
                at[k] = node.position;
                let owner = body_of.get(&n).map(|&b| self.bodies[b].name.as_str());
                if owner != Some(body.as_str()) {
                    return Err(invalid(
                        key("hinge"),
                        format!("node {n} is not in body `{body}`"),
                    ));
                }
            }
            let gap = (at[0] - at[1]).norm();
            if gap > HINGE_TOLERANCE * size {
                return Err(invalid(
                    key("hinge"),
                    format!(
                        "hinge nodes {} and {} do not coincide (they are {gap:e} apart)",
                        joint.hinge[0], joint.hinge[1]
                    ),
                ));
            }
            if nalgebra::Vector3::from(joint.axis).norm() == 0.0 {
                return Err(invalid(key("axis"), "the pin axis is zero".into()));
            }
            for (field, body) in [
                ("link_body", &joint.link_body),
                ("rocker_body", &joint.rocker_body),
                ("barrel_body", &joint.barrel_body),
                ("rod_body", &joint.rod_body),
            ] {
                let Some(body) = body else { continue };
                let kind = joint.linkage.as_ref().map(|l| l.kind.as_str());
                if field.starts_with("link") || field.starts_with("rocker") {
                    if kind != Some("six_bar") {
                        return Err(invalid(key(field), "only a six_bar linkage has one".into()));
                    }
                } else if kind.is_none() || joint.cylinder.is_none() {
                    return Err(invalid(
                        key(field),
                        "a cylinder body needs the joint's linkage and cylinder".into(),
                    ));
                }
                if self.body_index(body).is_none() {
                    return Err(invalid(key(field), format!("unknown body `{body}`")));
                }
                let in_chain = self
                    .joints
                    .iter()
                    .any(|o| &o.parent == body || &o.child == body)
                    || self.slew.as_ref().and_then(|s| s.body.as_ref()) == Some(body);
                let uses = self
                    .joints
                    .iter()
                    .flat_map(|o| [&o.link_body, &o.rocker_body, &o.barrel_body, &o.rod_body])
                    .filter(|b| b.as_ref() == Some(body))
                    .count();
                if in_chain || uses > 1 {
                    return Err(invalid(
                        key(field),
                        format!("body `{body}` is moved by another joint or linkage"),
                    ));
                }
            }
            if let Some(c) = &joint.cylinder {
                match model.elements.get(c.element).map(|e| &e.kind) {
                    Some(crate::model::ElementKind::Bush(b)) if b.gb.is_some() => {}
                    Some(_) => {
                        return Err(invalid(
                            key("cylinder.element"),
                            format!("element {} is not a two-node CBUSH", c.element),
                        ))
                    }
                    None => {
                        return Err(invalid(
                            key("cylinder.element"),
                            format!("element {} does not exist", c.element),
                        ))
                    }
                }
            }
        }
        if let Some(s) = &self.slew {
            if let Some(body) = &s.body {
                if self.body_index(body).is_none() {
                    return Err(invalid(
                        "slew.body".into(),
                        format!("unknown body `{body}`"),
                    ));
                }
            }
        }
        for (name, &n) in &self.points {
            if !model.nodes.contains(n) {
                return Err(invalid(
                    format!("points.{name}"),
                    format!("node {n} does not exist"),
                ));
            }
        }
        if let Some(p) = &self.pipe {
            for (field, list) in [("nodes", &p.nodes), ("clamps", &p.clamps)] {
                if let Some(n) = list.iter().find(|&&n| !model.nodes.contains(n)) {
                    return Err(invalid(
                        format!("pipe.{field}"),
                        format!("node {n} does not exist"),
                    ));
                }
            }
        }
        let count = self.joints.len();
        for (name, p) in &self.postures {
            let given: Vec<_> = [
                ("absolute", &p.absolute),
                ("relative", &p.relative),
                ("strokes", &p.strokes),
            ]
            .into_iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| (k, v.len())))
            .chain(p.joints.as_ref().map(|v| ("joints", v.len())))
            .collect();
            match given.as_slice() {
                [(_, len)] if *len == count => {}
                [(k, len)] => {
                    return Err(invalid(
                        format!("postures.{name}.{k}"),
                        format!("{len} values for {count} joints"),
                    ))
                }
                _ => {
                    return Err(invalid(
                        format!("postures.{name}"),
                        "give exactly one of absolute, relative, strokes, joints".into(),
                    ))
                }
            }
            for (j, v) in p.joints.iter().flatten().enumerate() {
                let kinds = [v.absolute, v.relative, v.stroke].iter().flatten().count();
                if kinds != 1 {
                    return Err(invalid(
                        format!("postures.{name}.joints[{j}]"),
                        "give exactly one of absolute, relative, stroke".into(),
                    ));
                }
            }
        }
        Ok(ResolvedBodies { nodes, body_of })
    }
}
