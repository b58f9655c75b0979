//! From model cards to element matrices: resolves properties, materials, orientation vectors,
//! offsets and coordinate systems into the inputs of each element routine.

use super::beam::{beam_matrices, line_frame, pbarl_section, BeamGeometry, BeamSection, LineCard};
use super::dofs::AssemblyError;
use super::laminate::{laminate, PlyData, PlyMaterial};
use super::mass::{conm1, conm2, scalar_mass};
use super::rod::rod_matrices;
use super::shell::{quad4_matrices, tria3_matrices, MaterialAxis, PshellMaterials, ShellSection};
use super::solid::{
    hex8_matrices, penta6_matrices, tetra10_matrices, tetra4_matrices, HexIntegration,
};
use super::spring::{bush_matrices, scalar_spring};
use super::{ElementMatrices, Isotropic, MassKind, Vec3};
use crate::model::element::{
    LineElement, LineShape, Orientation, ScalarConnection, ShellElement, ShellOrientation,
    SolidElement, SolidShape,
};
use crate::model::property::Pcomp;
use crate::model::{Element, ElementKind, Model, PropertyKind, Value};
use nalgebra::{Matrix3, Matrix6};

/// One element's matrices and the grids/points they act on.
pub struct Contribution {
    /// Point ids in the order of the matrices' local node indices.
    pub nodes: Vec<u32>,
    pub matrices: ElementMatrices,
    /// Scalar elements act on components in the grid's CD frame (slot 0..6, or 0 for a scalar
    /// point); all others in the basic frame.
    pub cd_components: bool,
    /// Only mass, no stiffness (CONM2, CMASS…).
    pub mass_only: bool,
    /// The mass is a scalar matrix times the identity over each node's translations
    /// (m_ab·I₃, the solid elements'): it couples only equal components of the basic frame,
    /// whatever the element's shape or position.
    pub mass_per_component: bool,
}

fn err(e: &Element, message: impl Into<String>) -> AssemblyError {
    AssemblyError::Element {
        card: e.card_name(),
        id: e.id,
        message: message.into(),
    }
}

fn material(model: &Model, e: &Element, mid: u32) -> Result<Isotropic, AssemblyError> {
    let m = model
        .materials
        .get(mid)
        .ok_or_else(|| err(e, format!("material {mid} does not exist")))?;
    let (e_mod, g, nu) = m.elastic();
    Ok(Isotropic {
        e: e_mod,
        g,
        nu,
        rho: m.density(),
    })
}

/// Axes (columns, basic) of coordinate system `cid` at `at`, 0 being basic; `field` names the
/// card field in the error.
fn system_axes(
    model: &Model,
    e: &Element,
    field: &str,
    cid: u32,
    at: &Vec3,
) -> Result<Matrix3<f64>, AssemblyError> {
    if cid == 0 {
        return Ok(Matrix3::identity());
    }
    let c = model
        .coords
        .get(cid)
        .ok_or_else(|| err(e, format!("{field} {cid} does not exist")))?;
    Ok(c.axes_at(at).expect("resolved"))
}

fn position(model: &Model, id: u32) -> Vec3 {
    model.nodes.get(id).expect("checked by the reader").position
}

/// A vector given in grid `g`'s displacement frame, in basic.
fn in_cd(model: &Model, g: u32, v: [f64; 3]) -> Vec3 {
    let t = model.displacement_axes(g).expect("resolved");
    t * Vec3::from(v)
}

