//! Language retrieval: ranking a scene's objects for a prompt such as "the injured person" (the
//! paper's open-vocabulary retrieval over the semantic map).
//!
//! With a prompt embedding and per-object embeddings, the score is their cosine similarity.
//! Without, it is a lexicon match: 1 when the prompt names the object's kind (synonyms and head
//! nouns included: "crate" finds a box, "the injured person" the label "injured person"), plus
//! 0.5 when it names the object's colour ("gray" and "grey" alike).

use coplan_core::lexicon::{canonical_colour, canonical_label, object_label, words};
use coplan_core::Scene;
use serde::Serialize;

use crate::map::cosine;

/// One ranked object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranked {
    /// The object's id.
    pub id: String,
    /// Its label.
    pub label: String,
    /// Its score (higher is better).
    pub score: f64,
}

/// How the scores were computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// Cosine similarity of the prompt's and the objects' embeddings.
    #[serde(rename = "cosine similarity of embeddings")]
    Embedding,
    /// The lexicon's label and colour match.
    #[serde(rename = "label match")]
    Label,
}

/// The scene's objects ranked for `prompt`, best first (ties by id); with `embedding`, by
/// cosine similarity where an object has an embedding of the same dimension.
pub fn rank(scene: &Scene, prompt: &str, embedding: Option<&[f32]>) -> (Vec<Ranked>, Method) {
    let pw = words(prompt);
    let labels: Vec<&str> = pw.iter().filter_map(|w| canonical_label(w)).collect();
    let colours: Vec<&str> = pw.iter().filter_map(|w| canonical_colour(w)).collect();
    let joined = pw.join(" ");
    let mut ranked: Vec<Ranked> = scene
        .objects
        .iter()
        .map(|o| {
            let score = match (embedding, &o.embedding) {
                (Some(p), Some(e)) => cosine(p, e),
                _ => {
                    let label = object_label(o);
                    let own = words(&o.label).join(" ");
                    let mut s = if labels.contains(&label.as_str())
                        || (!own.is_empty() && coplan_core::lexicon::has_phrase(&joined, &own))
                    {
                        1.0
                    } else {
                        0.0
                    };
                    if o.color
                        .as_deref()
                        .and_then(canonical_colour)
                        .is_some_and(|c| colours.contains(&c))
                    {
                        s += 0.5;
                    }
                    s
                }
            };
            Ranked {
                id: o.id.clone(),
                label: o.label.clone(),
                score,
            }
        })
        .collect();
    ranked.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.id.cmp(&b.id)));
    let method = if embedding.is_some() {
        Method::Embedding
    } else {
        Method::Label
    };
    (ranked, method)
}
