//! Hypothesis-augmented A*: every path to the goal worth considering, with the uncertain objects
//! each one assumes passable.
//!
//! This is the search of the paper's Algorithm 1 (section "Uncertainty-Mitigation Joint
//! Planning"). A state is ⟨cell, H⟩ where H is the set of uncertain objects the path so far
//! assumes passable. Entering a cell adds the uncertain objects covering it to H; a diagonal move
//! also needs the two cells beside it (no corner cutting), so their objects are added too. Each
//! state is expanded once. When the goal is popped with some H, the path and H are recorded and
//! every state whose H is a superset of a recorded one is discarded, queued or not yet
//! generated: a superset hypothesis can only be worse. The search stops when ⟨goal, ∅⟩ is reached
//! (a path that needs no assumption) or the queue runs dry.
//!
//! With a consistent heuristic the goal states come out in order of cost, so for every truth
//! assignment S of the uncertain objects the cheapest recorded candidate with H ⊆ S costs exactly
//! what a plain Dijkstra with the objects of S passable would find (the oracle test checks it).
//!
//! Costs are integers (a straight step is [`STRAIGHT`] units, a diagonal [`DIAGONAL`]), so equal
//! paths tie exactly and the output is deterministic; metres are derived at the edge.
//! States are stored in dense per-hypothesis layers (one array per distinct H) because the number
//! of distinct H in a search is small while the number of cells is large.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rustc_hash::FxHashMap;

use crate::error::PlanError;
use crate::grid::{Cell, Grid, NEIGHBOURS};
use crate::hyp::Hyp;
use crate::scene::Point;

/// Cost of a straight step, in integer cost units (one cell = 10⁶ units).
pub const STRAIGHT: u64 = 1_000_000;
/// Cost of a diagonal step: √2 cells, rounded to the unit.
pub const DIAGONAL: u64 = 1_414_214;

/// Default budget of ⟨cell, hypothesis⟩ states (dense layers × cells).
pub const DEFAULT_MAX_STATES: u64 = 64_000_000;

/// One candidate path and the hypothesis it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Grid path cost in integer units (see [`STRAIGHT`]).
    pub cost_units: u64,
    /// Grid path cost in metres.
    pub cost: f64,
    /// The uncertain objects the path assumes passable (bits as in [`Grid::uncertain_objects`]).
    pub hyp: Hyp,
    /// The cell path, start cell first.
    pub cells: Vec<Cell>,
    /// The smoothed path: start point, turning points, goal point.
    pub waypoints: Vec<Point>,
    /// Length of the smoothed path, metres.
    pub length: f64,
}

/// The outcome of one hypothesis search.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateSet {
    /// Pareto-minimal candidates, cheapest first.
    pub candidates: Vec<Candidate>,
    /// The uncertain objects that occur in some candidate's hypothesis; the rest are pruned
    /// from the decision.
    pub relevant: Hyp,
    /// ⟨cell, H⟩ states expanded (for benchmarks and diagnostics).
    pub expanded: u64,
}

/// The octile distance between two cells in cost units: admissible and consistent on an
/// 8-connected grid with these step costs.
pub fn octile(a: Cell, b: Cell) -> u64 {
    let dx = (a.0 as i64 - b.0 as i64).unsigned_abs();
    let dy = (a.1 as i64 - b.1 as i64).unsigned_abs();
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    DIAGONAL * lo + STRAIGHT * (hi - lo)
}

