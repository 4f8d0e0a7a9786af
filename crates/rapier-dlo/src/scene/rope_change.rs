//! A rope changed from a scene's own: softer or stiffer, shorter or longer, lighter or heavier,
//! more or less damped. This is the one perturbation of a rope: the benchmark's variants deploy
//! a model on such ropes, and the environments draw one per episode. It owns the change's
//! meaning (a factor keeps the material's kind: rigidities stay rigidities, a total mass a total
//! mass; a new length re-scales the workspaces about the fixed end) and touches only the scene.

use super::{Aabb, Mass, NonNegative, Positive, Scene, SceneError, Stiffness, ValueError};
use thiserror::Error;

/// How a rope differs from a scene's own.
///
/// ```
/// use rapier_dlo::scene::{RopeChange, Scene};
///
/// let base = Scene::default();
/// let short = RopeChange { length: Some(0.4), ..RopeChange::NONE }.scene(&base).unwrap();
/// assert_eq!(short.dlo.length.get(), 0.4);
/// // The features keep their places along the rope, as fractions of it.
/// assert_eq!(short.features, base.features);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RopeChange {
    /// Factor on the bending and twisting stiffness (on the rigidities or on the moduli,
    /// whichever the scene gives).
    pub stiffness: f32,
    /// The rope's length, m (`None`: the scene's own). Every workspace is scaled about the fixed
    /// end by the length ratio, so the gripper can reach as far along the shorter or longer
    /// rope as along the scene's.
    pub length: Option<f32>,
    /// Factor on the mass (on the total mass or the linear density, whichever the scene gives).
    pub mass: f32,
    /// Factor on the damping time.
    pub damping: f32,
}

/// Why a [`RopeChange`] cannot be applied.
#[derive(Debug, Error)]
pub enum RopeChangeError {
    /// A factor or the length gives a value its field refuses (a factor of 0, a negative length).
    #[error("rope change `{field}` = {value}: {source}")]
    Value {
        /// The change's field: `stiffness`, `length`, `mass` or `damping`.
        field: &'static str,
        /// The factor or length given.
        value: f32,
        /// What the changed field refuses.
        source: ValueError,
    },
    /// The changed rope contradicts the rest of the scene (a radius too large for the links of
    /// a shorter rope, say).
    #[error("the changed rope: {0}")]
    Scene(#[source] Box<SceneError>),
}

impl RopeChange {
    /// No change: the scene's own rope.
    pub const NONE: RopeChange = RopeChange {
        stiffness: 1.0,
        length: None,
        mass: 1.0,
        damping: 1.0,
    };

    /// Whether this is [`RopeChange::NONE`].
    pub fn is_none(&self) -> bool {
        *self == RopeChange::NONE
    }

    /// `base` with this rope, validated.
    ///
    /// # Errors
    /// [`RopeChangeError::Value`] naming the change's field whose value the rope refuses, or
    /// [`RopeChangeError::Scene`] if the changed scene is inconsistent.
    pub fn scene(&self, base: &Scene) -> Result<Scene, RopeChangeError> {
        let mut scene = base.clone();
        let change = *self;
        let dlo = &mut scene.dlo;
        let scaled = |field: &'static str, v: f32, f: f32| {
            Positive::new(v * f).map_err(|source| RopeChangeError::Value {
                field,
                value: f,
                source,
            })
        };
        let k = change.stiffness;
        dlo.stiffness = match dlo.stiffness {
            Stiffness::Rigidities { bending, twisting } => Stiffness::Rigidities {
                bending: scaled("stiffness", bending.get(), k)?,
                twisting: scaled("stiffness", twisting.get(), k)?,
            },
            Stiffness::Moduli { young, shear } => Stiffness::Moduli {
                young: scaled("stiffness", young.get(), k)?,
                shear: scaled("stiffness", shear.get(), k)?,
            },
        };
        dlo.mass = match dlo.mass {
            Mass::Total(m) => Mass::Total(scaled("mass", m.get(), change.mass)?),
            Mass::LinearDensity(rho) => {
                Mass::LinearDensity(scaled("mass", rho.get(), change.mass)?)
            }
        };
        dlo.damping_time =
            NonNegative::new(dlo.damping_time.get() * change.damping).map_err(|source| {
                RopeChangeError::Value {
                    field: "damping",
                    value: change.damping,
                    source,
                }
            })?;
        if let Some(length) = change.length {
            let ratio = length / dlo.length.get();
            dlo.length = Positive::new(length).map_err(|source| RopeChangeError::Value {
                field: "length",
                value: length,
                source,
            })?;
            let fixed = dlo.fixed_end;
            scene.collect.workspace = scale_about(scene.collect.workspace, fixed, ratio);
            scene.collect.near_workspace = scene
                .collect
                .near_workspace
                .map(|w| scale_about(w, fixed, ratio));
            for g in scene
                .gripper
                .iter_mut()
                .chain(scene.near_gripper.iter_mut())
            {
                g.workspace = g.workspace.map(|w| scale_about(w, fixed, ratio));
            }
        }
        scene
            .validate()
            .map_err(|e| RopeChangeError::Scene(Box::new(e)))?;
        Ok(scene)
    }
}

/// `b` scaled by `ratio` about `fixed`.
fn scale_about(b: Aabb, fixed: [f32; 3], ratio: f32) -> Aabb {
    Aabb {
        min: std::array::from_fn(|i| fixed[i] + (b.min[i] - fixed[i]) * ratio),
        max: std::array::from_fn(|i| fixed[i] + (b.max[i] - fixed[i]) * ratio),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_change_gives_the_scene_itself() {
        let base = Scene::default();
        assert_eq!(RopeChange::NONE.scene(&base).unwrap(), base);
    }

    #[test]
    fn a_factor_scales_the_fields_the_scene_gives_and_a_length_its_workspaces() {
        let base = Scene::default();
        let change = RopeChange {
            stiffness: 0.25,
            length: Some(0.6),
            mass: 2.0,
            damping: 5.0,
        };
        let scene = change.scene(&base).unwrap();
        let (Stiffness::Rigidities { bending: b0, .. }, Stiffness::Rigidities { bending: b1, .. }) =
            (base.dlo.stiffness, scene.dlo.stiffness)
        else {
            panic!("the default scene gives rigidities");
        };
        assert_eq!(b1.get(), b0.get() * 0.25);
        assert_eq!(
            scene.dlo.damping_time.get(),
            base.dlo.damping_time.get() * 5.0
        );
        let ratio = 0.6 / base.dlo.length.get();
        let fixed = base.dlo.fixed_end;
        let (w0, w1) = (base.collect.workspace, scene.collect.workspace);
        for (i, f) in fixed.iter().enumerate() {
            let want = f + (w0.max[i] - f) * ratio;
            assert!(
                (w1.max[i] - want).abs() < 1e-6,
                "axis {i}: {} vs {want}",
                w1.max[i]
            );
        }
    }

    #[test]
    fn a_refused_factor_names_the_changes_field() {
        let zero = RopeChange {
            mass: 0.0,
            ..RopeChange::NONE
        };
        let message = zero.scene(&Scene::default()).unwrap_err().to_string();
        assert!(message.contains("`mass` = 0"), "{message}");
        let negative = RopeChange {
            length: Some(-0.1),
            ..RopeChange::NONE
        };
        let message = negative.scene(&Scene::default()).unwrap_err().to_string();
        assert!(message.contains("`length` = -0.1"), "{message}");
    }
}
