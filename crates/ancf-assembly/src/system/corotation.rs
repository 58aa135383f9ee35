//! The sheet's elements as the solver's corotation groups ([`solver::corotation`]): an element's
//! frame comes from the free facet gradients it uses, weighted by their flat-pattern directions;
//! every fully free position, facet gradient and crease tangent turns with the orthonormalised
//! mean of the elements that use it. Elements rather than facets, so that a bending facet's local
//! rotations are followed too (README main job: 1,180 factorizations per facet-wide group 1,716,
//! none 2,053).

use super::System;
use crate::dof::GvecKind;
use solver::corotation::Corotation;

impl System {
    /// The elements as corotation groups, or `None` for a model without free facet gradients
    /// (user elements on [`GvecKind::Other`] unknowns are not rotated).
    pub fn corotation(&self) -> Option<Corotation> {
        let model = &self.model;
        let triple = |g: usize| -> Option<[usize; 3]> {
            Some([self.free_index(g, 0)?, self.free_index(g, 1)?, self.free_index(g, 2)?])
        };
        let mut map = Corotation { groups: model.elements.len(), ..Corotation::default() };
        let mut elements_of: Vec<Vec<usize>> = vec![Vec::new(); model.gvecs.len()];
        for (e, element) in model.elements.iter().enumerate() {
            for (g, _) in element.slots.iter().flat_map(|s| s.terms()) {
                if elements_of[g].last() == Some(&e) || elements_of[g].contains(&e) {
                    continue;
                }
                elements_of[g].push(e);
                if let (GvecKind::FacetGradient { flat_direction, .. }, Some(dofs)) = (&model.gvecs[g].kind, triple(g))
                {
                    map.frame.push((e, dofs, *flat_direction));
                }
            }
        }
        for (g, gvec) in model.gvecs.iter().enumerate() {
            let turns = !matches!(gvec.kind, GvecKind::Other) && !elements_of[g].is_empty();
            if let (true, Some(dofs)) = (turns, triple(g)) {
                map.vectors.push((dofs, std::mem::take(&mut elements_of[g])));
            }
        }
        (!map.frame.is_empty()).then_some(map)
    }
}
