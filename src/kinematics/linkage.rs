//! The linkage of one joint: relative angle θ ⇄ cylinder stroke L (pin-to-pin length D–H, the
//! paper's L_DH), equations 1–10 of papers/000_358ae5b2420c3046.txt solved as vector geometry.
//!
//! Two kinds (design.md, "Linkage"):
//!
//! ```text
//!   direct                                six_bar (paper Fig. 2)
//!
//!        H (child)                              G (child)     F (parent)
//!       /                                      / \            |
//!      / cylinder                        rocker   I ---link---+
//!     /                                     \   /
//!    D (parent)      E (hinge)               H ---cylinder--- D (parent)
//! ```
//!
//! Forward (θ → L, dL/dθ) is closed form: the child points rotate about E by θ; for the six-bar,
//! I is the intersection of circle(F, |FI|) and circle(G, |GI|) on the side of line F–G it had in
//! the reference, and H follows I and G as a point of the rigid rocker triangle G–I–H. The rate
//! dL/dθ is differentiated analytically. Inverse (L → θ) is a safeguarded Newton solve in the
//! bracket of the joint's valid range, on which L is strictly monotonic.
//!
//! The valid range is found once, when the linkage is built: starting from the reference (θ = 0,
//! or the angle limit nearest to it), it walks toward each angle limit and stops where the
//! linkage stops closing (the link and the rocker can no longer meet) or where dL/dθ changes
//! sign (a dead point, where the cylinder cannot drive the joint). Both are located by bisection
//! after a scan in steps of [`SCAN_STEP_DEG`].

use nalgebra::Vector2;
use std::fmt;

/// A point or vector of the joint plane: (x along the parent boom, z up).
pub type Point = Vector2<f64>;

/// Scan step of the range search. Linkage features (closure limits, dead points) are tens of
/// degrees apart in real booms; two sign changes of dL/dθ within one step would go unnoticed.
pub const SCAN_STEP_DEG: f64 = 0.5;

/// Bisection steps for a range end: halves the scan step to below the f64 resolution of θ.
const BISECTIONS: usize = 80;

/// Newton iterations of the inverse; bisection fallback halves the bracket, so 200 covers the
/// f64 range of any bracket even if every Newton step were rejected.
const MAX_INVERSE_ITERATIONS: usize = 200;

/// The points of a joint's linkage in the reference configuration (θ = 0).
#[derive(Debug, Clone, PartialEq)]
pub enum LinkagePoints {
    /// Hinge `e`; cylinder base `d` on the parent; cylinder head `h` on the child.
    Direct { e: Point, d: Point, h: Point },
    /// Hinge `e`; cylinder base `d` and link pivot `f` on the parent; rocker pivot `g` on the
    /// child; `i` joins link F–I and rocker G–I–H; cylinder head `h` on the rocker.
    SixBar {
        e: Point,
        d: Point,
        f: Point,
        g: Point,
        i: Point,
        h: Point,
    },
}

/// Which kind of linkage, for messages and scripts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkageKind {
    Direct,
    SixBar,
}

impl LinkageKind {
    /// The name boom.toml and scripts use: `direct`, `six_bar`.
    pub fn name(self) -> &'static str {
        match self {
            LinkageKind::Direct => "direct",
            LinkageKind::SixBar => "six_bar",
        }
    }
}

/// Why the valid range ends where it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeEnd {
    /// The joint's angle limit (`min_deg` / `max_deg`).
    Limit,
    /// Beyond it the link F–I and the rocker G–I cannot meet (six-bar only).
    Closure,
    /// dL/dθ = 0 there: a dead point, beyond which the stroke would run back.
    DeadPoint,
}

impl RangeEnd {
    /// The name scripts see: `limit`, `closure`, `dead_point`.
    pub fn name(self) -> &'static str {
        match self {
            RangeEnd::Limit => "limit",
            RangeEnd::Closure => "closure",
            RangeEnd::DeadPoint => "dead_point",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            RangeEnd::Limit => "angle limit",
            RangeEnd::Closure => "linkage stops closing",
            RangeEnd::DeadPoint => "dead point",
        }
    }
}

