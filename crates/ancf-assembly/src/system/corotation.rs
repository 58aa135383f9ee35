//! The model's elements as the solver's corotation groups ([`solver::corotation`]). An element's
//! frame comes from its own gradient slots ([`ancf_element::SlotKind::Gradient`]): the sum of its
//! direction-0 slot values and the sum of its direction-1 slot values, orthonormalised — the
//! plate's `r_x`, `r_y`, a rigid body's `u₁`, `u₂`. Every fully free unknown used by such an
//! element turns with the orthonormalised mean rotation of those elements. Elements rather than
//! facets, so that a bending facet's local rotations are followed too (README main job: 1,180
//! factorizations against 1,716 with one group per facet and 2,053 without corotation).

use super::System;
use ancf_element::SlotKind;
use solver::corotation::Corotation;

impl System {
    /// The elements with gradient slots in two directions as corotation groups, or `None` when
    /// the model has none (a bar-only model).
    pub fn corotation(&self) -> Option<Corotation> {
        let model = &self.model;
        let triple = |g: usize| -> Option<[usize; 3]> {
            Some([self.free_index(g, 0)?, self.free_index(g, 1)?, self.free_index(g, 2)?])
        };
        let mut map = Corotation::default();
        let mut groups_of: Vec<Vec<usize>> = vec![Vec::new(); model.gvecs.len()];
        for element in &model.elements {
            let direction = |k: usize| match element.element.slot_kind(k) {
                SlotKind::Gradient { direction, .. } if direction < 2 => Some(direction),
                _ => None,
            };
            let has = |d: usize| (0..element.slots.len()).any(|k| direction(k) == Some(d));
            if !(has(0) && has(1)) {
                continue;
            }
            let group = map.groups;
            map.groups += 1;
            for (k, slot) in element.slots.iter().enumerate() {
                for (g, c) in slot.terms() {
                    if let (Some(d), Some(dofs)) = (direction(k), triple(g)) {
                        let mut w = [0.0; 2];
                        w[d] = c;
                        map.frame.push((group, dofs, w));
                    }
                    if groups_of[g].last() != Some(&group) {
                        groups_of[g].push(group);
                    }
                }
            }
        }
        for (g, groups) in groups_of.into_iter().enumerate() {
            if let (false, Some(dofs)) = (groups.is_empty(), triple(g)) {
                map.vectors.push((dofs, groups));
            }
        }
        (map.groups > 0).then_some(map)
    }
}
