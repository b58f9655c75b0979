//! Dynamic response in scripts: `run_transient`, `run_periodic`, `run_frf`, the `Response` type
//! (amplitude over the steady window, CSV, ParaView time series) and the `Frf` type (magnitude,
//! phase, CSV).

use super::error::{bad_argument, failed};
use super::excitation::ExcitationHandle;
use super::modal::ModesHandle;
use super::model::ModelHandle;
use super::options::{to_number, Options};
use super::Registry;
use crate::excitation::Excitation;
use crate::solve::frf::{frf, Frf, FrfOptions, HarmonicLoad};
use crate::solve::periodic::{run_periodic as periodic, PeriodicOptions};
use crate::solve::static_solve::{Flexibility, StaticError};
use crate::solve::transient::{
    run_transient as transient, Damping, Quantity, Response, Start, StaticCorrection,
    TransientOptions,
};
use nalgebra::{Complex, Matrix3, Vector3};
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map};
use std::path::Path;
use std::sync::Arc;

/// A response as scripts hold it (shared, read-only).
#[derive(Debug, Clone)]
pub struct ResponseHandle(pub Arc<Response>);

/// A frequency response as scripts hold it (shared, read-only).
#[derive(Debug, Clone)]
pub struct FrfHandle(pub Arc<Frf>);

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<ResponseHandle>("Response");
    registry.register_type::<FrfHandle>("Frf");
    registry.add_topic(
        "response",
        "dynamic response: modal transient, periodic steady state, frequency response, \
         amplitudes, CSV, ParaView",
        exported_module!(api),
    );
}

/// The options every response function reads besides `modes`, `damping` and `outputs`.
const COMMON: [&str; 6] = ["modes", "damping", "outputs", "residual", "frame", "count"];

