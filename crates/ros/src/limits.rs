//! The limits of what the nodes take in, declared once: the longest instruction and answer, the
//! largest scene and task status, the longest path, and how much of a refused input an event
//! echoes. An input beyond its limit is refused before it is read, with one error event a second
//! naming the limit (rate-limited like every refusal: [`crate::events::Refusals`]), so no input,
//! however large or frequent, can flood a node's status topic, `/rosout` or stderr, or stall its
//! control loop. `docs/ros2.md` lists them.

/// The longest instruction the planner reads, bytes (as the server's `MAX_TEXT`): a spoken or
/// typed command in words is far shorter.
pub const MAX_INSTRUCTION: usize = 2000;

/// The longest answer the planner reads, bytes.
pub const MAX_ANSWER: usize = 2000;

/// The largest scene JSON the planner reads, bytes (as the server's scene body limit; the CDR
/// decoder's `coplan_record::cdr::MAX_SAMPLE` leaves room for it in a `std_msgs/String`).
pub const MAX_SCENE: usize = 4 * 1024 * 1024;

/// The largest task status JSON the planner reads, bytes: room for a snapshot of a thousand
/// task ids of 60 characters.
pub const MAX_TASK_STATUS: usize = 64 * 1024;

/// The most poses in a path the simulator flies.
pub const MAX_PATH_POSES: usize = 10_000;

/// How much of an input an event echoes, characters; beyond it the echo is cut and says the
/// input's length.
pub const ECHO: usize = 200;

/// `text` as an event echoes it: whole up to [`ECHO`] characters, else its first [`ECHO`]
/// characters, an ellipsis and its length in bytes.
pub fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… [{} bytes]", &text[..end], text.len()),
    }
}

/// The message of an error event refusing `what` of `len` bytes beyond `limit` (the constant
/// `name` of this module).
pub fn refused(what: &str, len: usize, limit: usize, name: &str) -> String {
    format!("{what} of {len} bytes refused, unread: the limit is {limit} bytes (coplan_ros::limits::{name})")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_echo_is_cut_at_its_limit_and_says_the_length() {
        assert_eq!(echo("go to the box"), "go to the box");
        let exact = "x".repeat(ECHO);
        assert_eq!(echo(&exact), exact);
        let long = "é".repeat(10 * ECHO);
        let e = echo(&long);
        assert!(e.starts_with(&"é".repeat(ECHO)), "cut on a character");
        assert!(e.ends_with(&format!("… [{} bytes]", long.len())), "{e}");
        assert!(e.chars().count() < ECHO + 20);
    }
}
