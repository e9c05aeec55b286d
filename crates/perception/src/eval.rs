//! How well a built scene matches the truth: footprint IoU per true object, spurious objects
//! (built objects matching no true one: phantoms, duplicates, slivers) and missed ones.
//!
//! Matching is one-to-one and greedy on footprint IoU (highest first); a pair needs an IoU of at
//! least [`MIN_MATCH_IOU`]. The mean IoU counts a missed object as 0.

use coplan_core::{Object, Scene};
use serde::Serialize;

/// The least footprint IoU for a built object to count as a true object's.
pub const MIN_MATCH_IOU: f64 = 0.1;

/// One true object's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Match {
    /// The true object's id.
    pub truth: String,
    /// The built object matched to it, if any.
    pub built: Option<String>,
    /// Footprint IoU (0 when missed).
    pub iou: f64,
    /// Distance between the footprint centres, metres.
    pub centre_error: Option<f64>,
    /// Whether the labels name the same kind.
    pub label_ok: bool,
}

/// A scene's evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Per true object.
    pub matches: Vec<Match>,
    /// Mean footprint IoU over the true objects.
    pub mean_iou: f64,
    /// Built objects that match no true one.
    pub spurious: Vec<String>,
    /// True objects nothing matched.
    pub missed: Vec<String>,
}

/// Footprint IoU of two objects.
pub fn iou(a: &Object, b: &Object) -> f64 {
    let ix = (a.max[0].min(b.max[0]) - a.min[0].max(b.min[0])).max(0.0);
    let iy = (a.max[1].min(b.max[1]) - a.min[1].max(b.min[1])).max(0.0);
    let inter = ix * iy;
    let area = |o: &Object| (o.max[0] - o.min[0]) * (o.max[1] - o.min[1]);
    let union = area(a) + area(b) - inter;
    if union <= 0.0 {
        0.0
    } else {
        inter / union
    }
}

fn centre(o: &Object) -> [f64; 2] {
    [(o.min[0] + o.max[0]) / 2.0, (o.min[1] + o.max[1]) / 2.0]
}

/// Evaluates `built` against `truth`.
pub fn evaluate(built: &Scene, truth: &Scene) -> Evaluation {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (t, to) in truth.objects.iter().enumerate() {
        for (b, bo) in built.objects.iter().enumerate() {
            let v = iou(to, bo);
            if v >= MIN_MATCH_IOU {
                pairs.push((v, t, b));
            }
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let mut of_truth: Vec<Option<(usize, f64)>> = vec![None; truth.objects.len()];
    let mut taken = vec![false; built.objects.len()];
    for (v, t, b) in pairs {
        if of_truth[t].is_none() && !taken[b] {
            of_truth[t] = Some((b, v));
            taken[b] = true;
        }
    }
    let matches: Vec<Match> = truth
        .objects
        .iter()
        .zip(&of_truth)
        .map(|(to, m)| match m {
            Some((b, v)) => {
                let bo = &built.objects[*b];
                let (c, d) = (centre(to), centre(bo));
                Match {
                    truth: to.id.clone(),
                    built: Some(bo.id.clone()),
                    iou: *v,
                    centre_error: Some(((c[0] - d[0]).powi(2) + (c[1] - d[1]).powi(2)).sqrt()),
                    label_ok: coplan_core::lexicon::label_similarity(&to.label, &bo.label) >= 1.0,
                }
            }
            None => Match {
                truth: to.id.clone(),
                built: None,
                iou: 0.0,
                centre_error: None,
                label_ok: false,
            },
        })
        .collect();
    let mean_iou = if matches.is_empty() {
        1.0
    } else {
        matches.iter().map(|m| m.iou).sum::<f64>() / matches.len() as f64
    };
    Evaluation {
        spurious: built
            .objects
            .iter()
            .zip(&taken)
            .filter(|(_, &t)| !t)
            .map(|(o, _)| o.id.clone())
            .collect(),
        missed: matches
            .iter()
            .filter(|m| m.built.is_none())
            .map(|m| m.truth.clone())
            .collect(),
        matches,
        mean_iou,
    }
}
