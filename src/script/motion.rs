//! Boom motion in scripts: cylinder drives (`step`, `drive_table`, `+`) and `run_motion`
//! (the rigid or the flexible model) returning a `Motion` (joint angles, strokes, cylinder
//! forces, point paths; the flexible model adds deflections and energy).

use super::error::{bad_argument, failed};
use super::model::ModelHandle;
use super::options::{to_number, Options};
use super::response::output_in;
use super::Registry;
use crate::multibody::{
    flexible_motion, rigid_motion, Drive, FlexibleOptions, FlexibleStart, Motion, MotionOptions,
    Step,
};
use nalgebra::Vector3;
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map, FLOAT};
use std::sync::Arc;

/// A motion as scripts hold it (shared, read-only).
#[derive(Debug, Clone)]
pub struct MotionHandle(pub Arc<Motion>);

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<Drive>("Drive");
    registry.register_type::<MotionHandle>("Motion");
    registry.add_topic(
        "motion",
        "boom motion under cylinder drives: STEP drives, rigid and flexible models, cylinder forces",
        exported_module!(api),
    );
}

/// Standard gravity (m/s²) of the SI models, along −Z.
const GRAVITY: f64 = 9.80665;

fn drives(o: &Options<'_>, joints: usize) -> Result<Vec<Option<Drive>>, Box<EvalAltResult>> {
    let expected =
        format!("an array of {joints} drives (step(...), drive_table(...) or () for a held joint)");
    let list = o
        .array("drives")?
        .ok_or_else(|| bad_argument(o.function, "drives", &expected, "nothing"))?;
    if list.len() != joints {
        return Err(bad_argument(
            o.function,
            "drives",
            &expected,
            format!("{} entries", list.len()),
        ));
    }
    list.into_iter()
        .map(|d| {
            if d.is_unit() {
                Ok(None)
            } else {
                d.clone()
                    .try_cast::<Drive>()
                    .map(Some)
                    .ok_or_else(|| o.wrong("drives", &expected, &d))
            }
        })
        .collect()
}

fn joint_index(function: &str, m: &Motion, joint: &Dynamic) -> Result<usize, Box<EvalAltResult>> {
    let expected = format!(
        "a joint number 1 to {} or one of {}",
        m.joints.len(),
        m.joints.join(", ")
    );
    if let Ok(i) = joint.as_int() {
        if i >= 1 && (i as usize) <= m.joints.len() {
            return Ok(i as usize - 1);
        }
    } else if let Some(k) = m.joints.iter().position(|j| *j == joint.to_string()) {
        return Ok(k);
    }
    Err(bad_argument(function, "joint", &expected, joint))
}

fn flexible_part<'a>(
    function: &str,
    m: &'a Motion,
) -> Result<&'a crate::multibody::FlexibleHistory, Box<EvalAltResult>> {
    m.flexible.as_ref().ok_or_else(|| {
        failed(
            function,
            "the motion is the rigid model's: run_motion with model: \"flexible\"",
        )
    })
}

fn floats(values: impl IntoIterator<Item = f64>) -> Array {
    values.into_iter().map(Dynamic::from_float).collect()
}

#[export_module]
mod api {
    use super::*;

    /// The STEP drive of multibody codes: `h0` before `t0`, `h1` after `t1` (seconds; heights
    /// are stroke changes in model units, m for the SI models), the cubic 3x² − 2x³ between.
    /// Add steps with `+` for a manoeuvre of several phases.
    ///
    /// ```rhai
    /// let d1 = step(0.0, 0.0, 10.0, 0.28);
    /// let d2 = step(10.0, 0.0, 20.0, -0.14) + step(30.0, 0.0, 40.0, 0.12);
    /// ```
    #[rhai_fn(return_raw)]
    pub fn step(t0: FLOAT, h0: FLOAT, t1: FLOAT, h1: FLOAT) -> Result<Drive, Box<EvalAltResult>> {
        Step::new(t0, h0, t1, h1)
            .map(|s| Drive::Steps(vec![s]))
            .map_err(|e| failed("step", e))
    }