/// The moves out of `cell`: neighbour, step cost, and the uncertain objects the move needs on
/// top of the neighbour's own (the side cells of a diagonal). `None` for moves that leave the
/// grid, enter a blocked cell, or cut a blocked corner.
fn moves(grid: &Grid, cell: Cell) -> impl Iterator<Item = (Cell, u64, Hyp)> + '_ {
    let (nx, ny) = (grid.nx() as i64, grid.ny() as i64);
    NEIGHBOURS.iter().filter_map(move |&(dx, dy)| {
        let x = cell.0 as i64 + dx as i64;
        let y = cell.1 as i64 + dy as i64;
        if x < 0 || y < 0 || x >= nx || y >= ny {
            return None;
        }
        let n = (x as u32, y as u32);
        let k = grid.index(n);
        if grid.blocked_at(k) {
            return None;
        }
        let mut need = grid.unc_at(k);
        if dx != 0 && dy != 0 {
            let s1 = grid.index((x as u32, cell.1));
            let s2 = grid.index((cell.0, y as u32));
            if grid.blocked_at(s1) || grid.blocked_at(s2) {
                return None;
            }
            need = need.union(grid.unc_at(s1)).union(grid.unc_at(s2));
            Some((n, DIAGONAL, need))
        } else {
            Some((n, STRAIGHT, need))
        }
    })
}

const NONE: u64 = u64::MAX;

/// A queue entry: (f, |H|, u64::MAX − g, layer, cell). Ties on f go to the smaller hypothesis,
/// then to the deeper node; the rest only makes the order total.
type QueueEntry = (u64, u32, u64, u32, u32);

struct Layer {
    hyp: Hyp,
    g: Vec<u64>,
    /// Packed parent state: `layer << 32 | flat cell`, or `NONE`.
    parent: Vec<u64>,
    closed: Vec<bool>,
    dead: bool,
}

/// The goal paths of a hypothesis search, in the order the search reached them.
#[derive(Debug, Clone, PartialEq)]
pub struct HypPaths {
    /// Per goal reached: the node path (start first), its cost, its hypothesis.
    pub paths: Vec<(Vec<usize>, u64, Hyp)>,
    /// States expanded.
    pub expanded: u64,
}

/// The hypothesis-augmented A* over any graph of `nodes` dense node indices, in the shape of
/// pathfinding's `astar`: `successors(n)` yields (neighbour, step cost, the uncertain objects the
/// step needs), `heuristic(n)` must be consistent, `success(n)` marks goals. Each goal reached
/// with some H is recorded and every state with a superset of H discarded; the search ends at a
/// goal with ∅ or when the queue runs dry. States live in dense per-hypothesis layers of `nodes`
/// entries; more than `max_states` of them is an error.
pub fn hypothesis_search<FN, IN, FH, FS>(
    nodes: usize,
    start: usize,
    mut successors: FN,
    mut heuristic: FH,
    mut success: FS,
    max_states: u64,
) -> Result<HypPaths, PlanError>
where
    FN: FnMut(usize) -> IN,
    IN: IntoIterator<Item = (usize, u64, Hyp)>,
    FH: FnMut(usize) -> u64,
    FS: FnMut(usize) -> bool,
{
    let mut layers: Vec<Layer> = Vec::new();
    let mut layer_of: FxHashMap<Hyp, u32> = FxHashMap::default();
    let mut recorded: Vec<(u32, u32)> = Vec::new(); // (layer, goal node)
    let mut heap: BinaryHeap<Reverse<QueueEntry>> = BinaryHeap::new();
    let mut expanded = 0u64;

    let new_layer = |layers: &mut Vec<Layer>,
                     layer_of: &mut FxHashMap<Hyp, u32>,
                     recorded: &[(u32, u32)],
                     hyp: Hyp|
     -> Result<u32, PlanError> {
        layer_for(layers, layer_of, recorded, hyp, nodes, max_states)
    };

    let l0 = new_layer(&mut layers, &mut layer_of, &recorded, Hyp::EMPTY)?;
    layers[l0 as usize].g[start] = 0;
    heap.push(Reverse((heuristic(start), 0, 0, l0, start as u32)));

    while let Some(Reverse((_f, _hl, _ng, l, k))) = heap.pop() {
        let (l, k) = (l as usize, k as usize);
        if layers[l].dead || layers[l].closed[k] {
            continue;
        }
        layers[l].closed[k] = true;
        if success(k) {
            recorded.push((l as u32, k as u32));
            let h = layers[l].hyp;
            kill_supersets(&mut layers, h);
            if h.is_empty() {
                break;
            }
            continue;
        }
        expanded += 1;
        let g = layers[l].g[k];
        let h = layers[l].hyp;
        for (nk, step, need) in successors(k) {
            let h2 = h.union(need);
            let l2 = if h2 == h {
                l
            } else {
                new_layer(&mut layers, &mut layer_of, &recorded, h2)? as usize
            };
            if layers[l2].dead {
                continue;
            }
            let g2 = g + step;
            if layers[l2].closed[nk] || g2 >= layers[l2].g[nk] {
                continue;
            }
            layers[l2].g[nk] = g2;
            layers[l2].parent[nk] = (l as u64) << 32 | k as u64;
            heap.push(Reverse((
                g2 + heuristic(nk),
                h2.len(),
                u64::MAX - g2,
                l2 as u32,
                nk as u32,
            )));
        }
    }

    let paths = recorded
        .iter()
        .map(|&(l, k)| trace(&layers, l, k))
        .collect();
    Ok(HypPaths { paths, expanded })
}

