//! Resolving coordinate systems and grid positions to the basic frame.

use super::coord::{CoordDef, Frame};
use super::Model;
use nalgebra::{Matrix3, Vector3};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("coordinate system {id} references {what} {missing}, which does not exist")]
    MissingReference {
        id: u32,
        what: &'static str,
        missing: u32,
    },
    #[error("coordinate system {id}: its three defining points are coincident or collinear")]
    Degenerate { id: u32 },
    #[error("coordinate systems {ids:?} reference each other in a cycle")]
    Cycle { ids: Vec<u32> },
    #[error("GRID {node} references coordinate system {cid}, which does not exist")]
    NodeMissingCoord { node: u32, cid: u32 },
}

impl Model {
    /// Resolves every coordinate system (CORD2x relative to others, CORD1x through grids) and
    /// every grid's basic position. Order-independent: systems are resolved as soon as what
    /// they reference is.
    pub fn resolve_geometry(&mut self) -> Result<(), GeometryError> {
        for c in self.coords.iter_mut() {
            c.frame = None;
        }
        loop {
            let mut progress = false;
            let mut pending = Vec::new();
            for i in 0..self.coords.len() {
                let c = &self.coords.as_slice()[i];
                if c.frame.is_some() {
                    continue;
                }
                let points = match &c.def {
                    CoordDef::Points { rid, a, b, c: cp } => {
                        if *rid == 0 {
                            Some([Vector3::from(*a), Vector3::from(*b), Vector3::from(*cp)])
                        } else {
                            let r =
                                self.coords
                                    .get(*rid)
                                    .ok_or(GeometryError::MissingReference {
                                        id: c.id,
                                        what: "coordinate system",
                                        missing: *rid,
                                    })?;
                            match (r.to_global(*a), r.to_global(*b), r.to_global(*cp)) {
                                (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                                _ => None,
                            }
                        }
                    }
                    CoordDef::Grids { g1, g2, g3 } => {
                        let mut pts = [Vector3::zeros(); 3];
                        let mut ready = true;
                        for (p, g) in pts.iter_mut().zip([g1, g2, g3]) {
                            match self.node_position_if_ready(*g, c.id)? {
                                Some(x) => *p = x,
                                None => ready = false,
                            }
                        }
                        ready.then_some(pts)
                    }
                };
                match points {
                    Some([a, b, cc]) => {
                        let id = c.id;
                        let frame =
                            Frame::from_points(a, b, cc).ok_or(GeometryError::Degenerate { id })?;
                        self.coords.at_mut(i).frame = Some(frame);
                        progress = true;
                    }
                    None => pending.push(c.id),
                }
            }
            if pending.is_empty() {
                break;
            }
            if !progress {
                return Err(GeometryError::Cycle { ids: pending });
            }
        }
        let positions = self
            .nodes
            .iter()
            .map(|n| {
                self.point_to_basic(n.cp, n.x)
                    .ok_or(GeometryError::NodeMissingCoord {
                        node: n.id,
                        cid: n.cp,
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (n, p) in self.nodes.iter_mut().zip(positions) {
            n.position = p;
        }
        Ok(())
    }

    /// Basic position of a point given in system `cid` (0 = basic); `None` if unknown or unresolved.
    pub fn point_to_basic(&self, cid: u32, x: [f64; 3]) -> Option<Vector3<f64>> {
        if cid == 0 {
            return Some(Vector3::from(x));
        }
        self.coords.get(cid)?.to_global(x)
    }

    /// Directions (columns, basic frame) of a node's displacement components 1-3 (and 4-6).
    pub fn displacement_axes(&self, node: u32) -> Option<Matrix3<f64>> {
        let n = self.nodes.get(node)?;
        if n.cd == 0 {
            return Some(Matrix3::identity());
        }
        self.coords.get(n.cd)?.axes_at(&n.position)
    }

    /// A grid's basic position while systems are being resolved: `Ok(None)` if its CP is not yet resolved.
    fn node_position_if_ready(
        &self,
        g: u32,
        for_coord: u32,
    ) -> Result<Option<Vector3<f64>>, GeometryError> {
        let n = self.nodes.get(g).ok_or(GeometryError::MissingReference {
            id: for_coord,
            what: "GRID",
            missing: g,
        })?;
        if n.cp == 0 {
            return Ok(Some(Vector3::from(n.x)));
        }
        let c = self
            .coords
            .get(n.cp)
            .ok_or(GeometryError::NodeMissingCoord { node: g, cid: n.cp })?;
        Ok(c.to_global(n.x))
    }
}

#[cfg(test)]
mod tests {
    use super::super::coord::{CoordKind, CoordSys};
    use super::super::node::Node;
    use super::*;
    use approx::assert_relative_eq;

    fn cord2(
        id: u32,
        kind: CoordKind,
        rid: u32,
        a: [f64; 3],
        b: [f64; 3],
        c: [f64; 3],
    ) -> CoordSys {
        CoordSys {
            id,
            kind,
            def: CoordDef::Points { rid, a, b, c },
            frame: None,
        }
    }

    #[test]
    fn chained_systems_resolve_in_any_order() {
        let mut m = Model::default();
        // System 2 is defined in system 1, which is listed after it.
        m.coords
            .insert(cord2(
                2,
                CoordKind::Cylindrical,
                1,
                [0.0; 3],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 0.0],
            ))
            .unwrap();
        m.coords
            .insert(cord2(
                1,
                CoordKind::Rectangular,
                0,
                [10.0, 0.0, 0.0],
                [10.0, 0.0, 1.0],
                [11.0, 0.0, 0.0],
            ))
            .unwrap();
        let mut n = Node::basic(5, [2.0, 90.0, 3.0]);
        n.cp = 2;
        m.nodes.insert(n).unwrap();
        m.resolve_geometry().unwrap();
        assert_relative_eq!(
            m.nodes.get(5).unwrap().position,
            Vector3::new(10.0, 2.0, 3.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn cord1_through_grids_and_cycles_are_reported() {
        let mut m = Model::default();
        for (id, x) in [
            (1, [0.0, 0.0, 0.0]),
            (2, [0.0, 0.0, 2.0]),
            (3, [0.0, 3.0, 0.0]),
        ] {
            m.nodes.insert(Node::basic(id, x)).unwrap();
        }
        m.coords
            .insert(CoordSys {
                id: 7,
                kind: CoordKind::Rectangular,
                def: CoordDef::Grids {
                    g1: 1,
                    g2: 2,
                    g3: 3,
                },
                frame: None,
            })
            .unwrap();
        let mut n = Node::basic(4, [1.0, 0.0, 0.0]);
        n.cp = 7;
        m.nodes.insert(n).unwrap();
        m.resolve_geometry().unwrap();
        assert_relative_eq!(
            m.nodes.get(4).unwrap().position,
            Vector3::new(0.0, 1.0, 0.0),
            epsilon = 1e-12
        );

        let mut bad = Model::default();
        bad.coords
            .insert(cord2(
                1,
                CoordKind::Rectangular,
                2,
                [0.0; 3],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 0.0],
            ))
            .unwrap();
        bad.coords
            .insert(cord2(
                2,
                CoordKind::Rectangular,
                1,
                [0.0; 3],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 0.0],
            ))
            .unwrap();
        assert!(matches!(
            bad.resolve_geometry(),
            Err(GeometryError::Cycle { .. })
        ));
    }
}