/// Element matrices of `e`, or `None` for what carries neither stiffness nor mass.
pub fn contribution(
    model: &Model,
    e: &Element,
    mass: MassKind,
) -> Result<Option<Contribution>, AssemblyError> {
    let elem = |nodes: Vec<u32>, m: Result<ElementMatrices, super::ElementError>| {
        m.map(|matrices| {
            Some(Contribution {
                nodes,
                matrices,
                cd_components: false,
                mass_only: false,
                mass_per_component: false,
            })
        })
        .map_err(|x| err(e, x.to_string()))
    };
    let prop = |pid: u32| model.properties.get(pid).map(|p| &p.kind);
    match &e.kind {
        ElementKind::Shell(s) => {
            let sec = match prop(s.pid) {
                Some(PropertyKind::Shell(p)) => shell_section(model, e, s, p)?,
                Some(PropertyKind::Composite(p)) => composite_section(model, e, s, p)?,
                _ => {
                    return Err(err(
                        e,
                        format!("property {} is not a PSHELL, PCOMP or PCOMPG", s.pid),
                    ))
                }
            };
            let x: Vec<Vec3> = s.nodes.iter().map(|&g| position(model, g)).collect();
            let m = if s.nodes.len() == 4 {
                quad4_matrices([x[0], x[1], x[2], x[3]], &sec, mass)
            } else {
                tria3_matrices([x[0], x[1], x[2]], &sec, mass)
            };
            elem(s.nodes.clone(), m)
        }
        ElementKind::Solid(s) => solid(model, e, s, mass, &elem),
        ElementKind::Line(l) => line(model, e, l, mass, &elem),
        ElementKind::Rod { pid, nodes } => {
            let Some(PropertyKind::Rod {
                mid, area, j, nsm, ..
            }) = prop(*pid)
            else {
                return Err(err(e, format!("property {pid} is not a PROD")));
            };
            let rod = RodData {
                mid: *mid,
                area: *area,
                j: *j,
                nsm: *nsm,
            };
            let mat = material(model, e, rod.mid)?;
            elem(nodes.to_vec(), rod.matrices(model, nodes, &mat, mass))
        }
        ElementKind::Conrod {
            nodes,
            mid,
            area,
            j,
            nsm,
            ..
        } => {
            let rod = RodData {
                mid: *mid,
                area: *area,
                j: *j,
                nsm: *nsm,
            };
            let mat = material(model, e, rod.mid)?;
            elem(nodes.to_vec(), rod.matrices(model, nodes, &mat, mass))
        }
        ElementKind::Bush(b) => {
            let Some(PropertyKind::Bush(p)) = prop(b.pid) else {
                return Err(err(e, format!("property {} is not a PBUSH", b.pid)));
            };
            let k = p.k.map(|v| v.unwrap_or(0.0));
            let a = position(model, b.ga);
            let bpos = b.gb.map(|g| position(model, g));
            let frame: Matrix3<f64> = match (b.cid, bpos) {
                (Some(cid), _) => system_axes(model, e, "CID", cid, &a)?.transpose(),
                (None, Some(bp)) if (bp - a).norm() > 1e-12 * a.norm().max(bp.norm()).max(1.0) => {
                    let v = match b.orientation {
                        Some(Orientation::Vector(v)) => in_cd(model, b.ga, v),
                        Some(Orientation::Node(g)) => position(model, g) - a,
                        None => {
                            return Err(err(
                                e,
                                "non-coincident CBUSH needs CID or an orientation (GO or X)",
                            ));
                        }
                    };
                    line_frame(a, bp, v).map_err(|x| err(e, x.to_string()))?
                }
                // Coincident grids (or grounded) without CID: element axes are the basic axes.
                _ => Matrix3::identity(),
            };
            let m = bush_matrices(k, frame, a, bpos, b.s.unwrap_or(0.5));
            elem(std::iter::once(b.ga).chain(b.gb).collect(), m)
        }
        ElementKind::Elas1 { pid, conn } => {
            let Some(PropertyKind::Elas { k, .. }) = prop(*pid) else {
                return Err(err(e, format!("property {pid} is not a PELAS")));
            };
            Ok(Some(scalar_element(
                conn,
                scalar_spring(*k, conn.1.is_some() && conn.0.is_some()),
                false,
            )))
        }
        ElementKind::Elas2 { k, conn, .. } => Ok(Some(scalar_element(
            conn,
            scalar_spring(*k, conn.1.is_some() && conn.0.is_some()),
            false,
        ))),
        ElementKind::Mass1 { pid, conn } => {
            let Some(PropertyKind::Mass { mass: m }) = prop(*pid) else {
                return Err(err(e, format!("property {pid} is not a PMASS")));
            };
            Ok(Some(scalar_element(
                conn,
                scalar_mass(*m, conn.1.is_some() && conn.0.is_some()),
                true,
            )))
        }
        ElementKind::Mass2 { mass: m, conn } => Ok(Some(scalar_element(
            conn,
            scalar_mass(*m, conn.1.is_some() && conn.0.is_some()),
            true,
        ))),
        ElementKind::Conm2(c) => {
            let x = position(model, c.node);
            let (offset, rot) = match c.cid {
                -1 => (Vec3::from(c.offset) - x, Matrix3::identity()),
                cid => {
                    let t = system_axes(model, e, "CID", cid as u32, &x)?;
                    (t * Vec3::from(c.offset), t)
                }
            };
            let [i11, i21, i22, i31, i32, i33] = c.inertia;
            // Inertia tensor in CID, rotated to basic: J_b = T J Tᵀ (then back to card order).
            let j = Matrix3::new(i11, -i21, -i31, -i21, i22, -i32, -i31, -i32, i33);
            let jb = rot * j * rot.transpose();
            let inertia = [
                jb[(0, 0)],
                -jb[(1, 0)],
                jb[(1, 1)],
                -jb[(2, 0)],
                -jb[(2, 1)],
                jb[(2, 2)],
            ];
            Ok(Some(Contribution {
                nodes: vec![c.node],
                matrices: conm2(c.mass, offset, inertia),
                cd_components: false,
                mass_only: true,
                mass_per_component: false,
            }))
        }
        ElementKind::Conm1 { node, cid, m } => {
            let mut mats = conm1(m);
            if *cid != 0 {
                let t = system_axes(model, e, "CID", *cid, &position(model, *node))?;
                let mut r = Matrix6::zeros();
                r.fixed_view_mut::<3, 3>(0, 0).copy_from(&t);
                r.fixed_view_mut::<3, 3>(3, 3).copy_from(&t);
                let rd = nalgebra::DMatrix::from_iterator(6, 6, r.iter().copied());
                mats.m = &rd * &mats.m * rd.transpose();
            }
            Ok(Some(Contribution {
                nodes: vec![*node],
                matrices: mats,
                cd_components: false,
                mass_only: true,
                mass_per_component: false,
            }))
        }
        ElementKind::Rbe2 { .. } | ElementKind::Rbar { .. } | ElementKind::Rbe3 { .. } => Ok(None),
    }
}

