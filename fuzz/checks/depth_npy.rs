//! Depth images as NumPy arrays (`coplan_perception::io::decode_depth` on a `.npy` name): the
//! same invariant as `depth_png` (width × height finite non-negative depths within the pixel
//! limit). Shared by the `depth_npy` fuzz target and perception's stable replay.

#[path = "depth_png.rs"]
mod depth_png;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    depth_png::check(data, std::path::Path::new("depth.npy"));
}
