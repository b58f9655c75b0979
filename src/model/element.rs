//! Elements, scalar elements, concentrated masses and rigid elements. They share Nastran's
//! element id space, so they live in one table.

use super::ids::HasId;
use super::node::Components;
use super::value::Value;

/// A grid (component 1..6) or scalar point (component 0) that a scalar element connects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalarDof {
    pub node: u32,
    pub component: u8,
}

/// The one or two ends of a scalar element; a missing end is ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalarConnection(pub Option<ScalarDof>, pub Option<ScalarDof>);

impl ScalarConnection {
    pub fn dofs(&self) -> impl Iterator<Item = ScalarDof> {
        self.0.into_iter().chain(self.1)
    }
}

/// Orientation of a line element: vector (X1, X2, X3) or a grid G0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    Vector([f64; 3]),
    Node(u32),
}

/// Shell material orientation: angle THETA (degrees) or coordinate system MCID.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShellOrientation {
    Theta(f64),
    Mcid(u32),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellShape {
    Quad4,
    Tria3,
}

/// CQUAD4 / CTRIA3.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellElement {
    pub shape: ShellShape,
    pub pid: u32,
    pub nodes: Vec<u32>,
    pub orientation: Option<ShellOrientation>,
    pub zoffs: Option<f64>,
    pub tflag: Option<i64>,
    /// Corner thicknesses T1..T4 (blank = the property's T).
    pub thickness: [Option<f64>; 4],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolidShape {
    Hexa,
    Penta,
    Tetra,
}

/// CHEXA / CPENTA / CTETRA. Mid-side grids left blank are stored as 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidElement {
    pub shape: SolidShape,
    pub pid: u32,
    pub nodes: Vec<u32>,
}

