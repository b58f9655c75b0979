//! Postures of a loaded model: `set_posture`, `posture`, `solve_linkage`. Angles are degrees
//! here (design.md, "Units and frames"); the library works in radians.

use super::error::{bad_argument, failed};
use super::model::{LoadedModel, ModelHandle};
use super::options::to_number as number;
use super::Registry;
use crate::kinematics::{JointInput, JointValue, Kinematics, Posture};
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map, FLOAT, INT};

pub(super) fn register(registry: &mut Registry) {
    registry.add_topic(
        "posture",
        "postures of a model with a boom.toml: slew, joint angles, cylinder strokes",
        exported_module!(api),
    );
}

fn kinematics<'a>(
    function: &str,
    loaded: &'a LoadedModel,
) -> Result<&'a Kinematics, Box<EvalAltResult>> {
    loaded.kinematics.as_ref().ok_or_else(|| {
        failed(
            function,
            "the model has no kinematic description (no boom.toml beside its deck)",
        )
    })
}

fn numbers(function: &str, key: &str, value: &Dynamic) -> Result<Vec<f64>, Box<EvalAltResult>> {
    value
        .read_lock::<Array>()
        .and_then(|a| a.iter().map(number).collect::<Option<Vec<_>>>())
        .ok_or_else(|| bad_argument(function, key, "an array of numbers", value))
}

/// `joints: [#{ absolute: 60.0 }, #{ stroke: 2.1 }, #{ relative: -20.0 }]`: each joint its
/// own kind (angles in degrees).
fn joint_values(value: &Dynamic) -> Result<Vec<JointValue>, Box<EvalAltResult>> {
    const F: &str = "set_posture";
    let expected =
        "an array of maps, each one of #{ absolute: deg }, #{ relative: deg }, #{ stroke: length }";
    let list = value
        .read_lock::<Array>()
        .ok_or_else(|| bad_argument(F, "joints", expected, value))?;
    list.iter()
        .map(|entry| {
            let map = entry
                .read_lock::<Map>()
                .ok_or_else(|| bad_argument(F, "joints", expected, entry))?;
            let single = match (map.len(), map.iter().next()) {
                (1, Some((k, v))) => number(v).map(|x| (k.as_str(), x)),
                _ => None,
            };
            match single {
                Some(("absolute", a)) => Ok(JointValue::Absolute(a.to_radians())),
                Some(("relative", r)) => Ok(JointValue::Relative(r.to_radians())),
                Some(("stroke", l)) => Ok(JointValue::Stroke(l)),
                _ => Err(bad_argument(F, "joints", expected, entry)),
            }
        })
        .collect()
}

fn posture_from_map(spec: &Map) -> Result<Posture, Box<EvalAltResult>> {
    const F: &str = "set_posture";
    let mut slew = 0.0;
    let mut joints = None;
    for (key, value) in spec {
        let input = match key.as_str() {
            "slew" => {
                slew = number(value)
                    .ok_or_else(|| bad_argument(F, "slew", "a number of degrees", value))?;
                continue;
            }
            "absolute" => JointInput::Absolute(
                numbers(F, key, value)?
                    .iter()
                    .map(|d| d.to_radians())
                    .collect(),
            ),
            "relative" => JointInput::Relative(
                numbers(F, key, value)?
                    .iter()
                    .map(|d| d.to_radians())
                    .collect(),
            ),
            "strokes" => JointInput::Strokes(numbers(F, key, value)?),
            "joints" => JointInput::Mixed(joint_values(value)?),
            other => {
                return Err(bad_argument(
                    F,
                    other,
                    "one of slew, absolute, relative, strokes, joints",
                    "an unknown key",
                ))
            }
        };
        if joints.replace(input).is_some() {
            return Err(failed(
                F,
                "give only one of absolute, relative, strokes, joints",
            ));
        }
    }
    let joints =
        joints.ok_or_else(|| failed(F, "give one of absolute, relative, strokes, joints"))?;
    Ok(Posture {
        slew: slew.to_radians(),
        joints,
    })
}