/// The options only the response functions read.
impl Options<'_> {
    pub(super) fn modes(&self) -> Result<ModesHandle, Box<EvalAltResult>> {
        self.map
            .get("modes")
            .and_then(|v| v.clone().try_cast::<ModesHandle>())
            .ok_or_else(|| {
                bad_argument(
                    self.function,
                    "modes",
                    "the Modes of run_modal (required)",
                    "another value",
                )
            })
    }

    pub(super) fn damping(&self) -> Result<Damping, Box<EvalAltResult>> {
        let f = self.function;
        let Some(v) = self.map.get("damping") else {
            return Err(bad_argument(
                f,
                "damping",
                "a ratio, an array of ratios or #{ alpha, beta } (required)",
                "nothing",
            ));
        };
        if let Some(z) = to_number(v) {
            return Ok(Damping::Ratio(z));
        }
        if let Some(a) = v.clone().try_cast::<Array>() {
            return a
                .iter()
                .map(to_number)
                .collect::<Option<Vec<f64>>>()
                .map(Damping::PerMode)
                .ok_or_else(|| bad_argument(f, "damping", "an array of numbers", "another array"));
        }
        if let Some(m) = v.clone().try_cast::<Map>() {
            let o = Options::new(f, &m, &["alpha", "beta", "table"])?;
            if let Some(rows) = o.array("table")? {
                if m.len() > 1 {
                    return Err(bad_argument(
                        f,
                        "damping",
                        "either #{ alpha, beta } or #{ table }",
                        "both",
                    ));
                }
                let expected = "a table [[f_hz, ratio], …]";
                return rows
                    .iter()
                    .map(|row| {
                        let pair = row.clone().try_cast::<Array>().filter(|p| p.len() == 2);
                        match pair
                            .as_deref()
                            .map(|p| (to_number(&p[0]), to_number(&p[1])))
                        {
                            Some((Some(hz), Some(z))) => Ok([hz, z]),
                            _ => Err(bad_argument(f, "damping.table", expected, row)),
                        }
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map(Damping::Table);
            }
            return Ok(Damping::Rayleigh {
                alpha: o.number("alpha")?.unwrap_or(0.0),
                beta: o.number("beta")?.unwrap_or(0.0),
            });
        }
        Err(bad_argument(
            f,
            "damping",
            "a ratio, an array of ratios, #{ alpha, beta } or #{ table: [[f_hz, ratio], …] }",
            v.type_name(),
        ))
    }

    /// `modes` option count: the lowest `count` modes of `modes` (default: all).
    fn mode_count(&self) -> Result<Option<usize>, Box<EvalAltResult>> {
        match self.count("count")? {
            Some(0) => Err(bad_argument(
                self.function,
                "count",
                "a positive number of modes",
                0,
            )),
            other => Ok(other),
        }
    }

    fn flag(&self, key: &str) -> Result<bool, Box<EvalAltResult>> {
        match self.map.get(key) {
            None => Ok(false),
            Some(v) => v.as_bool().map_err(|_| self.wrong(key, "true or false", v)),
        }
    }

    /// `start`: "rest" (default) or "static".
    fn start(&self) -> Result<Start, Box<EvalAltResult>> {
        match self.map.get("start") {
            None => Ok(Start::Rest),
            Some(v) => match v.clone().into_string().as_deref() {
                Ok("rest") => Ok(Start::Rest),
                Ok("static") => Ok(Start::Static),
                _ => Err(self.wrong("start", "\"rest\" or \"static\"", v)),
            },
        }
    }

    /// `frame`: "global" (default, `None`) or the name of a body of the boom.toml.
    fn frame(&self, m: &ModelHandle) -> Result<Option<(Matrix3<f64>, String)>, Box<EvalAltResult>> {
        let Some(v) = self.map.get("frame") else {
            return Ok(None);
        };
        let name = v
            .clone()
            .into_string()
            .map_err(|_| self.wrong("frame", "\"global\" or a body name", v))?;
        if name == "global" {
            return Ok(None);
        }
        let model = m.read();
        let Some(k) = model.kinematics.as_ref() else {
            return Err(bad_argument(
                self.function,
                "frame",
                "\"global\" (the model has no boom.toml, so no bodies)",
                format!("\"{name}\""),
            ));
        };
        let axes = k.body_axes(&name).ok_or_else(|| {
            let bodies: Vec<&str> = k.spec.bodies.iter().map(|b| b.name.as_str()).collect();
            bad_argument(
                self.function,
                "frame",
                &format!(
                    "\"global\" or a boom arm or the turntable of the boom.toml ({})",
                    bodies.join(", ")
                ),
                format!("\"{name}\""),
            )
        })?;
        Ok(Some((axes, name)))
    }

    /// The `outputs` option: node ids or named points of the model's boom.toml, as
    /// `(grid ids, names)`.
    pub(super) fn outputs(
        &self,
        m: &ModelHandle,
    ) -> Result<(Vec<u32>, Vec<String>), Box<EvalAltResult>> {
        let Some(a) = self
            .map
            .get("outputs")
            .and_then(|v| v.clone().try_cast::<Array>())
        else {
            return Err(bad_argument(
                self.function,
                "outputs",
                "an array of node ids or named points (required)",
                "another value",
            ));
        };
        a.iter()
            .map(|v| point_id(self.function, "outputs", m, v))
            .collect::<Result<Vec<_>, _>>()
            .map(|pairs| pairs.into_iter().unzip())
    }

    /// The static flexibility between `loads` and `outputs` when the model is supported: always
    /// computed for the static error; required with `residual: true`.
    fn statics(
        &self,
        m: &ModelHandle,
        modes: &ModesHandle,
        loads: &[u32],
        outputs: &[u32],
    ) -> Result<Option<StaticCorrection>, Box<EvalAltResult>> {
        let apply = self.flag("residual")?;
        let model = m.read();
        match Flexibility::new(&model.model, &modes.0, loads, outputs) {
            Ok(f) => Ok(Some(StaticCorrection {
                flexibility: Arc::new(f),
                apply,
            })),
            // A free structure has no static solution: no error estimate, no correction.
            Err(StaticError::Singular { .. } | StaticError::UnknownGrid(_)) if !apply => Ok(None),
            Err(e) => Err(failed(self.function, e)),
        }
    }
}

/// A node given as an id or a point named in the boom.toml's [points]: (grid id, name).
fn point_id(
    function: &str,
    argument: &str,
    m: &ModelHandle,
    v: &Dynamic,
) -> Result<(u32, String), Box<EvalAltResult>> {
    if let Some(id) = v.as_int().ok().and_then(|i| u32::try_from(i).ok()) {
        return Ok((id, id.to_string()));
    }
    let expected = "node ids or points named in the boom.toml's [points]";
    let name = v
        .clone()
        .into_string()
        .map_err(|_| bad_argument(function, argument, expected, v.type_name()))?;
    let model = m.read();
    model
        .kinematics
        .as_ref()
        .and_then(|k| k.spec.points.get(&name).copied())
        .or_else(|| name.parse().ok())
        .map(|id| (id, name.clone()))
        .ok_or_else(|| bad_argument(function, argument, expected, format!("\"{name}\"")))
}

/// Grid ids of an excitation's load points (those that are not ids are reported by the solver).
fn load_ids(exc: &Excitation) -> Vec<u32> {
    exc.load_points()
        .iter()
        .filter_map(|p| p.name().parse().ok())
        .collect()
}

/// `to_csv` quantities: "u", "v", "a".
fn quantities(function: &'static str, opts: &Map) -> Result<Vec<Quantity>, Box<EvalAltResult>> {
    let o = Options::new(function, opts, &["quantities"])?;
    let expected = "an array of \"u\", \"v\", \"a\"";
    let Some(a) = o.array("quantities")? else {
        return Ok(vec![Quantity::Displacement]);
    };
    let q = a
        .iter()
        .map(|v| match v.clone().into_string().as_deref() {
            Ok("u") => Ok(Quantity::Displacement),
            Ok("v") => Ok(Quantity::Velocity),
            Ok("a") => Ok(Quantity::Acceleration),
            _ => Err(bad_argument(function, "quantities", expected, v)),
        })
        .collect::<Result<Vec<_>, _>>()?;
    if q.is_empty() {
        return Err(bad_argument(function, "quantities", expected, "[]"));
    }
    Ok(q)
}

/// `run_frf` loads: a map or an array of maps `#{ node, dir, value }`, value a number or
/// `[re, im]`; loads at the same node add up.
fn harmonic_loads(
    m: &ModelHandle,
    loads: &Dynamic,
) -> Result<Vec<HarmonicLoad>, Box<EvalAltResult>> {
    const F: &str = "run_frf";
    let items: Array = match loads.clone().try_cast::<Array>() {
        Some(a) => a,
        None => vec![loads.clone()],
    };
    let mut out: Vec<HarmonicLoad> = Vec::new();
    for item in &items {
        let Some(map) = item.clone().try_cast::<Map>() else {
            return Err(bad_argument(
                F,
                "loads",
                "#{ node, dir, value } or an array of them",
                item.type_name(),
            ));
        };
        let o = Options::new(F, &map, &["node", "dir", "value"])?;
        let node = map.get("node").ok_or_else(|| {
            bad_argument(F, "node", "a node id or named point (required)", "nothing")
        })?;
        let (node, _) = point_id(F, "node", m, node)?;
        let dir = map
            .get("dir")
            .and_then(|d| d.clone().into_string().ok())
            .ok_or_else(|| bad_argument(F, "dir", "\"x\", \"y\" or \"z\" (required)", "nothing"))?;
        let d = direction(F, &dir)?;
        let value = match map.get("value") {
            None => Complex::new(1.0, 0.0),
            Some(v) => match (to_number(v), v.clone().try_cast::<Array>()) {
                (Some(x), _) => Complex::new(x, 0.0),
                (None, Some(p)) if p.len() == 2 => match (to_number(&p[0]), to_number(&p[1])) {
                    (Some(re), Some(im)) => Complex::new(re, im),
                    _ => return Err(o.wrong("value", "a number or [re, im]", v)),
                },
                _ => return Err(o.wrong("value", "a number or [re, im]", v)),
            },
        };
        let i = match out.iter().position(|l| l.node == node) {
            Some(i) => i,
            None => {
                out.push(HarmonicLoad {
                    node,
                    force: Vector3::zeros(),
                });
                out.len() - 1
            }
        };
        out[i].force[d] += value;
    }
    if out.is_empty() {
        return Err(bad_argument(F, "loads", "at least one load", "none"));
    }
    Ok(out)
}

/// The grid id of a response output given as a name (`"tip"`) or an id.
pub(super) fn output_of(
    function: &str,
    r: &Response,
    point: &Dynamic,
) -> Result<u32, Box<EvalAltResult>> {
    output_in(function, &r.names, &r.points, point)
}

/// The grid id of the output `point` (a name or an id) among `names`/`points`.
pub(super) fn output_in(
    function: &str,
    names: &[String],
    points: &[u32],
    point: &Dynamic,
) -> Result<u32, Box<EvalAltResult>> {
    let name = match point.as_int() {
        Ok(i) => i.to_string(),
        Err(_) => point.to_string(),
    };
    names
        .iter()
        .position(|n| *n == name)
        .map(|i| points[i])
        .or_else(|| name.parse().ok().filter(|id| points.contains(id)))
        .ok_or_else(|| {
            bad_argument(
                function,
                "point",
                &format!("one of the outputs ({})", names.join(", ")),
                &name,
            )
        })
}

pub(super) fn direction(function: &str, dir: &str) -> Result<usize, Box<EvalAltResult>> {
    match dir {
        "x" | "X" => Ok(0),
        "y" | "Y" => Ok(1),
        "z" | "Z" => Ok(2),
        _ => Err(bad_argument(
            function,
            "direction",
            "\"x\", \"y\" or \"z\"",
            dir,
        )),
    }
}

/// Frame rotation, names and the shared modes applied to a response computed in basic.
fn finish(
    r: Response,
    names: Vec<String>,
    frame: Option<(Matrix3<f64>, String)>,
    modes: &ModesHandle,
) -> ResponseHandle {
    let mut r = r.with_names(names);
    r.modal.shapes = Some(modes.0.clone());
    ResponseHandle(Arc::new(match frame {
        Some((axes, name)) => r.in_frame(&axes, &name),
        None => r,
    }))
}

/// The response's static error for scripts: a number, or `()` when unknown.
fn error_value(e: Option<f64>) -> Dynamic {
    e.map_or(Dynamic::UNIT, Dynamic::from_float)
}

/// Writes the deformed mesh of every `every`-th sample as .vtu files beside `path` and the .pvd
/// collection at `path`.
fn write_series(
    m: &ModelHandle,
    r: &Response,
    path: &str,
    every: usize,
) -> Result<(), Box<EvalAltResult>> {
    const F: &str = "export_vtk";
    let Some(modes) = r.modal.shapes.as_ref() else {
        return Err(failed(F, "the response carries no mode shapes"));
    };
    let loaded = m.read();
    if loaded.model.nodes.len() != modes.dofs.n_grids {
        return Err(failed(
            F,
            "the model's grids differ from those of the response's modes",
        ));
    }
    let pvd = Path::new(path);
    let stem = pvd
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| bad_argument(F, "path", "a file path such as \"out/run.pvd\"", path))?;
    let dir = pvd.parent().unwrap_or(Path::new(""));
    let n = r.modal.modes;
    let vectors = modes.solution.vectors.as_ref().subcols(0, n);
    let mut entries = Vec::new();
    for j in (0..r.times.len()).step_by(every) {
        let q = r.modal.at(j);
        let x: Vec<f64> = (0..vectors.nrows())
            .map(|row| (0..n).map(|i| vectors[(row, i)] * q[i]).sum())
            .collect();
        let field = crate::io::vtk::PointField {
            name: "displacement".into(),
            components: 3,
            values: modes
                .dofs
                .grid_displacements(&x)
                .iter()
                .flat_map(|d| [d[0], d[1], d[2]])
                .collect(),
        };
        let file = format!("{stem}_{j:06}.vtu");
        crate::io::vtk::write_vtu(&loaded.model, &[field], &dir.join(&file))
            .map_err(|e| failed(F, format!("{}: {e}", dir.join(&file).display())))?;
        entries.push((r.times[j], file));
    }
    crate::io::vtk::write_pvd(&entries, pvd).map_err(|e| failed(F, format!("{path}: {e}")))
}

