//! Building a generated model: id blocks per rigid body and the one connection idiom every
//! generated part uses.
//!
//! Ids: the structural elements of body `b` are numbered from `BODY_BLOCK·(b + 1) + 1` on, so that
//! each body is a single `element_ranges` entry of boom.toml; cylinders, rigid elements and masses
//! take ids from their own blocks above every body's, so that no element id is shared between the
//! element, rigid and mass tables (Nastran's one id space).
//!
//! Connections: a part is tied to another part, a pin, a cylinder eye, a clamp or a lumped mass
//! through an *anchor*, a grid at the centre of one of its section rings that an RBE2 (CM 123456)
//! makes the independent grid of the whole ring: the ring stays plane and undeformed, like the
//! bulkhead and lug plates welded in at every pin, cylinder bracket and clamp. A point off the
//! centre (a cylinder eye below the boom, a clamp on its top plate) is a further grid rigidly
//! linked to the anchor. Every such grid also gets a short *lug* bar to the grid it is linked to,
//! of a massless material: the bar adds neither mass nor stiffness (its two ends move rigidly
//! together) but makes the grid a node of its body's elements, which is how boom.toml assigns
//! grids to bodies.

use crate::model::element::{Conm2, LineElement, LineShape, Orientation};
use crate::model::{Components, Element, ElementKind, Model, Node};
use nalgebra::Vector3;
use std::collections::HashMap;

/// Element ids per body.
pub const BODY_BLOCK: u32 = 10_000_000;
/// Cylinder CBUSH ids: `CYLINDER_BASE + joint`.
pub const CYLINDER_BASE: u32 = 1_990_000_000;
const RIGID_BASE: u32 = 2_000_000_000;
const MASS_BASE: u32 = 3_000_000_000;
/// At most this many bodies fit below the cylinder block.
const MAX_BODIES: usize = (CYLINDER_BASE / BODY_BLOCK) as usize - 1;

/// Property id of the lug bars, and of their massless material.
pub const LUG_PROPERTY: u32 = 9;
pub const LUG_MATERIAL: u32 = 9;

/// The element ids one body holds.
#[derive(Debug, Clone)]
pub struct BodyIds {
    pub name: String,
    first: u32,
    next: u32,
}

impl BodyIds {
    /// `[first, last]`, or None for a body without elements.
    pub fn range(&self) -> Option<[u32; 2]> {
        (self.next > self.first).then(|| [self.first, self.next - 1])
    }
}

/// A model under construction.
#[derive(Debug, Default)]
pub struct Assembly {
    pub model: Model,
    pub bodies: Vec<BodyIds>,
    next_node: u32,
    next_rigid: u32,
    next_mass: u32,
    /// First grid of a ring → its anchor.
    anchors: HashMap<u32, u32>,
}

/// A unit vector not parallel to `d`, for the orientation of a bar along `d`.
pub fn side_vector(d: Vector3<f64>) -> [f64; 3] {
    let d = d.normalize();
    if d.z.abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    }
}

impl Assembly {
    /// A new body; its index.
    pub fn body(&mut self, name: &str) -> Result<usize, String> {
        let b = self.bodies.len();
        if b >= MAX_BODIES {
            return Err(format!("more than {MAX_BODIES} bodies"));
        }
        let first = BODY_BLOCK * (b as u32 + 1) + 1;
        self.bodies.push(BodyIds {
            name: name.to_string(),
            first,
            next: first,
        });
        Ok(b)
    }

    pub fn node(&mut self, p: Vector3<f64>) -> u32 {
        self.next_node += 1;
        let id = self.next_node;
        self.model
            .nodes
            .insert(Node::basic(id, p.into()))
            .expect("node ids are fresh");
        id
    }

    pub fn position(&self, node: u32) -> Vector3<f64> {
        self.model
            .nodes
            .get(node)
            .map_or(Vector3::zeros(), |n| n.position)
    }

    /// A structural element of body `b`.
    pub fn element(&mut self, b: usize, kind: ElementKind) -> Result<u32, String> {
        let body = &mut self.bodies[b];
        if body.next - body.first >= BODY_BLOCK - 1 {
            return Err(format!(
                "body `{}` has more than {} elements",
                body.name,
                BODY_BLOCK - 1
            ));
        }
        let id = body.next;
        body.next += 1;
        self.model
            .elements
            .insert(Element { id, kind })
            .expect("element ids are fresh");
        Ok(id)
    }

    /// A CBAR of body `b` from `a` to `b_node`.
    pub fn bar(&mut self, b: usize, pid: u32, a: u32, b_node: u32) -> Result<u32, String> {
        let d = self.position(b_node) - self.position(a);
        self.element(
            b,
            ElementKind::Line(LineElement {
                shape: LineShape::Bar,
                pid,
                ga: a,
                gb: b_node,
                orientation: Some(Orientation::Vector(side_vector(d))),
                offt: None,
                pa: Components::NONE,
                pb: Components::NONE,
                wa: [0.0; 3],
                wb: [0.0; 3],
                sa: None,
                sb: None,
            }),
        )
    }

    /// RBE2: `dependents` follow `independent` in components `cm`.
    pub fn rigid(&mut self, independent: u32, cm: Components, dependents: Vec<u32>) {
        self.next_rigid += 1;
        let id = RIGID_BASE + self.next_rigid;
        self.model
            .rigids
            .insert(Element {
                id,
                kind: ElementKind::Rbe2 {
                    gn: independent,
                    cm,
                    gm: dependents,
                    alpha: None,
                },
            })
            .expect("rigid ids are fresh");
    }

    /// A point mass at `node`, no offset, no inertia of its own.
    pub fn mass(&mut self, node: u32, mass: f64) {
        self.next_mass += 1;
        let id = MASS_BASE + self.next_mass;
        self.model
            .masses
            .insert(Element {
                id,
                kind: ElementKind::Conm2(Conm2 {
                    node,
                    cid: 0,
                    mass,
                    offset: [0.0; 3],
                    inertia: [0.0; 6],
                }),
            })
            .expect("mass ids are fresh");
    }

    /// The anchor of `ring` (created on first use): a grid at `centre`, independent grid of an
    /// RBE2 over the ring, lugged to the ring's first grid.
    pub fn anchor(&mut self, b: usize, ring: &[u32], centre: Vector3<f64>) -> Result<u32, String> {
        if let Some(&a) = self.anchors.get(&ring[0]) {
            return Ok(a);
        }
        let a = self.node(centre);
        self.rigid(a, Components::ALL, ring.to_vec());
        self.bar(b, LUG_PROPERTY, a, ring[0])?;
        self.anchors.insert(ring[0], a);
        Ok(a)
    }

    /// A grid at `p` rigidly linked to `to` (which must already be a node of body `b`), or `to`
    /// itself when `p` is where `to` is.
    pub fn linked(&mut self, b: usize, to: u32, p: Vector3<f64>) -> Result<u32, String> {
        if (self.position(to) - p).norm() <= 1e-9 {
            return Ok(to);
        }
        let n = self.node(p);
        self.rigid(to, Components::ALL, vec![n]);
        self.bar(b, LUG_PROPERTY, to, n)?;
        Ok(n)
    }

    /// `[first, last]` element ids of every body, in body order.
    pub fn element_ranges(&self) -> Vec<(String, Option<[u32; 2]>)> {
        self.bodies
            .iter()
            .map(|b| (b.name.clone(), b.range()))
            .collect()
    }
}
