//! `to_json(value)`: script values as JSON text, for reports and machine-read results.

use super::error::failed;
use super::Registry;
use rhai::{Array, Dynamic, EvalAltResult, FuncRegistration, Map, Module, NativeCallContext};
use serde_json::Value;

pub(super) fn register(registry: &mut Registry) {
    let mut module = Module::new();
    FuncRegistration::new("to_json")
        .with_comments([TO_JSON])
        .with_params_info(["value: Dynamic", "String"])
        .set_into_module(&mut module, |ctx: NativeCallContext, value: Dynamic| {
            to_json(&ctx, &value)
        });
    // Rhai's standard library has a compact `to_json` for maps that an exact type match would
    // prefer; this overload (registered later, so it wins) keeps maps on the rules above.
    FuncRegistration::new("to_json")
        .with_comments([TO_JSON])
        .with_params_info(["value: Map", "String"])
        .set_into_module(&mut module, |ctx: NativeCallContext, map: Map| {
            to_json(&ctx, &map.into())
        });
    registry.add_topic("json", "script values as JSON text", module);
}

/// Converts one value; `at` is its path in the whole value (`.modes[2]`) for the error message.
/// JSON has no NaN or infinity and no form for a Model, so those are errors rather than a
/// silently wrong `null`.
fn convert(ctx: &NativeCallContext, value: &Dynamic, at: &str) -> Result<Value, String> {
    let here = || {
        if at.is_empty() {
            "the value".to_string()
        } else {
            format!("the value at {at}")
        }
    };
    if value.is_unit() {
        Ok(Value::Null)
    } else if let Ok(b) = value.as_bool() {
        Ok(b.into())
    } else if let Ok(i) = value.as_int() {
        Ok(i.into())
    } else if let Ok(x) = value.as_float() {
        serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| format!("{} is {x}, which JSON cannot represent", here()))
    } else if let Ok(c) = value.as_char() {
        Ok(c.to_string().into())
    } else if value.is_string() {
        Ok(value.to_string().into())
    } else if value.is_array() {
        let array = value.read_lock::<Array>().ok_or("array is locked")?;
        array
            .iter()
            .enumerate()
            .map(|(i, v)| convert(ctx, v, &format!("{at}[{i}]")))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array)
    } else if value.is_map() {
        let map = value.read_lock::<Map>().ok_or("map is locked")?;
        map.iter()
            .map(|(k, v)| Ok((k.to_string(), convert(ctx, v, &format!("{at}.{k}"))?)))
            .collect::<Result<serde_json::Map<_, _>, String>>()
            .map(Value::Object)
    } else if value.is_blob() {
        let bytes = value.read_lock::<rhai::Blob>().ok_or("blob is locked")?;
        Ok(Value::Array(bytes.iter().map(|b| (*b).into()).collect()))
    } else {
        Err(format!(
            "{} is a {}, which has no JSON form",
            here(),
            ctx.engine().map_type_name(value.type_name())
        ))
    }
}

const TO_JSON: &str = "\
/// Any value as JSON text. The text is indented by two spaces; maps become objects (keys
/// sorted), arrays arrays, integers and floats numbers, strings strings, `()` null.
///
/// NaN, infinity and values without a JSON form (a Model) are errors that say where in the
/// value they are.
///
/// ```rhai
/// let text = to_json(#{ mode: 1, frequency_hz: 2.5, tags: [\"boom\", \"tip\"] });
/// ```";

fn to_json(ctx: &NativeCallContext, value: &Dynamic) -> Result<String, Box<EvalAltResult>> {
    let json = convert(ctx, value, "").map_err(|e| failed("to_json", e))?;
    serde_json::to_string_pretty(&json).map_err(|e| failed("to_json", e))
}