fn apply(
    m: &ModelHandle,
    posture: Result<Posture, Box<EvalAltResult>>,
) -> Result<(), Box<EvalAltResult>> {
    let mut guard = m.write();
    let loaded = &mut *guard;
    let kin = loaded.kinematics.as_mut().ok_or_else(|| {
        failed(
            "set_posture",
            "the model has no kinematic description (no boom.toml beside its deck)",
        )
    })?;
    kin.set_posture(&mut loaded.model, &posture?)
        .map_err(|e| failed("set_posture", e))
}

fn degrees(values: &[f64]) -> Dynamic {
    values
        .iter()
        .map(|v| Dynamic::from_float(v.to_degrees()))
        .collect::<Array>()
        .into()
}

fn solve(m: &ModelHandle, joint: usize, spec: &Map) -> Result<Map, Box<EvalAltResult>> {
    const F: &str = "solve_linkage";
    let loaded = m.read();
    let kin = kinematics(F, &loaded)?;
    let linkage = kin
        .linkage(joint)
        .ok_or_else(|| failed(F, format!("joint {} has no linkage", joint + 1)))?;
    let angle = match (spec.get("stroke"), spec.get("angle"), spec.len()) {
        (Some(s), None, 1) => {
            let s = number(s).ok_or_else(|| bad_argument(F, "stroke", "a number", s))?;
            linkage.angle(s).map_err(|e| failed(F, e))?
        }
        (None, Some(a), 1) => number(a)
            .ok_or_else(|| bad_argument(F, "angle", "a number of degrees", a))?
            .to_radians(),
        _ => return Err(failed(F, "give exactly one of stroke, angle")),
    };
    let fwd = linkage.forward(angle).map_err(|e| failed(F, e))?;
    let mut out = Map::new();
    out.insert("angle".into(), (angle.to_degrees() as FLOAT).into());
    out.insert("stroke".into(), (fwd.stroke as FLOAT).into());
    out.insert("dl_dangle".into(), (fwd.dl_dangle as FLOAT).into());
    Ok(out)
}

#[export_module]
mod api {
    use super::*;

    /// Moves the model to the named posture of its boom.toml (`[postures.<name>]`), always
    /// starting from the reference configuration. An unknown name or an angle outside a joint's
    /// range is an error naming the joint and its range, and leaves the model unchanged.
    ///
    /// ```rhai
    /// set_posture(m, "big_arched");
    /// ```
    #[rhai_fn(name = "set_posture", return_raw)]
    pub fn set_named_posture(m: ModelHandle, name: &str) -> Result<(), Box<EvalAltResult>> {
        let posture = {
            let loaded = m.read();
            kinematics("set_posture", &loaded)?
                .named(name)
                .map_err(|e| failed("set_posture", e))
        };
        apply(&m, posture)
    }

    /// Moves the model to a posture given as a map: `slew` (degrees about +Z, default 0) and
    /// exactly one of `absolute` (boom angles above the horizontal, degrees), `relative` (joint
    /// angles, degrees), `strokes` (cylinder pin-to-pin lengths), one value per joint, or
    /// `joints` (one map per joint, each its own kind: `#{ absolute: deg }`,
    /// `#{ relative: deg }` or `#{ stroke: length }`; an absolute angle is taken from the angle
    /// of the boom before it, however that one was given). Always starts from the reference
    /// configuration; on error the model is unchanged.
    ///
    /// ```rhai
    /// set_posture(m, #{ slew: 87.0, absolute: [60.0, 10.0, -20.0, -45.0, -80.0] });
    /// set_posture(m, #{ strokes: [1.9, 2.1, 1.8, 1.7, 1.6] });
    /// set_posture(m, #{ joints: [#{ absolute: 60.0 }, #{ stroke: 2.1 }, #{ relative: -20.0 }] });
    /// ```
    #[rhai_fn(name = "set_posture", return_raw)]
    pub fn set_posture_map(m: ModelHandle, spec: Map) -> Result<(), Box<EvalAltResult>> {
        apply(&m, posture_from_map(&spec))
    }