/// The valid range of a joint: angles (radians) on which the linkage closes on its reference
/// branch and the stroke is strictly monotonic, and the strokes at its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Range {
    pub min_angle: f64,
    pub max_angle: f64,
    pub stroke_at_min_angle: f64,
    pub stroke_at_max_angle: f64,
    pub min_angle_end: RangeEnd,
    pub max_angle_end: RangeEnd,
}

impl Range {
    /// The shortest stroke of the range.
    pub fn min_stroke(&self) -> f64 {
        self.stroke_at_min_angle.min(self.stroke_at_max_angle)
    }

    /// The longest stroke of the range.
    pub fn max_stroke(&self) -> f64 {
        self.stroke_at_min_angle.max(self.stroke_at_max_angle)
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "angle {:.3}° ({}) to {:.3}° ({}), stroke {:.6} to {:.6}",
            self.min_angle.to_degrees(),
            self.min_angle_end.describe(),
            self.max_angle.to_degrees(),
            self.max_angle_end.describe(),
            self.stroke_at_min_angle,
            self.stroke_at_max_angle
        )
    }
}

/// What goes wrong with a linkage. Every variant names the joint; the out-of-range ones carry
/// the valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkageError {
    #[error("joint `{joint}`: point {point} is not finite")]
    NonFinite { joint: String, point: &'static str },
    #[error("joint `{joint}`: points {a} and {b} coincide")]
    Coincident {
        joint: String,
        a: &'static str,
        b: &'static str,
    },
    #[error("joint `{joint}`: angle limits must be finite with min_deg < max_deg, got {min_deg}° to {max_deg}°")]
    BadLimits {
        joint: String,
        min_deg: f64,
        max_deg: f64,
    },
    #[error(
        "joint `{joint}`: the linkage cannot close at {angle_deg:.3}° (link F–I and rocker G–I \
         cannot meet), so no part of the angle limits {min_deg}° to {max_deg}° is reachable \
         from the reference configuration"
    )]
    CannotClose {
        joint: String,
        angle_deg: f64,
        min_deg: f64,
        max_deg: f64,
    },
    #[error("joint `{joint}`: angle {angle_deg}° is outside the valid range: {range}")]
    AngleOutOfRange {
        joint: String,
        angle_deg: f64,
        range: Range,
    },
    #[error("joint `{joint}`: stroke {stroke} is outside the valid range: {range}")]
    StrokeOutOfRange {
        joint: String,
        stroke: f64,
        range: Range,
    },
}

/// The stroke and its rate at one angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forward {
    /// Cylinder pin-to-pin length |D − H|.
    pub stroke: f64,
    /// dL/dθ, length per radian.
    pub dl_dangle: f64,
}

/// A joint's linkage with its valid range.
#[derive(Debug, Clone, PartialEq)]
pub struct Linkage {
    joint: String,
    geometry: Geometry,
    range: Range,
}

#[derive(Debug, Clone, PartialEq)]
enum Geometry {
    Direct { e: Point, d: Point, h: Point },
    SixBar(SixBar),
}

/// The six-bar reduced to what θ does not change.
#[derive(Debug, Clone, PartialEq)]
struct SixBar {
    e: Point,
    d: Point,
    f: Point,
    /// Rocker pivot in the reference; rotates with the child.
    g: Point,
    fi: f64,
    gi: f64,
    /// +1 or −1: the side of the directed line F→G that I is on in the reference. Kept for every
    /// θ: the branch can only change where the circles are tangent, which ends the range.
    branch: f64,
    /// H in the rocker's frame: along G→I and along its left normal (the rigid triangle G–I–H).
    h_along: f64,
    h_normal: f64,
}

fn rotate(v: Point, (sin, cos): (f64, f64)) -> Point {
    Point::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y)
}

/// v turned by +90° (x toward z): d/dθ of a vector rotating with θ.
fn perp(v: Point) -> Point {
    Point::new(-v.y, v.x)
}

fn cross(a: Point, b: Point) -> f64 {
    a.x * b.y - a.y * b.x
}

/// −1, 0 or +1; NaN counts as 0 so that it never matches a direction.
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