#[export_module]
mod api {
    use super::*;

    /// Modal transient response: each modal equation integrated exactly for loads linear
    /// between time steps (no stability limit).
    ///
    /// Options: `modes` (from `run_modal`, required), `dt` and `duration` (s, required),
    /// `damping` (required: a ratio, an array of ratios per mode, `#{ alpha, beta }` for
    /// Rayleigh, or `#{ table: [[f_hz, ratio], …] }` by natural frequency, linear in between and
    /// constant beyond the ends), `outputs` (node ids or named points of the boom.toml,
    /// required), `count` (use the lowest `count` modes; default all), `start` ("rest", default,
    /// or "static": the static response to the mean load), `residual` (true: add the static
    /// correction of the modes left out; default false), `frame` ("global", default, or a body
    /// name of the boom.toml: translations along its x root→tip pin, y pin axis, z up). The
    /// excitation's load points must be node ids. The static error of the modes is computed
    /// from a static solution of the model: see `r.static_error()`.
    ///
    /// ```rhai
    /// let r = run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 120.0, damping: 0.02, outputs: [40001] });
    /// let s = run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 60.0, damping: #{ table: [[0.0, 0.02], [5.0, 0.04]] }, outputs: ["tip"], start: "static", residual: true, frame: "boom1" });
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_transient(
        m: ModelHandle,
        exc: ExcitationHandle,
        opts: Map,
    ) -> Result<ResponseHandle, Box<EvalAltResult>> {
        const F: &str = "run_transient";
        let known: Vec<&str> = COMMON
            .iter()
            .copied()
            .chain(["dt", "duration", "start"])
            .collect();
        let o = Options::new(F, &opts, &known)?;
        let modes = o.modes()?;
        let (outputs, names) = o.outputs(&m)?;
        let frame = o.frame(&m)?;
        let options = TransientOptions {
            modes: o.mode_count()?,
            dt: o.required("dt")?,
            duration: o.required("duration")?,
            damping: o.damping()?,
            start: o.start()?,
            statics: o.statics(&m, &modes, &load_ids(&exc.0), &outputs)?,
            outputs,
        };
        let r = transient(&modes.0, &exc.0, &options).map_err(|e| failed(F, e))?;
        Ok(finish(r, names, frame, &modes))
    }

