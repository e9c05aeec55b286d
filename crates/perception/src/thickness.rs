//! Thin objects keep their thickness (issue 33, item 3).
//!
//! A wall, net or curtain is seen mostly as one face: its points lie in a slab a centimetre
//! deep, and trimming (the paper's 92 %) can cut the far face's fewer points away, so the box
//! collapses to that face. Two lower bounds hold its thin horizontal axis open: the spread of
//! its well-supported points (every voxel holding at least half the object's typical point
//! count, whichever face it is on), and the label's prior thickness, [`PRIORS`]. The prior grows
//! the box away from the floor seen free: a face seen from one side only is the near face, and
//! the object lies behind it.
//!
//! The priors are lower bounds for real objects of each kind, not the study's sizes: an
//! interior partition wall (studs and boards, or a half brick) is at least 10 cm; a hanging
//! curtain's folds and a rope net's knots and sag make either at least 4 cm deep.

use crate::geometry::V3;

/// The prior least thickness of a kind, metres, by the label's head noun
/// ([`coplan_core::lexicon::canonical_phrase`]).
pub const PRIORS: &[(&str, f64)] = &[("wall", 0.10), ("net", 0.04), ("curtain", 0.04)];

/// The prior least thickness of `label` (0 for a kind without one).
pub fn prior(label: &str) -> f64 {
    let kind = coplan_core::lexicon::canonical_phrase(label);
    PRIORS.iter().find(|(k, _)| *k == kind).map_or(0.0, |p| p.1)
}

/// The thin horizontal axis of a box (0 = x, 1 = y): the shorter of its footprint's sides.
pub fn thin_axis(lo: V3, hi: V3) -> usize {
    usize::from(hi[1] - lo[1] < hi[0] - lo[0])
}

/// Grows the box's thin horizontal axis to at least `least` metres: towards the side with less
/// floor seen free beside it (`free(axis, side)`, side 0 below, 1 above), evenly when both sides
/// are alike. A box already as thick is returned unchanged.
pub fn thicken(
    (mut lo, mut hi): (V3, V3),
    least: f64,
    free: impl Fn(usize, usize) -> usize,
) -> (V3, V3) {
    let a = thin_axis(lo, hi);
    let short = least - (hi[a] - lo[a]);
    if short <= 0.0 {
        return (lo, hi);
    }
    let (below, above) = (free(a, 0), free(a, 1));
    let share_below = match below.cmp(&above) {
        std::cmp::Ordering::Less => 1.0,
        std::cmp::Ordering::Greater => 0.0,
        std::cmp::Ordering::Equal => 0.5,
    };
    lo[a] -= short * share_below;
    hi[a] += short * (1.0 - share_below);
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn priors_go_by_head_noun() {
        assert_eq!(prior("wall"), 0.10);
        assert_eq!(prior("fishing net"), 0.04);
        assert_eq!(prior("red curtain"), 0.04);
        assert_eq!(prior("cardboard box"), 0.0);
    }

    #[test]
    fn a_net_seen_as_one_face_grows_away_from_the_free_side() {
        // A net's near face, 1 cm deep, at y = 2.00..2.01, the floor seen free below it (y < 2).
        let face = ([1.0, 2.0, 0.0], [2.5, 2.01, 1.8]);
        let (lo, hi) = thicken(face, prior("net"), |axis, side| {
            assert_eq!(axis, 1);
            if side == 0 {
                40
            } else {
                0
            }
        });
        assert!((lo[1] - 2.0).abs() < 1e-12 && (hi[1] - 2.04).abs() < 1e-12);
        assert_eq!((lo[0], hi[0]), (1.0, 2.5));
        // Seen from both sides alike: it grows evenly.
        let (lo, hi) = thicken(face, 0.04, |_, _| 7);
        assert!((lo[1] - 1.985).abs() < 1e-12 && (hi[1] - 2.025).abs() < 1e-12);
        // Already thicker than the prior: unchanged.
        assert_eq!(thicken(face, 0.005, |_, _| 0), face);
    }
}
