//! The `Linkage` type of the scripts: a joint's cylinder linkage without a model, for checking
//! linkage data and for stroke ⇄ angle tables. Angles are degrees here (design.md, "Units and
//! frames"); the library works in radians.

use super::error::{bad_argument, failed};
use super::options::to_number as number;
use super::Registry;
use crate::kinematics::linkage::Point;
use crate::kinematics::{Linkage, LinkagePoints, Range};
use rhai::plugin::*;
use rhai::{Dynamic, Map, FLOAT};

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<Linkage>("Linkage");
    registry.add_topic(
        "kinematics",
        "cylinder linkages of the boom joints: stroke ⇄ angle",
        exported_module!(api),
    );
}

const DIRECT_POINTS: [&str; 3] = ["E", "D", "H"];
const SIX_BAR_POINTS: [&str; 6] = ["E", "D", "F", "G", "I", "H"];
const OTHER_KEYS: [&str; 4] = ["kind", "joint", "min_deg", "max_deg"];

fn point(
    spec: &Map,
    key: &str,
    kind: &str,
    all: &[&str],
) -> Result<[FLOAT; 2], Box<EvalAltResult>> {
    let expected = format!(
        "a point [x, z] (numbers; a {kind} linkage needs {})",
        all.join(", ")
    );
    let Some(value) = spec.get(key) else {
        return Err(bad_argument("linkage", key, &expected, "nothing"));
    };
    let coords = value
        .read_lock::<rhai::Array>()
        .map(|a| a.iter().map(number).collect::<Option<Vec<_>>>());
    match coords {
        Some(Some(c)) if c.len() == 2 => Ok([c[0], c[1]]),
        Some(Some(c)) => Err(bad_argument(
            "linkage",
            key,
            &expected,
            format!("an array of {} numbers", c.len()),
        )),
        _ => Err(bad_argument("linkage", key, &expected, value.to_string())),
    }
}

fn limit(spec: &Map, key: &str) -> Result<FLOAT, Box<EvalAltResult>> {
    match spec.get(key) {
        Some(v) => number(v).ok_or_else(|| bad_argument("linkage", key, "a number of degrees", v)),
        None => Err(bad_argument(
            "linkage",
            key,
            "a number of degrees",
            "nothing",
        )),
    }
}

fn range_map(range: &Range) -> Map {
    let mut map = Map::new();
    let mut put = |key: &str, value: Dynamic| {
        map.insert(key.into(), value);
    };
    put("min_deg", range.min_angle.to_degrees().into());
    put("max_deg", range.max_angle.to_degrees().into());
    put("min_stroke", range.min_stroke().into());
    put("max_stroke", range.max_stroke().into());
    put("stroke_at_min_deg", range.stroke_at_min_angle.into());
    put("stroke_at_max_deg", range.stroke_at_max_angle.into());
    put("min_deg_end", range.min_angle_end.name().into());
    put("max_deg_end", range.max_angle_end.name().into());
    map
}

fn describe(k: &Linkage) -> String {
    format!(
        "Linkage({} `{}`: {})",
        k.kind().name(),
        k.joint(),
        k.range()
    )
}

#[export_module]
mod api {
    use super::*;

