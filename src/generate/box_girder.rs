//! A clamped thin-walled box girder: the benchmark structure of the modal solver and the
//! simplest stand-in for one boom section.
//!
//! The cross-section is a rectangle `width` (y) × `height` (z) with walls `wall` thick,
//! the girder runs along x from 0 (clamped) to `length`. Shells are placed on the wall
//! mid-surfaces; solids fill the walls with `through_thickness` layers of CHEXA (corner cells
//! are the trapezoids of a mitred rectangle offset).

use crate::model::element::{ShellElement, ShellShape, SolidElement, SolidShape};
use crate::model::property::{Pshell, Psolid};
use crate::model::{
    Components, Eigrl, Element, ElementKind, Mat1, Model, Node, Param, Property, PropertyKind,
    SpcCard, Value,
};
use serde::Deserialize;

/// `[box_girder]` spec (SI units).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxGirder {
    pub length: f64,
    pub width: f64,
    pub height: f64,
    pub wall: f64,
    /// Target element edge length.
    pub mesh_size: f64,
    /// "quad4" (default) or "hex8".
    #[serde(default = "default_element")]
    pub element: String,
    /// CHEXA layers through the wall (hex8 only).
    #[serde(default = "one")]
    pub through_thickness: usize,
    #[serde(default = "steel_e")]
    pub e: f64,
    #[serde(default = "steel_nu")]
    pub nu: f64,
    #[serde(default = "steel_rho")]
    pub rho: f64,
    /// Modes asked for by the deck's EIGRL.
    #[serde(default = "twenty")]
    pub modes: u32,
    /// PARAM,COUPMASS,1 (consistent mass) when true.
    #[serde(default)]
    pub coupled_mass: bool,
    /// PSOLID ISOP=FULL (plain 2×2×2 CHEXA) when true.
    #[serde(default)]
    pub full_integration: bool,
}

fn default_element() -> String {
    "quad4".into()
}
fn one() -> usize {
    1
}
fn twenty() -> u32 {
    20
}
fn steel_e() -> f64 {
    2.1e11
}
fn steel_nu() -> f64 {
    0.3
}
fn steel_rho() -> f64 {
    7850.0
}

/// Points around a rectangle of half-sizes (a, b), `n` per side pair split by length, starting
/// at corner (a, −b) and going counter-clockwise; corners included once.
pub(crate) fn perimeter(a: f64, b: f64, size: f64) -> Vec<(f64, f64, usize)> {
    let ny = ((2.0 * a / size).round() as usize).max(1);
    let nz = ((2.0 * b / size).round() as usize).max(1);
    let corners = [(a, -b), (a, b), (-a, b), (-a, -b)];
    let counts = [nz, ny, nz, ny];
    let mut pts = Vec::new();
    for side in 0..4 {
        let (p, q) = (corners[side], corners[(side + 1) % 4]);
        for k in 0..counts[side] {
            let t = k as f64 / counts[side] as f64;
            pts.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1), side));
        }
    }
    pts
}