/// Axial/torsion data a CROD takes from its PROD and a CONROD carries itself.
struct RodData {
    mid: u32,
    area: f64,
    j: Option<f64>,
    nsm: Option<f64>,
}

impl RodData {
    fn matrices(
        &self,
        model: &Model,
        nodes: &[u32; 2],
        mat: &Isotropic,
        mass: MassKind,
    ) -> Result<ElementMatrices, super::ElementError> {
        rod_matrices(
            position(model, nodes[0]),
            position(model, nodes[1]),
            self.area,
            self.j.unwrap_or(0.0),
            self.nsm.unwrap_or(0.0),
            mat,
            mass,
        )
    }
}

/// A scalar spring or mass between one or two (point, component) pairs.
fn scalar_element(
    conn: &ScalarConnection,
    m: nalgebra::DMatrix<f64>,
    is_mass: bool,
) -> Contribution {
    let ends: Vec<_> = conn.dofs().collect();
    let dofs = ends
        .iter()
        .enumerate()
        .map(|(i, d)| (i, d.component.saturating_sub(1)))
        .collect();
    let zero = nalgebra::DMatrix::zeros(m.nrows(), m.ncols());
    let (k, mm) = if is_mass { (zero, m) } else { (m, zero) };
    Contribution {
        nodes: ends.iter().map(|d| d.node).collect(),
        matrices: ElementMatrices { dofs, k, m: mm },
        cd_components: true,
        mass_only: is_mass,
        mass_per_component: false,
    }
}

fn shell_section(
    model: &Model,
    e: &Element,
    s: &ShellElement,
    p: &crate::model::property::Pshell,
) -> Result<ShellSection, AssemblyError> {
    let mat = |mid: Option<u32>| mid.map(|m| material(model, e, m)).transpose();
    let t = p.t.unwrap_or(0.0);
    let corners = s.nodes.len();
    let corner_t = if s.thickness[..corners].iter().any(Option::is_some) {
        let relative = s.tflag == Some(1);
        let mut ct = [t; 4];
        for (c, v) in ct.iter_mut().zip(&s.thickness).take(corners) {
            *c = match v {
                Some(v) if relative => v * t,
                Some(v) => *v,
                None => t,
            };
        }
        Some(ct)
    } else {
        None
    };
    if t <= 0.0 && corner_t.is_none() {
        return Err(err(
            e,
            "PSHELL has no thickness T and the element gives none",
        ));
    }
    let mid2 = p.mid2.filter(|&m| m > 0).map(|m| m as u32);
    if p.mid2 == Some(-1) {
        return Err(err(e, "PSHELL MID2 = -1 (plane strain) is not supported"));
    }
    if let Some(m4) = p.mid4.filter(|&m4| Some(m4) == p.mid1 || Some(m4) == mid2) {
        return Err(err(
            e,
            format!("PSHELL MID4 = {m4} may not be MID1 or MID2 (QRG PSHELL)"),
        ));
    }
    let materials = PshellMaterials {
        membrane: mat(p.mid1)?,
        bending: mat(mid2)?,
        bending_ratio: p.bending_ratio.unwrap_or(1.0),
        shear: mat(p.mid3)?,
        shear_ratio: p.shear_ratio.unwrap_or(5.0 / 6.0),
        coupling: mat(p.mid4)?,
    };
    ShellSection::pshell(
        t,
        corner_t,
        &materials,
        p.nsm.unwrap_or(0.0),
        s.zoffs.unwrap_or(0.0),
    )
    .map_err(|x| err(e, x.to_string()))
}

