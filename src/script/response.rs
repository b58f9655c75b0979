//! Dynamic response in scripts: `run_transient`, `run_periodic`, and the `Response` type
//! (amplitude over the steady window, CSV).

use super::error::{bad_argument, failed};
use super::excitation::ExcitationHandle;
use super::modal::ModesHandle;
use super::model::ModelHandle;
use super::options::{to_number, Options};
use super::Registry;
use crate::solve::periodic::{run_periodic as periodic, PeriodicOptions};
use crate::solve::transient::{run_transient as transient, Damping, Response, TransientOptions};
use rhai::plugin::*;
use rhai::{Array, Dynamic, Map};
use std::sync::Arc;

/// A response as scripts hold it (shared, read-only).
#[derive(Debug, Clone)]
pub struct ResponseHandle(pub Arc<Response>);

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<ResponseHandle>("Response");
    registry.add_topic(
        "response",
        "dynamic response: modal transient, periodic steady state, amplitudes, CSV",
        exported_module!(api),
    );
}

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
            let o = Options::new(f, &m, &["alpha", "beta"])?;
            return Ok(Damping::Rayleigh {
                alpha: o.number("alpha")?.unwrap_or(0.0),
                beta: o.number("beta")?.unwrap_or(0.0),
            });
        }
        Err(bad_argument(
            f,
            "damping",
            "a ratio, an array of ratios or #{ alpha, beta }",
            v.type_name(),
        ))
    }

    /// The `outputs` option: node ids or named points of the model's boom.toml, as
    /// `(grid ids, names)`.
    pub(super) fn outputs(
        &self,
        m: &ModelHandle,
    ) -> Result<(Vec<u32>, Vec<String>), Box<EvalAltResult>> {
        let f = self.function;
        let expected = "an array of node ids or named points (required)";
        let Some(a) = self
            .map
            .get("outputs")
            .and_then(|v| v.clone().try_cast::<Array>())
        else {
            return Err(bad_argument(f, "outputs", expected, "another value"));
        };
        let model = m.read();
        let named = |name: &str| -> Option<u32> {
            model
                .kinematics
                .as_ref()
                .and_then(|k| k.spec.points.get(name).copied())
        };
        a.iter()
            .map(|v| {
                if let Some(id) = v.as_int().ok().and_then(|i| u32::try_from(i).ok()) {
                    return Ok((id, id.to_string()));
                }
                let name = v
                    .clone()
                    .into_string()
                    .map_err(|_| bad_argument(f, "outputs", expected, v.type_name()))?;
                named(&name)
                    .or_else(|| name.parse().ok())
                    .map(|id| (id, name.clone()))
                    .ok_or_else(|| {
                        bad_argument(
                            f,
                            "outputs",
                            "node ids or points named in the boom.toml's [points]",
                            format!("\"{name}\""),
                        )
                    })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(|pairs| pairs.into_iter().unzip())
    }
}

/// The grid id of a response output given as a name (`"tip"`) or an id.
pub(super) fn output_of(
    function: &str,
    r: &Response,
    point: &Dynamic,
) -> Result<u32, Box<EvalAltResult>> {
    let name = match point.as_int() {
        Ok(i) => i.to_string(),
        Err(_) => point.to_string(),
    };
    r.output(&name).ok_or_else(|| {
        bad_argument(
            function,
            "point",
            &format!("one of the response's outputs ({})", r.names.join(", ")),
            &name,
        )
    })
}

fn direction(function: &str, dir: &str) -> Result<usize, Box<EvalAltResult>> {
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

#[export_module]
mod api {
    use super::*;

    /// Modal transient response from rest: each modal equation integrated exactly for loads
    /// linear between time steps (no stability limit).
    ///
    /// Options: `modes` (from `run_modal`, required), `dt` and `duration` (s, required),
    /// `damping` (a ratio, an array of ratios per mode, or `#{ alpha, beta }` for Rayleigh,
    /// required), `outputs` (node ids or named points of the boom.toml, required). The excitation's load points must be node ids.
    ///
    /// ```rhai
    /// let r = run_transient(m, exc, #{ modes: modes, dt: 0.01, duration: 120.0, damping: 0.02, outputs: [40001] });
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_transient(
        m: ModelHandle,
        exc: ExcitationHandle,
        opts: Map,
    ) -> Result<ResponseHandle, Box<EvalAltResult>> {
        const F: &str = "run_transient";
        let o = Options::new(F, &opts, &["modes", "dt", "duration", "damping", "outputs"])?;
        let modes = o.modes()?;
        let (outputs, names) = o.outputs(&m)?;
        let options = TransientOptions {
            modes: None,
            dt: o.required("dt")?,
            duration: o.required("duration")?,
            damping: o.damping()?,
            outputs,
        };
        let r = transient(&modes.0, &exc.0, &options).map_err(|e| failed(F, e))?;
        Ok(ResponseHandle(Arc::new(r.with_names(names))))
    }

    /// Exact periodic steady state of a pumping excitation: its Fourier harmonics through the
    /// modal frequency response, summed (the mean through the static modal response).
    ///
    /// Options: `modes`, `damping`, `outputs` as for `run_transient`; `periods` (default 5) and
    /// `samples_per_period` (default 200).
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
        let o = Options::new(
            F,
            &opts,
            &[
                "modes",
                "damping",
                "outputs",
                "periods",
                "samples_per_period",
            ],
        )?;
        let modes = o.modes()?;
        let (outputs, names) = o.outputs(&m)?;
        let options = PeriodicOptions {
            modes: None,
            damping: o.damping()?,
            outputs,
            periods: o.positive("periods", 5)?,
            samples_per_period: o.positive("samples_per_period", 200)?,
        };
        let r = periodic(&modes.0, &exc.0, &options).map_err(|e| failed(F, e))?;
        Ok(ResponseHandle(Arc::new(r.with_names(names))))
    }

    /// (max − min)/2 of the displacement at output `point` (a named point such as "tip", or a
    /// node id) in direction "x", "y" or "z" (basic) over the steady window: the last 5 pumping
    /// periods, or the whole record.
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

    /// Writes the displacements as CSV, `t,<p>.ux,<p>.uy,<p>.uz` per output p (m, basic frame),
    /// one row per time; the file is replaced atomically.
    ///
    /// ```rhai
    /// r.to_csv("out/tip.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn to_csv(r: &mut ResponseHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        r.0.to_csv(std::path::Path::new(path))
            .map_err(|e| failed("to_csv", e))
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
        format!(
            "Response: {} outputs, {} samples over {} s",
            r.0.points.len(),
            r.0.times.len(),
            r.0.times.last().copied().unwrap_or(0.0)
        )
    }
}
