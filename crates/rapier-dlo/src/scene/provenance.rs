//! Provenance: fingerprints of what a data set or model came from, so that a model is never
//! used on a rope, feature layout or gripper it did not learn without somebody saying so.

use super::Scene;
use crate::common::hash::fnv1a;
use serde::{Deserialize, Serialize};

/// Where a data set or model comes from: fingerprints of the rope (the whole `dlo` section:
/// size, mass, stiffness, damping, where it is held and its initial shape) and of the feature
/// and gripper layout, and the dimensions `(m, l, n)` of features and gripper command.
///
/// Two scenes give equal provenance exactly when their ropes, features and dimensions are
/// described the same; obstacles, tasks, physics and collection settings do not enter.
///
/// ```
/// use rapier_dlo::scene::{Provenance, Scene};
/// let a = Scene::default();
/// let mut b = a.clone();
/// b.dlo.damping_time = rapier_dlo::scene::NonNegative::new(0.5).unwrap();
/// assert_eq!(Provenance::of(&a), Provenance::of(&a.clone()));
/// assert_eq!(Provenance::of(&a).difference(&Provenance::of(&b)).as_deref(), Some("the rope"));
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// FNV-1a fingerprint of the rope's description, 16 hex digits.
    pub rope: String,
    /// FNV-1a fingerprint of the feature layout (count, whether the ends are features).
    pub features: String,
    /// `(m, l, n)`: features, dimension of a feature, dimension of the gripper command.
    pub dims: [usize; 3],
}

impl Provenance {
    /// The provenance of data collected in (or a model trained for) `scene`.
    pub fn of(scene: &Scene) -> Provenance {
        let rope = ron::to_string(&scene.dlo).expect("a rope description serialises");
        let mut features = format!(
            "{}/{}",
            scene.features.count.get(),
            scene.features.include_ends
        );
        let kinds = scene.gripper_kinds();
        // Only grippers other than the paper's enter the fingerprint, so the fingerprints of
        // ropes held the paper's way (and the model caches keyed by them) stay as they were.
        if !scene.holds_the_papers_way() {
            features.push_str(&format!("/near {}/{kinds:?}", scene.near_gripper.is_some()));
        }
        Provenance {
            rope: format!("{:016x}", fnv1a(rope.as_bytes())),
            features: format!("{:016x}", fnv1a(features.as_bytes())),
            dims: [
                scene.features.count.get(),
                3,
                crate::common::gripper_kinds::command_dim(&kinds),
            ],
        }
    }

    /// A short key of the whole provenance (8 hex digits), for file names.
    pub fn key(&self) -> String {
        let all = format!("{}/{}/{:?}", self.rope, self.features, self.dims);
        format!("{:08x}", fnv1a(all.as_bytes()) >> 32)
    }

    /// What differs from `other` ("the rope", "the features", "the dimensions (m, l, n)",
    /// or several joined by "and"), or `None` when both are the same.
    pub fn difference(&self, other: &Provenance) -> Option<String> {
        let parts: Vec<&str> = [
            (self.rope != other.rope, "the rope"),
            (self.features != other.features, "the features"),
            (self.dims != other.dims, "the dimensions (m, l, n)"),
        ]
        .into_iter()
        .filter_map(|(differs, what)| differs.then_some(what))
        .collect();
        (!parts.is_empty()).then(|| parts.join(" and "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::NearEnd;

    /// Fields added after models were made leave a rope's fingerprint alone at their defaults,
    /// so the models' caches and provenance checks still match; set, they change it.
    #[test]
    fn a_clamped_ropes_fingerprint_leaves_near_end_out() {
        let clamped = Scene::default();
        assert!(!ron::to_string(&clamped.dlo).unwrap().contains("near_end"));
        let mut free = clamped.clone();
        free.dlo.near_end = NearEnd::Free;
        assert_eq!(
            Provenance::of(&clamped)
                .difference(&Provenance::of(&free))
                .as_deref(),
            Some("the rope")
        );
    }
}