impl SolidElement {
    /// Number of corner nodes of the shape.
    pub fn corners(&self) -> usize {
        match self.shape {
            SolidShape::Hexa => 8,
            SolidShape::Penta => 6,
            SolidShape::Tetra => 4,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineShape {
    Bar,
    Beam,
}

/// CBAR / CBEAM.
#[derive(Debug, Clone, PartialEq)]
pub struct LineElement {
    pub shape: LineShape,
    pub pid: u32,
    pub ga: u32,
    pub gb: u32,
    pub orientation: Option<Orientation>,
    /// CBAR OFFT ("GGG" when blank); CBEAM puts OFFT or BIT in the same field.
    pub offt: Option<Value>,
    pub pa: Components,
    pub pb: Components,
    pub wa: [f64; 3],
    pub wb: [f64; 3],
    /// CBEAM warping scalar points.
    pub sa: Option<u32>,
    pub sb: Option<u32>,
}

/// CBUSH.
#[derive(Debug, Clone, PartialEq)]
pub struct BushElement {
    pub pid: u32,
    pub ga: u32,
    pub gb: Option<u32>,
    pub orientation: Option<Orientation>,
    /// CID: `Some(0)` is the basic system, `None` means axes from GA→GB or the orientation.
    pub cid: Option<u32>,
    pub s: Option<f64>,
    pub ocid: Option<i64>,
    pub s_offset: [Option<f64>; 3],
}

/// CONM2.
#[derive(Debug, Clone, PartialEq)]
pub struct Conm2 {
    pub node: u32,
    /// -1: `offset` is the absolute position of the centre of gravity in the basic system.
    pub cid: i64,
    pub mass: f64,
    pub offset: [f64; 3],
    /// I11, I21, I22, I31, I32, I33 about the centre of gravity.
    pub inertia: [f64; 6],
}

/// RBE3 weight group: weight, components, grids.
#[derive(Debug, Clone, PartialEq)]
pub struct Rbe3Weight {
    pub weight: f64,
    pub components: Components,
    pub nodes: Vec<u32>,
}

/// Every element-id card the reader knows.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    Shell(ShellElement),
    Solid(SolidElement),
    Line(LineElement),
    Rod {
        pid: u32,
        nodes: [u32; 2],
    },
    Conrod {
        nodes: [u32; 2],
        mid: u32,
        area: f64,
        j: Option<f64>,
        c: Option<f64>,
        nsm: Option<f64>,
    },
    Bush(BushElement),
    Elas1 {
        pid: u32,
        conn: ScalarConnection,
    },
    Elas2 {
        k: f64,
        conn: ScalarConnection,
        ge: Option<f64>,
        s: Option<f64>,
    },
    Mass1 {
        pid: u32,
        conn: ScalarConnection,
    },
    Mass2 {
        mass: f64,
        conn: ScalarConnection,
    },
    Conm2(Conm2),
    /// CONM1: lower triangle M11, M21, M22, …, M66 of the 6×6 mass matrix in system `cid`.
    Conm1 {
        node: u32,
        cid: u32,
        m: [f64; 21],
    },
    Rbe2 {
        gn: u32,
        cm: Components,
        gm: Vec<u32>,
        alpha: Option<f64>,
    },
    Rbar {
        ga: u32,
        gb: u32,
        cna: Components,
        cnb: Components,
        cma: Components,
        cmb: Components,
        alpha: Option<f64>,
    },
    Rbe3 {
        refgrid: u32,
        refc: Components,
        weights: Vec<Rbe3Weight>,
        um: Vec<(u32, Components)>,
        alpha: Option<f64>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub id: u32,
    pub kind: ElementKind,
}

impl HasId for Element {
    fn id(&self) -> u32 {
        self.id
    }
}

impl Element {
    /// The bulk-data card name.
    pub fn card_name(&self) -> &'static str {
        match &self.kind {
            ElementKind::Shell(s) => match s.shape {
                ShellShape::Quad4 => "CQUAD4",
                ShellShape::Tria3 => "CTRIA3",
            },
            ElementKind::Solid(s) => match s.shape {
                SolidShape::Hexa => "CHEXA",
                SolidShape::Penta => "CPENTA",
                SolidShape::Tetra => "CTETRA",
            },
            ElementKind::Line(l) => match l.shape {
                LineShape::Bar => "CBAR",
                LineShape::Beam => "CBEAM",
            },
            ElementKind::Rod { .. } => "CROD",
            ElementKind::Conrod { .. } => "CONROD",
            ElementKind::Bush(_) => "CBUSH",
            ElementKind::Elas1 { .. } => "CELAS1",
            ElementKind::Elas2 { .. } => "CELAS2",
            ElementKind::Mass1 { .. } => "CMASS1",
            ElementKind::Mass2 { .. } => "CMASS2",
            ElementKind::Conm2(_) => "CONM2",
            ElementKind::Conm1 { .. } => "CONM1",
            ElementKind::Rbe2 { .. } => "RBE2",
            ElementKind::Rbar { .. } => "RBAR",
            ElementKind::Rbe3 { .. } => "RBE3",
        }
    }

    /// Property id, for the elements that have one.
    pub fn pid(&self) -> Option<u32> {
        match &self.kind {
            ElementKind::Shell(s) => Some(s.pid),
            ElementKind::Solid(s) => Some(s.pid),
            ElementKind::Line(l) => Some(l.pid),
            ElementKind::Bush(b) => Some(b.pid),
            ElementKind::Rod { pid, .. }
            | ElementKind::Elas1 { pid, .. }
            | ElementKind::Mass1 { pid, .. } => Some(*pid),
            _ => None,
        }
    }

    /// Every grid or scalar point the element references (including orientation grids).
    pub fn nodes(&self) -> Vec<u32> {
        let mut out = Vec::new();
        match &self.kind {
            ElementKind::Shell(s) => out.extend(&s.nodes),
            ElementKind::Solid(s) => out.extend(s.nodes.iter().filter(|&&n| n != 0)),
            ElementKind::Line(l) => {
                out.extend([l.ga, l.gb]);
                if let Some(Orientation::Node(g)) = l.orientation {
                    out.push(g);
                }
            }
            ElementKind::Rod { nodes, .. } | ElementKind::Conrod { nodes, .. } => out.extend(nodes),
            ElementKind::Bush(b) => {
                out.push(b.ga);
                out.extend(b.gb);
                if let Some(Orientation::Node(g)) = b.orientation {
                    out.push(g);
                }
            }
            ElementKind::Elas1 { conn, .. }
            | ElementKind::Elas2 { conn, .. }
            | ElementKind::Mass1 { conn, .. }
            | ElementKind::Mass2 { conn, .. } => out.extend(conn.dofs().map(|d| d.node)),
            ElementKind::Conm2(c) => out.push(c.node),
            ElementKind::Conm1 { node, .. } => out.push(*node),
            ElementKind::Rbe2 { gn, gm, .. } => {
                out.push(*gn);
                out.extend(gm);
            }
            ElementKind::Rbar { ga, gb, .. } => out.extend([*ga, *gb]),
            ElementKind::Rbe3 {
                refgrid,
                weights,
                um,
                ..
            } => {
                out.push(*refgrid);
                out.extend(weights.iter().flat_map(|w| w.nodes.iter().copied()));
                out.extend(um.iter().map(|u| u.0));
            }
        }
        out
    }

    /// Which id space the element lives in.
    pub fn table(&self) -> ElementTable {
        match self.kind {
            ElementKind::Rbe2 { .. } | ElementKind::Rbar { .. } | ElementKind::Rbe3 { .. } => {
                ElementTable::Rigid
            }
            ElementKind::Conm2(_)
            | ElementKind::Conm1 { .. }
            | ElementKind::Mass1 { .. }
            | ElementKind::Mass2 { .. } => ElementTable::Mass,
            _ => ElementTable::Structural,
        }
    }
}

/// Nastran keeps three element id spaces: structural elements (with scalar springs),
/// concentrated and scalar masses, and rigid elements. A CBAR and a CONM2 may share an id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ElementTable {
    Structural,
    Mass,
    Rigid,
}
