//! `IdMap`: entities stored in a vector in input order, found by their deck id in O(1).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Multiplicative hash for integer ids: deck ids are not adversarial, and SipHash costs more
/// than the rest of reading a GRID card.
#[derive(Default, Clone, Copy)]
pub struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ u64::from(b)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.0 = (u64::from(v) ^ 0x9e37_79b9_7f4a_7c15).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        self.0 ^= self.0 >> 29;
    }
}

/// Hash map keyed by deck ids.
pub type IdIndex<V> = HashMap<u32, V, BuildHasherDefault<IdHasher>>;

/// Anything stored in an [`IdMap`] carries its deck id.
pub trait HasId {
    fn id(&self) -> u32;
}

/// Entities in insertion order plus an id → index table.
///
/// Equality compares contents by id, not order: a deck written back in another order is the same model.
#[derive(Debug, Clone)]
pub struct IdMap<T> {
    items: Vec<T>,
    index: IdIndex<usize>,
}

impl<T> Default for IdMap<T> {
    fn default() -> Self {
        Self {
            items: Vec::new(),
            index: IdIndex::default(),
        }
    }
}

impl<T: HasId> IdMap<T> {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            items: Vec::with_capacity(n),
            index: IdIndex::with_capacity_and_hasher(n, Default::default()),
        }
    }

    /// Inserts `item`; gives it back as `Err` if its id is already taken.
    pub fn insert(&mut self, item: T) -> Result<usize, T> {
        let id = item.id();
        if self.index.contains_key(&id) {
            return Err(item);
        }
        let at = self.items.len();
        self.index.insert(id, at);
        self.items.push(item);
        Ok(at)
    }

    pub fn get(&self, id: u32) -> Option<&T> {
        self.index.get(&id).map(|&i| &self.items[i])
    }

    pub fn get_mut(&mut self, id: u32) -> Option<&mut T> {
        self.index.get(&id).map(|&i| &mut self.items[i])
    }

    /// Position of `id` in insertion order (the index of dense per-entity arrays).
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.index.get(&id).copied()
    }

    pub fn contains(&self, id: u32) -> bool {
        self.index.contains_key(&id)
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn iter(&self) -> std::slice::Iter<'_, T> {
        self.items.iter()
    }

    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, T> {
        self.items.iter_mut()
    }

    /// The entity at position `index` of insertion order (panics when out of range).
    pub fn at_mut(&mut self, index: usize) -> &mut T {
        &mut self.items[index]
    }

    pub fn as_slice(&self) -> &[T] {
        &self.items
    }

    /// Ids in ascending order.
    pub fn sorted_ids(&self) -> Vec<u32> {
        let mut ids: Vec<u32> = self.items.iter().map(HasId::id).collect();
        ids.sort_unstable();
        ids
    }
}

impl<T: HasId + PartialEq> PartialEq for IdMap<T> {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.items.iter().all(|a| other.get(a.id()) == Some(a))
    }
}

impl<'a, T> IntoIterator for &'a IdMap<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq)]
    struct Item(u32, &'static str);
    impl HasId for Item {
        fn id(&self) -> u32 {
            self.0
        }
    }

    #[test]
    fn duplicate_id_is_refused_and_lookup_finds_items() {
        let mut map = IdMap::default();
        assert!(map.insert(Item(7, "a")).is_ok());
        assert!(map.insert(Item(3, "b")).is_ok());
        assert_eq!(map.insert(Item(7, "c")).unwrap_err(), Item(7, "c"));
        assert_eq!(map.get(3), Some(&Item(3, "b")));
        assert_eq!(map.index_of(7), Some(0));
        assert_eq!(map.sorted_ids(), vec![3, 7]);
    }

    #[test]
    fn equality_ignores_order() {
        let mut a = IdMap::default();
        let mut b = IdMap::default();
        a.insert(Item(1, "x")).unwrap();
        a.insert(Item(2, "y")).unwrap();
        b.insert(Item(2, "y")).unwrap();
        b.insert(Item(1, "x")).unwrap();
        assert_eq!(a, b);
        b.get_mut(1).unwrap().1 = "z";
        assert_ne!(a, b);
    }
}
