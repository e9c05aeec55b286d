//! The semantic map: the scene file the planner reads, and its validation.
//!
//! A scene is the structured semantic map M of the paper's problem statement ("Uncertainty-
//! Mitigation Joint Planning"): the arena, the robot, and detected objects with their footprint,
//! attributes and a prior probability `passable` that the robot can pass through each one. The
//! JSON form is documented in `docs/scene-format.md`. Parsing is pure (a `&str` in, a value out)
//! so the core stays free of I/O; every error names the field or value at fault.

use serde::{Deserialize, Serialize};

use crate::error::SceneError;

/// A point or vector in the arena plane, metres.
pub type Point = [f64; 2];

/// Euclidean distance between two points, metres.
pub fn distance(a: Point, b: Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Default grid cell size in metres.
pub const DEFAULT_RESOLUTION: f64 = 0.1;

/// Largest number of uncertain objects one scene may hold (the width of [`crate::Hyp`]).
pub const MAX_UNCERTAIN: usize = 128;

/// An axis-aligned rectangle, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Lower-left corner `[x, y]`.
    pub min: Point,
    /// Upper-right corner `[x, y]`.
    pub max: Point,
}

impl Rect {
    /// Whether `p` lies inside the rectangle (boundary included).
    pub fn contains(&self, p: Point) -> bool {
        p[0] >= self.min[0] && p[0] <= self.max[0] && p[1] >= self.min[1] && p[1] <= self.max[1]
    }

    /// The rectangle grown by `d` on every side.
    pub fn inflate(&self, d: f64) -> Rect {
        Rect {
            min: [self.min[0] - d, self.min[1] - d],
            max: [self.max[0] + d, self.max[1] + d],
        }
    }

    /// The centre point.
    pub fn centre(&self) -> Point {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }

    /// Area in square metres.
    pub fn area(&self) -> f64 {
        (self.max[0] - self.min[0]) * (self.max[1] - self.min[1])
    }
}

/// The robot's start pose and footprint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Start position `[x, y]`, metres.
    pub start: Point,
    /// Radius of the robot's footprint, metres.
    pub radius: f64,
}

/// One detected object of the semantic map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// Unique identifier, used in questions, truth files and plans.
    pub id: String,
    /// Class label such as `"box"`, `"net"`, `"person"`.
    pub label: String,
    /// Colour name, if the detector or the operator gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<String>,
    /// Lower-left corner of the footprint `[x, y]`, metres.
    pub min: Point,
    /// Upper-right corner of the footprint `[x, y]`, metres.
    pub max: Point,
    /// Height in metres, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Detector confidence in `[0, 1]`, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confidence: Option<f64>,
    /// Prior probability p_i that the robot can pass through the object: `0` is a certain
    /// obstacle, `1` free space, anything in between an uncertain object.
    pub passable: f64,
    /// A feature embedding from the perception pipeline (for language retrieval), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub embedding: Option<Vec<f32>>,
}

impl Object {
    /// The footprint as a rectangle.
    pub fn rect(&self) -> Rect {
        Rect {
            min: self.min,
            max: self.max,
        }
    }

    /// How the planner treats the object, from its prior.
    pub fn kind(&self) -> ObjectKind {
        if self.passable <= 0.0 {
            ObjectKind::Obstacle
        } else if self.passable >= 1.0 {
            ObjectKind::Free
        } else {
            ObjectKind::Uncertain
        }
    }

    /// A short human description: colour and label, e.g. "black box".
    pub fn describe(&self) -> String {
        match &self.color {
            Some(c) if !c.is_empty() => format!("{c} {}", self.label),
            _ => self.label.clone(),
        }
    }
}

/// How an object enters the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectKind {
    /// `passable == 0`: always blocks.
    Obstacle,
    /// `0 < passable < 1`: blocks unless assumed (or answered) passable.
    Uncertain,
    /// `passable == 1`: never blocks.
    Free,
}

fn default_resolution() -> f64 {
    DEFAULT_RESOLUTION
}

/// A whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The arena bounds, metres.
    pub arena: Rect,
    /// Grid cell size, metres (default 0.1).
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// The robot.
    pub robot: Robot,
    /// Extra clearance added to the robot radius when inflating objects, metres (default 0).
    #[serde(default)]
    pub safety_margin: f64,
    /// The detected objects.
    #[serde(default)]
    pub objects: Vec<Object>,
}

impl Scene {
    /// Parses and validates a scene from JSON text.
    ///
    /// ```
    /// let scene = coplan_core::Scene::from_json(r#"{
    ///   "arena": {"min": [0, 0], "max": [4, 2]},
    ///   "robot": {"start": [0.5, 1.0], "radius": 0.2},
    ///   "objects": [{"id": "net", "label": "net", "min": [2, 0], "max": [2.2, 2], "passable": 0.5}]
    /// }"#).unwrap();
    /// assert_eq!(scene.objects.len(), 1);
    /// ```
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| SceneError::Parse {
            path: e.path().to_string(),
            message: crate::error::json_message(text, e.inner().to_string()),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Serialises the scene as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scene of finite numbers always serialises")
    }