impl Geometry {
    /// Stroke and dL/dθ at θ, or None where the six-bar does not close.
    fn forward(&self, theta: f64) -> Option<Forward> {
        let rot = theta.sin_cos();
        let (d, h, h_rate) = match self {
            Geometry::Direct { e, d, h } => {
                let arm = rotate(h - e, rot);
                (*d, e + arm, perp(arm))
            }
            Geometry::SixBar(s) => {
                let (h, h_rate) = s.rocker_point(rot)?;
                (s.d, h, h_rate)
            }
        };
        let cyl = h - d;
        let stroke = cyl.norm();
        Some(Forward {
            stroke,
            dl_dangle: cyl.dot(&h_rate) / stroke,
        })
    }

    fn closes(&self, theta: f64) -> bool {
        self.forward(theta).is_some()
    }
}

impl SixBar {
    /// G, dG/dθ and I at θ, or None where circle(F, |FI|) and circle(G, |GI|) do not meet.
    fn pins(&self, rot: (f64, f64)) -> Option<(Point, Point, Point)> {
        let arm = rotate(self.g - self.e, rot);
        let g = self.e + arm;
        let fg = g - self.f;
        let dist = fg.norm();
        let u = fg / dist;
        // Foot of I on line F–G, and I's distance from that line (law of cosines in F–I–G).
        let along = (dist * dist + self.fi * self.fi - self.gi * self.gi) / (2.0 * dist);
        let off2 = self.fi * self.fi - along * along;
        // NaN is G on F; tangency (0) is a toggle position, where İ is unbounded: not in range.
        if off2.is_nan() || off2 <= 0.0 {
            return None;
        }
        let i = self.f + u * along + perp(u) * (self.branch * off2.sqrt());
        Some((g, perp(arm), i))
    }

    /// H and dH/dθ, or None where the link and the rocker do not meet.
    fn rocker_point(&self, rot: (f64, f64)) -> Option<(Point, Point)> {
        let (g, g_rate, i) = self.pins(rot)?;
        // I moves on its circle about F, (I−F)·İ = 0, and keeps |GI|, (I−G)·(İ−Ġ) = 0;
        // the 2×2 solve gives İ ∥ perp(I−F), with a nonzero determinant off the toggle.
        let p = i - self.f;
        let q = i - g;
        let i_rate = perp(p) * (q.dot(&g_rate) / cross(p, q));
        let w = q / self.gi;
        let w_rate = (i_rate - g_rate) / self.gi;
        let h = g + w * self.h_along + perp(w) * self.h_normal;
        let h_rate = g_rate + w_rate * self.h_along + perp(w_rate) * self.h_normal;
        Some((h, h_rate))
    }
}

/// The pins of a six-bar at one angle, in the joint plane: what moves the link (about F) and
/// the rocker (G–I) as bodies of their own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixBarPose {
    /// Link pivot on the parent (fixed).
    pub f: Point,
    /// Rocker pivot on the child.
    pub g: Point,
    /// Link–rocker pin.
    pub i: Point,
}

/// Points closer than this (relative to the linkage's size) count as coinciding: their link has
/// no length and its direction is noise.
const COINCIDENT: f64 = 1e-9;

/// A point with the letter it has in the paper's figure, for messages.
type Named = (&'static str, Point);

fn check_points(joint: &str, named: &[Named]) -> Result<(), LinkageError> {
    for (name, p) in named {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err(LinkageError::NonFinite {
                joint: joint.to_string(),
                point: name,
            });
        }
    }
    Ok(())
}

fn check_apart(joint: &str, scale: f64, pairs: &[(Named, Named)]) -> Result<(), LinkageError> {
    for ((a, pa), (b, pb)) in pairs {
        if (pa - pb).norm() <= COINCIDENT * scale {
            return Err(LinkageError::Coincident {
                joint: joint.to_string(),
                a,
                b,
            });
        }
    }
    Ok(())
}