/// A PCOMP or PCOMPG section: the laminate of its MAT1 or MAT8 plies, laid from the element's
/// material axis (THETA from the G1→G2 edge, or MCID).
fn composite_section(
    model: &Model,
    e: &Element,
    s: &ShellElement,
    p: &Pcomp,
) -> Result<ShellSection, AssemblyError> {
    if s.thickness.iter().any(Option::is_some) {
        return Err(err(
            e,
            "grid-point thicknesses T1..T4 with a PCOMP are not supported (the laminate fixes the thickness)",
        ));
    }
    let plies = p
        .plies
        .iter()
        .map(|ply| {
            let material = match model.ply_materials.get(ply.mid) {
                Some(m8) => PlyMaterial::Orthotropic {
                    e1: m8.e1,
                    e2: m8.e2,
                    nu12: m8.nu12,
                    g12: m8.g12.unwrap_or(0.0),
                    g1z: m8.g1z.filter(|&g| g != 0.0),
                    g2z: m8.g2z.filter(|&g| g != 0.0),
                    rho: m8.rho.unwrap_or(0.0),
                },
                None => PlyMaterial::Isotropic(material(model, e, ply.mid)?),
            };
            Ok(PlyData {
                material,
                t: ply.t,
                theta: ply.theta,
            })
        })
        .collect::<Result<Vec<_>, AssemblyError>>()?;
    let l = laminate(&plies, p.lam, p.z0).map_err(|x| err(e, x.to_string()))?;
    let axis = match s.orientation {
        None => MaterialAxis::FromFirstEdge(0.0),
        Some(ShellOrientation::Theta(theta)) => MaterialAxis::FromFirstEdge(theta),
        Some(ShellOrientation::Mcid(cid)) => {
            let centroid =
                s.nodes.iter().map(|&g| position(model, g)).sum::<Vec3>() / s.nodes.len() as f64;
            let axes = system_axes(model, e, "MCID", cid, &centroid)?;
            MaterialAxis::Direction(axes.column(0).into_owned())
        }
    };
    Ok(ShellSection::laminate(
        &l,
        p.nsm.unwrap_or(0.0),
        s.zoffs.unwrap_or(0.0),
        axis,
    ))
}

fn solid(
    model: &Model,
    e: &Element,
    s: &SolidElement,
    mass: MassKind,
    elem: &dyn Fn(
        Vec<u32>,
        Result<ElementMatrices, super::ElementError>,
    ) -> Result<Option<Contribution>, AssemblyError>,
) -> Result<Option<Contribution>, AssemblyError> {
    let Some(PropertyKind::Solid(p)) = model.properties.get(s.pid).map(|p| &p.kind) else {
        return Err(err(e, format!("property {} is not a PSOLID", s.pid)));
    };
    let mat = material(model, e, p.mid)?;
    let corners = s.corners();
    let midside = s.nodes.iter().skip(corners).any(|&g| g != 0);
    let x: Vec<Vec3> = s
        .nodes
        .iter()
        .map(|&g| {
            if g == 0 {
                Vec3::zeros()
            } else {
                position(model, g)
            }
        })
        .collect();
    let m = match (s.shape, midside) {
        (SolidShape::Hexa, false) => {
            let integ = match &p.isop {
                Some(Value::Text(t)) if t.eq_ignore_ascii_case("FULL") => HexIntegration::Full2x2x2,
                _ => HexIntegration::IncompatibleModes,
            };
            hex8_matrices(std::array::from_fn(|i| x[i]), &mat, integ, mass)
        }
        (SolidShape::Penta, false) => penta6_matrices(std::array::from_fn(|i| x[i]), &mat, mass),
        (SolidShape::Tetra, false) => tetra4_matrices(std::array::from_fn(|i| x[i]), &mat, mass),
        (SolidShape::Tetra, true) if s.nodes.iter().all(|&g| g != 0) && s.nodes.len() == 10 => {
            tetra10_matrices(std::array::from_fn(|i| x[i]), &mat, mass)
        }
        _ => {
            return Err(err(
                e,
                "quadratic CHEXA/CPENTA and partial mid-side nodes are not supported",
            ))
        }
    };
    let solid = elem(s.nodes.clone(), m)?.map(|c| Contribution {
        mass_per_component: true,
        ..c
    });
    Ok(solid)
}

