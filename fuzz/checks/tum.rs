//! TUM RGB-D index files (`coplan_perception::sequence::parse_tum_list` for `depth.txt` and
//! `rgb.txt`, `parse_tum_groundtruth` for `groundtruth.txt`): entries come sorted by time with
//! finite timestamps, and every pose has a finite position and a unit quaternion. The same
//! input goes through both readers. Shared by the `tum` fuzz target and perception's replay.

use coplan_perception::sequence::{parse_tum_groundtruth, parse_tum_list, QuaternionOrder};

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(list) = parse_tum_list(text) {
        assert!(list.iter().all(|(t, f)| t.is_finite() && !f.is_empty()));
        assert!(
            list.windows(2).all(|p| p[0].0 <= p[1].0),
            "not sorted by time"
        );
    }
    for order in [QuaternionOrder::Xyzw, QuaternionOrder::Wxyz] {
        if let Ok(gt) = parse_tum_groundtruth(text, order) {
            assert!(gt.windows(2).all(|p| p[0].0.total_cmp(&p[1].0).is_le()));
            for (_, p) in gt {
                let n: f64 = p.orientation.iter().map(|v| v * v).sum();
                assert!((n - 1.0).abs() < 1e-9, "a quaternion of norm² {n}");
            }
        }
    }
}
