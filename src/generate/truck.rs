//! `[truck]` specs: a boom on a truck (subframe, outriggers, rubber pads, slewing ring, turntable,
//! conveying pipe, lumped chassis masses) or on a rigid clamped base (a test rig), written as a
//! bulk-data model plus its boom.toml (docs/models.md describes every modelling choice).
//!
//! The reference configuration is the one boom.toml's linkage points are given in: every boom
//! horizontal along +x from the boom-1 hinge, collinear (θ = 0 at every joint), in the x–z plane,
//! pins along y. Boom j is body j of the joint chain base → boom 1 → … → boom N; its pin is an
//! RBE2 CM 12345 from the parent's end anchor to the child's root anchor, whose CD system has
//! axis 3 along the pin. Each cylinder is a CBUSH from its base D (parent) to its head H with the
//! oil-column stiffness at the reference stroke, and its barrel, rod and oil as two CONM2 halves
//! at D and H. In a `direct` linkage H is on the child; in a `six_bar` one H is on a rocker
//! G–I–H pinned to the child at G and driven by a link F–I pinned to the parent at F, each of
//! them a body of its own.

use super::assembly::{side_vector, Assembly, CYLINDER_BASE, LUG_MATERIAL, LUG_PROPERTY};
use super::section::{mesh_box, BoxPart, BoxShape, Plates};
use crate::io::boom_toml::PostureSpec;
use crate::kinematics::{Cylinder, Linkage, LinkagePoints};
use crate::model::element::{BushElement, Orientation, SolidElement, SolidShape};
use crate::model::property::{Pbar, Pbush, Pshell, Psolid};
use crate::model::{
    Components, CoordDef, CoordKind, CoordSys, Eigrl, ElementKind, Mat1, Param, Property,
    PropertyKind, SpcCard, Value,
};
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// `[truck]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruckSpec {
    /// Target edge length of every shell and solid element (m).
    pub mesh_size: f64,
    #[serde(default = "twenty")]
    pub modes: u32,
    /// PARAM,COUPMASS,1 when true.
    #[serde(default)]
    pub coupled_mass: bool,
    pub steel: MaterialSpec,
    /// The boom-1 pivot, basic coordinates.
    pub hinge: [f64; 3],
    /// The truck; without it the boom stands on a rigid clamped base.
    pub chassis: Option<ChassisSpec>,
    pub booms: Vec<BoomSpec>,
    pub pipe: Option<PipeSpec>,
    pub slew: Option<SlewLimits>,
    #[serde(default)]
    pub postures: BTreeMap<String, PostureSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
}

/// One boom section and the joint and cylinder at its root.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoomSpec {
    pub name: String,
    pub length: f64,
    /// Outer `[width, height]` at the root and at the tip.
    pub root: [f64; 2],
    pub tip: [f64; 2],
    pub plates: Plates,
    /// Structural mass of the section: non-structural mass on its plates makes up what the plates
    /// themselves do not weigh.
    pub mass: Option<f64>,
    pub min_deg: f64,
    pub max_deg: f64,
    pub cylinder: CylinderDesign,
}

/// A cylinder by its pins and bore; its length and stroke follow from the joint range.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderDesign {
    /// Base pin D relative to the hinge, `[x, z]`, parent frame (on the parent).
    pub base: [f64; 2],
    /// Head pin H relative to the hinge, `[x, z]`, this boom's frame (on this boom).
    pub head: [f64; 2],
    pub bore: f64,
    pub rod: f64,
    pub bulk_modulus: f64,
    #[serde(default)]
    pub dead_volume_cap: f64,
    #[serde(default)]
    pub dead_volume_rod: f64,
    /// Barrel, rod and oil.
    pub mass: f64,
    /// Stroke kept beyond the joint range at each end (m).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// A six-bar linkage instead of the direct one: the cylinder head H (`head`) is then on the
    /// rocker.
    pub six_bar: Option<SixBarDesign>,
}

/// The link F–I and the rocker G–I–H of a six-bar linkage (papers/000 Fig. 2), all points
/// relative to the hinge, `[x, z]`, in the reference configuration (every boom along +x).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SixBarDesign {
    /// Link pivot F, on the parent.
    pub link_pivot: [f64; 2],
    /// Rocker pivot G, on this boom.
    pub rocker_pivot: [f64; 2],
    /// Link–rocker pin I.
    pub pin: [f64; 2],
    /// Solid steel section `[width, height]` of the link and the rocker's arms (m).
    pub section: [f64; 2],
}