/// The layer of hypothesis `hyp`, made (dead if a goal was reached with a subset of it) when
/// there is none yet; more than `max_states` states in all is an error.
fn layer_for(
    layers: &mut Vec<Layer>,
    layer_of: &mut FxHashMap<Hyp, u32>,
    recorded: &[(u32, u32)],
    hyp: Hyp,
    nodes: usize,
    max_states: u64,
) -> Result<u32, PlanError> {
    if let Some(&l) = layer_of.get(&hyp) {
        return Ok(l);
    }
    if (layers.len() as u64 + 1).saturating_mul(nodes as u64) > max_states {
        return Err(PlanError::SearchBudget { max: max_states });
    }
    let dead = recorded
        .iter()
        .any(|&(rl, _)| layers[rl as usize].hyp.is_subset(hyp));
    let id = layers.len() as u32;
    layers.push(Layer {
        hyp,
        g: vec![u64::MAX; nodes],
        parent: vec![NONE; nodes],
        closed: vec![false; nodes],
        dead,
    });
    layer_of.insert(hyp, id);
    Ok(id)
}

/// A goal reached with `h`: every layer of a superset of `h` is dead.
fn kill_supersets(layers: &mut [Layer], h: Hyp) {
    for layer in layers.iter_mut() {
        if h.is_subset(layer.hyp) {
            layer.dead = true;
        }
    }
}

/// The path to goal node `k` of layer `l` (start first), its cost and its hypothesis.
fn trace(layers: &[Layer], l: u32, k: u32) -> (Vec<usize>, u64, Hyp) {
    let layer = &layers[l as usize];
    let mut path = vec![k as usize];
    let (mut pl, mut pk) = (l as usize, k as usize);
    while layers[pl].parent[pk] != NONE {
        let p = layers[pl].parent[pk];
        pl = (p >> 32) as usize;
        pk = (p & 0xffff_ffff) as usize;
        path.push(pk);
    }
    path.reverse();
    (path, layer.g[k as usize], layer.hyp)
}

