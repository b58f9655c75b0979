//! Eigenvalue methods and dynamic-load cards (read where given, written for SOL 112 export).

use super::ids::HasId;
use super::value::Value;

/// EIGRL: Lanczos method.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Eigrl {
    pub id: u32,
    /// Frequency range in Hz (V1, V2).
    pub v1: Option<f64>,
    pub v2: Option<f64>,
    /// Number of roots wanted.
    pub nd: Option<u32>,
    pub msglvl: Option<i64>,
    pub maxset: Option<i64>,
    pub shfscl: Option<f64>,
    pub norm: Option<String>,
}

/// EIGR: the older real eigenvalue card, read so its range and count are honoured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Eigr {
    pub id: u32,
    pub method: Option<String>,
    pub f1: Option<f64>,
    pub f2: Option<f64>,
    pub ne: Option<i64>,
    pub nd: Option<u32>,
    pub norm: Option<String>,
    pub g: Option<u32>,
    pub c: Option<i64>,
}

impl HasId for Eigrl {
    fn id(&self) -> u32 {
        self.id
    }
}
impl HasId for Eigr {
    fn id(&self) -> u32 {
        self.id
    }
}

/// TABLED1 (and TABDMP1's x-y list): a piecewise-linear table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub id: u32,
    /// TABLED1: XAXIS, YAXIS ("LINEAR"/"LOG"); TABDMP1: TYPE ("G", "CRIT", "Q").
    pub options: Vec<Value>,
    pub points: Vec<(f64, f64)>,
}

impl HasId for Table {
    fn id(&self) -> u32 {
        self.id
    }
}

/// Dynamic and static load cards that a SOL 112 export writes.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadCard {
    /// TLOAD1: SID, EXCITEID, DELAY, TYPE, TID, US0, VS0.
    Tload1 {
        sid: u32,
        excite_id: u32,
        delay: Value,
        kind: Value,
        tid: u32,
        us0: Option<f64>,
        vs0: Option<f64>,
    },
    /// DAREA: one (grid, component, scale) triple.
    Darea {
        sid: u32,
        node: u32,
        component: u8,
        scale: f64,
    },
    /// FORCE: SID, G, CID, F, N1, N2, N3.
    Force {
        sid: u32,
        node: u32,
        cid: u32,
        scale: f64,
        direction: [f64; 3],
    },
    /// DLOAD: overall scale and (scale, set) pairs.
    Dload {
        sid: u32,
        scale: f64,
        loads: Vec<(f64, u32)>,
    },
    /// TSTEP: (N, DT, NO) per line.
    Tstep {
        sid: u32,
        steps: Vec<(u32, f64, u32)>,
    },
}