impl Linkage {
    /// Builds the linkage of `joint` from its reference points and angle limits (radians), and
    /// finds its valid range.
    pub fn new(
        joint: impl Into<String>,
        points: LinkagePoints,
        min_angle: f64,
        max_angle: f64,
    ) -> Result<Linkage, LinkageError> {
        let joint = joint.into();
        if !(min_angle.is_finite() && max_angle.is_finite() && min_angle < max_angle) {
            return Err(LinkageError::BadLimits {
                joint,
                min_deg: min_angle.to_degrees(),
                max_deg: max_angle.to_degrees(),
            });
        }
        let geometry = match points {
            LinkagePoints::Direct { e, d, h } => {
                let named = [("E", e), ("D", d), ("H", h)];
                check_points(&joint, &named)?;
                let scale = (d - e).norm().max((h - e).norm());
                // D on E would leave L = |EH| constant; H on E or D has no lever or no length.
                check_apart(
                    &joint,
                    scale,
                    &[
                        (named[0], named[1]),
                        (named[0], named[2]),
                        (named[1], named[2]),
                    ],
                )?;
                Geometry::Direct { e, d, h }
            }
            LinkagePoints::SixBar { e, d, f, g, i, h } => {
                let named = [("E", e), ("D", d), ("F", f), ("G", g), ("I", i), ("H", h)];
                check_points(&joint, &named)?;
                let scale = named
                    .iter()
                    .map(|(_, p)| (p - e).norm())
                    .fold(0.0, f64::max);
                let [pe, pd, pf, pg, pi, ph] = named;
                // G on E would not move with θ; the links F–I, G–I and the cylinder need
                // length; F on G makes the side of I undefined.
                check_apart(
                    &joint,
                    scale,
                    &[(pe, pg), (pf, pi), (pg, pi), (pd, ph), (pf, pg)],
                )?;
                let gi = (i - g).norm();
                let w = (i - g) / gi;
                SixBar {
                    e,
                    d,
                    f,
                    g,
                    fi: (i - f).norm(),
                    gi,
                    branch: if cross(g - f, i - f) >= 0.0 {
                        1.0
                    } else {
                        -1.0
                    },
                    h_along: (h - g).dot(&w),
                    h_normal: (h - g).dot(&perp(w)),
                }
                .into()
            }
        };
        let range = find_range(&joint, &geometry, min_angle, max_angle)?;
        Ok(Linkage {
            joint,
            geometry,
            range,
        })
    }

    /// The joint's name, as errors show it.
    pub fn joint(&self) -> &str {
        &self.joint
    }

    pub fn kind(&self) -> LinkageKind {
        match self.geometry {
            Geometry::Direct { .. } => LinkageKind::Direct,
            Geometry::SixBar(_) => LinkageKind::SixBar,
        }
    }

    /// The hinge E in the joint plane.
    pub fn hinge(&self) -> Point {
        match &self.geometry {
            Geometry::Direct { e, .. } => *e,
            Geometry::SixBar(s) => s.e,
        }
    }

    /// The cylinder base D in the joint plane (on the parent).
    pub fn base(&self) -> Point {
        match &self.geometry {
            Geometry::Direct { d, .. } => *d,
            Geometry::SixBar(s) => s.d,
        }
    }

    /// The cylinder head H at `angle` (radians), in the joint plane; None where the linkage
    /// does not close.
    pub fn head(&self, angle: f64) -> Option<Point> {
        let rot = angle.sin_cos();
        match &self.geometry {
            Geometry::Direct { e, h, .. } => Some(e + rotate(h - e, rot)),
            Geometry::SixBar(s) => s.rocker_point(rot).map(|(h, _)| h),
        }
    }

    /// The pins F, G, I of a six-bar at `angle` (radians); None for a direct linkage or where
    /// the linkage does not close.
    pub fn six_bar_pose(&self, angle: f64) -> Option<SixBarPose> {
        match &self.geometry {
            Geometry::Direct { .. } => None,
            Geometry::SixBar(s) => {
                let (g, _, i) = s.pins(angle.sin_cos())?;
                Some(SixBarPose { f: s.f, g, i })
            }
        }
    }

    /// The valid range (angles in radians).
    pub fn range(&self) -> &Range {
        &self.range
    }

