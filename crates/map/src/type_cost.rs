//! Confidence as a cost factor: a cell's traversability cost from its
//! height evidence and its object types' confidences, as the seed paper's
//! world model weighs them.
//!
//! The height rule ([`Cell::cost`]) says what the robot meets in a cell
//! now: lethal, costly (below the step height), free or unknown. The type
//! layer ([`TypeLayer`](crate::types::TypeLayer)) remembers what kind of
//! thing the cell held, and how sure it is. [`type_cost`] combines them:
//!
//! - **hazards** (wall, pole, low obstacle, drop-off, glass, other): the
//!   cost is the larger of the height rule's and the type's, where the
//!   type's is lethal once its confidence reaches the model's threshold
//!   and below it `253 · confidence / threshold` (at least 1 when any):
//!   a pane whose returns come and go, or a wall the last beams missed,
//!   stays costly by what the layer remembers of it;
//! - **moving** (lethal evidence that came and went: where a person
//!   walked): the height rule's cost, lowered by up to half as the layer
//!   grows sure the thing has moved on, `cost · (1 − confidence / (2 ·
//!   max))`, and never lethal: a planner goes round a trail if it can and
//!   through it if it must;
//! - **floor, tables and wall overhangs**: the height rule's cost alone
//!   (it knows whether the robot fits beneath an overhang);
//! - a cell the map does not know costs [`COST_UNKNOWN`] whatever the
//!   layer says.
//!
//! The type whose confidence is highest among those with any decides
//! (hazards first on a tie), whether or not it yet leads the cell.

use crate::cell::{COST_FREE, COST_LETHAL, COST_UNKNOWN, Cell};
use crate::types::{ObjectType, TypeCell, TypeModel};

/// The cost of `cell` given what the type layer says of it (`None`:
/// nothing), under `model`'s confidences (see the [module](self)).
pub fn type_cost(cell: &Cell, types: Option<&TypeCell>, model: &TypeModel) -> u8 {
    if !cell.is_known() {
        return COST_UNKNOWN;
    }
    let height = cell.cost;
    let Some((kind, confidence)) = types.and_then(strongest) else {
        return height;
    };
    match kind {
        ObjectType::Floor | ObjectType::Table | ObjectType::WallOverhang => height,
        ObjectType::Moving => {
            let keep = 1.0 - confidence / (2.0 * model.max_confidence.max(1e-6));
            let cost = (f32::from(height) * keep.clamp(0.5, 1.0)).round() as u8;
            cost.min(COST_LETHAL - 1)
        }
        _ => height.max(hazard_cost(confidence, model)),
    }
}

/// A hazard type's own cost at `confidence`.
fn hazard_cost(confidence: f32, model: &TypeModel) -> u8 {
    if confidence >= model.threshold {
        return COST_LETHAL;
    }
    let share = (confidence / model.threshold.max(1e-6)).clamp(0.0, 1.0);
    if share <= 0.0 {
        COST_FREE
    } else {
        ((253.0 * share).round() as u8).max(1)
    }
}

/// The type with the highest confidence above 0 (hazards first on a tie,
/// then the order of [`ObjectType::ALL`]) and its confidence.
fn strongest(types: &TypeCell) -> Option<(ObjectType, f32)> {
    let hazard = |t: ObjectType| {
        !matches!(
            t,
            ObjectType::Floor | ObjectType::Table | ObjectType::WallOverhang | ObjectType::Moving
        )
    };
    ObjectType::ALL
        .into_iter()
        .map(|t| (t, types.confidence_of(t)))
        .filter(|(_, c)| *c > 0.0 && c.is_finite())
        .max_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(hazard(a.0).cmp(&hazard(b.0)))
                .then(b.0.index().cmp(&a.0.index()))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Class;
    use crate::types::TYPE_COUNT;

    fn cell(class: Class, cost: u8) -> Cell {
        let mut c = Cell::default();
        (c.class, c.cost, c.confidence) = (class, cost, 1.0);
        c
    }

    fn believed(pairs: &[(ObjectType, f32)]) -> TypeCell {
        let mut confidences = [0.0; TYPE_COUNT];
        for (t, c) in pairs {
            confidences[t.index()] = *c;
        }
        TypeCell {
            leading: None,
            confidence: pairs.iter().map(|p| p.1).fold(0.0, f32::max),
            confidences,
        }
    }

    #[test]
    fn a_hazard_the_layer_is_sure_of_is_lethal_and_a_doubtful_one_costly() {
        let m = TypeModel::default(); // threshold 0.5, max 1
        let floor = cell(Class::Floor, COST_FREE);
        // Glass at 0.5 (the threshold) where the height evidence shows floor
        // (the pane passed the last beams): lethal.
        let glass = believed(&[(ObjectType::Glass, 0.5), (ObjectType::Floor, 0.3)]);
        assert_eq!(type_cost(&floor, Some(&glass), &m), COST_LETHAL);
        // At 0.25, half the threshold: 253 / 2 = 126.5 → 127.
        let faint = believed(&[(ObjectType::Wall, 0.25)]);
        assert_eq!(type_cost(&floor, Some(&faint), &m), 127);
        // The height rule's lethal stands whatever the layer's doubt.
        let obstacle = cell(Class::Obstacle, COST_LETHAL);
        assert_eq!(type_cost(&obstacle, Some(&faint), &m), COST_LETHAL);
        // A hint: at least 1.
        let hint = believed(&[(ObjectType::Pole, 1e-4)]);
        assert_eq!(type_cost(&floor, Some(&hint), &m), 1);
    }

    #[test]
    fn a_trail_costs_less_the_surer_the_layer_is_that_it_moved_and_is_never_lethal() {
        let m = TypeModel::default();
        let ghost = cell(Class::Obstacle, COST_LETHAL);
        // Sure it moved (1.0 of 1.0): half of 254.
        let moved = believed(&[(ObjectType::Moving, 1.0)]);
        assert_eq!(type_cost(&ghost, Some(&moved), &m), 127);
        // Half sure: 254 · 0.75 = 190.5 → 191.
        let maybe = believed(&[(ObjectType::Moving, 0.5)]);
        assert_eq!(type_cost(&ghost, Some(&maybe), &m), 191);
        // Barely: just below lethal.
        let barely = believed(&[(ObjectType::Moving, 1e-3)]);
        assert_eq!(type_cost(&ghost, Some(&barely), &m), COST_LETHAL - 1);
    }

    #[test]
    fn floor_tables_and_overhangs_keep_the_height_rule_and_unknown_stays_unknown() {
        let m = TypeModel::default();
        let under = cell(Class::Overhang, COST_FREE);
        let table = believed(&[(ObjectType::Table, 1.0)]);
        assert_eq!(type_cost(&under, Some(&table), &m), COST_FREE);
        let lip = cell(Class::Obstacle, 80);
        let floor = believed(&[(ObjectType::Floor, 1.0)]);
        assert_eq!(type_cost(&lip, Some(&floor), &m), 80);
        assert_eq!(type_cost(&lip, None, &m), 80);
        // A hazard and a table alike sure: the hazard decides.
        let tie = believed(&[(ObjectType::Table, 0.5), (ObjectType::Wall, 0.5)]);
        assert_eq!(type_cost(&under, Some(&tie), &m), COST_LETHAL);
        let unknown = Cell::default();
        assert_eq!(type_cost(&unknown, Some(&tie), &m), COST_UNKNOWN);
    }
}