    /// The sum of two step drives.
    ///
    /// ```rhai
    /// let d = step(0.0, 0.0, 1.0, 0.01) + step(5.0, 0.0, 6.0, -0.01);
    /// ```
    #[rhai_fn(name = "+", return_raw)]
    pub fn add(a: Drive, b: Drive) -> Result<Drive, Box<EvalAltResult>> {
        a.plus(&b).ok_or_else(|| {
            failed(
                "+",
                "only step drives add up; write a table as one drive_table",
            )
        })
    }

    /// A piecewise-linear drive from `[[t, stroke change], …]` (times increasing), constant
    /// before the first point and after the last.
    ///
    /// ```rhai
    /// let d = drive_table([[0.0, 0.0], [2.0, 0.05], [8.0, 0.05], [10.0, 0.0]]);
    /// ```
    #[rhai_fn(return_raw)]
    pub fn drive_table(points: Array) -> Result<Drive, Box<EvalAltResult>> {
        const F: &str = "drive_table";
        let pairs = points
            .iter()
            .map(|p| {
                p.read_lock::<Array>()
                    .and_then(|a| match a.as_slice() {
                        [t, v] => Some((to_number(t)?, to_number(v)?)),
                        _ => None,
                    })
                    .ok_or_else(|| bad_argument(F, "points", "pairs [t, value] of numbers", p))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Drive::table(pairs).map_err(|e| failed(F, e))
    }

    /// Moves the boom from its current posture by driving its cylinders and returns the
    /// `Motion`: joint angles, strokes and cylinder forces and the paths of `outputs`.
    ///
    /// `model: "rigid"` (the default): the booms as rigid bodies with the mass and inertia of
    /// their mesh on the prescribed strokes, cylinder forces by inverse dynamics.
    /// `model: "flexible"`: each boom a floating-frame body carrying its own component modes
    /// (computed from its mesh), each cylinder an oil spring in series with its stroke; the
    /// motion also gives the deflection from the rigid path and the energy. `model: "oil"`:
    /// the same with rigid booms, the cylinders' oil the only compliance.
    ///
    /// Options: `drives` (one per joint: a drive of the cylinder's stroke change, or `()` to
    /// hold the joint; required), `duration` and `dt` (s, required), `outputs` (node ids or
    /// named points, default none), `model`, `gravity` (m/s², default 9.80665, along −Z).
    /// Flexible and oil models: `modes` (fixed-interface modes per boom, default 8), `damping`
    /// (ratio of every mode of the mechanism, default 0.02), `rho_infinity` (integrator's
    /// spectral radius at infinite frequency, default 0.8; 1 keeps the energy), `tolerance`
    /// (local error per step, m, default 1e-6), `start` ("static": hanging in equilibrium, the
    /// default; "rest": undeformed, gravity released at t = 0).
    ///
    /// ```rhai
    /// let r = run_motion(m, #{ drives: [step(0.0, 0.0, 10.0, 0.28), (), (), ()], duration: 15.0, dt: 0.01, outputs: ["tip"] });
    /// print(r.max_force(1));
    /// let f = run_motion(m, #{ drives: [step(0.0, 0.0, 1.0, 0.01), (), (), ()], duration: 5.0, dt: 0.01, outputs: ["tip"], model: "flexible", damping: 0.02 });
    /// print(f.deflection("tip")[100]);
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_motion(m: ModelHandle, opts: Map) -> Result<MotionHandle, Box<EvalAltResult>> {
        const F: &str = "run_motion";
        const FLEXIBLE_KEYS: [&str; 5] = ["modes", "damping", "rho_infinity", "tolerance", "start"];
        let o = Options::new(
            F,
            &opts,
            &[
                "drives",
                "duration",
                "dt",
                "outputs",
                "model",
                "gravity",
                "modes",
                "damping",
                "rho_infinity",
                "tolerance",
                "start",
            ],
        )?;
        let kind = opts
            .get("model")
            .map_or_else(|| "rigid".to_string(), |v| v.to_string());
        if !["rigid", "flexible", "oil"].contains(&kind.as_str()) {
            return Err(bad_argument(
                F,
                "model",
                "\"rigid\", \"flexible\" or \"oil\"",
                kind,
            ));
        }
        let flexible = kind != "rigid";
        if !flexible {
            if let Some(key) = FLEXIBLE_KEYS.iter().find(|k| opts.contains_key(**k)) {
                return Err(failed(
                    F,
                    format!(
                        "`{key}` belongs to the flexible and oil models: add model: \"flexible\""
                    ),
                ));
            }
        }
        let (outputs, names) = if opts.contains_key("outputs") {
            o.outputs(&m)?
        } else {
            (vec![], vec![])
        };
        let loaded = m.read();
        let kin = loaded.kinematics.as_ref().ok_or_else(|| {
            failed(
                F,
                "the model has no kinematic description (no boom.toml beside its deck)",
            )
        })?;
        let options = MotionOptions {
            drives: drives(&o, kin.joint_count())?,
            duration: o.required("duration")?,
            dt: o.required("dt")?,
            outputs,
            gravity: Vector3::new(0.0, 0.0, -o.number("gravity")?.unwrap_or(GRAVITY)),
        };
        let motion = if flexible {
            let defaults = FlexibleOptions::default();
            let start = match opts.get("start").map(|v| v.to_string()) {
                None => defaults.start,
                Some(s) if s == "static" => FlexibleStart::Static,
                Some(s) if s == "rest" => FlexibleStart::Rest,
                Some(s) => return Err(bad_argument(F, "start", "\"static\" or \"rest\"", s)),
            };
            let flex = FlexibleOptions {
                modes: o.count("modes")?.unwrap_or(defaults.modes),
                damping: o.number("damping")?.unwrap_or(defaults.damping),
                rho_infinity: o.number("rho_infinity")?.unwrap_or(defaults.rho_infinity),
                tolerance: o.number("tolerance")?.unwrap_or(defaults.tolerance),
                start,
                rigid_booms: kind == "oil",
            };
            flexible_motion(&loaded.model, kin, &options, &flex)
        } else {
            rigid_motion(&loaded.model, kin, &options)
        }
        .map_err(|e| failed(F, e))?;
        Ok(MotionHandle(Arc::new(motion.with_names(names))))
    }

    /// The deflection of an output point from its rigid path, flexible minus rigid:
    /// `[[dx, dy, dz], …]` (basic, one per sample); flexible model only.
    ///
    /// ```rhai
    /// let d = f.deflection("tip");
    /// print(d[d.len() - 1]);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn deflection(r: &mut MotionHandle, point: Dynamic) -> Result<Array, Box<EvalAltResult>> {
        const F: &str = "deflection";
        let id = output_in(F, &r.0.names, &r.0.points, &point)?;
        let i = r.0.points.iter().position(|&p| p == id).unwrap_or_default();
        let flex = flexible_part(F, &r.0)?;
        let d = &flex.deflections[i];
        Ok((0..r.0.times.len())
            .map(|k| Dynamic::from_array(floats([d[0][k], d[1][k], d[2][k]])))
            .collect())
    }

    /// Total energy (kinetic, elastic, oil and gravity; J) at each sample; flexible model only.
    /// Constant in a free vibration without damping and with `rho_infinity: 1.0`.
    ///
    /// ```rhai
    /// let e = f.energy();
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn energy(r: &mut MotionHandle) -> Result<Array, Box<EvalAltResult>> {
        Ok(floats(
            flexible_part("energy", &r.0)?.energy.iter().copied(),
        ))
    }

    /// Natural frequencies (Hz, ascending) of the flexible mechanism linearised about its
    /// static equilibrium at the start; flexible model only.
    ///
    /// ```rhai
    /// print(f.frequencies()[0]);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn frequencies(r: &mut MotionHandle) -> Result<Array, Box<EvalAltResult>> {
        Ok(floats(
            flexible_part("frequencies", &r.0)?
                .frequencies
                .iter()
                .copied(),
        ))
    }