    /// Stroke and dL/dθ at `angle` (radians), which must lie in the valid range.
    pub fn forward(&self, angle: f64) -> Result<Forward, LinkageError> {
        let r = &self.range;
        let inside = angle >= r.min_angle && angle <= r.max_angle;
        // Inside the range the linkage closes by construction of the range.
        match self.geometry.forward(angle).filter(|_| inside) {
            Some(fw) => Ok(fw),
            None => Err(LinkageError::AngleOutOfRange {
                joint: self.joint.clone(),
                angle_deg: angle.to_degrees(),
                range: r.clone(),
            }),
        }
    }

    /// Cylinder pin-to-pin length at `angle` (radians).
    pub fn stroke(&self, angle: f64) -> Result<f64, LinkageError> {
        self.forward(angle).map(|fw| fw.stroke)
    }

    /// dL/dθ at `angle` (radians): length per radian.
    pub fn dl_dangle(&self, angle: f64) -> Result<f64, LinkageError> {
        self.forward(angle).map(|fw| fw.dl_dangle)
    }

    /// The cylinder force that holds joint torque `torque` at `angle`: F = τ / (dL/dθ), by
    /// virtual work (F δL = τ δθ) for massless, frictionless links. τ is taken in the sense of
    /// increasing θ; F > 0 pushes D and H apart (rod in compression). At a dead-point end of
    /// the range dL/dθ → 0 and F grows without bound.
    pub fn cylinder_force(&self, angle: f64, torque: f64) -> Result<f64, LinkageError> {
        self.dl_dangle(angle).map(|rate| torque / rate)
    }

    /// The angle (radians) at which the cylinder length is `stroke`.
    pub fn angle(&self, stroke: f64) -> Result<f64, LinkageError> {
        let r = &self.range;
        if !(stroke >= r.min_stroke() && stroke <= r.max_stroke()) {
            return Err(LinkageError::StrokeOutOfRange {
                joint: self.joint.clone(),
                stroke,
                range: r.clone(),
            });
        }
        let residual = |theta: f64| {
            // Only evaluated inside the range, where the linkage closes.
            let fw = self.geometry.forward(theta).unwrap_or(Forward {
                stroke: f64::NAN,
                dl_dangle: f64::NAN,
            });
            (fw.stroke - stroke, fw.dl_dangle)
        };
        let (mut lo, mut hi) = (r.min_angle, r.max_angle);
        let (f_lo, f_hi) = (
            r.stroke_at_min_angle - stroke,
            r.stroke_at_max_angle - stroke,
        );
        if f_lo == 0.0 {
            return Ok(lo);
        }
        if f_hi == 0.0 {
            return Ok(hi);
        }
        let lo_sign = sign(f_lo);
        // Start from the chord: exact for a linear L(θ), close for a mildly curved one.
        let mut theta = lo + (hi - lo) * f_lo / (f_lo - f_hi);
        for _ in 0..MAX_INVERSE_ITERATIONS {
            let (f, rate) = residual(theta);
            if f == 0.0 {
                return Ok(theta);
            }
            if sign(f) == lo_sign {
                lo = theta;
            } else {
                hi = theta;
            }
            let newton = theta - f / rate;
            // Newton unless it leaves the bracket (near a dead point dL/dθ → 0) or is NaN.
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let tol = 4.0 * f64::EPSILON * theta.abs().max(1.0);
            if (next - theta).abs() <= tol || hi - lo <= tol {
                return Ok(next);
            }
            theta = next;
        }
        Ok(theta)
    }
}

impl From<SixBar> for Geometry {
    fn from(s: SixBar) -> Self {
        Geometry::SixBar(s)
    }
}

