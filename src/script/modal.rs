//! Normal modes in scripts: `run_modal`, and the `Modes` type (frequencies, shapes, MAC, table,
//! ParaView export).

use super::error::{bad_argument, failed};
use super::model::ModelHandle;
use super::options::Options;
use super::Registry;
use crate::fe::assembly::AssemblyOptions;
use crate::fe::MassKind;
use crate::solve::normal_modes::{normal_modes, Modes, ModesRequest};
use rhai::plugin::*;
use std::sync::Arc;

/// Modes as scripts hold them (shared, read-only).
#[derive(Debug, Clone)]
pub struct ModesHandle(
    pub Arc<Modes>,
    /// The named points of the model's boom.toml when the modes were solved, for `shape`.
    pub Arc<std::collections::BTreeMap<String, u32>>,
);

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<ModesHandle>("Modes");
    registry.add_topic(
        "modal",
        "normal modes: solve, frequencies, shapes, MAC, ParaView export",
        exported_module!(api),
    );
}

/// Mode number (1-based, as in Nastran tables) → index.
fn mode_index(modes: &Modes, mode: rhai::INT, function: &str) -> Result<usize, Box<EvalAltResult>> {
    let n = modes.eigenvalues.len();
    if mode < 1 || mode as usize > n {
        return Err(bad_argument(
            function,
            "mode",
            &format!("a mode number from 1 to {n}"),
            mode,
        ));
    }
    Ok(mode as usize - 1)
}

#[export_module]
mod api {
    use super::*;

