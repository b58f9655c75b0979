//! `sweep(m, #{…})` and the `SweepTable` type: postures × pumping pressures × frequencies in one
//! call (the work is in `crate::solve::sweep`). The command line's `--shard K/N` reaches
//! `sweep` through the engine's tag ([`SweepContext`]), as does the REPL's Ctrl-C flag.

use super::error::{bad_argument, failed};
use super::model::ModelHandle;
use super::options::{describe_value, to_number, Options};
use super::posture::{kinematics, posture_from_map};
use super::Registry;
use crate::solve::sweep::{
    model_key, run, Event, Plan, Shard, SweepOutput, SweepPosture, SweepSpec, SweepTable,
};
use rhai::plugin::*;
use rhai::{Array, Dynamic, Engine, Map, FLOAT};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A sweep table as scripts hold it (shared, read-only).
#[derive(Debug, Clone)]
pub struct SweepTableHandle(pub Arc<SweepTable>);

/// What a sweep needs from the program that runs the script: its shard and the flag that
/// interrupts it. Kept as the engine's default tag.
#[derive(Debug, Clone)]
pub struct SweepContext {
    pub cancel: Arc<AtomicBool>,
    pub shard: Option<Shard>,
}

/// Makes every `sweep` of scripts run on `engine` do only shard `shard`.
pub fn set_shard(engine: &mut Engine, shard: Shard) {
    let tag = engine.default_tag_mut();
    if let Some(mut context) = tag.write_lock::<SweepContext>() {
        context.shard = Some(shard);
    }
}

pub(super) fn register(registry: &mut Registry) {
    registry.register_type::<SweepTableHandle>("SweepTable");
    registry.add_topic(
        "sweep",
        "postures × pumping conditions in one call: tip amplitudes as a table, sharded runs",
        exported_module!(api),
    );
}

const OPTIONS: [&str; 9] = [
    "postures",
    "pressures_mpa",
    "frequencies_hz",
    "outputs",
    "modes",
    "damping",
    "harmonics",
    "name",
    "out_dir",
];

fn numbers(o: &Options, key: &str) -> Result<Vec<f64>, Box<EvalAltResult>> {
    let expected = "an array of numbers (required)";
    let a = o
        .array(key)?
        .ok_or_else(|| bad_argument(o.function, key, expected, "nothing"))?;
    a.iter()
        .map(|v| to_number(v).ok_or_else(|| o.wrong(key, "an array of numbers", v)))
        .collect()
}

fn text(o: &Options, key: &str) -> Result<Option<String>, Box<EvalAltResult>> {
    o.map
        .get(key)
        .map(|v| {
            v.clone()
                .into_string()
                .map_err(|_| o.wrong(key, "a string", v))
        })
        .transpose()
}

fn postures(o: &Options, m: &ModelHandle) -> Result<Vec<SweepPosture>, Box<EvalAltResult>> {
    let f = o.function;
    let expected = "an array of posture names or maps with a `name` (required)";
    let list = o
        .array("postures")?
        .ok_or_else(|| bad_argument(f, "postures", expected, "nothing"))?;
    let loaded = m.read();
    let kin = kinematics(f, &loaded)?;
    list.iter()
        .map(|p| {
            if let Ok(name) = p.clone().into_string() {
                let posture = kin.named(&name).map_err(|e| failed(f, e))?;
                return Ok(SweepPosture {
                    label: name,
                    posture,
                });
            }
            let mut spec = p
                .clone()
                .try_cast::<Map>()
                .ok_or_else(|| bad_argument(f, "postures", expected, describe_value(p)))?;
            let label = spec
                .remove("name")
                .and_then(|n| n.into_string().ok())
                .ok_or_else(|| {
                    bad_argument(
                        f,
                        "postures",
                        "maps with a `name` string",
                        describe_value(p),
                    )
                })?;
            Ok(SweepPosture {
                label,
                posture: posture_from_map(f, &spec)?,
            })
        })
        .collect()
}

/// A progress bar on stderr (drawn only when stderr is a terminal).
fn progress_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix("sweep");
    bar
}

#[export_module]
mod api {
    use super::*;