fn line(
    model: &Model,
    e: &Element,
    l: &LineElement,
    mass: MassKind,
    elem: &dyn Fn(
        Vec<u32>,
        Result<ElementMatrices, super::ElementError>,
    ) -> Result<Option<Contribution>, AssemblyError>,
) -> Result<Option<Contribution>, AssemblyError> {
    let section = match model.properties.get(l.pid).map(|p| &p.kind) {
        Some(PropertyKind::Bar(p)) => BeamSection {
            area: p.area,
            i1: p.i1,
            i2: p.i2,
            i12: p.i12,
            j: p.j,
            k1: p.k1,
            k2: p.k2,
            nsm: p.nsm,
        },
        Some(PropertyKind::Beam(p)) => {
            // PBEAM: K1 = K2 = 1.0 by default (shear area = A), unlike PBAR.
            let (k1, k2) = p.shear_factors();
            BeamSection {
                area: p.area,
                i1: p.i1,
                i2: p.i2,
                i12: p.i12,
                j: p.j,
                k1: Some(k1),
                k2: Some(k2),
                nsm: p.nsm,
            }
        }
        Some(PropertyKind::BarLibrary(p) | PropertyKind::BeamLibrary(p)) => {
            let mut s = pbarl_section(&p.section, &p.dims).map_err(|x| err(e, x.to_string()))?;
            s.nsm = p.nsm.unwrap_or(0.0);
            s
        }
        _ => {
            return Err(err(
                e,
                format!("property {} is not a bar or beam property", l.pid),
            ))
        }
    };
    let mid = model.properties.get(l.pid).expect("checked").materials()[0];
    let mat = material(model, e, mid)?;
    // OFFT: orientation vector and offsets in the grids' displacement frames ("GGG", default)
    // or in basic ("B"); CBEAM's BIT (a real) leaves the default.
    let offt = match &l.offt {
        Some(Value::Text(t)) if l.shape == LineShape::Bar || t.len() == 3 => t.to_ascii_uppercase(),
        _ => "GGG".to_string(),
    };
    let offt: Vec<char> = offt.chars().collect();
    if offt.len() != 3 || offt.iter().any(|c| !matches!(c, 'G' | 'B')) {
        return Err(err(
            e,
            format!(
                "OFFT {} is not supported (G and B forms are)",
                offt.iter().collect::<String>()
            ),
        ));
    }
    let frame_vec = |c: char, g: u32, v: [f64; 3]| {
        if c == 'G' {
            in_cd(model, g, v)
        } else {
            Vec3::from(v)
        }
    };
    let a = position(model, l.ga);
    let b = position(model, l.gb);
    let v = match l.orientation {
        Some(Orientation::Vector(v)) => frame_vec(offt[0], l.ga, v),
        Some(Orientation::Node(g)) => position(model, g) - a,
        None => {
            return Err(err(
                e,
                "no orientation vector (X1-X3 or G0); BAROR/BEAMOR are not supported",
            ))
        }
    };
    let geom = BeamGeometry {
        card: match l.shape {
            LineShape::Bar => LineCard::Bar,
            LineShape::Beam => LineCard::Beam,
        },
        a,
        b,
        v,
        offset_a: frame_vec(offt[1], l.ga, l.wa),
        offset_b: frame_vec(offt[2], l.gb, l.wb),
        pin_a: l.pa.0,
        pin_b: l.pb.0,
    };
    elem(vec![l.ga, l.gb], beam_matrices(&geom, &section, &mat, mass))
}