/// Runs the hypothesis-augmented A* from `start` to `goal` (points in metres) on the grid: the
/// grid's cells are the nodes, its 8-connected moves the successors, the octile distance the
/// heuristic; each goal path is then smoothed into waypoints and the candidates kept
/// Pareto-minimal.
///
/// Fails when either point lies outside the arena or in a certain obstacle, or when the search
/// needs more than `max_states` ⟨cell, H⟩ states.
pub fn hypothesis_astar(
    grid: &Grid,
    start: Point,
    goal: Point,
    max_states: u64,
) -> Result<CandidateSet, PlanError> {
    let sc = endpoint_cell(grid, start, "start")?;
    let gc = endpoint_cell(grid, goal, "goal")?;
    let goal_k = grid.index(gc);
    let found = hypothesis_search(
        grid.len(),
        grid.index(sc),
        |k| moves(grid, grid.cell(k)).map(|(n, step, need)| (grid.index(n), step, need)),
        |k| octile(grid.cell(k), gc),
        |k| k == goal_k,
        max_states,
    )?;
    let start_unc = grid.unc(sc);
    let mut candidates: Vec<Candidate> = found
        .paths
        .into_iter()
        .map(|(nodes, cost_units, hyp)| {
            let path: Vec<Cell> = nodes.into_iter().map(|k| grid.cell(k)).collect();
            let waypoints = smooth(grid, &path, start, goal, hyp.union(start_unc));
            let length = polyline_length(&waypoints);
            Candidate {
                cost_units,
                cost: cost_units as f64 / STRAIGHT as f64 * grid.resolution(),
                hyp,
                cells: path,
                waypoints,
                length,
            }
        })
        .collect();
    candidates.sort_by_key(|c| (c.cost_units, c.hyp.len(), c.hyp));
    // Equal-cost ties can surface a superset before its subset; keep only Pareto-minimal ones.
    let keep: Vec<bool> = (0..candidates.len())
        .map(|j| {
            !(0..candidates.len()).any(|i| {
                i != j
                    && candidates[i].hyp.is_subset(candidates[j].hyp)
                    && candidates[i].cost_units <= candidates[j].cost_units
                    && (candidates[i].hyp != candidates[j].hyp || i < j)
            })
        })
        .collect();
    let mut it = keep.into_iter();
    candidates.retain(|_| it.next().unwrap_or(false));
    let relevant = candidates
        .iter()
        .fold(Hyp::EMPTY, |acc, c| acc.union(c.hyp));
    Ok(CandidateSet {
        candidates,
        relevant,
        expanded: found.expanded,
    })
}

fn endpoint_cell(grid: &Grid, p: Point, which: &'static str) -> Result<Cell, PlanError> {
    let c = grid.cell_of(p).ok_or(PlanError::OutsideArena {
        which,
        point: p,
        min: grid.arena().min,
        max: grid.arena().max,
    })?;
    if let Some(o) = grid.blocker(c) {
        return Err(PlanError::InsideObstacle {
            which,
            point: p,
            object: grid.object_id(o).to_string(),
        });
    }
    Ok(c)
}

/// Shortens a cell path to line-of-sight waypoints, never crossing a cell whose uncertain
/// objects are outside `allowed` (smoothing must not add a hypothesis).
fn smooth(grid: &Grid, path: &[Cell], start: Point, goal: Point, allowed: Hyp) -> Vec<Point> {
    let n = path.len();
    if n <= 1 {
        return if start == goal {
            vec![start]
        } else {
            vec![start, goal]
        };
    }
    let pts: Vec<Point> = (0..n)
        .map(|i| match i {
            0 => start,
            i if i == n - 1 => goal,
            i => grid.centre(path[i]),
        })
        .collect();
    let mut out = vec![pts[0]];
    let mut anchor = 0;
    while anchor < n - 1 {
        let mut best = anchor + 1;
        for j in anchor + 2..n {
            if grid.line_of_sight(pts[anchor], pts[j], allowed) {
                best = j;
            } else {
                break;
            }
        }
        out.push(pts[best]);
        anchor = best;
    }
    out
}

/// Total length of a polyline, metres.
pub fn polyline_length(points: &[Point]) -> f64 {
    points
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .fold(0.0, |a, b| a + b) // `sum()` of nothing is −0.0
}

/// A plain Dijkstra over cells with the uncertain objects of `passable` passable and every other
/// uncertain object blocked; returns the cost in units. This is the oracle the hypothesis search
/// is tested against, and the planner of the "passive" and "optimistic" baselines.
pub fn dijkstra_under(grid: &Grid, start: Cell, goal: Cell, passable: Hyp) -> Option<u64> {
    dijkstra_path_under(grid, start, goal, passable).map(|(c, _)| c)
}