    /// Exact periodic steady state of a pumping excitation: its Fourier harmonics through the
    /// modal frequency response, summed (the mean through the static modal response).
    ///
    /// Options: `modes`, `damping`, `outputs`, `count`, `residual`, `frame` as for
    /// `run_transient`; `periods` (default 5) and `samples_per_period` (default 200).
    ///
    /// ```rhai
    /// let r = run_periodic(m, exc, #{ modes: modes, damping: 0.02, outputs: [40001] });
    /// print(r.amplitude(40001, "y"));
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_periodic(
        m: ModelHandle,
        exc: ExcitationHandle,
        opts: Map,
    ) -> Result<ResponseHandle, Box<EvalAltResult>> {
        const F: &str = "run_periodic";
        let known: Vec<&str> = COMMON
            .iter()
            .copied()
            .chain(["periods", "samples_per_period"])
            .collect();
        let o = Options::new(F, &opts, &known)?;
        let modes = o.modes()?;
        let (outputs, names) = o.outputs(&m)?;
        let frame = o.frame(&m)?;
        let options = PeriodicOptions {
            modes: o.mode_count()?,
            damping: o.damping()?,
            periods: o.positive("periods", 5)?,
            samples_per_period: o.positive("samples_per_period", 200)?,
            statics: o.statics(&m, &modes, &load_ids(&exc.0), &outputs)?,
            outputs,
        };
        let r = periodic(&modes.0, &exc.0, &options).map_err(|e| failed(F, e))?;
        Ok(finish(r, names, frame, &modes))
    }