    /// The sample times (s).
    ///
    /// ```rhai
    /// let t = r.times();
    /// ```
    #[rhai_fn(pure)]
    pub fn times(r: &mut MotionHandle) -> Array {
        floats(r.0.times.iter().copied())
    }

    /// Relative angle (degrees) of a joint (number from 1, or name) at every sample.
    ///
    /// ```rhai
    /// let a = r.angles(2);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn angles(r: &mut MotionHandle, joint: Dynamic) -> Result<Array, Box<EvalAltResult>> {
        let j = joint_index("angles", &r.0, &joint)?;
        Ok(floats(r.0.angles[j].iter().map(|a| a.to_degrees())))
    }

    /// Cylinder pin-to-pin length of a joint at every sample.
    ///
    /// ```rhai
    /// let s = r.strokes("boom1");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn strokes(r: &mut MotionHandle, joint: Dynamic) -> Result<Array, Box<EvalAltResult>> {
        let j = joint_index("strokes", &r.0, &joint)?;
        Ok(floats(r.0.strokes[j].iter().copied()))
    }

    /// Cylinder force of a joint (N in SI models; positive pushes the cylinder's ends apart)
    /// at every sample.
    ///
    /// ```rhai
    /// let f = r.forces(1);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn forces(r: &mut MotionHandle, joint: Dynamic) -> Result<Array, Box<EvalAltResult>> {
        let j = joint_index("forces", &r.0, &joint)?;
        Ok(floats(r.0.forces[j].iter().copied()))
    }

    /// The largest cylinder force magnitude of a joint over the run.
    ///
    /// ```rhai
    /// print(r.max_force(1));
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn max_force(r: &mut MotionHandle, joint: Dynamic) -> Result<FLOAT, Box<EvalAltResult>> {
        let j = joint_index("max_force", &r.0, &joint)?;
        Ok(r.0.forces[j].iter().fold(0.0, |m, f| m.max(f.abs())))
    }

    /// The path of an output point: `[[x, y, z], …]` (basic, one per sample).
    ///
    /// ```rhai
    /// let p = r.path("tip");
    /// print(p[p.len() - 1]);
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn path(r: &mut MotionHandle, point: Dynamic) -> Result<Array, Box<EvalAltResult>> {
        let id = output_in("path", &r.0.names, &r.0.points, &point)?;
        let i = r.0.points.iter().position(|&p| p == id).unwrap_or_default();
        let p = &r.0.positions[i];
        Ok((0..r.0.times.len())
            .map(|k| Dynamic::from_array(floats([p[0][k], p[1][k], p[2][k]])))
            .collect())
    }

    /// Writes the motion as CSV: `t`, per joint `<joint>.angle_deg,<joint>.stroke,<joint>.force`,
    /// per output `<p>.x,<p>.y,<p>.z` (and for the flexible model `<p>.dx,<p>.dy,<p>.dz`, the
    /// deflection from the rigid path, then `energy`); the file is replaced atomically.
    ///
    /// ```rhai
    /// r.to_csv("out/motion.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn to_csv(r: &mut MotionHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        crate::io::atomic_write(std::path::Path::new(path), r.0.csv_text().as_bytes())
            .map_err(|e| failed("to_csv", format!("{path}: {e}")))
    }

    /// One line describing the motion.
    ///
    /// ```rhai
    /// print(r);
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(r: &mut MotionHandle) -> String {
        format!(
            "Motion ({}): {} joints, {} outputs, {} samples over {} s",
            if r.0.flexible.is_some() {
                "flexible"
            } else {
                "rigid"
            },
            r.0.joints.len(),
            r.0.names.len(),
            r.0.times.len(),
            r.0.times.last().copied().unwrap_or(0.0)
        )
    }
}
