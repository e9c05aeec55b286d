//! How an answer's words name the scene's objects: by id, colour and label, scored so that an id
//! beats a colour and a colour a bare label; shared by every answer reader and the frame.

use coplan_core::lexicon::{canonical_colour, canonical_label, has_phrase, object_label, words};
use coplan_core::Object;

/// How strongly the words name object `o`: its id 8, its colour 4, its kind 1 plus one per word
/// of its own label said as a phrase ("the injured person" names the object labelled "injured
/// person" more strongly than the one labelled "person"), summed.
pub(super) fn mention_score(ws: &[String], o: &Object) -> u8 {
    let (id, colour, label) = mentions(ws, o);
    let own = words(&o.label);
    let phrase = if !own.is_empty() && has_phrase(&ws.join(" "), &own.join(" ")) {
        own.len().min(3) as u8
    } else {
        0
    };
    // A several-word label said as a phrase ("the paper screen") names its object as its kind
    // would.
    let label = label || phrase > 0;
    8 * id as u8 + 4 * colour as u8 + if label { 1 + phrase } else { 0 }
}

/// How strongly the words name `o`, for telling which object an answer is about: the mention
/// score, doubled, plus one when the head noun of its several-word label is said on its own
/// ("the curtain" for the "strip curtain"). An object's own word names it more strongly than
/// a synonym of its kind names another ("the curtain" is not about the "plastic sheet", even
/// if both are curtains to the lexicon), and less strongly than a whole label said exactly.
pub(super) fn naming_strength(ws: &[String], o: &Object) -> u16 {
    let own = words(&o.label);
    let head_alone = own.len() > 1
        && own
            .last()
            .is_some_and(|h| ws.iter().any(|w| w.strip_suffix("'s").unwrap_or(w) == h));
    2 * u16::from(mention_score(ws, o)) + u16::from(head_alone)
}

/// Words that name object `o`: its id (with `-` as spaces), colour and label. Words that name
/// another colour than `o`'s do not name `o` ("the blue box" is not the yellow box).
pub(super) fn mentions(answer_words: &[String], o: &Object) -> (bool, bool, bool) {
    // "the tarp's fine": a possessive or a contracted "is" after a name is the name.
    let stems: Vec<String> = answer_words
        .iter()
        .map(|w| w.strip_suffix("'s").unwrap_or(w).to_string())
        .collect();
    let answer_words = stems.as_slice();
    let joined = format!(" {} ", answer_words.join(" "));
    let id = o.id.to_lowercase().replace(['-', '_'], " ");
    let id_hit = joined.contains(&format!(" {id} "))
        || joined.contains(&format!(" {} ", o.id.to_lowercase()));
    let own = o.color.as_deref().and_then(canonical_colour);
    let said: Vec<&str> = answer_words
        .iter()
        .filter_map(|w| canonical_colour(w))
        .collect();
    if !id_hit && own.is_some() && !said.is_empty() && !said.iter().any(|c| Some(*c) == own) {
        return (false, false, false);
    }
    let colour_hit = o
        .color
        .as_deref()
        .and_then(canonical_colour)
        .is_some_and(|c| answer_words.iter().any(|w| canonical_colour(w) == Some(c)));
    let label = object_label(o);
    let label_hit = answer_words
        .iter()
        .any(|w| canonical_label(w).is_some_and(|c| c == label) || *w == label);
    (id_hit, colour_hit, label_hit)
}

/// Whether the words name an object of the scene by its id or label (not by colour alone).
pub(super) fn names_by_kind(ws: &[String], o: &Object) -> bool {
    let (id, _, label) = mentions(ws, o);
    id || label
}
