//! `help()` and `help(name)`, generated from the doc comments the functions were registered with,
//! so that the reference can never fall behind the code.

use super::Registry;
use rhai::{Engine, EvalAltResult, FuncRegistration, Module, Shared};
use std::fmt::Write as _;

/// Every topic with its functions, filled once the engine is complete.
pub(super) struct Index {
    pub topics: Vec<Topic>,
    /// (Rust type name as written in signatures, name scripts see).
    pub type_names: Vec<(&'static str, &'static str)>,
}

pub(super) struct Topic {
    pub name: &'static str,
    pub about: &'static str,
    pub functions: Vec<FunctionDoc>,
}

/// One registered function (one overload) as the metadata describes it.
pub(super) struct FunctionDoc {
    name: String,
    /// (name, Rust type) per parameter.
    params: Vec<(String, String)>,
    return_type: String,
    /// The doc comment without its `///` markers.
    doc: String,
}

/// Reads the functions of a topic module. Rhai exposes metadata only through an engine, so the
/// module is put into an otherwise empty one.
pub(super) fn document(functions: &Shared<Module>) -> Vec<FunctionDoc> {
    let mut bare = Engine::new_raw();
    bare.register_global_module(functions.clone());
    let mut docs = bare.collect_fn_metadata(
        None,
        |info| {
            let m = info.metadata;
            let mut params: Vec<(String, String)> = m
                .params_info
                .iter()
                .map(|p| match p.split_once(':') {
                    Some((n, t)) => (n.trim().to_string(), t.trim().to_string()),
                    None => ("_".to_string(), p.trim().to_string()),
                })
                .collect();
            // FuncRegistration::with_params_info puts the return type last; plugin functions
            // list exactly their parameters.
            let mut return_type = m.return_type.to_string();
            if params.len() > m.num_params {
                return_type = params.pop().map(|(_, t)| t).unwrap_or_default();
            }
            Some(FunctionDoc {
                name: m.name.to_string(),
                params,
                return_type,
                doc: doc_text(m.comments.iter().map(|c| c.as_str())),
            })
        },
        false,
    );
    docs.sort_by(|a, b| (&a.name, a.params.len()).cmp(&(&b.name, b.params.len())));
    docs
}

/// Doc comment strings (`/// …` lines or `/** … */` blocks) as plain text.
fn doc_text<'a>(comments: impl Iterator<Item = &'a str>) -> String {
    let mut lines = Vec::new();
    for comment in comments {
        for line in comment.lines() {
            let line = line.trim_start();
            let line = line
                .strip_prefix("///")
                .or_else(|| line.strip_prefix("/**"))
                .or_else(|| line.strip_prefix('*').filter(|_| !line.starts_with("*/")))
                .unwrap_or(line);
            let line = line.strip_suffix("*/").unwrap_or(line);
            lines.push(
                line.strip_prefix(' ')
                    .unwrap_or(line)
                    .trim_end()
                    .to_string(),
            );
        }
    }
    while lines.last().is_some_and(String::is_empty) {
        lines.pop();
    }
    lines.join("\n")
}

impl FunctionDoc {
    /// The first sentence of the first paragraph, for the one-line listing.
    fn summary(&self) -> String {
        let paragraph: Vec<&str> = self
            .doc
            .lines()
            .map(str::trim)
            .skip_while(|l| l.is_empty())
            .take_while(|l| !l.is_empty())
            .collect();
        let text = paragraph.join(" ");
        match text.find(". ") {
            Some(end) => text[..=end].to_string(),
            None => text,
        }
    }

    /// A receiver taken as `&mut` reads as a method (`m.summary()`); a handle taken by value as a
    /// function (`save_model(m, path)`), as in the design's examples.
    fn is_method(&self) -> bool {
        self.params
            .first()
            .is_some_and(|(_, t)| t.trim_start().starts_with("&mut"))
    }