    /// Checks every invariant the planner relies on; the error names the field.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.validate_frame()?;
        for (i, o) in self.objects.iter().enumerate() {
            validate_object(i, o)?;
        }
        self.check_unique_ids()?;
        let uncertain = self
            .objects
            .iter()
            .filter(|o| o.kind() == ObjectKind::Uncertain)
            .count();
        if uncertain > MAX_UNCERTAIN {
            return Err(SceneError::TooManyUncertain {
                count: uncertain,
                max: MAX_UNCERTAIN,
            });
        }
        Ok(())
    }

    /// The arena, the resolution, the robot and the safety margin.
    fn validate_frame(&self) -> Result<(), SceneError> {
        check_rect("arena", &self.arena)?;
        if self.arena.area() <= 0.0 {
            return Err(SceneError::invalid("arena", "the arena has zero area"));
        }
        check_finite("resolution", self.resolution)?;
        if self.resolution <= 0.0 {
            return Err(SceneError::invalid(
                "resolution",
                format!("must be positive, got {}", self.resolution),
            ));
        }
        check_point("robot.start", self.robot.start)?;
        check_finite("robot.radius", self.robot.radius)?;
        if self.robot.radius < 0.0 {
            return Err(SceneError::invalid(
                "robot.radius",
                format!("must not be negative, got {}", self.robot.radius),
            ));
        }
        check_finite("safety_margin", self.safety_margin)?;
        if self.safety_margin < 0.0 {
            return Err(SceneError::invalid(
                "safety_margin",
                format!("must not be negative, got {}", self.safety_margin),
            ));
        }
        if !self.arena.contains(self.robot.start) {
            return Err(SceneError::invalid(
                "robot.start",
                format!(
                    "{:?} lies outside the arena {:?}..{:?}",
                    self.robot.start, self.arena.min, self.arena.max
                ),
            ));
        }
        Ok(())
    }

    /// No two objects share an id.
    fn check_unique_ids(&self) -> Result<(), SceneError> {
        let mut ids: Vec<(&str, usize)> = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id.as_str(), i))
            .collect();
        ids.sort();
        for w in ids.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(SceneError::DuplicateId {
                    id: w[0].0.to_string(),
                    first: w[0].1,
                    second: w[1].1,
                });
            }
        }
        Ok(())
    }

    /// The index of the object with this id.
    pub fn object_index(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    /// The object with this id, or an error naming it.
    pub fn object(&self, id: &str) -> Result<&Object, SceneError> {
        self.objects
            .iter()
            .find(|o| o.id == id)
            .ok_or_else(|| SceneError::UnknownObject {
                id: id.to_string(),
                known: self.objects.iter().map(|o| o.id.clone()).collect(),
            })
    }

    /// How far objects are grown before rasterising: robot radius plus safety margin.
    pub fn inflation(&self) -> f64 {
        self.robot.radius + self.safety_margin
    }
}

fn check_finite(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SceneError::invalid(
            field,
            format!("must be a finite number, got {v}"),
        ))
    }
}

fn check_point(field: &str, p: Point) -> Result<(), SceneError> {
    check_finite(&format!("{field}[0]"), p[0])?;
    check_finite(&format!("{field}[1]"), p[1])
}

/// Object `i`: its id, box, probability, height, confidence and embedding.
fn validate_object(i: usize, o: &Object) -> Result<(), SceneError> {
    let field = |f: &str| format!("objects[{i}].{f}");
    if o.id.trim().is_empty() {
        return Err(SceneError::invalid(field("id"), "must not be empty"));
    }
    check_rect(
        &format!("objects[{i}] ({})", o.id),
        &Rect {
            min: o.min,
            max: o.max,
        },
    )?;
    check_finite(&field("passable"), o.passable)?;
    if !(0.0..=1.0).contains(&o.passable) {
        return Err(SceneError::invalid(
            field("passable"),
            format!("must be a probability in [0, 1], got {}", o.passable),
        ));
    }
    if let Some(h) = o.height {
        check_finite(&field("height"), h)?;
        if h < 0.0 {
            return Err(SceneError::invalid(
                field("height"),
                format!("must not be negative, got {h}"),
            ));
        }
    }
    if let Some(c) = o.confidence {
        check_finite(&field("confidence"), c)?;
        if !(0.0..=1.0).contains(&c) {
            return Err(SceneError::invalid(
                field("confidence"),
                format!("must be in [0, 1], got {c}"),
            ));
        }
    }
    if let Some(e) = &o.embedding {
        if e.iter().any(|v| !v.is_finite()) {
            return Err(SceneError::invalid(
                field("embedding"),
                "every value must be a finite number",
            ));
        }
    }
    Ok(())
}

fn check_rect(field: &str, r: &Rect) -> Result<(), SceneError> {
    check_point(&format!("{field}.min"), r.min)?;
    check_point(&format!("{field}.max"), r.max)?;
    for axis in 0..2 {
        if r.min[axis] > r.max[axis] {
            return Err(SceneError::invalid(
                field,
                format!(
                    "min {:?} exceeds max {:?} on the {} axis",
                    r.min,
                    r.max,
                    ["x", "y"][axis]
                ),
            ));
        }
    }
    Ok(())
}

/// Parses `"x,y"` into a point (the command-line form of a position).
pub fn parse_point(text: &str) -> Option<Point> {
    let (a, b) = text.split_once(',')?;
    let x: f64 = a.trim().parse().ok()?;
    let y: f64 = b.trim().parse().ok()?;
    (x.is_finite() && y.is_finite()).then_some([x, y])
}
