//! Loosely typed card data: PARAM values and cards kept verbatim.

/// One bulk-data field as read: blank, integer, real or character.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Blank,
    Int(i64),
    Real(f64),
    Text(String),
}

impl Value {
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::Real(r) => Some(*r),
            _ => None,
        }
    }

    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }
}

/// `PARAM,NAME,V1,V2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    pub values: Vec<Value>,
}

/// A card outside the supported list, kept so that it is written back and counted in warnings.
#[derive(Debug, Clone, PartialEq)]
pub struct RawCard {
    pub name: String,
    pub fields: Vec<Value>,
}
