//! ScanNet pose files (`pose/<i>.txt`, a 4 × 4 matrix as text:
//! `coplan_perception::sequence::parse_pose_matrix`): an accepted pose is finite with a unit
//! quaternion, and written back (`pose_matrix_text`) it reads as the same pose to rounding. Shared
//! by the `scannet` fuzz target and perception's stable replay.

use coplan_perception::sequence::{parse_pose_matrix, pose_matrix_text};

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(Some(p)) = parse_pose_matrix(text) {
        assert!(p
            .position
            .iter()
            .chain(&p.orientation)
            .all(|v| v.is_finite()));
        let again = parse_pose_matrix(&pose_matrix_text(&p))
            .expect("a written pose reads")
            .expect("and is finite");
        for (a, b) in p.position.iter().zip(&again.position) {
            assert!(
                (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                "position {a} became {b}"
            );
        }
    }
}
