//! The posture schematic: a side view of the boom plane as SVG — booms from hinge to hinge and
//! to the tip, cylinders, each joint's relative and absolute angle, each cylinder's stroke, and
//! the tip's height and reach, like the schematic panel of a posture platform.

use super::Kinematics;
use crate::model::{ElementKind, Model};
use nalgebra::Vector3;
use std::fmt::Write as _;

/// A cylinder as drawn: joint name, base D and head H in the side view, stroke.
struct CylinderLine {
    joint: String,
    d: (f64, f64),
    h: (f64, f64),
    stroke: Option<f64>,
}

/// The schematic of `model` in the posture `kin` last set.
pub fn posture_svg(model: &Model, kin: &Kinematics) -> String {
    let pos = |id: u32| model.nodes.get(id).map(|n| n.position);
    let hinges: Vec<Vector3<f64>> = kin
        .spec
        .joints
        .iter()
        .filter_map(|j| pos(j.hinge[0]))
        .collect();
    let tip = kin.spec.points.get("tip").and_then(|&n| pos(n));
    let mut chain = hinges.clone();
    chain.extend(tip);
    let origin = chain.first().copied().unwrap_or_else(Vector3::zeros);
    // The boom plane's horizontal direction: from the first hinge toward the end of the chain
    // (along the slew direction when the boom stands vertical).
    let slew = kin.state().slew;
    let end = chain.last().copied().unwrap_or(origin);
    let horizontal = Vector3::new(end.x - origin.x, end.y - origin.y, 0.0);
    let dir = horizontal
        .try_normalize(1e-9)
        .unwrap_or_else(|| Vector3::new(slew.cos(), slew.sin(), 0.0));
    // Reach along the boom plane from the slew centre, height above the ground (z = 0).
    let centre = kin
        .spec
        .slew
        .as_ref()
        .map_or(Vector3::zeros(), |s| Vector3::from(s.centre));
    let side = |p: &Vector3<f64>| ((p - centre).dot(&dir), p.z);

    let cylinders: Vec<CylinderLine> = kin
        .spec
        .joints
        .iter()
        .zip(kin.strokes())
        .filter_map(|(j, stroke)| {
            let c = j.cylinder.as_ref()?;
            let ElementKind::Bush(b) = &model.elements.get(c.element)?.kind else {
                return None;
            };
            Some(CylinderLine {
                joint: j.name.clone(),
                d: side(&pos(b.ga)?),
                h: side(&pos(b.gb?)?),
                stroke,
            })
        })
        .collect();
    let pts: Vec<(f64, f64)> = chain.iter().map(side).collect();
    let all: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .chain(cylinders.iter().flat_map(|c| [c.d, c.h]))
        .chain([(0.0, 0.0)])
        .collect();
    let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, z) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        z0 = z0.min(z);
        z1 = z1.max(z);
    }
    let span = (x1 - x0).max(z1 - z0).max(1e-3);
    let margin = 0.15 * span;
    let (w, h) = (x1 - x0 + 2.0 * margin, z1 - z0 + 2.0 * margin);
    let font = span / 40.0;
    // SVG y points down: draw (x, −z).
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{} {} {w} {h}" width="900" height="{}">"##,
        x0 - margin,
        -z1 - margin,
        (900.0 * h / w).round()
    );
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{w}" height="{h}" fill="white"/>"##,
        x0 - margin,
        -z1 - margin
    );
    let _ = writeln!(
        s,
        r##"<line x1="{}" y1="0" x2="{}" y2="0" stroke="#8a6d3b" stroke-width="{}"/>"##,
        x0 - margin,
        x1 + margin,
        span / 300.0
    );
    let polyline: Vec<String> = pts.iter().map(|(x, z)| format!("{x},{}", -z)).collect();
    let _ = writeln!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#1f4e79" stroke-width="{}"/>"##,
        polyline.join(" "),
        span / 120.0
    );
    let state = kin.state();
    let absolute = state.absolute();
    for (i, j) in kin.spec.joints.iter().enumerate() {
        let Some(&(x, z)) = pts.get(i) else { continue };
        let _ = writeln!(
            s,
            r##"<circle cx="{x}" cy="{}" r="{}" fill="black"/>"##,
            -z,
            span / 150.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="{font}" font-family="sans-serif">{}: θ = {:.1}°, abs {:.1}°</text>"##,
            x + font * 0.5,
            -z - font * 0.5,
            j.name,
            state.relative.get(i).map_or(f64::NAN, |a| a.to_degrees()),
            absolute.get(i).map_or(f64::NAN, |a| a.to_degrees())
        );
    }
    for CylinderLine {
        joint: name,
        d: a,
        h: b,
        stroke,
    } in &cylinders
    {
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#c0504d" stroke-width="{}"/>"##,
            a.0,
            -a.1,
            b.0,
            -b.1,
            span / 200.0
        );
        if let Some(l) = stroke {
            let _ = writeln!(
                s,
                r##"<text x="{}" y="{}" font-size="{}" fill="#c0504d" font-family="sans-serif">{name} cylinder L = {l:.3} m</text>"##,
                0.5 * (a.0 + b.0),
                -0.5 * (a.1 + b.1) + font,
                font * 0.8
            );
        }
    }
    // Six-bar links F–I and rockers G–I–H.
    for pins in (0..kin.joint_count()).filter_map(|j| kin.six_bar_pins(j)) {
        let [f, i, g, h] = pins.map(|p| side(&p));
        let path: Vec<String> = [f, i, g, h, i]
            .iter()
            .map(|(x, z)| format!("{x},{}", -z))
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline class="link" points="{}" fill="none" stroke="#4f6228" stroke-width="{}"/>"##,
            path.join(" "),
            span / 250.0
        );
    }
    if let Some(t) = tip {
        let (reach, height) = side(&t);
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="{font}" font-family="sans-serif">tip: height {height:.3} m, reach {reach:.3} m, slew {:.1}°</text>"##,
            x0 - margin * 0.8,
            -z1 - margin * 0.4,
            slew.to_degrees()
        );
    }
    s.push_str("</svg>\n");
    s
}
