//! Single-point constraint sets.

use super::node::Components;

/// One SPC, SPC1 or SPCADD card, kept in its own form so that it is written back as given.
#[derive(Debug, Clone, PartialEq)]
pub enum SpcCard {
    /// SPC: grid, components, enforced value (one or two per card; each stored separately).
    Spc {
        sid: u32,
        node: u32,
        components: Components,
        value: f64,
    },
    /// SPC1: components on a list of grids (THRU ranges expanded).
    Spc1 {
        sid: u32,
        components: Components,
        nodes: Vec<u32>,
    },
    /// SPCADD: union of other sets.
    Add { sid: u32, sets: Vec<u32> },
}

impl SpcCard {
    pub fn sid(&self) -> u32 {
        match self {
            SpcCard::Spc { sid, .. } | SpcCard::Spc1 { sid, .. } | SpcCard::Add { sid, .. } => *sid,
        }
    }
}