/// Like [`dijkstra_under`], also returning the cell path.
pub fn dijkstra_path_under(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    passable: Hyp,
) -> Option<(u64, Vec<Cell>)> {
    let n = grid.len();
    let sk = grid.index(start);
    let gk = grid.index(goal);
    if grid.blocked_at(sk) || !grid.free_under(gk, passable) && sk != gk {
        return None;
    }
    let mut dist = vec![u64::MAX; n];
    let mut parent = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    dist[sk] = 0;
    heap.push(Reverse((0u64, sk)));
    while let Some(Reverse((d, k))) = heap.pop() {
        if d > dist[k] {
            continue;
        }
        if k == gk {
            let mut path = vec![grid.cell(k)];
            let mut p = k;
            while parent[p] != usize::MAX {
                p = parent[p];
                path.push(grid.cell(p));
            }
            path.reverse();
            return Some((d, path));
        }
        for (c, step, need) in moves(grid, grid.cell(k)) {
            if !need.is_subset(passable) {
                continue;
            }
            let nk = grid.index(c);
            if d + step < dist[nk] {
                dist[nk] = d + step;
                parent[nk] = k;
                heap.push(Reverse((d + step, nk)));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::DEFAULT_MAX_CELLS;
    use crate::scene::Scene;

    fn scene(objects: &str) -> Scene {
        Scene::from_json(&format!(
            r#"{{"arena": {{"min": [0, 0], "max": [3, 2]}}, "resolution": 0.1,
                "robot": {{"start": [0.25, 1.05], "radius": 0.0}},
                "objects": [{objects}]}}"#
        ))
        .expect("valid test scene")
    }

    #[test]
    fn free_arena_gives_one_candidate_straight_line() {
        let s = scene("");
        let g = Grid::new(&s, &[], DEFAULT_MAX_CELLS).expect("grid");
        let set =
            hypothesis_astar(&g, [0.25, 1.05], [2.75, 1.05], DEFAULT_MAX_STATES).expect("search");
        assert_eq!(set.candidates.len(), 1);
        let c = &set.candidates[0];
        assert!(c.hyp.is_empty());
        assert_eq!(c.cost_units, 25 * STRAIGHT);
        assert_eq!(c.waypoints, vec![[0.25, 1.05], [2.75, 1.05]]);
    }

    #[test]
    fn wall_with_uncertain_door_gives_two_candidates() {
        // A wall across x = 1.5 with a net filling the gap at y ∈ [0.9, 1.2], and a free gap at
        // the top (y > 1.8).
        let s = scene(
            r#"{"id":"w1","label":"wall","min":[1.5,0.0],"max":[1.6,0.9],"passable":0},
               {"id":"net","label":"net","min":[1.5,0.9],"max":[1.6,1.2],"passable":0.5},
               {"id":"w2","label":"wall","min":[1.5,1.2],"max":[1.6,1.8],"passable":0}"#,
        );
        let g = Grid::new(&s, &[], DEFAULT_MAX_CELLS).expect("grid");
        let set =
            hypothesis_astar(&g, [0.25, 1.05], [2.75, 1.05], DEFAULT_MAX_STATES).expect("search");
        assert_eq!(set.candidates.len(), 2);
        assert_eq!(set.candidates[0].hyp, Hyp::single(0));
        assert!(set.candidates[1].hyp.is_empty());
        assert!(set.candidates[0].cost_units < set.candidates[1].cost_units);
        assert_eq!(set.relevant, Hyp::single(0));
    }

    #[test]
    fn start_inside_obstacle_is_an_error() {
        let s = scene(r#"{"id":"b","label":"box","min":[0.0,0.9],"max":[0.5,1.2],"passable":0}"#);
        let g = Grid::new(&s, &[], DEFAULT_MAX_CELLS).expect("grid");
        let e = hypothesis_astar(&g, [0.25, 1.05], [2.75, 1.05], DEFAULT_MAX_STATES)
            .expect_err("inside");
        assert!(matches!(
            e,
            PlanError::InsideObstacle { which: "start", .. }
        ));
    }
}
