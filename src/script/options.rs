//! Option maps of script functions: typed getters, and unknown keys rejected so that a misspelt
//! option is an error rather than silently ignored.

use super::error::bad_argument;
use super::model::ModelHandle;
use rhai::{Array, Dynamic, EvalAltResult, Map};

/// A map of options read by one function: typed getters, and unknown keys rejected so that a
/// misspelt option is an error rather than silently ignored.
pub(super) struct Options<'a> {
    pub(super) function: &'static str,
    pub(super) map: &'a Map,
}

impl<'a> Options<'a> {
    pub(super) fn new(
        function: &'static str,
        map: &'a Map,
        known: &[&str],
    ) -> Result<Self, Box<EvalAltResult>> {
        if let Some(key) = map.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(bad_argument(
                function,
                key,
                &format!("one of the options {}", known.join(", ")),
                "an unknown option",
            ));
        }
        Ok(Options { function, map })
    }

    pub(super) fn number(&self, key: &str) -> Result<Option<f64>, Box<EvalAltResult>> {
        self.map
            .get(key)
            .map(|v| to_number(v).ok_or_else(|| self.wrong(key, "a number", v)))
            .transpose()
    }

    pub(super) fn count(&self, key: &str) -> Result<Option<usize>, Box<EvalAltResult>> {
        self.map
            .get(key)
            .map(|v| {
                v.as_int()
                    .ok()
                    .and_then(|i| usize::try_from(i).ok())
                    .ok_or_else(|| self.wrong(key, "a whole number ≥ 0", v))
            })
            .transpose()
    }

    pub(super) fn array(&self, key: &str) -> Result<Option<Array>, Box<EvalAltResult>> {
        self.map
            .get(key)
            .map(|v| {
                v.clone()
                    .try_cast::<Array>()
                    .ok_or_else(|| self.wrong(key, "an array", v))
            })
            .transpose()
    }

    pub(super) fn required(&self, key: &str) -> Result<f64, Box<EvalAltResult>> {
        self.number(key)?
            .ok_or_else(|| bad_argument(self.function, key, "a number (required)", "nothing"))
    }

    /// A positive whole number, `default` when absent.
    pub(super) fn positive(&self, key: &str, default: usize) -> Result<usize, Box<EvalAltResult>> {
        match self.map.get(key) {
            None => Ok(default),
            Some(v) => match v.as_int() {
                Ok(n) if n > 0 => Ok(n as usize),
                _ => Err(self.wrong(key, "a positive integer", v)),
            },
        }
    }

    /// The `outputs` option: node ids or named points of the model's boom.toml, as
    /// `(grid ids, names)`.
    pub(super) fn named_outputs(
        &self,
        m: &ModelHandle,
    ) -> Result<(Vec<u32>, Vec<String>), Box<EvalAltResult>> {
        let expected = "an array of node ids or named points (required)";
        let Some(a) = self.array("outputs")? else {
            return Err(bad_argument(self.function, "outputs", expected, "nothing"));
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
                    .map_err(|_| self.wrong("outputs", expected, v))?;
                named(&name)
                    .or_else(|| name.parse().ok())
                    .map(|id| (id, name.clone()))
                    .ok_or_else(|| {
                        self.wrong(
                            "outputs",
                            "node ids or points named in the boom.toml's [points]",
                            v,
                        )
                    })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(|pairs| pairs.into_iter().unzip())
    }

    pub(super) fn wrong(&self, key: &str, expected: &str, got: &Dynamic) -> Box<EvalAltResult> {
        bad_argument(self.function, key, expected, describe_value(got))
    }
}

pub(super) fn to_number(v: &Dynamic) -> Option<f64> {
    v.as_float()
        .ok()
        .or_else(|| v.as_int().ok().map(|i| i as f64))
}

pub(super) fn describe_value(v: &Dynamic) -> String {
    if v.is_string() {
        format!("{:?}", v.to_string())
    } else {
        format!("{v} ({})", v.type_name())
    }
}