/// A plated part from `from` to `to` (basic coordinates).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    pub from: [f64; 3],
    pub to: [f64; 3],
    /// Outer `[width, height]`; `tip` if it tapers.
    pub size: [f64; 2],
    pub tip: Option<[f64; 2]>,
    pub plates: Plates,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChassisSpec {
    pub subframe: PartSpec,
    pub slewing_ring: PartSpec,
    pub turntable: PartSpec,
    /// Each leg from its root on the subframe to its foot, over a pad.
    pub outriggers: Vec<PartSpec>,
    pub pad: PadSpec,
    #[serde(default)]
    pub masses: Vec<MassSpec>,
}

/// A rubber pad under an outrigger foot, standing on the ground.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadSpec {
    pub size: f64,
    pub thickness: f64,
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
}

/// A lumped mass (chassis, cab, engine, pump unit, water tank) at its centre of gravity,
/// rigidly linked to the nearest subframe station.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassSpec {
    pub name: String,
    pub mass: f64,
    pub at: [f64; 3],
}

/// The conveying pipe.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeSpec {
    pub outer_diameter: f64,
    pub wall: f64,
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
    /// Full of concrete of this density (equivalent density of the pipe wall) when true.
    pub filled: bool,
    pub concrete_density: f64,
    /// Pipe axis above the top plate (m).
    pub clearance: f64,
    pub clamp_spacing: f64,
    /// Pump outlet, on the subframe.
    pub pump: [f64; 3],
    pub sleeve: SleeveSpec,
}

/// The rubber sleeve of a clamp.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleeveSpec {
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
    pub length: f64,
    pub thickness: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlewLimits {
    pub min_deg: f64,
    pub max_deg: f64,
}

fn twenty() -> u32 {
    20
}
fn default_margin() -> f64 {
    0.02
}

const STEEL: u32 = 1;
const PAD_MATERIAL: u32 = 2;
const PIPE_MATERIAL: u32 = 3;
/// PBAR of the pipe beams.
pub const PIPE_PROPERTY: u32 = 5;
const SLEEVE_PROPERTY: u32 = 6;
const PAD_PROPERTY: u32 = 7;
/// Six-bar link and rocker PBAR ids: `LINK_PROPERTY + joint`.
const LINK_PROPERTY: u32 = 8000;
/// Cylinder PBUSH ids: `CYLINDER_PROPERTY + joint`.
const CYLINDER_PROPERTY: u32 = 9000;
/// PSHELL ids of part k: `PART_PROPERTY + 3k + {0 top, 1 bottom, 2 webs}`.
const PART_PROPERTY: u32 = 100;

/// What the builder keeps for boom.toml.
struct JointOut {
    name: String,
    parent: String,
    hinge: [u32; 2],
    points: LinkagePoints,
    /// Link and rocker body names of a six-bar.
    six_bar_bodies: Option<[String; 2]>,
    cylinder: Cylinder,
    min_deg: f64,
    max_deg: f64,
}

struct Builder<'a> {
    spec: &'a TruckSpec,
    asm: Assembly,
    parts: u32,
    pipe_nodes: Vec<u32>,
    clamps: Vec<u32>,
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::from(p)
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("{name} must be positive, got {v}"))
    }
}

impl TruckSpec {
    /// Builds the model and the text of its boom.toml.
    pub fn build(&self) -> Result<(crate::model::Model, String), String> {
        positive("mesh_size", self.mesh_size)?;
        if self.booms.is_empty() {
            return Err("booms: at least one boom".into());
        }
        let mut b = Builder {
            spec: self,
            asm: Assembly::default(),
            parts: 0,
            pipe_nodes: Vec::new(),
            clamps: Vec::new(),
        };
        b.materials()?;
        let hinge = v3(self.hinge);
        // The base of the chain: the turntable on a truck, else a clamped rigid base.
        let (base_name, base_body, base_part) = match &self.chassis {
            Some(c) => {
                let (body, tt) = b.chassis(c)?;
                ("turntable".to_string(), body, Some(tt))
            }
            None => ("base".to_string(), b.asm.body("base")?, None),
        };
        let mut joints = Vec::new();
        let mut parent: (String, usize, Option<BoxPart>) = (base_name, base_body, base_part);
        let mut x = hinge;
        let mut tip = 0;
        for (j, boom) in self.booms.iter().enumerate() {
            let key = |m: String| format!("booms[{j}] ({}): {m}", boom.name);
            positive("length", boom.length).map_err(key)?;
            let body = b.asm.body(&boom.name)?;
            let shape = b.shape(boom.root, boom.tip, &boom.plates);
            let end = x + Vector3::x() * boom.length;
            let part = mesh_box(
                &mut b.asm,
                body,
                x,
                end,
                Vector3::z(),
                &shape,
                self.mesh_size,
            )
            .map_err(key)?;
            if let Some(target) = boom.mass {
                b.calibrate_mass(&part, &shape, target).map_err(key)?;
            }
            let out = b.joint(j, boom, &parent, body, &part, x).map_err(key)?;
            joints.push(out);
            if self.pipe.is_some() {
                b.boom_pipe(body, &part).map_err(key)?;
            }
            if j + 1 == self.booms.len() {
                tip = part.attach(&mut b.asm, body, end)?;
            }
            parent = (boom.name.clone(), body, Some(part));
            x = end;
        }
        b.finish()?;
        let boom_toml = b.boom_toml(&joints, tip);
        let mut model = b.asm.model;
        model.resolve_geometry().map_err(|e| e.to_string())?;
        Ok((model, boom_toml))
    }
}

