//! The pipe route: the centre line of the conveying pipe as a polyline from the pump (first
//! vertex) to the outlet (last vertex). Its straight segments are the straight pipes of the paper,
//! its interior vertices the elbows (papers/000, Fig. 3), and every vertex is a load point.

use super::ExcitationError;
use nalgebra::Vector3;
use std::fmt;

/// Where a load acts, by the name the wide CSV uses for it (`<name>.fx`): a node id of the model
/// (`"40001"`), a route vertex index for a bare route (`"0"`, `"1"`, …), or a named point of a
/// measured-load file. The solvers resolve the name against the model.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LoadPoint(String);

impl LoadPoint {
    /// The `index`-th vertex of a bare route (no model).
    pub fn vertex(index: usize) -> Self {
        LoadPoint(index.to_string())
    }

    /// A node of the model, by its deck id.
    pub fn node(id: u32) -> Self {
        LoadPoint(id.to_string())
    }

    /// A load point named in a file header; `None` for a name the wide CSV cannot carry (empty,
    /// or with a comma, quote or line break in it).
    pub fn named(name: &str) -> Option<Self> {
        let ok = !name.is_empty() && !name.contains([',', '"', '\n', '\r']);
        ok.then(|| LoadPoint(name.to_string()))
    }

    pub fn name(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for LoadPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// One straight pipe between two consecutive vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Length L (m).
    pub length: f64,
    /// Unit vector of the flow direction u (from the segment's first vertex to its second).
    pub direction: Vector3<f64>,
    /// Inner radius r (m).
    pub radius: f64,
}

impl Segment {
    /// Cross-section area A = π r².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }
}

/// A validated route: at least two vertices, no zero-length segment, positive radii.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    points: Vec<LoadPoint>,
    vertices: Vec<Vector3<f64>>,
    segments: Vec<Segment>,
}

impl Route {
    /// Builds the route from (load point, position) pairs in flow order, pump first. `radii` holds
    /// one inner radius for every segment, or a single value for all of them.
    pub fn new(
        points: &[(LoadPoint, Vector3<f64>)],
        radii: &[f64],
    ) -> Result<Self, ExcitationError> {
        if points.len() < 2 {
            return Err(ExcitationError::TooFewVertices(points.len()));
        }
        for (i, (p, x)) in points.iter().enumerate() {
            if !x.iter().all(|c| c.is_finite()) {
                return Err(ExcitationError::NonFiniteVertex {
                    point: p.clone(),
                    position: format!("[{}, {}, {}]", x.x, x.y, x.z),
                });
            }
            if let Some((q, _)) = points[..i].iter().find(|(q, _)| q == p) {
                return Err(ExcitationError::DuplicateLoadPoint(q.clone()));
            }
        }
        let n = points.len() - 1;
        if radii.len() != 1 && radii.len() != n {
            return Err(ExcitationError::RadiusCount {
                got: radii.len(),
                segments: n,
            });
        }
        // Coincident vertices are judged relative to the route's size, so that a route in mm and
        // one in m are treated alike.
        let extent = points
            .iter()
            .map(|(_, x)| (x - points[0].1).norm())
            .fold(0.0, f64::max);
        let mut segments = Vec::with_capacity(n);
        for i in 0..n {
            let radius = if radii.len() == 1 { radii[0] } else { radii[i] };
            if !(radius.is_finite() && radius > 0.0) {
                return Err(ExcitationError::BadRadius { segment: i, radius });
            }
            let d = points[i + 1].1 - points[i].1;
            let length = d.norm();
            if length <= 1e-12 * extent.max(f64::MIN_POSITIVE) {
                return Err(ExcitationError::ZeroLengthSegment {
                    first: points[i].0.clone(),
                    second: points[i + 1].0.clone(),
                });
            }
            segments.push(Segment {
                length,
                direction: d / length,
                radius,
            });
        }
        Ok(Route {
            points: points.iter().map(|(p, _)| p.clone()).collect(),
            vertices: points.iter().map(|(_, x)| *x).collect(),
            segments,
        })
    }

    /// A bare route: the vertices are named by their index, 0 … n.
    pub fn bare(vertices: &[Vector3<f64>], radii: &[f64]) -> Result<Self, ExcitationError> {
        let points: Vec<_> = vertices
            .iter()
            .enumerate()
            .map(|(i, x)| (LoadPoint::vertex(i), *x))
            .collect();
        Route::new(&points, radii)
    }

    /// The load points, one per vertex, in flow order.
    pub fn points(&self) -> &[LoadPoint] {
        &self.points
    }

    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// The straight pipes; segment i runs from vertex i to vertex i + 1.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_route_keeps_node_names_and_per_segment_radii() {
        let points = [
            (LoadPoint::node(40001), Vector3::new(0.0, 0.0, 0.0)),
            (LoadPoint::node(40002), Vector3::new(3.0, 0.0, 4.0)),
            (LoadPoint::node(40007), Vector3::new(3.0, 2.0, 4.0)),
        ];
        let route = Route::new(&points, &[0.0625, 0.05]).unwrap();
        assert_eq!(route.points()[2].name(), "40007");
        let s = route.segments();
        assert_eq!(s[0].length, 5.0);
        assert_eq!(s[0].direction, Vector3::new(0.6, 0.0, 0.8));
        assert_eq!(s[1].radius, 0.05);
    }

    #[test]
    fn a_repeated_vertex_a_bad_radius_and_a_duplicate_name_are_errors() {
        let a = Vector3::new(1.0, 2.0, 3.0);
        let b = Vector3::new(1.0, 2.0, 5.0);
        let e = Route::bare(&[a, b, b], &[0.06]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "route vertices 1 and 2 coincide (a zero-length segment)"
        );
        let e = Route::bare(&[a, b], &[0.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the radius of segment 0 must be a positive number of metres, got 0"
        );
        let e = Route::bare(&[a, b, a], &[0.06, 0.06, 0.06]).unwrap_err();
        assert!(e.to_string().contains("3 radii for 2 segments"), "{e}");
        let e = Route::bare(&[a], &[0.06]).unwrap_err();
        assert!(e.to_string().contains("at least 2 vertices"), "{e}");
        let dup = [(LoadPoint::node(7), a), (LoadPoint::node(7), b)];
        let e = Route::new(&dup, &[0.06]).unwrap_err();
        assert!(e.to_string().contains("`7`"), "{e}");
        assert!(LoadPoint::named("a,b").is_none());
    }
}
