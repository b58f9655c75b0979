//! Grid points and scalar points.

use super::ids::HasId;
use nalgebra::Vector3;

/// A set of displacement components 1..6 (bit c-1), as in Nastran's "123456" fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Components(pub u8);

impl Components {
    pub const ALL: Components = Components(0b11_1111);
    pub const NONE: Components = Components(0);

    /// Components 1..=6 contained, ascending.
    pub fn iter(self) -> impl Iterator<Item = u8> {
        (1..=6u8).filter(move |c| self.0 & (1 << (c - 1)) != 0)
    }

    pub fn contains(self, c: u8) -> bool {
        (1..=6).contains(&c) && self.0 & (1 << (c - 1)) != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The digits as Nastran writes them ("123456").
    pub fn digits(self) -> String {
        self.iter().map(|c| char::from(b'0' + c)).collect()
    }
}

/// A GRID card with its resolved global position.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub id: u32,
    /// Coordinate system the position is given in (0 = basic).
    pub cp: u32,
    /// Position as given in `cp`.
    pub x: [f64; 3],
    /// Coordinate system of the displacement components (0 = basic).
    pub cd: u32,
    /// Permanent single-point constraints.
    pub ps: Components,
    pub seid: u32,
    /// Global (basic) position, resolved from `cp` and `x`.
    pub position: Vector3<f64>,
}

impl HasId for Node {
    fn id(&self) -> u32 {
        self.id
    }
}

impl Node {
    /// A node given directly in the basic system.
    pub fn basic(id: u32, x: [f64; 3]) -> Node {
        Node {
            id,
            cp: 0,
            x,
            cd: 0,
            ps: Components::NONE,
            seid: 0,
            position: Vector3::from(x),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn component_digits_round_trip() {
        let c = Components(0b10_0101);
        assert_eq!(c.digits(), "136");
        assert!(c.contains(6) && !c.contains(2) && !c.contains(0));
        assert_eq!(Components::ALL.iter().count(), 6);
    }
}