impl BoxGirder {
    pub fn build(&self) -> Result<Model, String> {
        for (name, v) in [
            ("length", self.length),
            ("width", self.width),
            ("height", self.height),
            ("wall", self.wall),
            ("mesh_size", self.mesh_size),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("{name} must be positive, got {v}"));
            }
        }
        if 2.0 * self.wall >= self.width.min(self.height) {
            return Err("wall is too thick for the section".into());
        }
        let hex = match self.element.as_str() {
            "quad4" => false,
            "hex8" => true,
            other => {
                return Err(format!(
                    "element must be \"quad4\" or \"hex8\", got \"{other}\""
                ))
            }
        };
        let mut m = Model::default();
        m.materials
            .insert(Mat1 {
                id: 1,
                e: Some(self.e),
                nu: Some(self.nu),
                rho: Some(self.rho),
                ..Default::default()
            })
            .expect("fresh");
        let nx = ((self.length / self.mesh_size).round() as usize).max(1);
        // Mid-surface rectangle half-sizes (y, z).
        let (a, b) = (
            (self.width - self.wall) / 2.0,
            (self.height - self.wall) / 2.0,
        );
        let ring = perimeter(a, b, self.mesh_size);
        let np = ring.len();
        let layers = if hex {
            self.through_thickness.max(1) + 1
        } else {
            1
        };
        let per_station = np * layers;
        let node_id = |ix: usize, layer: usize, ip: usize| {
            (ix * per_station + layer * np + ip % np + 1) as u32
        };
        for ix in 0..=nx {
            let x = self.length * ix as f64 / nx as f64;
            for layer in 0..layers {
                // Offset from the mid-surface, −wall/2 … +wall/2 (outward).
                let d = if hex {
                    self.wall * (layer as f64 / (layers - 1) as f64 - 0.5)
                } else {
                    0.0
                };
                for (ip, &(y, z, _)) in ring.iter().enumerate() {
                    // Mitred offset: every point moves to the offset rectangle of half-sizes (a+d, b+d).
                    let on_y_side = (y / a).abs() >= 1.0 - 1e-12;
                    let on_z_side = (z / b).abs() >= 1.0 - 1e-12;
                    let yy = if on_y_side {
                        y.signum() * (a + d)
                    } else {
                        y * (a + d) / a
                    };
                    let zz = if on_z_side {
                        z.signum() * (b + d)
                    } else {
                        z * (b + d) / b
                    };
                    m.nodes
                        .insert(Node::basic(node_id(ix, layer, ip), [x, yy, zz]))
                        .expect("unique ids");
                }
            }
        }
        let mut eid = 1;
        if hex {
            let isop = self.full_integration.then(|| Value::Text("FULL".into()));
            m.properties
                .insert(Property {
                    id: 1,
                    kind: PropertyKind::Solid(Psolid {
                        mid: 1,
                        isop,
                        ..Default::default()
                    }),
                })
                .expect("fresh");
            for ix in 0..nx {
                for layer in 0..layers - 1 {
                    for ip in 0..np {
                        let q =
                            |dx: usize, dl: usize, dp: usize| node_id(ix + dx, layer + dl, ip + dp);
                        // Face 1-4 at station ix, face 5-8 at ix+1: positive Jacobian (x, outward, around).
                        let nodes = vec![
                            q(0, 0, 0),
                            q(0, 1, 0),
                            q(0, 1, 1),
                            q(0, 0, 1),
                            q(1, 0, 0),
                            q(1, 1, 0),
                            q(1, 1, 1),
                            q(1, 0, 1),
                        ];
                        m.elements
                            .insert(Element {
                                id: eid,
                                kind: ElementKind::Solid(SolidElement {
                                    shape: SolidShape::Hexa,
                                    pid: 1,
                                    nodes,
                                }),
                            })
                            .expect("fresh");
                        eid += 1;
                    }
                }
            }
        } else {
            m.properties
                .insert(Property {
                    id: 1,
                    kind: PropertyKind::Shell(Pshell {
                        mid1: Some(1),
                        t: Some(self.wall),
                        mid2: Some(1),
                        mid3: Some(1),
                        ..Default::default()
                    }),
                })
                .expect("fresh");
            for ix in 0..nx {
                for ip in 0..np {
                    let nodes = vec![
                        node_id(ix, 0, ip),
                        node_id(ix + 1, 0, ip),
                        node_id(ix + 1, 0, ip + 1),
                        node_id(ix, 0, ip + 1),
                    ];
                    m.elements
                        .insert(Element {
                            id: eid,
                            kind: ElementKind::Shell(ShellElement {
                                shape: ShellShape::Quad4,
                                pid: 1,
                                nodes,
                                orientation: None,
                                zoffs: None,
                                tflag: None,
                                thickness: [None; 4],
                            }),
                        })
                        .expect("fresh");
                    eid += 1;
                }
            }
        }
        m.spcs.push(SpcCard::Spc1 {
            sid: 1,
            components: if hex {
                Components(0b111)
            } else {
                Components::ALL
            },
            nodes: (1..=per_station as u32).collect(),
        });
        m.eigrls
            .insert(Eigrl {
                id: 1,
                nd: Some(self.modes),
                ..Default::default()
            })
            .expect("fresh");
        if self.coupled_mass {
            m.params.push(Param {
                name: "COUPMASS".into(),
                values: vec![Value::Int(1)],
            });
        }
        m.case_control = vec!["SPC = 1".into(), "METHOD = 1".into()];
        m.executive = vec!["SOL 103".into(), "CEND".into()];
        m.resolve_geometry().map_err(|e| e.to_string())?;
        Ok(m)
    }
}