    /// Modal frequency response to harmonic loads F·e^{iΩt}: complex displacement amplitudes at
    /// the outputs for `steps` + 1 frequencies from `from_hz` to `to_hz`.
    ///
    /// `loads`: `#{ node, dir, value }` or an array of them — `node` a node id or named point,
    /// `dir` "x", "y" or "z" (basic), `value` the amplitude in N, a number or `[re, im]`
    /// (default 1). Options: `modes`, `damping`, `outputs`, `count`, `residual`, `frame` as for
    /// `run_transient`; `from_hz` (default 0), `to_hz` (required), `steps` (default 200).
    ///
    /// ```rhai
    /// let h = run_frf(m, [#{ node: 40001, dir: "z", value: 1.0 }], #{ modes: modes, damping: 0.02, to_hz: 5.0, outputs: ["tip"] });
    /// print(h.magnitude("tip", "z"));
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_frf(
        m: ModelHandle,
        loads: Dynamic,
        opts: Map,
    ) -> Result<FrfHandle, Box<EvalAltResult>> {
        const F: &str = "run_frf";
        let known: Vec<&str> = COMMON
            .iter()
            .copied()
            .chain(["from_hz", "to_hz", "steps"])
            .collect();
        let o = Options::new(F, &opts, &known)?;
        let modes = o.modes()?;
        let loads = harmonic_loads(&m, &loads)?;
        let (outputs, names) = o.outputs(&m)?;
        let frame = o.frame(&m)?;
        let nodes: Vec<u32> = loads.iter().map(|l| l.node).collect();
        let options = FrfOptions {
            modes: o.mode_count()?,
            damping: o.damping()?,
            from_hz: o.number("from_hz")?.unwrap_or(0.0),
            to_hz: o.required("to_hz")?,
            steps: o.positive("steps", 200)?,
            statics: o.statics(&m, &modes, &nodes, &outputs)?,
            outputs,
        };
        let h = frf(&modes.0, &loads, &options)
            .map_err(|e| failed(F, e))?
            .with_names(names);
        Ok(FrfHandle(Arc::new(match frame {
            Some((axes, name)) => h.in_frame(&axes, &name),
            None => h,
        })))
    }