    /// Solves the normal modes of the model in its current state (SOL 103).
    ///
    /// Options: `count` (number of modes; default: the deck's EIGRL/EIGR ND), `from_hz`, `to_hz`
    /// (frequency range), `spc` (SPC set id; default: the case control's), `mass` ("lumped" or
    /// "coupled"; default: PARAM,COUPMASS). Shapes are normalised to unit generalised mass.
    /// Ctrl-C in the REPL stops the solve after the current Lanczos step.
    ///
    /// ```rhai
    /// let modes = run_modal(m, #{ count: 30 });
    /// print(modes.frequencies());
    /// ```
    #[rhai_fn(return_raw)]
    pub fn run_modal(
        ctx: NativeCallContext,
        m: ModelHandle,
        opts: rhai::Map,
    ) -> Result<ModesHandle, Box<EvalAltResult>> {
        const F: &str = "run_modal";
        let o = Options::new(F, &opts, &["count", "from_hz", "to_hz", "spc", "mass"])?;
        let count = match opts.get("count") {
            None => None,
            Some(v) => match v.as_int() {
                Ok(n) if n > 0 => Some(n as usize),
                _ => return Err(bad_argument(F, "count", "a positive integer", v)),
            },
        };
        let spc = match opts.get("spc") {
            None => None,
            Some(v) => match v.as_int() {
                Ok(n) if n > 0 => Some(n as u32),
                _ => return Err(bad_argument(F, "spc", "a positive SPC set id", v)),
            },
        };
        let mass = match opts.get("mass").map(|v| v.clone().into_string()) {
            None => None,
            Some(Ok(s)) if s == "lumped" => Some(MassKind::Lumped),
            Some(Ok(s)) if s == "coupled" => Some(MassKind::Coupled),
            Some(_) => {
                return Err(bad_argument(
                    F,
                    "mass",
                    "\"lumped\" or \"coupled\"",
                    "another value",
                ))
            }
        };
        let request = ModesRequest {
            count,
            range_hz: (o.number("from_hz")?, o.number("to_hz")?),
            assembly: AssemblyOptions { spc_set: spc, mass },
            // Ctrl-C in the REPL stops a long solve between Lanczos steps.
            cancel: ctx
                .tag()
                .and_then(|t| t.clone().try_cast::<crate::script::sweep::SweepContext>())
                .map(|c| c.cancel),
        };
        let loaded = m.read();
        // A progress bar on stderr, drawn only when stderr is a terminal.
        let bar = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} modes, {msg} ({elapsed})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix("run_modal");
        let progress = |p: crate::solve::ModalProgress| {
            bar.set_length(p.wanted as u64);
            bar.set_position(p.converged as u64);
            bar.set_message(format!("{:?}", p.phase).to_lowercase());
        };
        let result = normal_modes(&loaded.model, &request, &progress);
        bar.finish_and_clear();
        let modes = result.map_err(|e| failed(F, e))?;
        let points = loaded
            .kinematics
            .as_ref()
            .map(|k| k.spec.points.clone())
            .unwrap_or_default();
        Ok(ModesHandle(Arc::new(modes), Arc::new(points)))
    }

    /// Natural frequencies in Hz, lowest first.
    ///
    /// ```rhai
    /// let f = modes.frequencies();
    /// print(f[0]);
    /// ```
    #[rhai_fn(pure)]
    pub fn frequencies(modes: &mut ModesHandle) -> rhai::Array {
        modes
            .0
            .frequencies_hz
            .iter()
            .map(|&f| Dynamic::from_float(f))
            .collect()
    }

    /// Number of modes computed.
    ///
    /// ```rhai
    /// print(modes.count());
    /// ```
    #[rhai_fn(pure)]
    pub fn count(modes: &mut ModesHandle) -> rhai::INT {
        modes.0.eigenvalues.len() as rhai::INT
    }

    /// Mode shape (mode NUMBER, 1-based, as in Nastran tables) at a grid id or a point named
    /// in the boom.toml's `[points]`, in the global frame: `[ux, uy, uz, rx, ry, rz]` (unit
    /// generalised mass).
    ///
    /// ```rhai
    /// let s = modes.shape(1, 40001);
    /// let t = modes.shape(1, "tip");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn shape(
        modes: &mut ModesHandle,
        mode: rhai::INT,
        node: Dynamic,
    ) -> Result<rhai::Array, Box<EvalAltResult>> {
        const F: &str = "shape";
        let i = mode_index(&modes.0, mode, F)?;
        let id = match node.as_int() {
            Ok(id) => u32::try_from(id).ok(),
            Err(_) => modes.1.get(&node.to_string()).copied(),
        };
        let d = id.and_then(|id| modes.0.shape_at(i, id)).ok_or_else(|| {
            bad_argument(
                F,
                "node",
                "the id of a grid of the model or a point named in its boom.toml",
                &node,
            )
        })?;
        Ok(d.iter().map(|&v| Dynamic::from_float(v)).collect())
    }

    /// Modal assurance criterion matrix against another set of modes of the same mesh
    /// (rows: these modes, columns: the other's), on the grid translations.
    ///
    /// ```rhai
    /// let mac = modes.mac(other_modes);
    /// print(mac[0][0]);
    /// ```
    #[rhai_fn(pure)]
    pub fn mac(modes: &mut ModesHandle, other: ModesHandle) -> rhai::Array {
        modes
            .0
            .mac(&other.0)
            .into_iter()
            .map(|row| Dynamic::from_array(row.into_iter().map(Dynamic::from_float).collect()))
            .collect()
    }

    /// The modes as a text table: mode, frequency, eigenvalue, effective mass in X, Y, Z.
    ///
    /// ```rhai
    /// print(modes.table());
    /// ```
    #[rhai_fn(pure)]
    pub fn table(modes: &mut ModesHandle) -> String {
        let m = &modes.0;
        let mut s = String::from(
            " mode  frequency (Hz)      eigenvalue  eff. mass X   eff. mass Y   eff. mass Z\n",
        );
        for i in 0..m.eigenvalues.len() {
            let e = m.effective_mass[i];
            s.push_str(&format!(
                "{:>5} {:>15.6} {:>15.6e} {:>12.4e} {:>13.4e} {:>13.4e}\n",
                i + 1,
                m.frequencies_hz[i],
                m.eigenvalues[i],
                e[0],
                e[1],
                e[2]
            ));
        }
        s
    }

    /// What `print(modes)` and the REPL show: the mode count and the table of `modes.table()`.
    ///
    /// ```rhai
    /// print(modes);
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(modes: &mut ModesHandle) -> String {
        format!(
            "Modes: {} modes\n{}",
            modes.0.eigenvalues.len(),
            table(modes)
        )
    }

    /// Writes the model with every mode shape (translations) as a ParaView .vtu file.
    ///
    /// ```rhai
    /// export_vtk(m, modes, "out/modes.vtu");
    /// ```
    #[rhai_fn(return_raw)]
    pub fn export_vtk(
        m: ModelHandle,
        modes: ModesHandle,
        path: &str,
    ) -> Result<(), Box<EvalAltResult>> {
        let loaded = m.read();
        let fields: Vec<crate::io::vtk::PointField> = (0..modes.0.eigenvalues.len())
            .map(|i| crate::io::vtk::PointField {
                name: format!("mode_{:03}_{:.4}Hz", i + 1, modes.0.frequencies_hz[i]),
                components: 3,
                values: modes
                    .0
                    .shape(i)
                    .iter()
                    .flat_map(|d| [d[0], d[1], d[2]])
                    .collect(),
            })
            .collect();
        crate::io::vtk::write_vtu(&loaded.model, &fields, std::path::Path::new(path))
            .map_err(|e| failed("export_vtk", format!("{path}: {e}")))
    }
}
