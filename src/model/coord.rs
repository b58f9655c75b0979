//! Coordinate systems (CORD2R/C/S, CORD1R/C/S) and their resolution to global frames.

use super::ids::HasId;
use nalgebra::{Matrix3, Vector3};

/// Geometry type of a coordinate system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordKind {
    Rectangular,
    Cylindrical,
    Spherical,
}

/// How a coordinate system is defined on its card.
#[derive(Debug, Clone, PartialEq)]
pub enum CoordDef {
    /// CORD2x: origin A, point B on the z axis, point C in the x-z plane, all given in system `rid`.
    Points {
        rid: u32,
        a: [f64; 3],
        b: [f64; 3],
        c: [f64; 3],
    },
    /// CORD1x: the same three points given as grids.
    Grids { g1: u32, g2: u32, g3: u32 },
}

/// A rectangular frame in global coordinates: `global = origin + axes * local`.
/// Columns of `axes` are the unit vectors e1, e2, e3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub origin: Vector3<f64>,
    pub axes: Matrix3<f64>,
}

impl Frame {
    pub const GLOBAL: Frame = Frame {
        origin: Vector3::new(0.0, 0.0, 0.0),
        axes: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };

    /// The Nastran three-point construction: e3 along A→B, e1 toward C in the A-B-C plane.
    /// `None` when the points are coincident or collinear.
    pub fn from_points(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> Option<Frame> {
        let ab = b - a;
        let ac = c - a;
        let scale = ab.norm().max(ac.norm());
        let e3 = ab.try_normalize(1e-12 * scale.max(f64::MIN_POSITIVE))?;
        let e2 = e3.cross(&ac).try_normalize(1e-9 * scale)?;
        let e1 = e2.cross(&e3);
        Some(Frame {
            origin: a,
            axes: Matrix3::from_columns(&[e1, e2, e3]),
        })
    }
}

/// A coordinate system card with its resolved frame (filled by [`super::Model::resolve_geometry`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordSys {
    pub id: u32,
    pub kind: CoordKind,
    pub def: CoordDef,
    pub frame: Option<Frame>,
}

impl HasId for CoordSys {
    fn id(&self) -> u32 {
        self.id
    }
}

impl CoordKind {
    /// Cartesian coordinates (in the system's own rectangular frame) of a point given in this
    /// system's coordinates: (x, y, z), (r, θ°, z) or (r, θ°, φ°).
    pub fn to_cartesian(self, p: [f64; 3]) -> Vector3<f64> {
        match self {
            CoordKind::Rectangular => Vector3::from(p),
            CoordKind::Cylindrical => {
                let t = p[1].to_radians();
                Vector3::new(p[0] * t.cos(), p[0] * t.sin(), p[2])
            }
            CoordKind::Spherical => {
                let (t, f) = (p[1].to_radians(), p[2].to_radians());
                Vector3::new(
                    p[0] * t.sin() * f.cos(),
                    p[0] * t.sin() * f.sin(),
                    p[0] * t.cos(),
                )
            }
        }
    }

    /// Local unit directions (columns, in the system's rectangular frame) of the displacement
    /// components at a point whose Cartesian position in that frame is `local`:
    /// (x, y, z), (r, θ, z) or (r, θ, φ). On the axis the rectangular directions are used, as Nastran does.
    pub fn displacement_axes(self, local: Vector3<f64>) -> Matrix3<f64> {
        let rho = (local.x * local.x + local.y * local.y).sqrt();
        match self {
            CoordKind::Rectangular => Matrix3::identity(),
            CoordKind::Cylindrical => {
                if rho <= 1e-12 * local.norm().max(1.0) {
                    return Matrix3::identity();
                }
                let (c, s) = (local.x / rho, local.y / rho);
                Matrix3::from_columns(&[
                    Vector3::new(c, s, 0.0),
                    Vector3::new(-s, c, 0.0),
                    Vector3::z(),
                ])
            }
            CoordKind::Spherical => {
                let r = local.norm();
                if r <= 1e-300 || rho <= 1e-12 * r {
                    return Matrix3::identity();
                }
                let er = local / r;
                let (cf, sf) = (local.x / rho, local.y / rho);
                let (ct, st) = (local.z / r, rho / r);
                let et = Vector3::new(ct * cf, ct * sf, -st);
                let ef = Vector3::new(-sf, cf, 0.0);
                Matrix3::from_columns(&[er, et, ef])
            }
        }
    }
}

impl CoordSys {
    /// Global position of a point given in this system's coordinates. Needs the resolved frame.
    pub fn to_global(&self, p: [f64; 3]) -> Option<Vector3<f64>> {
        let f = self.frame?;
        Some(f.origin + f.axes * self.kind.to_cartesian(p))
    }

    /// Global directions (columns) of the displacement components at global point `at`.
    pub fn axes_at(&self, at: &Vector3<f64>) -> Option<Matrix3<f64>> {
        let f = self.frame?;
        let local = f.axes.transpose() * (at - f.origin);
        Some(f.axes * self.kind.displacement_axes(local))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn three_point_frame_matches_nastran_definition() {
        // A at (1,2,3), z along global y, x along global z  => y along global x.
        let f = Frame::from_points(
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(1.0, 5.0, 3.0),
            Vector3::new(1.0, 2.0, 9.0),
        )
        .unwrap();
        assert_relative_eq!(f.axes.column(0).into_owned(), Vector3::z(), epsilon = 1e-15);
        assert_relative_eq!(f.axes.column(1).into_owned(), Vector3::x(), epsilon = 1e-15);
        assert_relative_eq!(f.axes.column(2).into_owned(), Vector3::y(), epsilon = 1e-15);
        assert!(Frame::from_points(Vector3::zeros(), Vector3::x(), Vector3::x() * 2.0).is_none());
    }

    #[test]
    fn cylindrical_and_spherical_points_and_axes() {
        let p = CoordKind::Cylindrical.to_cartesian([2.0, 90.0, 1.0]);
        assert_relative_eq!(p, Vector3::new(0.0, 2.0, 1.0), epsilon = 1e-14);
        let q = CoordKind::Spherical.to_cartesian([2.0, 90.0, 0.0]);
        assert_relative_eq!(q, Vector3::new(2.0, 0.0, 0.0), epsilon = 1e-14);
        let ax = CoordKind::Cylindrical.displacement_axes(p);
        assert_relative_eq!(ax.column(0).into_owned(), Vector3::y(), epsilon = 1e-14);
        assert_relative_eq!(ax.column(1).into_owned(), -Vector3::x(), epsilon = 1e-14);
        let sx = CoordKind::Spherical.displacement_axes(q);
        assert_relative_eq!(sx.column(0).into_owned(), Vector3::x(), epsilon = 1e-14);
        assert_relative_eq!(sx.column(1).into_owned(), -Vector3::z(), epsilon = 1e-14);
        assert_relative_eq!(sx.column(2).into_owned(), Vector3::y(), epsilon = 1e-14);
    }
}
