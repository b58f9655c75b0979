//! The named parts of a loaded model, for finding one's way around it in the REPL: points, joints
//! and postures of its boom.toml, and the deck's element groups.

use super::error::{bad_argument, failed};
use super::model::ModelHandle;
use super::posture::kinematics;
use super::Registry;
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map, FLOAT, INT};

pub(super) fn register(registry: &mut Registry) {
    registry.add_topic(
        "inspect",
        "what a model names: points, joints, postures (boom.toml), element groups",
        exported_module!(api),
    );
}

fn xyz(p: &nalgebra::Vector3<f64>) -> Dynamic {
    Dynamic::from_array(p.iter().map(|&x| Dynamic::from_float(x)).collect())
}

#[export_module]
mod api {
    use super::*;

    /// The named points of the boom.toml (`[points]`): a map of name → node id.
    ///
    /// ```rhai
    /// print(points(m));   // #{tip: 40001, ...}
    /// ```
    #[rhai_fn(return_raw)]
    pub fn points(m: ModelHandle) -> Result<Map, Box<EvalAltResult>> {
        let loaded = m.read();
        let kin = kinematics("points", &loaded)?;
        Ok(kin
            .spec
            .points
            .iter()
            .map(|(name, &id)| (name.as_str().into(), Dynamic::from_int(INT::from(id))))
            .collect())
    }

    /// One named point of the boom.toml: its node and current position.
    ///
    /// A map of `node` (grid id) and `position` ([x, y, z] in the current posture, basic frame).
    /// An unknown name is an error listing the known ones.
    ///
    /// ```rhai
    /// let tip = m.point("tip");
    /// print(tip.position[2]);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn point(m: &mut ModelHandle, name: &str) -> Result<Map, Box<EvalAltResult>> {
        const F: &str = "point";
        let loaded = m.read();
        let kin = kinematics(F, &loaded)?;
        let known = || {
            let names: Vec<&str> = kin.spec.points.keys().map(String::as_str).collect();
            if names.is_empty() {
                "a point named in the boom.toml's [points] (it has none)".to_string()
            } else {
                format!("one of the boom.toml's points ({})", names.join(", "))
            }
        };
        let id = *kin
            .spec
            .points
            .get(name)
            .ok_or_else(|| bad_argument(F, "name", &known(), format!("{name:?}")))?;
        let node =
            loaded.model.nodes.get(id).ok_or_else(|| {
                failed(F, format!("point {name:?}: grid {id} is not in the model"))
            })?;
        let mut out = Map::new();
        out.insert("node".into(), Dynamic::from_int(INT::from(id)));
        out.insert("position".into(), xyz(&node.position));
        Ok(out)
    }

    /// The joints of the boom.toml with their limits, current angles and strokes.
    ///
    /// An array in boom.toml order of maps: `name`, `parent`, `child`, `hinge` ([parent node,
    /// child node]), `min_deg`, `max_deg`, the current `relative` and `absolute` angle (degrees),
    /// `stroke` (current cylinder length; `()` without a linkage) and `cylinder` (its CBUSH id,
    /// or `()`).
    ///
    /// ```rhai
    /// for j in joints(m) { print(`${j.name}: ${j.relative}° (${j.min_deg} … ${j.max_deg})`); }
    /// ```
    #[rhai_fn(return_raw)]
    pub fn joints(m: ModelHandle) -> Result<Array, Box<EvalAltResult>> {
        let loaded = m.read();
        let kin = kinematics("joints", &loaded)?;
        let state = kin.state();
        let absolute = state.absolute();
        let strokes = kin.strokes();
        Ok(kin
            .spec
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let mut out = Map::new();
                out.insert("name".into(), j.name.clone().into());
                out.insert("parent".into(), j.parent.clone().into());
                out.insert("child".into(), j.child.clone().into());
                let hinge: Array = j.hinge.iter().map(|&n| INT::from(n).into()).collect();
                out.insert("hinge".into(), hinge.into());
                out.insert("min_deg".into(), (j.min_deg as FLOAT).into());
                out.insert("max_deg".into(), (j.max_deg as FLOAT).into());
                let angle = |v: Option<&f64>| v.map_or(Dynamic::UNIT, |a| a.to_degrees().into());
                out.insert("relative".into(), angle(state.relative.get(i)));
                out.insert("absolute".into(), angle(absolute.get(i)));
                let stroke = strokes.get(i).copied().flatten();
                out.insert(
                    "stroke".into(),
                    stroke.map_or(Dynamic::UNIT, Dynamic::from_float),
                );
                let cylinder = j.cylinder.as_ref().map(|c| INT::from(c.element));
                out.insert(
                    "cylinder".into(),
                    cylinder.map_or(Dynamic::UNIT, Dynamic::from_int),
                );
                Dynamic::from_map(out)
            })
            .collect())
    }

    /// The names of the boom.toml's postures (`[postures.<name>]`), for `set_posture`.
    ///
    /// ```rhai
    /// for p in postures(m) { set_posture(m, p); print(posture(m).tip); }
    /// ```
    #[rhai_fn(return_raw)]
    pub fn postures(m: ModelHandle) -> Result<Array, Box<EvalAltResult>> {
        let loaded = m.read();
        let kin = kinematics("postures", &loaded)?;
        Ok(kin.spec.postures.keys().map(|n| n.clone().into()).collect())
    }

    /// The deck's element groups (HyperMesh components).
    ///
    /// A map of name → `#{ id, elements }` (the `$HMNAME COMP` id, the number of member
    /// elements); empty for a deck without components.
    ///
    /// ```rhai
    /// for (g, name) in groups(m) { print(`${name}: ${g.elements} elements`); }
    /// ```
    pub fn groups(m: ModelHandle) -> Map {
        let loaded = m.read();
        loaded
            .model
            .groups
            .iter()
            .map(|g| {
                let mut out = Map::new();
                out.insert("id".into(), Dynamic::from_int(INT::from(g.id)));
                out.insert("elements".into(), Dynamic::from_int(g.members.len() as INT));
                (g.name.as_str().into(), Dynamic::from_map(out))
            })
            .collect()
    }
}