    /// Builds a joint's cylinder linkage from its points in the joint plane: 2-D `[x, z]`, x along
    /// the parent boom, z up, in the reference configuration where the relative angle is 0
    /// (child collinear with parent); a positive angle raises the child.
    ///
    /// `kind: "direct"` takes hinge `E`, cylinder base `D` (parent) and cylinder head `H`
    /// (child). `kind: "six_bar"` takes hinge `E`, cylinder base `D` and link pivot `F` (parent),
    /// rocker pivot `G` (child), `I` joining link F–I and rocker G–I–H, and cylinder head `H` on
    /// the rocker. `min_deg` and `max_deg` are the angle limits; the valid range is the part of
    /// them around the reference where the linkage closes and the stroke is monotonic (see
    /// `range()`). `joint` (optional, default `"linkage"`) names the joint in error messages.
    ///
    /// ```rhai
    /// let k = linkage(#{ kind: "six_bar", joint: "boom2",
    ///     E: [0.0, 0.0], D: [-3.29, -1.156], F: [-1.10, 0.064], G: [0.49, 0.023],
    ///     I: [0.015, -0.241], H: [-0.466, -0.723], min_deg: -5.0, max_deg: 165.0 });
    /// print(k.stroke(90.0));
    /// ```
    #[rhai_fn(return_raw)]
    pub fn linkage(spec: Map) -> Result<Linkage, Box<EvalAltResult>> {
        let kind = match spec.get("kind") {
            Some(v) => v.to_string(),
            None => {
                return Err(bad_argument(
                    "linkage",
                    "kind",
                    r#""direct" or "six_bar""#,
                    "nothing",
                ))
            }
        };
        let names: &[&str] = match kind.as_str() {
            "direct" => &DIRECT_POINTS,
            "six_bar" => &SIX_BAR_POINTS,
            _ => {
                return Err(bad_argument(
                    "linkage",
                    "kind",
                    r#""direct" or "six_bar""#,
                    format!("{kind:?}"),
                ))
            }
        };
        if let Some(unknown) = spec
            .keys()
            .find(|k| !names.contains(&k.as_str()) && !OTHER_KEYS.contains(&k.as_str()))
        {
            return Err(failed(
                "linkage",
                format!(
                    "unknown key `{unknown}` for a {kind} linkage (keys: {}, {})",
                    names.join(", "),
                    OTHER_KEYS.join(", ")
                ),
            ));
        }
        let joint = spec
            .get("joint")
            .map_or_else(|| "linkage".to_string(), |j| j.to_string());
        let at = |key: &str| point(&spec, key, &kind, names).map(|[x, z]| Point::new(x, z));
        let points = if kind == "direct" {
            LinkagePoints::Direct {
                e: at("E")?,
                d: at("D")?,
                h: at("H")?,
            }
        } else {
            LinkagePoints::SixBar {
                e: at("E")?,
                d: at("D")?,
                f: at("F")?,
                g: at("G")?,
                i: at("I")?,
                h: at("H")?,
            }
        };
        let (min_deg, max_deg) = (limit(&spec, "min_deg")?, limit(&spec, "max_deg")?);
        Linkage::new(joint, points, min_deg.to_radians(), max_deg.to_radians())
            .map_err(|e| failed("linkage", e))
    }

    /// Cylinder stroke (pin-to-pin length D–H, model units) at relative angle `deg` (degrees).
    /// An angle outside the valid range is an error that shows the range.
    ///
    /// ```rhai
    /// let l = k.stroke(30.0);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn stroke(k: &mut Linkage, deg: FLOAT) -> Result<FLOAT, Box<EvalAltResult>> {
        k.stroke(deg.to_radians()).map_err(|e| failed("stroke", e))
    }

    /// Relative angle (degrees) at which the cylinder length is `stroke`. A stroke outside the
    /// valid range is an error that shows the range.
    ///
    /// ```rhai
    /// let deg = k.angle(3.5);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn angle(k: &mut Linkage, stroke: FLOAT) -> Result<FLOAT, Box<EvalAltResult>> {
        k.angle(stroke)
            .map(FLOAT::to_degrees)
            .map_err(|e| failed("angle", e))
    }

    /// dL/dθ at relative angle `deg` (degrees): stroke change per RADIAN, the cylinder's lever
    /// arm about the hinge. The cylinder force for a joint torque τ is τ / dL/dθ.
    ///
    /// ```rhai
    /// let arm = k.dl_dangle(30.0);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn dl_dangle(k: &mut Linkage, deg: FLOAT) -> Result<FLOAT, Box<EvalAltResult>> {
        k.dl_dangle(deg.to_radians())
            .map_err(|e| failed("dl_dangle", e))
    }

    /// The valid range as a map: `min_deg`, `max_deg`, `min_stroke`, `max_stroke`,
    /// `stroke_at_min_deg`, `stroke_at_max_deg`, and why each angle end is where it is
    /// (`min_deg_end`, `max_deg_end`: `"limit"`, `"closure"` or `"dead_point"`).
    ///
    /// ```rhai
    /// let r = k.range();
    /// print(`${r.min_deg}..${r.max_deg}°, ends: ${r.max_deg_end}`);
    /// ```
    #[rhai_fn(pure)]
    pub fn range(k: &mut Linkage) -> Map {
        range_map(k.range())
    }

    /// The one-line description that `print(k)` shows: kind, joint and valid range.
    ///
    /// ```rhai
    /// print(k);   // Linkage(six_bar `boom2`: angle -5.000° (angle limit) to …)
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(k: &mut Linkage) -> String {
        describe(k)
    }

    /// The same one-line description, for `debug(k)`.
    ///
    /// ```rhai
    /// debug(k);
    /// ```
    #[rhai_fn(name = "to_debug", pure)]
    pub fn to_debug(k: &mut Linkage) -> String {
        describe(k)
    }
}