impl Builder<'_> {
    fn materials(&mut self) -> Result<(), String> {
        let s = &self.spec.steel;
        positive("steel.e", s.e)?;
        positive("steel.rho", s.rho)?;
        let mut mats = vec![
            (STEEL, s.e, s.nu, s.rho),
            // The lug bars: steel without mass (assembly.rs).
            (LUG_MATERIAL, s.e, s.nu, 0.0),
        ];
        if let Some(c) = &self.spec.chassis {
            mats.push((PAD_MATERIAL, c.pad.e, c.pad.nu, c.pad.rho));
        }
        if let Some(p) = &self.spec.pipe {
            positive("pipe.outer_diameter", p.outer_diameter)?;
            positive("pipe.wall", p.wall)?;
            if 2.0 * p.wall >= p.outer_diameter {
                return Err("pipe.wall: thicker than the pipe's radius".into());
            }
            let (a_wall, a_bore) = pipe_areas(p);
            // Equivalent density: the wall carries the concrete's mass (Table 1 footnote in
            // docs/models.md).
            let fill = if p.filled {
                p.concrete_density * a_bore / a_wall
            } else {
                0.0
            };
            mats.push((PIPE_MATERIAL, p.e, p.nu, p.rho + fill));
            let r_o = p.outer_diameter / 2.0;
            let r_i = r_o - p.wall;
            let i = std::f64::consts::FRAC_PI_4 * (r_o.powi(4) - r_i.powi(4));
            self.property(
                PIPE_PROPERTY,
                PropertyKind::Bar(Pbar {
                    mid: PIPE_MATERIAL,
                    area: a_wall,
                    i1: i,
                    i2: i,
                    j: 2.0 * i,
                    ..Default::default()
                }),
            );
            let k = sleeve_stiffness(p);
            self.property(
                SLEEVE_PROPERTY,
                PropertyKind::Bush(Pbush {
                    k: k.map(Some),
                    ..Default::default()
                }),
            );
        }
        for (id, e, nu, rho) in mats {
            self.asm
                .model
                .materials
                .insert(Mat1 {
                    id,
                    e: Some(e),
                    nu: Some(nu),
                    rho: Some(rho),
                    ..Default::default()
                })
                .map_err(|_| "duplicate material")?;
        }
        // Lug bars: a solid 50 mm square of massless steel (they only carry grids into bodies).
        let (a, i) = (0.05 * 0.05, 0.05f64.powi(4) / 12.0);
        self.property(
            LUG_PROPERTY,
            PropertyKind::Bar(Pbar {
                mid: LUG_MATERIAL,
                area: a,
                i1: i,
                i2: i,
                j: 2.25 * 0.025f64.powi(4),
                ..Default::default()
            }),
        );
        Ok(())
    }

    fn property(&mut self, id: u32, kind: PropertyKind) {
        // Ids are distinct by construction (the constants above and PART_PROPERTY blocks).
        let _ = self.asm.model.properties.insert(Property { id, kind });
    }

    /// The PSHELLs of a new part and its shape.
    fn shape(&mut self, root: [f64; 2], tip: [f64; 2], plates: &Plates) -> BoxShape {
        let first = PART_PROPERTY + 3 * self.parts;
        self.parts += 1;
        for (k, t) in [plates.top, plates.bottom, plates.web]
            .into_iter()
            .enumerate()
        {
            self.property(
                first + k as u32,
                PropertyKind::Shell(Pshell {
                    mid1: Some(STEEL),
                    t: Some(t),
                    mid2: Some(STEEL as i64),
                    mid3: Some(STEEL),
                    ..Default::default()
                }),
            );
        }
        BoxShape {
            root,
            tip,
            plates: plates.clone(),
            pids: [first, first + 1, first + 2],
        }
    }

    fn part(
        &mut self,
        body: usize,
        p: &PartSpec,
        toward_top: Vector3<f64>,
    ) -> Result<BoxPart, String> {
        let shape = self.shape(p.size, p.tip.unwrap_or(p.size), &p.plates);
        mesh_box(
            &mut self.asm,
            body,
            v3(p.from),
            v3(p.to),
            toward_top,
            &shape,
            self.spec.mesh_size,
        )
    }

    /// Non-structural mass per area on the part's PSHELLs so that it weighs `target`.
    fn calibrate_mass(
        &mut self,
        part: &BoxPart,
        shape: &BoxShape,
        target: f64,
    ) -> Result<(), String> {
        let plates = part.plate_mass(self.spec.steel.rho, &shape.plates);
        let area: f64 = part.areas.iter().sum();
        let nsm = (target - plates) / area;
        if nsm < 0.0 {
            return Err(format!(
                "its plates weigh {plates:.1}, more than its mass {target}"
            ));
        }
        for pid in shape.pids {
            if let Some(Property {
                kind: PropertyKind::Shell(s),
                ..
            }) = self.asm.model.properties.get_mut(pid)
            {
                s.nsm = Some(nsm);
            }
        }
        Ok(())
    }

    /// The chassis body (subframe, slewing ring, legs, pads, masses) and the turntable body;
    /// returns the turntable's body and part.
    fn chassis(&mut self, c: &ChassisSpec) -> Result<(usize, BoxPart), String> {
        let spec = self.spec;
        let chassis = self.asm.body("chassis")?;
        let turntable = self.asm.body("turntable")?;
        let sub = self
            .part(chassis, &c.subframe, Vector3::z())
            .map_err(|m| format!("chassis.subframe: {m}"))?;
        let ring = self
            .part(chassis, &c.slewing_ring, Vector3::x())
            .map_err(|m| format!("chassis.slewing_ring: {m}"))?;
        let ring_bottom = self.anchor_at(chassis, &ring, 0)?;
        self.join(chassis, &sub, ring_bottom)?;
        let tt = self
            .part(turntable, &c.turntable, Vector3::x())
            .map_err(|m| format!("chassis.turntable: {m}"))?;
        // The slewing drive and brake hold the turntable: rigid to the ring's upper race.
        let tt_bottom = self.anchor_at(turntable, &tt, 0)?;
        let ring_top = self.anchor_at(chassis, &ring, ring.rings.len() - 1)?;
        self.asm.rigid(ring_top, Components::ALL, vec![tt_bottom]);
        if c.outriggers.is_empty() {
            return Err("chassis.outriggers: at least one leg".into());
        }
        positive("chassis.pad.size", c.pad.size)?;
        positive("chassis.pad.thickness", c.pad.thickness)?;
        let mut ground = Vec::new();
        for (k, leg) in c.outriggers.iter().enumerate() {
            let part = self
                .part(chassis, leg, Vector3::z())
                .map_err(|m| format!("chassis.outriggers[{k}]: {m}"))?;
            let root = self.anchor_at(chassis, &part, 0)?;
            self.join(chassis, &sub, root)?;
            let foot = self.anchor_at(chassis, &part, part.rings.len() - 1)?;
            let under = part.heights[part.heights.len() - 1] / 2.0;
            ground.extend(self.pad(chassis, &c.pad, foot, under)?);
        }
        self.asm.model.spcs.push(SpcCard::Spc1 {
            sid: 1,
            components: Components(0b111),
            nodes: ground,
        });
        for m in &c.masses {
            positive(&format!("chassis.masses ({})", m.name), m.mass)?;
            let at = sub.attach(&mut self.asm, chassis, v3(m.at))?;
            self.asm.mass(at, m.mass);
        }
        if let Some(p) = &spec.pipe {
            // Pump outlet → under the turntable's rear face, on the subframe; then up the
            // turntable's rear face.
            let depth = c.turntable.size[1] / 2.0 + p.clearance;
            let start = v3(p.pump);
            let turn = Vector3::new(tt.from.x - depth, start.y, start.z);
            let top = v3(c.subframe.from).z.max(v3(c.subframe.to).z) + c.subframe.size[1] / 2.0;
            self.pipe_run(chassis, &sub, start, turn, |q| Vector3::new(q.x, q.y, top))?;
            let rise0 = Vector3::new(turn.x, turn.y, tt.from.z + p.clearance);
            let rise1 = Vector3::new(turn.x, turn.y, tt.from.z + tt.length - p.clearance);
            let face = tt.from.x - c.turntable.size[1] / 2.0;
            self.pipe_run(turntable, &tt, rise0, rise1, |q| {
                Vector3::new(face, q.y, q.z)
            })?;
        }
        Ok((turntable, tt))
    }

    fn anchor_at(&mut self, b: usize, part: &BoxPart, s: usize) -> Result<u32, String> {
        self.asm.anchor(b, &part.rings[s], part.centre(s))
    }

    /// Welds a part's end anchor `guest` to `host` at the nearest station.
    fn join(&mut self, b: usize, host: &BoxPart, guest: u32) -> Result<(), String> {
        let p = self.asm.position(guest);
        let h = host.attach(&mut self.asm, b, p)?;
        self.asm.rigid(h, Components::ALL, vec![guest]);
        Ok(())
    }

    /// A CHEXA rubber pad under `foot`, its top face `under` below the foot's axis point; returns
    /// its bottom grids (on the ground).
    fn pad(&mut self, b: usize, pad: &PadSpec, foot: u32, under: f64) -> Result<Vec<u32>, String> {
        if self.asm.model.properties.get(PAD_PROPERTY).is_none() {
            self.property(
                PAD_PROPERTY,
                PropertyKind::Solid(Psolid {
                    mid: PAD_MATERIAL,
                    ..Default::default()
                }),
            );
        }
        let n = ((pad.size / self.spec.mesh_size).round() as usize).max(2);
        let nz = ((pad.thickness / self.spec.mesh_size).round() as usize).max(1);
        let c = self.asm.position(foot) - Vector3::z() * under;
        let mut id = vec![0u32; (n + 1) * (n + 1) * (nz + 1)];
        let at = |i: usize, j: usize, k: usize| (k * (n + 1) + j) * (n + 1) + i;
        for k in 0..=nz {
            for j in 0..=n {
                for i in 0..=n {
                    let p = c + Vector3::new(
                        pad.size * (i as f64 / n as f64 - 0.5),
                        pad.size * (j as f64 / n as f64 - 0.5),
                        -pad.thickness * (1.0 - k as f64 / nz as f64),
                    );
                    id[at(i, j, k)] = self.asm.node(p);
                }
            }
        }
        for k in 0..nz {
            for j in 0..n {
                for i in 0..n {
                    let q = |di: usize, dj: usize, dk: usize| id[at(i + di, j + dj, k + dk)];
                    let nodes = vec![
                        q(0, 0, 0),
                        q(1, 0, 0),
                        q(1, 1, 0),
                        q(0, 1, 0),
                        q(0, 0, 1),
                        q(1, 0, 1),
                        q(1, 1, 1),
                        q(0, 1, 1),
                    ];
                    self.asm.element(
                        b,
                        ElementKind::Solid(SolidElement {
                            shape: SolidShape::Hexa,
                            pid: PAD_PROPERTY,
                            nodes,
                        }),
                    )?;
                }
            }
        }
        let top: Vec<u32> = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| (i, j)))
            .map(|(i, j)| id[at(i, j, nz)])
            .collect();
        // The foot plate is rigid next to the rubber; solids carry no rotations.
        self.asm.rigid(foot, Components(0b111), top);
        Ok((0..=n)
            .flat_map(|j| (0..=n).map(move |i| (i, j)))
            .map(|(i, j)| id[at(i, j, 0)])
            .collect())
    }

    /// The joint at the root of boom `j` (body `body`, mesh `part`, hinge `e`).
    fn joint(
        &mut self,
        j: usize,
        boom: &BoomSpec,
        parent: &(String, usize, Option<BoxPart>),
        body: usize,
        part: &BoxPart,
        e: Vector3<f64>,
    ) -> Result<JointOut, String> {
        let c = &boom.cylinder;
        let at = |p: [f64; 2]| e + Vector3::new(p[0], 0.0, p[1]);
        let (d, h) = (at(c.base), at(c.head));
        let (pname, pbody, ppart) = parent;
        let link_pivot = c.six_bar.as_ref().map(|sb| at(sb.link_pivot));
        let on_parent: Vec<Vector3<f64>> = [e, d].into_iter().chain(link_pivot).collect();
        let grids = match ppart {
            Some(pp) => on_parent
                .iter()
                .map(|&q| pp.attach(&mut self.asm, *pbody, q))
                .collect::<Result<Vec<_>, _>>()?,
            None => {
                // The rigid base: the pin, the cylinder base (and the link pivot) on clamped bars.
                let pin = self.asm.node(e);
                let mut grids = vec![pin];
                for &q in &on_parent[1..] {
                    let g = self.asm.node(q);
                    self.asm.bar(*pbody, LUG_PROPERTY, pin, g)?;
                    grids.push(g);
                }
                self.asm.model.spcs.push(SpcCard::Spc1 {
                    sid: 1,
                    components: Components::ALL,
                    nodes: grids.clone(),
                });
                grids
            }
        };
        let (p_pin, p_base) = (grids[0], grids[1]);
        let c_pin = part.attach(&mut self.asm, body, e)?;
        // Pin frame: axis 3 along the pin (y), axis 1 along the booms.
        let cid = j as u32 + 1;
        self.asm
            .model
            .coords
            .insert(CoordSys {
                id: cid,
                kind: CoordKind::Rectangular,
                def: CoordDef::Points {
                    rid: 0,
                    a: e.into(),
                    b: (e + Vector3::y()).into(),
                    c: (e + Vector3::x()).into(),
                },
                frame: None,
            })
            .map_err(|_| "duplicate pin frame")?;
        let xz = |p: Vector3<f64>| Vector2::new(p.x, p.z);
        let (head, points, six_bar_bodies) = match &c.six_bar {
            None => (
                part.attach(&mut self.asm, body, h)?,
                LinkagePoints::Direct {
                    e: xz(e),
                    d: xz(d),
                    h: xz(h),
                },
                None,
            ),
            Some(sb) => {
                // grids[2] is the parent's grid at the link pivot (`on_parent`)
                let (f_parent, f, g, i) =
                    (grids[2], at(sb.link_pivot), at(sb.rocker_pivot), at(sb.pin));
                let names = [
                    format!("{}_link", boom.name),
                    format!("{}_rocker", boom.name),
                ];
                let link = self.asm.body(&names[0])?;
                let rocker = self.asm.body(&names[1])?;
                let pid = LINK_PROPERTY + j as u32;
                let [w, t] = sb.section;
                positive("six_bar.section width", w)?;
                positive("six_bar.section height", t)?;
                self.property(
                    pid,
                    PropertyKind::Bar(Pbar {
                        mid: STEEL,
                        area: w * t,
                        i1: w * t.powi(3) / 12.0,
                        i2: t * w.powi(3) / 12.0,
                        j: w * t * (w * w + t * t) / 12.0,
                        ..Default::default()
                    }),
                );
                // The link F–I and the rigid rocker triangle G–I–H, pinned at F (parent), G
                // (this boom) and I (to each other).
                let [f_link, i_link, g_rocker, i_rocker, h_rocker] =
                    [f, i, g, i, h].map(|q| self.asm.node(q));
                self.asm.bar(link, pid, f_link, i_link)?;
                for (a, b) in [
                    (g_rocker, i_rocker),
                    (i_rocker, h_rocker),
                    (h_rocker, g_rocker),
                ] {
                    self.asm.bar(rocker, pid, a, b)?;
                }
                let g_boom = part.attach(&mut self.asm, body, g)?;
                self.pin(cid, f_parent, f_link);
                self.pin(cid, i_link, i_rocker);
                self.pin(cid, g_boom, g_rocker);
                (
                    h_rocker,
                    LinkagePoints::SixBar {
                        e: xz(e),
                        d: xz(d),
                        f: xz(f),
                        g: xz(g),
                        i: xz(i),
                        h: xz(h),
                    },
                    Some(names),
                )
            }
        };
        self.pin(cid, p_pin, c_pin);
        // The linkage and the cylinder that fits the joint's range.
        let (min, max) = (boom.min_deg.to_radians(), boom.max_deg.to_radians());
        let linkage = Linkage::new(boom.name.clone(), points.clone(), min, max)
            .map_err(|e| format!("cylinder: {e}"))?;
        let ends = [
            linkage.stroke(min).map_err(|e| e.to_string())?,
            linkage.stroke(max).map_err(|e| e.to_string())?,
        ];
        positive("cylinder.margin", c.margin)?;
        let shortest = ends[0].min(ends[1]) - c.margin;
        positive("cylinder: shortest length minus margin", shortest)?;
        let cylinder = Cylinder {
            bore: c.bore,
            rod: c.rod,
            retracted_length: shortest,
            stroke: (ends[1] - ends[0]).abs() + 2.0 * c.margin,
            dead_volume_cap: c.dead_volume_cap,
            dead_volume_rod: c.dead_volume_rod,
            bulk_modulus: c.bulk_modulus,
            rod_modulus: self.spec.steel.e,
            rod_length_retracted: shortest,
        };
        let k = cylinder
            .stiffness((d - h).norm())
            .map_err(|e| e.to_string())?
            .total;
        let pid = CYLINDER_PROPERTY + j as u32;
        self.property(
            pid,
            PropertyKind::Bush(Pbush {
                k: [Some(k), None, None, None, None, None],
                ..Default::default()
            }),
        );
        let eid = CYLINDER_BASE + j as u32;
        self.asm
            .model
            .elements
            .insert(crate::model::Element {
                id: eid,
                kind: ElementKind::Bush(BushElement {
                    pid,
                    ga: p_base,
                    gb: Some(head),
                    orientation: Some(Orientation::Vector([0.0, 1.0, 0.0])),
                    cid: None,
                    s: None,
                    ocid: None,
                    s_offset: [None; 3],
                }),
            })
            .map_err(|_| "duplicate cylinder element")?;
        positive("cylinder.mass", c.mass)?;
        self.asm.mass(p_base, c.mass / 2.0);
        self.asm.mass(head, c.mass / 2.0);
        Ok(JointOut {
            name: boom.name.clone(),
            parent: pname.clone(),
            hinge: [p_pin, c_pin],
            points,
            six_bar_bodies,
            cylinder,
            min_deg: boom.min_deg,
            max_deg: boom.max_deg,
        })
    }

    /// A revolute pin: `dependent` follows `independent` in every component but the rotation
    /// about the pin, axis 3 of its CD system `cid`.
    fn pin(&mut self, cid: u32, independent: u32, dependent: u32) {
        if let Some(n) = self.asm.model.nodes.get_mut(dependent) {
            n.cd = cid;
        }
        self.asm
            .rigid(independent, Components(0b1_1111), vec![dependent]);
    }

    /// The pipe along a boom's top plate, from 0.5 m after the root to 0.3 m before the tip.
    fn boom_pipe(&mut self, body: usize, part: &BoxPart) -> Result<(), String> {
        let p = self.spec.pipe.as_ref().expect("called with a pipe");
        let at = |x: f64| {
            let t = x / part.length;
            let h = part.heights[0] + t * (part.heights[part.heights.len() - 1] - part.heights[0]);
            part.from + part.axis.as_ref() * x + part.up.as_ref() * (h / 2.0)
        };
        let (s0, s1) = (
            0.5f64.min(part.length / 4.0),
            part.length - 0.3f64.min(part.length / 4.0),
        );
        let up = part.up.into_inner() * p.clearance;
        self.pipe_run(body, part, at(s0) + up, at(s1) + up, |q| {
            at((q - part.from).dot(&part.axis))
        })
    }

    /// A straight pipe run of body `b` from `a` to `z`, clamped every `clamp_spacing` (and at both
    /// ends) to `host` at `base(pipe point)`, with one free node between clamps.
    fn pipe_run(
        &mut self,
        b: usize,
        host: &BoxPart,
        a: Vector3<f64>,
        z: Vector3<f64>,
        base: impl Fn(Vector3<f64>) -> Vector3<f64>,
    ) -> Result<(), String> {
        let p = self.spec.pipe.clone().expect("called with a pipe");
        positive("pipe.clamp_spacing", p.clamp_spacing)?;
        let bays = (((z - a).norm() / p.clamp_spacing).round() as usize).max(1);
        let mut previous = None;
        for k in 0..=2 * bays {
            let q = a + (z - a) * (k as f64 / (2 * bays) as f64);
            let n = self.asm.node(q);
            if let Some(prev) = previous {
                self.asm.bar(b, PIPE_PROPERTY, prev, n)?;
            }
            if k % 2 == 0 {
                let foot = host.attach(&mut self.asm, b, base(q))?;
                self.asm.element(
                    b,
                    ElementKind::Bush(BushElement {
                        pid: SLEEVE_PROPERTY,
                        ga: foot,
                        gb: Some(n),
                        orientation: Some(Orientation::Vector(side_vector(
                            q - self.asm.position(foot),
                        ))),
                        cid: None,
                        s: None,
                        ocid: None,
                        s_offset: [None; 3],
                    }),
                )?;
                let s = &p.sleeve;
                self.asm.mass(
                    n,
                    s.rho * std::f64::consts::PI * p.outer_diameter * s.length * s.thickness,
                );
                self.clamps.push(n);
            }
            self.pipe_nodes.push(n);
            previous = Some(n);
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), String> {
        let m = &mut self.asm.model;
        m.eigrls
            .insert(Eigrl {
                id: 1,
                nd: Some(self.spec.modes),
                ..Default::default()
            })
            .map_err(|_| "duplicate EIGRL")?;
        if self.spec.coupled_mass {
            m.params.push(Param {
                name: "COUPMASS".into(),
                values: vec![Value::Int(1)],
            });
        }
        m.case_control = vec!["SPC = 1".into(), "METHOD = 1".into()];
        m.executive = vec!["SOL 103".into(), "CEND".into()];
        Ok(())
    }

    fn boom_toml(&self, joints: &[JointOut], tip: u32) -> String {
        let f = |x: f64| format!("{x:?}");
        let p2 = |p: Vector2<f64>| format!("[{}, {}]", f(p.x), f(p.y));
        let list = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        let mut t = String::from(
            "# Written by `boomdyn generate` with the deck beside it; regenerate rather than edit.\n",
        );
        for (name, range) in self.asm.element_ranges() {
            let _ = write!(t, "\n[[bodies]]\nname = \"{name}\"\n");
            if let Some([a, z]) = range {
                let _ = writeln!(t, "element_ranges = [[{a}, {z}]]");
            }
        }
        for (j, o) in joints.iter().enumerate() {
            let c = &o.cylinder;
            let linkage = match &o.points {
                LinkagePoints::Direct { e, d, h } => format!(
                    "kind = \"direct\", E = {}, D = {}, H = {}",
                    p2(*e),
                    p2(*d),
                    p2(*h)
                ),
                LinkagePoints::SixBar { e, d, f, g, i, h } => format!(
                    "kind = \"six_bar\", E = {}, D = {}, F = {}, G = {}, I = {}, H = {}",
                    p2(*e),
                    p2(*d),
                    p2(*f),
                    p2(*g),
                    p2(*i),
                    p2(*h)
                ),
            };
            let bodies = o.six_bar_bodies.as_ref().map_or(String::new(), |[l, r]| {
                format!("link_body = \"{l}\"\nrocker_body = \"{r}\"\n")
            });
            let _ = write!(
                t,
                "\n[[joints]]\nname = \"{}\"\nparent = \"{}\"\nchild = \"{}\"\nhinge = [{}, {}]\n\
                 axis = [0.0, 1.0, 0.0]\n\
                 linkage = {{ {linkage} }}\n{bodies}\
                 cylinder = {{ element = {}, bore = {}, rod = {}, retracted_length = {}, stroke = {}, \
                 bulk_modulus = {}, dead_volume_cap = {}, dead_volume_rod = {}, rod_modulus = {} }}\n\
                 min_deg = {}\nmax_deg = {}\n",
                o.name,
                o.parent,
                o.name,
                o.hinge[0],
                o.hinge[1],
                CYLINDER_BASE + j as u32,
                f(c.bore),
                f(c.rod),
                f(c.retracted_length),
                f(c.stroke),
                f(c.bulk_modulus),
                f(c.dead_volume_cap),
                f(c.dead_volume_rod),
                f(c.rod_modulus),
                f(o.min_deg),
                f(o.max_deg),
            );
        }
        if let (Some(s), Some(c)) = (&self.spec.slew, &self.spec.chassis) {
            let centre = v3(c.slewing_ring.from);
            let _ = write!(
                t,
                "\n[slew]\naxis = [0.0, 0.0, 1.0]\ncentre = [{}, {}, {}]\nmin_deg = {}\nmax_deg = {}\nbody = \"turntable\"\n",
                f(centre.x),
                f(centre.y),
                f(centre.z),
                f(s.min_deg),
                f(s.max_deg)
            );
        }
        let _ = write!(t, "\n[points]\ntip = {tip}\n");
        if let (Some(p), Some(&outlet)) = (&self.spec.pipe, self.pipe_nodes.last()) {
            let _ = writeln!(t, "outlet = {outlet}");
            let _ = write!(
                t,
                "\n[pipe]\nnodes = [{}]\nradius = {}\nclamps = [{}]\n",
                list(&self.pipe_nodes),
                f(p.outer_diameter / 2.0 - p.wall),
                list(&self.clamps)
            );
        }
        for (name, p) in &self.spec.postures {
            let _ = write!(t, "\n[postures.{name}]\nslew = {}\n", f(p.slew));
            for (key, v) in [
                ("absolute", &p.absolute),
                ("relative", &p.relative),
                ("strokes", &p.strokes),
            ] {
                if let Some(v) = v {
                    let v: Vec<String> = v.iter().map(|&x| f(x)).collect();
                    let _ = writeln!(t, "{key} = [{}]", v.join(", "));
                }
            }
        }
        t
    }
}