    /// Amplitudes at the outputs for every posture × pumping pressure × frequency.
    ///
    /// Each combination is the periodic steady state of the model's `[pipe]` pumping excitation,
    /// reduced to the amplitude (max − min)/2 in X, Y and Z of each of the `outputs`. The modes are solved once per
    /// posture and shared by its conditions, which run in parallel. The model is left in the
    /// posture it was in.
    ///
    /// Options: `postures` (names from the boom.toml, or maps as for `set_posture` with a
    /// `name`), `pressures_mpa`, `frequencies_hz`, `outputs` (named points or node ids), `damping`
    /// (as for `run_periodic`) — all required; `modes` (per posture, default 20), `harmonics`
    /// (of the pumping waveform, default 50), `name` (of the files, default "sweep"), `out_dir`:
    /// each finished condition is written to `out_dir/parts/<name>/` at once and read back instead
    /// of recomputed when the sweep is run again with the same parameters; the whole table goes to
    /// `out_dir/<name>.csv` and `.md`. Run under `boomdyn run --shard K/N`, a sweep computes only
    /// its share (`out_dir` required) and `boomdyn merge out_dir` assembles the table.
    ///
    /// ```rhai
    /// let t = sweep(m, #{ postures: ["big_arched", "horizontal"], pressures_mpa: [7.0, 10.0],
    ///                     frequencies_hz: [0.2, 0.267], outputs: ["tip"], modes: 20,
    ///                     damping: 0.02, out_dir: "out/sweep" });
    /// print(t);
    /// ```
    #[rhai_fn(return_raw)]
    pub fn sweep(
        ctx: NativeCallContext,
        m: ModelHandle,
        opts: Map,
    ) -> Result<SweepTableHandle, Box<EvalAltResult>> {
        const F: &str = "sweep";
        let o = Options::new(F, &opts, &OPTIONS)?;
        let context = ctx.tag().and_then(|t| t.clone().try_cast::<SweepContext>());
        let shard = context.as_ref().and_then(|c| c.shard);
        let (nodes, names) = o.outputs(&m)?;
        let spec = SweepSpec {
            name: text(&o, "name")?.unwrap_or_else(|| "sweep".into()),
            postures: postures(&o, &m)?,
            pressures_mpa: numbers(&o, "pressures_mpa")?,
            frequencies_hz: numbers(&o, "frequencies_hz")?,
            outputs: nodes
                .into_iter()
                .zip(names)
                .map(|(node, name)| SweepOutput { node, name })
                .collect(),
            modes: o.positive("modes", 20)?,
            damping: o.damping()?,
            harmonics: o.count("harmonics")?,
        };
        let out_dir = text(&o, "out_dir")?.map(PathBuf::from);
        if let (Some(s), None) = (shard, &out_dir) {
            return Err(failed(
                F,
                format!("a sharded run (--shard {s}) writes parts: give `out_dir`"),
            ));
        }
        let loaded = m.read();
        let kin = kinematics(F, &loaded)?;
        let mut files: Vec<PathBuf> = loaded
            .source
            .iter()
            .chain(&loaded.inputs)
            .cloned()
            .collect();
        files.push(kin.file.clone());
        files.sort();
        files.dedup();
        let plan = Plan {
            shard,
            out_dir,
            model_key: model_key(&files, &loaded.model).map_err(|e| failed(F, e))?,
            cancel: context.as_ref().map(|c| c.cancel.as_ref()),
        };
        let bar = progress_bar();
        let observer = |event: Event| match event {
            Event::Start { conditions, done } => {
                bar.set_length(conditions as u64);
                bar.set_position(done as u64);
            }
            Event::Modes { posture } => bar.set_message(format!("modes of {posture}")),
            Event::Condition => bar.inc(1),
        };
        let table = run(&loaded.model, kin, &spec, &plan, &observer);
        bar.finish_and_clear();
        table
            .map(|t| SweepTableHandle(Arc::new(t)))
            .map_err(|e| failed(F, e))
    }

    /// Writes the table as CSV, one row per condition and output.
    ///
    /// Columns `posture,pressure_mpa,frequency_hz,output,amplitude_x,amplitude_y,amplitude_z`,
    /// amplitudes in model units (m); the file is replaced atomically.
    ///
    /// ```rhai
    /// t.to_csv("out/sweep.csv");
    /// ```
    #[rhai_fn(pure, return_raw)]
    pub fn to_csv(t: &mut SweepTableHandle, path: &str) -> Result<(), Box<EvalAltResult>> {
        crate::io::atomic_write(std::path::Path::new(path), t.0.csv_text().as_bytes())
            .map_err(|e| failed("to_csv", format!("{path}: {e}")))
    }

    /// The table as Markdown, amplitudes in mm.
    ///
    /// ```rhai
    /// print(t.to_markdown());
    /// ```
    #[rhai_fn(pure)]
    pub fn to_markdown(t: &mut SweepTableHandle) -> String {
        t.0.markdown()
    }

    /// The rows as maps, for use in scripts.
    ///
    /// Each has `posture`, `pressure_mpa`, `frequency_hz`, `output`, and `x`, `y`, `z`
    /// (amplitudes in model units).
    ///
    /// ```rhai
    /// for row in t.rows() { print(`${row.posture}: ${row.y}`); }
    /// ```
    #[rhai_fn(pure)]
    pub fn rows(t: &mut SweepTableHandle) -> Array {
        t.0.rows
            .iter()
            .map(|r| {
                let mut row = Map::new();
                row.insert("posture".into(), r.posture.clone().into());
                row.insert("pressure_mpa".into(), (r.pressure_mpa as FLOAT).into());
                row.insert("frequency_hz".into(), (r.frequency_hz as FLOAT).into());
                row.insert("output".into(), r.output.clone().into());
                for (key, a) in ["x", "y", "z"].iter().zip(r.amplitude) {
                    row.insert((*key).into(), (a as FLOAT).into());
                }
                Dynamic::from_map(row)
            })
            .collect()
    }

    /// The table as text, with how many conditions were computed and how many were read.
    ///
    /// The Markdown table, then the row count and how many conditions were computed and how many
    /// read from the parts of an earlier run.
    ///
    /// ```rhai
    /// print(t);
    /// ```
    #[rhai_fn(name = "to_string", pure)]
    pub fn to_string(t: &mut SweepTableHandle) -> String {
        format!(
            "{}SweepTable: {} rows; {} conditions computed, {} read from parts\n",
            t.0.markdown(),
            t.0.rows.len(),
            t.0.computed,
            t.0.reused
        )
    }
}