    /// (max − min)/2 of the displacement at output `point` (a named point such as "tip", or a
    /// node id) in direction "x", "y" or "z" (basic, or the response's body frame) over the
    /// steady window: the last 5 pumping periods, or the whole record.
    ///
    /// ```rhai
    /// let a = r.amplitude("tip", "y");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn amplitude(
        r: &mut ResponseHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<f64, Box<EvalAltResult>> {
        const F: &str = "amplitude";
        let d = direction(F, dir)?;
        let id = output_of(F, &r.0, &point)?;
        r.0.amplitude(id, d)
            .ok_or_else(|| bad_argument(F, "point", "an output with samples", point))
    }

    /// Writes the displacements as CSV, `t,<p>.ux,<p>.uy,<p>.uz` per output p (m, basic frame
    /// or the response's body frame), one row per time; the file is replaced atomically.
    ///
    /// ```rhai
    /// r.to_csv("out/tip.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn to_csv(r: &mut ResponseHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        r.0.to_csv(Path::new(path)).map_err(|e| failed("to_csv", e))
    }

    /// Writes the `quantities` as CSV: "u" (displacement, m), "v" (velocity, m/s), "a"
    /// (acceleration, m/s²), columns `<p>.ux…`, `<p>.vx…`, `<p>.ax…` in the order given.
    ///
    /// ```rhai
    /// r.to_csv("out/tip.csv", #{ quantities: ["u", "v", "a"] });
    /// ```
    #[rhai_fn(name = "to_csv", pure, return_raw)]
    pub fn to_csv_quantities(
        r: &mut ResponseHandle,
        path: &str,
        opts: Map,
    ) -> Result<(), Box<EvalAltResult>> {
        const F: &str = "to_csv";
        let q = quantities(F, &opts)?;
        r.0.write_csv(Path::new(path), &q).map_err(|e| failed(F, e))
    }

    /// Relative static error of the modes used at the outputs, for the run's largest load
    /// sample: ‖u_modal − u_static‖ / ‖u_static‖ (about 1e-15 with `residual: true`); `()` when
    /// the model has no static solution (not supported).
    ///
    /// ```rhai
    /// print(r.static_error());
    /// ```
    #[rhai_fn(name = "static_error", pure)]
    pub fn static_error(r: &mut ResponseHandle) -> Dynamic {
        error_value(r.0.static_error)
    }

    /// The sample times (s).
    ///
    /// ```rhai
    /// let t = r.times();
    /// ```
    #[rhai_fn(pure)]
    pub fn times(r: &mut ResponseHandle) -> Array {
        r.0.times.iter().map(|&t| t.into()).collect()
    }

    /// One line describing the response.
    ///
    /// ```rhai
    /// print(r);
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(r: &mut ResponseHandle) -> String {
        let error = r.0.static_error.map_or(String::new(), |e| {
            format!(
                ", static error {e:.2e}{}",
                if r.0.residual { " (residual on)" } else { "" }
            )
        });
        format!(
            "Response: {} outputs, {} samples over {} s, {} modes, {} frame{error}",
            r.0.points.len(),
            r.0.times.len(),
            r.0.times.last().copied().unwrap_or(0.0),
            r.0.natural_hz.len(),
            r.0.frame
        )
    }

    /// Writes the deformed mesh over time as a ParaView .pvd collection of .vtu files beside
    /// it (`<stem>_<sample>.vtu`), the displacement reconstructed from the modal coordinates
    /// (global frame; without the residual correction).
    ///
    /// ```rhai
    /// export_vtk(m, r, "out/run.pvd");
    /// ```
    #[rhai_fn(name = "export_vtk", return_raw)]
    pub fn export_response_vtk(
        m: ModelHandle,
        r: ResponseHandle,
        path: &str,
    ) -> Result<(), Box<EvalAltResult>> {
        write_series(&m, &r.0, path, 1)
    }

    /// `export_vtk` writing every `every`-th sample only (option `every`, default 1).
    ///
    /// ```rhai
    /// export_vtk(m, r, "out/run.pvd", #{ every: 10 });
    /// ```
    #[rhai_fn(name = "export_vtk", return_raw)]
    pub fn export_response_vtk_every(
        m: ModelHandle,
        r: ResponseHandle,
        path: &str,
        opts: Map,
    ) -> Result<(), Box<EvalAltResult>> {
        let o = Options::new("export_vtk", &opts, &["every"])?;
        write_series(&m, &r.0, path, o.positive("every", 1)?)
    }

    /// The frequencies of a frequency response (Hz).
    ///
    /// ```rhai
    /// let f = h.frequencies();
    /// ```
    #[rhai_fn(pure)]
    pub fn frequencies(h: &mut FrfHandle) -> Array {
        h.0.frequencies_hz.iter().map(|&f| f.into()).collect()
    }

    /// |u| (m per unit load) at output `point` in direction "x", "y" or "z", one value per
    /// frequency.
    ///
    /// ```rhai
    /// let a = h.magnitude("tip", "z");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn magnitude(
        h: &mut FrfHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<Array, Box<EvalAltResult>> {
        const F: &str = "magnitude";
        let d = direction(F, dir)?;
        let id = output_in(F, &h.0.names, &h.0.points, &point)?;
        let v = h.0.magnitude(id, d).unwrap_or_default();
        Ok(v.into_iter().map(Dynamic::from_float).collect())
    }

    /// Phase of u in degrees, (−180, 180], at output `point` in direction "x", "y" or "z", one
    /// value per frequency.
    ///
    /// ```rhai
    /// let p = h.phase("tip", "z");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn phase(
        h: &mut FrfHandle,
        point: Dynamic,
        dir: &str,
    ) -> Result<Array, Box<EvalAltResult>> {
        const F: &str = "phase";
        let d = direction(F, dir)?;
        let id = output_in(F, &h.0.names, &h.0.points, &point)?;
        let v = h.0.phase_deg(id, d).unwrap_or_default();
        Ok(v.into_iter().map(Dynamic::from_float).collect())
    }

    /// Writes the frequency response as CSV: `f,<p>.ux_mag,<p>.ux_phase,…` (Hz, m, degrees) per
    /// output and direction, one row per frequency; replaced atomically.
    ///
    /// ```rhai
    /// h.to_csv("out/frf.csv");
    /// ```
    #[rhai_fn(name = "to_csv", pure, return_raw)]
    pub fn frf_to_csv(h: &mut FrfHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        h.0.to_csv(Path::new(path)).map_err(|e| failed("to_csv", e))
    }

    /// Relative static error of the modes used at the outputs for the load (see the
    /// Response's `static_error`); `()` when unknown.
    ///
    /// ```rhai
    /// print(h.static_error());
    /// ```
    #[rhai_fn(name = "static_error", pure)]
    pub fn frf_static_error(h: &mut FrfHandle) -> Dynamic {
        error_value(h.0.static_error)
    }

    /// One line describing the frequency response.
    ///
    /// ```rhai
    /// print(h);
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn frf_to_string(h: &mut FrfHandle) -> String {
        let f = &h.0.frequencies_hz;
        format!(
            "Frf: {} outputs, {} frequencies from {} to {} Hz, {} modes, {} frame",
            h.0.points.len(),
            f.len(),
            f.first().copied().unwrap_or(0.0),
            f.last().copied().unwrap_or(0.0),
            h.0.natural_hz.len(),
            h.0.frame
        )
    }
}
