//! A straight, linearly tapered, welded box girder of four CQUAD4 plates: the boom sections and
//! every other plated part of a generated truck (turntable, slewing ring, subframe, outrigger
//! legs).
//!
//! The plates lie on the mid-surfaces: a part of outer width w and height h with a top plate
//! t_t, a bottom plate t_b and webs t_w has its mid-surface rectangle (w − t_w) × (h − (t_t +
//! t_b)/2). The corner welds are shared grids. Each ring has the same grids around it at every
//! station (the counts come from the root section and the mesh size), scaled with the taper, so
//! that quads join station to station.

use super::assembly::Assembly;
use super::box_girder::perimeter;
use crate::model::element::{ShellElement, ShellShape};
use crate::model::ElementKind;
use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

/// Outer width and height of a box section and its plate thicknesses (m).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Plates {
    pub top: f64,
    pub bottom: f64,
    pub web: f64,
}

/// A box part: root and tip outer sizes `[width, height]`, plates.
#[derive(Debug, Clone)]
pub struct BoxShape {
    pub root: [f64; 2],
    pub tip: [f64; 2],
    pub plates: Plates,
    /// PSHELL ids of the top plate, the bottom plate and the webs.
    pub pids: [u32; 3],
}

/// A meshed box part.
#[derive(Debug, Clone)]
pub struct BoxPart {
    pub from: Vector3<f64>,
    /// Unit axis from root to tip.
    pub axis: Unit<Vector3<f64>>,
    /// Unit "up" of the section (the height direction, toward the top plate).
    pub up: Unit<Vector3<f64>>,
    pub length: f64,
    /// Ring grids per station, root to tip.
    pub rings: Vec<Vec<u32>>,
    /// Outer height at each station.
    pub heights: Vec<f64>,
    /// Plate area per plate (top, bottom, webs).
    pub areas: [f64; 3],
}

impl BoxPart {
    /// The station nearest to the projection of `p` on the axis.
    pub fn station_near(&self, p: Vector3<f64>) -> usize {
        let n = self.rings.len() - 1;
        let s = (p - self.from).dot(&self.axis) / self.length;
        ((s.clamp(0.0, 1.0) * n as f64).round() as usize).min(n)
    }

    /// The axis point of station `s`.
    pub fn centre(&self, s: usize) -> Vector3<f64> {
        let n = (self.rings.len() - 1) as f64;
        self.from + self.axis.as_ref() * (self.length * s as f64 / n)
    }

    /// The anchor (see `assembly`) of the station nearest `p`, then a grid at `p` linked to it.
    pub fn attach(&self, asm: &mut Assembly, b: usize, p: Vector3<f64>) -> Result<u32, String> {
        let s = self.station_near(p);
        let anchor = asm.anchor(b, &self.rings[s], self.centre(s))?;
        asm.linked(b, anchor, p)
    }

    /// Shell mass: ρ t A per plate.
    pub fn plate_mass(&self, rho: f64, plates: &Plates) -> f64 {
        rho * (plates.top * self.areas[0]
            + plates.bottom * self.areas[1]
            + plates.web * self.areas[2])
    }
}

/// Meshes a box part of body `b` from `from` to `to`; `toward_top` fixes the section's height
/// direction (its component normal to the axis).
pub fn mesh_box(
    asm: &mut Assembly,
    b: usize,
    from: Vector3<f64>,
    to: Vector3<f64>,
    toward_top: Vector3<f64>,
    shape: &BoxShape,
    mesh_size: f64,
) -> Result<BoxPart, String> {
    let length = (to - from).norm();
    let axis = Unit::try_new(to - from, 1e-12).ok_or("a part of zero length")?;
    let up = Unit::try_new(toward_top - axis.as_ref() * toward_top.dot(&axis), 1e-9)
        .ok_or("the top direction is along the part's axis")?;
    let lateral = up.cross(&axis);
    let p = &shape.plates;
    let mid = |size: [f64; 2]| {
        [
            (size[0] - p.web) / 2.0,
            (size[1] - (p.top + p.bottom) / 2.0) / 2.0,
        ]
    };
    let (root, tip) = (mid(shape.root), mid(shape.tip));
    for (name, v) in [
        ("length", length),
        ("mesh size", mesh_size),
        ("root mid-surface width", root[0]),
        ("root mid-surface height", root[1]),
        ("tip mid-surface width", tip[0]),
        ("tip mid-surface height", tip[1]),
        ("top plate", p.top),
        ("bottom plate", p.bottom),
        ("web plate", p.web),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!("{name} must be positive, got {v}"));
        }
    }
    // Two elements per side at least, so that a web bends in its own plane.
    let ring = perimeter(root[0], root[1], mesh_size.min(root[0].min(root[1])));
    let nx = ((length / mesh_size).round() as usize).max(2);
    let mut rings = Vec::with_capacity(nx + 1);
    let mut heights = Vec::with_capacity(nx + 1);
    for ix in 0..=nx {
        let t = ix as f64 / nx as f64;
        let half = [
            root[0] + t * (tip[0] - root[0]),
            root[1] + t * (tip[1] - root[1]),
        ];
        let c = from + axis.as_ref() * (length * t);
        heights.push(shape.root[1] + t * (shape.tip[1] - shape.root[1]));
        rings.push(
            ring.iter()
                .map(|&(y, z, _)| {
                    asm.node(
                        c + lateral * (y * half[0] / root[0])
                            + up.as_ref() * (z * half[1] / root[1]),
                    )
                })
                .collect::<Vec<u32>>(),
        );
    }
    let mut areas = [0.0; 3];
    let np = ring.len();
    for ix in 0..nx {
        for ip in 0..np {
            // Sides of `perimeter`: 0 and 2 are webs, 1 the top, 3 the bottom.
            let plate = match ring[ip].2 {
                1 => 0,
                3 => 1,
                _ => 2,
            };
            let nodes = vec![
                rings[ix][ip],
                rings[ix + 1][ip],
                rings[ix + 1][(ip + 1) % np],
                rings[ix][(ip + 1) % np],
            ];
            let x: Vec<Vector3<f64>> = nodes.iter().map(|&n| asm.position(n)).collect();
            areas[plate] += 0.5 * (x[2] - x[0]).cross(&(x[3] - x[1])).norm();
            asm.element(
                b,
                ElementKind::Shell(ShellElement {
                    shape: ShellShape::Quad4,
                    pid: shape.pids[plate],
                    nodes,
                    orientation: None,
                    zoffs: None,
                    tflag: None,
                    thickness: [None; 4],
                }),
            )?;
        }
    }
    Ok(BoxPart {
        from,
        axis,
        up,
        length,
        rings,
        heights,
        areas,
    })
}