    /// The current posture as a map: `slew` (degrees), `absolute` and `relative` (degrees, per
    /// joint), `strokes` (per joint; `()` for a joint without linkage), `cylinder_stiffness`
    /// (axial, N/m in SI models: oil columns in series with the rod at the current length;
    /// `()` for a joint without cylinder) and `tip` ([x, y, z] of `[points] tip`, if boom.toml
    /// names one).
    ///
    /// ```rhai
    /// let p = posture(m);
    /// print(p.absolute);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn posture(m: &mut ModelHandle) -> Result<Map, Box<EvalAltResult>> {
        let loaded = m.read();
        let kin = kinematics("posture", &loaded)?;
        let state = kin.state();
        let mut out = Map::new();
        out.insert("slew".into(), (state.slew.to_degrees() as FLOAT).into());
        out.insert("absolute".into(), degrees(&state.absolute()));
        out.insert("relative".into(), degrees(&state.relative));
        let strokes: Array = kin
            .strokes()
            .into_iter()
            .map(|s| s.map_or(Dynamic::UNIT, Dynamic::from_float))
            .collect();
        out.insert("strokes".into(), strokes.into());
        let stiffness: Array = kin
            .cylinder_stiffness(&loaded.model)
            .into_iter()
            .map(|k| k.map_or(Dynamic::UNIT, Dynamic::from_float))
            .collect();
        out.insert("cylinder_stiffness".into(), stiffness.into());
        if let Some(p) = kin
            .spec
            .points
            .get("tip")
            .and_then(|&n| loaded.model.nodes.get(n))
        {
            let tip: Array = p.position.iter().map(|&x| Dynamic::from_float(x)).collect();
            out.insert("tip".into(), tip.into());
        }
        Ok(out)
    }

    /// Draws the side view of the boom plane as SVG: booms, cylinders, each joint's relative and
    /// absolute angle, each cylinder's stroke, and the tip's height and reach.
    ///
    /// ```rhai
    /// set_posture(m, "big_arched");
    /// posture_svg(m, "out/big_arched.svg");
    /// ```
    #[rhai_fn(return_raw)]
    pub fn posture_svg(m: ModelHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        let loaded = m.read();
        let kin = kinematics("posture_svg", &loaded)?;
        let svg = crate::kinematics::picture::posture_svg(&loaded.model, kin);
        crate::io::atomic_write(std::path::Path::new(path), svg.as_bytes())
            .map_err(|e| failed("posture_svg", format!("{path}: {e}")))
    }

    /// Solves joint `joint`'s linkage (1-based, in boom.toml order) for `#{ stroke: L }` or
    /// `#{ angle: deg }`: a map of `angle` (relative, degrees), `stroke` and `dl_dangle` (length
    /// per radian). Outside the joint's valid range it is an error naming the joint and range.
    ///
    /// ```rhai
    /// let s = solve_linkage(m, 2, #{ stroke: 1.85 });
    /// print(s.angle);
    /// ```
    #[rhai_fn(name = "solve_linkage", return_raw)]
    pub fn solve_linkage_index(
        m: ModelHandle,
        joint: INT,
        spec: Map,
    ) -> Result<Map, Box<EvalAltResult>> {
        let count = kinematics("solve_linkage", &m.read())?.joint_count();
        if joint < 1 || joint as usize > count {
            return Err(bad_argument(
                "solve_linkage",
                "joint",
                &format!("a joint number 1 to {count}"),
                joint,
            ));
        }
        solve(&m, joint as usize - 1, &spec)
    }

    /// Solves the linkage of the joint called `joint` (its boom.toml name) for
    /// `#{ stroke: L }` or `#{ angle: deg }`: a map of `angle`, `stroke` and `dl_dangle`.
    ///
    /// ```rhai
    /// let s = solve_linkage(m, "boom2", #{ angle: 30.0 });
    /// print(s.stroke);
    /// ```
    #[rhai_fn(name = "solve_linkage", return_raw)]
    pub fn solve_linkage_name(
        m: ModelHandle,
        joint: &str,
        spec: Map,
    ) -> Result<Map, Box<EvalAltResult>> {
        let index = {
            let loaded = m.read();
            let kin = kinematics("solve_linkage", &loaded)?;
            let names = kin.joint_names();
            names.iter().position(|n| *n == joint).ok_or_else(|| {
                bad_argument(
                    "solve_linkage",
                    "joint",
                    &format!("one of {}", names.join(", ")),
                    joint,
                )
            })?
        };
        solve(&m, index, &spec)
    }
}