/// Wall and bore areas of the pipe.
fn pipe_areas(p: &PipeSpec) -> (f64, f64) {
    let q = std::f64::consts::FRAC_PI_4;
    let d_i = p.outer_diameter - 2.0 * p.wall;
    (q * (p.outer_diameter.powi(2) - d_i * d_i), q * d_i * d_i)
}

/// CBUSH stiffness of a clamp's rubber sleeve (docs/theory.md, "Clamp sleeves"): a layer of
/// thickness t and length l round a pipe of diameter d. Radially (K1 along the bracket, K3
/// sideways) the layer is loaded in compression over the projected area d·l, axially (K2) in
/// shear over the whole bond π·d·l; the rotations follow from the radial stiffness at the
/// sleeve's half length (bending) and the shear at the pipe radius (torsion).
fn sleeve_stiffness(p: &PipeSpec) -> [f64; 6] {
    let s = &p.sleeve;
    let d = p.outer_diameter;
    let radial = s.e * d * s.length / s.thickness;
    let g = s.e / (2.0 * (1.0 + s.nu));
    let axial = g * std::f64::consts::PI * d * s.length / s.thickness;
    let bending = radial * (s.length / 2.0).powi(2);
    let torsion = axial * (d / 2.0).powi(2);
    [radial, axial, radial, bending, torsion, bending]
}