/// Bisects between `good` (pred true) and `bad` (pred false); returns the last good point, so
/// that a range end always satisfies the property that defines the range.
fn bisect(mut good: f64, mut bad: f64, pred: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (good + bad);
        if mid == good || mid == bad {
            break;
        }
        if pred(mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// The scan points from `from` to `to` (exclusive of `from`, inclusive of `to`).
fn scan(from: f64, to: f64) -> impl Iterator<Item = f64> {
    let steps = ((to - from).abs() / SCAN_STEP_DEG.to_radians())
        .ceil()
        .max(1.0) as usize;
    (1..=steps).map(move |k| {
        if k == steps {
            to
        } else {
            from + (to - from) * k as f64 / steps as f64
        }
    })
}

/// The first angle from `from` toward `to` beyond which the linkage stops closing.
fn closure_end(geometry: &Geometry, from: f64, to: f64) -> Option<f64> {
    let mut prev = from;
    for t in scan(from, to) {
        if !geometry.closes(t) {
            return Some(bisect(prev, t, |x| geometry.closes(x)));
        }
        prev = t;
    }
    None
}

/// Walks from `start` toward `limit` while the linkage closes and dL/dθ keeps sign `dir`
/// (None: the sign of the first step, for a start on a dead point).
fn walk(geometry: &Geometry, start: f64, limit: f64, mut dir: Option<i8>) -> (f64, RangeEnd) {
    let rate_sign = |x: f64| geometry.forward(x).map_or(0, |fw| sign(fw.dl_dangle));
    let mut prev = start;
    for t in scan(start, limit) {
        let (end, kind) = match closure_end(geometry, prev, t) {
            Some(c) => (c, RangeEnd::Closure),
            None => (t, RangeEnd::Limit),
        };
        let s = rate_sign(end);
        match dir {
            None if s != 0 => dir = Some(s),
            Some(d) if s != d => {
                return (
                    bisect(prev, end, |x| rate_sign(x) == d),
                    RangeEnd::DeadPoint,
                );
            }
            _ => {}
        }
        if kind == RangeEnd::Closure || t == limit {
            return (end, kind);
        }
        prev = t;
    }
    // Not reached: the scan's last point is `limit`, which returns above.
    (limit, RangeEnd::Limit)
}

fn find_range(
    joint: &str,
    geometry: &Geometry,
    min_angle: f64,
    max_angle: f64,
) -> Result<Range, LinkageError> {
    let cannot_close = |angle: f64| LinkageError::CannotClose {
        joint: joint.to_string(),
        angle_deg: angle.to_degrees(),
        min_deg: min_angle.to_degrees(),
        max_deg: max_angle.to_degrees(),
    };
    // The branch is defined by the reference; a start outside it must be reached by continuity.
    let start = 0.0_f64.clamp(min_angle, max_angle);
    if !geometry.closes(0.0) {
        return Err(cannot_close(0.0));
    }
    if let Some(stop) = closure_end(geometry, 0.0, start) {
        return Err(cannot_close(stop));
    }
    let start_sign = geometry.forward(start).map_or(0, |fw| sign(fw.dl_dangle));
    let (lo, lo_end, hi, hi_end) = if start_sign != 0 {
        let (lo, lo_end) = walk(geometry, start, min_angle, Some(start_sign));
        let (hi, hi_end) = walk(geometry, start, max_angle, Some(start_sign));
        (lo, lo_end, hi, hi_end)
    } else if start < max_angle {
        // The start is itself a dead point: the range runs from it toward the upper limit.
        let (hi, hi_end) = walk(geometry, start, max_angle, None);
        (start, RangeEnd::DeadPoint, hi, hi_end)
    } else {
        let (lo, lo_end) = walk(geometry, start, min_angle, None);
        (lo, lo_end, start, RangeEnd::DeadPoint)
    };
    let stroke = |x: f64| geometry.forward(x).map(|fw| fw.stroke);
    match (stroke(lo), stroke(hi)) {
        (Some(at_lo), Some(at_hi)) if lo < hi && at_lo != at_hi => Ok(Range {
            min_angle: lo,
            max_angle: hi,
            stroke_at_min_angle: at_lo,
            stroke_at_max_angle: at_hi,
            min_angle_end: lo_end,
            max_angle_end: hi_end,
        }),
        _ => Err(cannot_close(start)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, z: f64) -> Point {
        Point::new(x, z)
    }

    /// A six-bar with the cylinder above the hinge line and H ahead of it (tests/linkage.rs has
    /// one laid out as the paper's figure).
    fn six_bar_points() -> LinkagePoints {
        LinkagePoints::SixBar {
            e: p(0.0, 0.0),
            d: p(-5.40, 0.33),
            f: p(-0.92, 0.06),
            g: p(1.25, 0.12),
            i: p(0.00, -0.55),
            h: p(1.60, 0.10),
        }
    }

    #[test]
    fn the_reference_configuration_gives_the_reference_stroke() {
        let k = Linkage::new("b2", six_bar_points(), -0.1, 2.9).unwrap();
        let reference = (p(1.60, 0.10) - p(-5.40, 0.33)).norm();
        assert!((k.stroke(0.0).unwrap() - reference).abs() < 1e-14);
        let d = Linkage::new(
            "b1",
            LinkagePoints::Direct {
                e: p(0.0, 0.0),
                d: p(0.45, -1.85),
                h: p(2.60, -0.40),
            },
            -0.1,
            1.5,
        )
        .unwrap();
        let reference = (p(2.60, -0.40) - p(0.45, -1.85)).norm();
        assert!((d.stroke(0.0).unwrap() - reference).abs() < 1e-15);
    }

    #[test]
    fn the_reference_side_of_i_selects_the_branch() {
        // I mirrored across line F–G: same link lengths, the other assembly of the same points.
        // Both reproduce the reference stroke at θ = 0 and then move differently.
        let (f, g) = (p(-0.92, 0.06), p(1.25, 0.12));
        let u = (g - f).normalize();
        let LinkagePoints::SixBar { e, d, i, h, .. } = six_bar_points() else {
            unreachable!()
        };
        let mirrored = f + u * (2.0 * (i - f).dot(&u)) - (i - f);
        let other = LinkagePoints::SixBar {
            e,
            d,
            f,
            g,
            i: mirrored,
            h,
        };
        let a = Linkage::new("a", six_bar_points(), 0.0, 0.5).unwrap();
        let b = Linkage::new("b", other, 0.0, 0.5).unwrap();
        assert!((a.stroke(0.0).unwrap() - b.stroke(0.0).unwrap()).abs() < 1e-14);
        // Reference values: an independent circle-intersection script (Python, by hand).
        assert!((a.stroke(0.5).unwrap() - 6.791309338433582).abs() < 1e-12);
        assert!((b.stroke(0.5).unwrap() - 6.798921966045094).abs() < 1e-12);
    }

    #[test]
    fn the_branch_is_continuous_over_the_range() {
        let k = Linkage::new("b2", six_bar_points(), -0.0873, 2.967).unwrap();
        let r = k.range();
        let n = 20_000;
        let mut prev = k.stroke(r.min_angle).unwrap();
        let step = (r.max_angle - r.min_angle) / n as f64;
        for j in 1..=n {
            let fw = k.forward(r.min_angle + step * j as f64).unwrap();
            // No jump to the other branch: the change per step is bounded by the rate.
            assert!((fw.stroke - prev).abs() <= 1.01 * fw.dl_dangle.abs() * step + 1e-12);
            prev = fw.stroke;
        }
    }

    #[test]
    fn bisect_keeps_the_good_side() {
        let x = bisect(0.0, 1.0, |x| x < 0.3);
        assert!(x < 0.3 && 0.3 - x < 1e-15);
    }

    #[test]
    fn scan_ends_exactly_at_the_limit() {
        let pts: Vec<f64> = scan(0.0, -0.02).collect();
        assert_eq!(pts.len(), 3);
        assert_eq!(*pts.last().unwrap(), -0.02);
    }

    #[test]
    fn bad_limits_and_coincident_points_are_errors() {
        let err = Linkage::new("b2", six_bar_points(), 1.0, 1.0).unwrap_err();
        assert!(matches!(err, LinkageError::BadLimits { .. }), "{err}");
        let err = Linkage::new(
            "b1",
            LinkagePoints::Direct {
                e: p(0.0, 0.0),
                d: p(0.0, 0.0),
                h: p(2.6, -0.4),
            },
            0.0,
            1.0,
        )
        .unwrap_err();
        assert_eq!(err.to_string(), "joint `b1`: points E and D coincide");
        let err = Linkage::new(
            "b1",
            LinkagePoints::Direct {
                e: p(0.0, 0.0),
                d: p(f64::NAN, 0.0),
                h: p(2.6, -0.4),
            },
            0.0,
            1.0,
        )
        .unwrap_err();
        assert_eq!(err.to_string(), "joint `b1`: point D is not finite");
    }
}