    /// How a script calls it, with parameter names only: `m.summary()`, `load_model(path)`, `m.x`.
    fn call_form(&self) -> String {
        let names: Vec<&str> = self.params.iter().map(|(n, _)| n.as_str()).collect();
        if let Some(prop) = self.name.strip_prefix("get$") {
            return format!("{}.{prop}", names.first().unwrap_or(&"_"));
        }
        if let Some(prop) = self.name.strip_prefix("set$") {
            return format!("{}.{prop} = {}", names[0], names.get(1).unwrap_or(&"_"));
        }
        if self.is_method() {
            format!("{}.{}({})", names[0], self.name, names[1..].join(", "))
        } else {
            format!("{}({})", self.name, names.join(", "))
        }
    }

    /// Full signature with script type names: `load_model(path: string) -> Model`.
    fn signature(&self, index: &Index) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|(n, t)| format!("{n}: {}", index.script_type(t)))
            .collect();
        let mut s = format!("{}({})", self.name, params.join(", "));
        let ret = index.script_type(&self.return_type);
        if !ret.is_empty() {
            let _ = write!(s, " -> {ret}");
        }
        s
    }

    /// The name `help(name)` finds it under: a property getter or setter by its property.
    fn lookup_name(&self) -> &str {
        self.name
            .strip_prefix("get$")
            .or_else(|| self.name.strip_prefix("set$"))
            .unwrap_or(&self.name)
    }
}

impl Index {
    /// A Rust type as written in a signature, in the words scripts use.
    fn script_type(&self, rust: &str) -> String {
        let mut t = rust.trim().replace(' ', "");
        if let Some(inner) = t
            .strip_prefix("Result<")
            .and_then(|r| r.strip_suffix(",Box<EvalAltResult>>"))
        {
            t = inner.to_string();
        }
        for prefix in ["&mut", "&", "rhai::"] {
            if let Some(rest) = t.strip_prefix(prefix) {
                t = rest.to_string();
            }
        }
        let basic = match t.as_str() {
            "" | "()" => "",
            "INT" | "i64" | "i32" | "usize" => "int",
            "FLOAT" | "f64" | "f32" => "float",
            "str" | "String" | "ImmutableString" => "string",
            "bool" => "bool",
            "char" => "char",
            "Dynamic" => "any",
            "Map" => "map",
            "Array" => "array",
            other => {
                return self
                    .type_names
                    .iter()
                    .find(|(rust, _)| *rust == other)
                    .map_or(other, |(_, script)| *script)
                    .to_string()
            }
        };
        basic.to_string()
    }

    /// The text of `help()`.
    fn list(&self) -> String {
        let mut out =
            String::from("boomdyn script functions by topic (help(\"name\") shows one in full)\n");
        for topic in &self.topics {
            let _ = writeln!(out, "\n{}: {}", topic.name, topic.about);
            // One row per name: overloads share it.
            let mut rows: Vec<(&str, Vec<String>, String)> = Vec::new();
            for f in &topic.functions {
                let call = f.call_form();
                match rows.last_mut() {
                    Some((name, calls, _)) if *name == f.name => {
                        if !calls.contains(&call) {
                            calls.push(call);
                        }
                    }
                    _ => rows.push((&f.name, vec![call], f.summary())),
                }
            }
            let rows: Vec<(String, String)> = rows
                .into_iter()
                .map(|(_, c, s)| (c.join(", "), s))
                .collect();
            let width = rows.iter().map(|(c, _)| c.len()).max().unwrap_or(0);
            for (calls, summary) in rows {
                let _ = writeln!(out, "  {calls:<width$}  {summary}");
            }
        }
        out
    }

