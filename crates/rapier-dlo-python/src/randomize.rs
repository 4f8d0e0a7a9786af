//! Domain randomisation: ranges on any numeric field of a scene, drawn per episode.
//!
//! A range names its field by the dotted path of the scene's dict (`"dlo.length"`,
//! `"dlo.mass.Total"`, `"dlo.stiffness.Rigidities.bending"`; a number indexes a list, as in
//! the goal's `"task.kind.FixedTarget.position.0"`), so anything a scene file can say can be
//! varied, the task's goal included, and the drawn scene is validated as a file is.
//!
//! The rope as a whole changes through `"rope.length"` (m) and the factors `"rope.stiffness"`,
//! `"rope.mass"` and `"rope.damping"`: the library's [`RopeChange`], the benchmark's own
//! perturbation, so a drawn length scales the workspaces with the rope and a stiffness factor
//! applies to the rigidities or the moduli, whichever the scene gives. The field paths are set
//! first, then the rope change is applied to the result.
//!
//! Fields are drawn in the order of their paths from the episode's seeded generator, so a seed
//! gives the same ropes.

use rapier_dlo::common::rng::Rng;
use rapier_dlo::scene::{RopeChange, Scene};
use serde_json::Value;

/// How a drawn value sets a field of a [`RopeChange`].
type SetRope = fn(&mut RopeChange, f32);

/// The keys of a [`RopeChange`], with how a drawn value sets it.
const ROPE_KEYS: [(&str, SetRope); 4] = [
    ("rope.damping", |c, v| c.damping = v),
    ("rope.length", |c, v| c.length = Some(v)),
    ("rope.mass", |c, v| c.mass = v),
    ("rope.stiffness", |c, v| c.stiffness = v),
];

fn rope_key(path: &str) -> Option<SetRope> {
    ROPE_KEYS
        .iter()
        .find(|(k, _)| *k == path)
        .map(|(_, set)| *set)
}

/// Uniform ranges on numeric scene fields.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Randomization {
    /// `(path, low, high)`, sorted by path.
    ranges: Vec<(String, f64, f64)>,
}

/// The value at a dotted path; a number in the path indexes a list (`task.kind.FixedTarget.position.0`).
fn field<'a>(root: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    path.split('.').try_fold(root, |v, key| match v {
        Value::Array(items) => items.get_mut(key.parse::<usize>().ok()?),
        v => v.get_mut(key),
    })
}

impl Randomization {
    /// Ranges from a JSON object of `path: [low, high]`, checked against `base`: every path
    /// must name a number of the scene and every range must be finite with `low <= high`.
    ///
    /// # Errors
    /// A message naming the path that does not fit.
    pub fn parse(value: Value, base: &Scene) -> Result<Randomization, String> {
        let Value::Object(map) = value else {
            return Err("randomize: expected a dict of `field path: (low, high)`".into());
        };
        let mut ranges = Vec::new();
        let mut scene = serde_json::to_value(base).map_err(|e| e.to_string())?;
        for (path, range) in map {
            let bounds: Option<(f64, f64)> = match &range {
                Value::Array(pair) if pair.len() == 2 => pair[0].as_f64().zip(pair[1].as_f64()),
                _ => None,
            };
            let Some((low, high)) = bounds else {
                return Err(format!(
                    "randomize[{path:?}]: expected (low, high), got {range}"
                ));
            };
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(format!(
                    "randomize[{path:?}]: ({low}, {high}) is not a finite range with low <= high"
                ));
            }
            if path.starts_with("rope.") {
                if rope_key(&path).is_none() {
                    let known: Vec<&str> = ROPE_KEYS.iter().map(|(k, _)| *k).collect();
                    return Err(format!(
                        "randomize[{path:?}]: not a change of the rope; known: {}",
                        known.join(", ")
                    ));
                }
                ranges.push((path, low, high));
                continue;
            }
            match field(&mut scene, &path) {
                Some(v) if v.is_number() => {}
                Some(v) => {
                    return Err(format!(
                        "randomize[{path:?}]: the scene's value there is {v}, not a number"
                    ));
                }
                None => {
                    return Err(format!(
                        "randomize[{path:?}]: the scene has no such field (paths are the keys \
                         of Scene.to_dict(), joined by dots; a list's items by their index)"
                    ));
                }
            }
            ranges.push((path, low, high));
        }
        ranges.sort_by(|a, b| a.0.cmp(&b.0));
        Ok(Randomization { ranges })
    }

    /// Whether nothing is randomised.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// `base` with every ranged field drawn from `rng`, validated (`base` itself, and no
    /// number drawn, when nothing is randomised).
    ///
    /// # Errors
    /// A message naming the field when the drawn scene is invalid (a radius too large for a
    /// drawn length, say).
    pub fn draw(&self, base: &Scene, rng: &mut Rng) -> Result<Scene, String> {
        if self.is_empty() {
            return Ok(base.clone());
        }
        let mut value = serde_json::to_value(base).map_err(|e| e.to_string())?;
        let mut rope = RopeChange::NONE;
        for (path, low, high) in &self.ranges {
            let drawn = rng.range(*low, *high);
            if let Some(set) = rope_key(path) {
                set(&mut rope, drawn as f32);
                continue;
            }
            let slot = field(&mut value, path).expect("checked in parse");
            *slot = serde_json::Number::from_f64(drawn)
                .map(Value::Number)
                .ok_or_else(|| format!("randomize[{path:?}]: drew {drawn}"))?;
        }
        let scene: Scene = serde_path_to_error::deserialize(value)
            .map_err(|e| format!("randomized scene: field `{}`: {}", e.path(), e.inner()))?;
        scene
            .validate()
            .map_err(|e| format!("randomized scene: {e}"))?;
        rope.scene(&scene)
            .map_err(|e| format!("randomized scene: {e}"))
    }
}
