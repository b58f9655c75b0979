//! `boomdyn run SCRIPT [--set name=value]…`: one script, evaluated once.

use super::{new_engine, render, Sources};
use crate::solve::sweep::Shard;
use rhai::{Dynamic, EvalAltResult, Scope, FLOAT, INT};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A `--set` value. Not a `Dynamic`, which is neither `Send` nor `Sync` and so cannot be a
/// command-line argument type.
#[derive(Debug, Clone, PartialEq)]
pub enum Constant {
    Int(INT),
    Float(FLOAT),
    Text(String),
}

impl From<Constant> for Dynamic {
    fn from(c: Constant) -> Self {
        match c {
            Constant::Int(i) => Dynamic::from_int(i),
            Constant::Float(x) => Dynamic::from_float(x),
            Constant::Text(s) => s.into(),
        }
    }
}

/// Parses `name=value` into a script constant: an integer when the value parses as one (`3`), a
/// float when it parses as a finite number (`7.5`, `1e-3`), otherwise the text (`big_arched`).
/// `inf` and `nan` stay text: a posture named "nan" is more likely than a deliberate NaN.
pub fn parse_set(arg: &str) -> Result<(String, Constant), String> {
    let (name, value) = arg
        .split_once('=')
        .ok_or_else(|| format!("--set {arg}: expected name=value"))?;
    let name = name.trim();
    if !rhai::is_valid_identifier(name) {
        return Err(format!(
            "--set {arg}: {name:?} is not a script variable name (letters, digits, _; not \
             starting with a digit)"
        ));
    }
    let value = if let Ok(i) = value.parse::<INT>() {
        Constant::Int(i)
    } else if let Some(x) = value.parse::<FLOAT>().ok().filter(|x| x.is_finite()) {
        Constant::Float(x)
    } else {
        Constant::Text(value.to_string())
    };
    Ok((name.to_string(), value))
}

/// Runs the script at `path` with `constants` in its scope; with `shard`, each `sweep` of the
/// script does only that share. The error is the rendered text (`script.rhai:LINE:COL: message`,
/// source line, caret, call chain).
pub fn run_file(
    path: &Path,
    constants: Vec<(String, Constant)>,
    shard: Option<Shard>,
) -> Result<(), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the script: {e}", path.display()))?;
    let mut engine = new_engine(Arc::new(AtomicBool::new(false)));
    if let Some(shard) = shard {
        super::sweep::set_shard(&mut engine, shard);
    }
    let mut scope = Scope::new();
    for (name, value) in constants {
        scope.push_constant_dynamic(name, value.into());
    }
    let name = path.display().to_string();
    let mut sources = Sources::default();
    let main = sources.add(name.clone(), text.clone());
    let result = engine
        .compile_with_scope(&scope, &text)
        .map_err(Box::<EvalAltResult>::from)
        .and_then(|mut ast| {
            // Relative `import` paths then resolve beside the script.
            ast.set_source(name);
            engine.eval_ast_with_scope::<Dynamic>(&mut scope, &ast)
        });
    result
        .map(drop)
        .map_err(|e| render(&e, &sources, main).trim_end().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_values_become_int_float_or_string() {
        let text = |s: &str| Constant::Text(s.into());
        assert_eq!(parse_set("n=3"), Ok(("n".into(), Constant::Int(3))));
        assert_eq!(parse_set("p=7.5").unwrap().1, Constant::Float(7.5));
        assert_eq!(parse_set("p=1e-3").unwrap().1, Constant::Float(1e-3));
        assert_eq!(parse_set("s=abc").unwrap().1, text("abc"));
        assert_eq!(parse_set("s=nan").unwrap().1, text("nan"));
        assert_eq!(parse_set("s=a=b").unwrap().1, text("a=b"));
        assert!(parse_set("novalue").is_err());
        assert!(parse_set("1x=2").is_err());
    }
}