    /// The whole reference as Markdown: per topic, every function's signatures and doc comment
    /// (docs/script-reference.md is this text).
    fn markdown(&self) -> String {
        let mut out = String::from(
            "# Script reference\n\nGenerated from the engine's own metadata by `help_markdown()` \
             (tests/script_engine.rs checks that this file is current).\n",
        );
        for topic in &self.topics {
            let _ = writeln!(out, "\n## {}\n\n{}\n", topic.name, topic.about);
            let mut names: Vec<&str> = Vec::new();
            for f in &topic.functions {
                if !names.contains(&f.lookup_name()) {
                    names.push(f.lookup_name());
                }
            }
            for name in names {
                let _ = writeln!(out, "### `{name}`\n");
                // Overloads in a fixed order: the metadata's order varies from run to run.
                let mut overloads: Vec<(String, &str)> = topic
                    .functions
                    .iter()
                    .filter(|f| f.lookup_name() == name)
                    .map(|f| (f.signature(self), f.doc.as_str()))
                    .collect();
                overloads.sort();
                overloads.dedup();
                let mut docs: Vec<&str> = Vec::new();
                for (signature, doc) in &overloads {
                    let _ = writeln!(out, "    {signature}");
                    if !docs.contains(doc) {
                        docs.push(doc);
                    }
                }
                for doc in docs {
                    let _ = write!(out, "\n{doc}\n\n");
                }
            }
        }
        out
    }

    /// The text of `help(name)`: every overload's signature, then the doc comments.
    fn describe(&self, name: &str) -> Option<String> {
        let mut out = String::new();
        let mut docs: Vec<&str> = Vec::new();
        for topic in &self.topics {
            for f in topic.functions.iter().filter(|f| f.lookup_name() == name) {
                let _ = writeln!(out, "{}    [{}]", f.signature(self), topic.name);
                if !docs.contains(&f.doc.as_str()) {
                    docs.push(&f.doc);
                }
            }
        }
        if out.is_empty() {
            return None;
        }
        for doc in docs {
            let _ = write!(out, "\n{doc}\n");
        }
        Some(out)
    }

    /// Names close to a misspelt one, for the error of `help(name)`.
    fn similar(&self, name: &str) -> Vec<&str> {
        let wanted = name.to_ascii_lowercase();
        let mut names: Vec<&str> = self
            .topics
            .iter()
            .flat_map(|t| &t.functions)
            .map(FunctionDoc::lookup_name)
            .filter(|n| {
                let n = n.to_ascii_lowercase();
                !wanted.is_empty() && (n.contains(&wanted) || wanted.contains(&n))
            })
            .collect();
        names.dedup();
        names
    }
}

const HELP_ALL: &str = "\
/// Lists every script function by topic, with a one-line description each.
///
/// Returns the text; the REPL prints it, a script can `print(help())`.
///
/// ```rhai
/// help()
/// ```";

const HELP_MARKDOWN: &str = "\
/// The whole reference as Markdown, by topic: every function's signatures and documentation.
/// docs/script-reference.md is this text.
///
/// ```rhai
/// write_text(\"out/script-reference.md\", help_markdown());
/// ```";

const HELP_ONE: &str = "\
/// Shows one function in full: its signature(s), units, errors and an example.
///
/// `name` is the function's name without parentheses (`\"load_model\"`); for a property, its
/// name (`\"tip\"`). An unknown name is an error that lists similar names.
///
/// ```rhai
/// help(\"load_model\")
/// ```";

pub(super) fn register(registry: &mut Registry) {
    let mut module = Module::new();
    let index = registry.index.clone();
    FuncRegistration::new("help")
        .with_comments([HELP_ALL])
        .with_params_info(["String"])
        .set_into_module(&mut module, move || {
            index.get().map(Index::list).unwrap_or_default()
        });
    let index = registry.index.clone();
    FuncRegistration::new("help")
        .with_comments([HELP_ONE])
        .with_params_info(["name: &str", "String"])
        .set_into_module(
            &mut module,
            move |name: &str| -> Result<String, Box<EvalAltResult>> {
                let index = index.get().ok_or("help: the engine is still being built")?;
                index.describe(name).ok_or_else(|| {
                    let similar = index.similar(name);
                    let hint = if similar.is_empty() {
                        "help() lists them all".to_string()
                    } else {
                        format!("did you mean {}?", similar.join(", "))
                    };
                    format!("help: no function named {name:?}; {hint}").into()
                })
            },
        );
    let index = registry.index.clone();
    FuncRegistration::new("help_markdown")
        .with_comments([HELP_MARKDOWN])
        .with_params_info(["String"])
        .set_into_module(&mut module, move || {
            index.get().map(Index::markdown).unwrap_or_default()
        });
    registry.add_topic("help", "this reference", module);
}
