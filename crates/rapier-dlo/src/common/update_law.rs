//! The adaptive controller's settings that a scene file states and the controller runs with:
//! the units of its online update law ([`UpdateLaw`]) and the default values of its gains
//! ([`adaptive_defaults`]). They live here, below both the scene and the control layer, so
//! that a scene's `controller` section and `control::AdaptiveParams` share one type and one
//! set of defaults.

use serde::{Deserialize, Serialize};

/// The units and scaling of the online update law (eq. 12). `L` and `lambda` mean different
/// things in each: the law adds `dy` (a length) to `lambda e_w` (a velocity), so their
/// relative weight depends on the units the law is written in.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum UpdateLaw {
    /// SI units, the step divided by `1 + theta^T theta` (a normalised adaptive law). The raw
    /// law moves `J_hat` by `theta^T theta` (15-79 for the default 256 wide neurons) times the
    /// weight step; this keeps the step bounded whatever the network's width.
    #[default]
    EnergyNormalised,
    /// Eq. 12 literally, in SI units (m, m/s, s).
    Raw,
    /// Eq. 12 in the network's own normalised units, where the paper trained and adapted:
    /// `r_dot` divided by the RMS command, `dy` by the shape scale and `e_w` by the RMS
    /// feature speed of the training data; the weight step is then mapped back to SI.
    NetworkUnits,
}

/// The adaptive controller's default gains, for a scene's `controller` section and for
/// `control::AdaptiveParams::default()` alike.
pub mod adaptive_defaults {
    /// Position gain K_p.
    pub const KP: f64 = 0.2;
    /// Update gain L_i.
    pub const L_GAIN: f64 = 20.0;
    /// Model-error weight lambda.
    pub const LAMBDA: f64 = 10.0;
    /// Relative singular-value truncation of the pseudo-inverse.
    pub const TRUNCATION: f64 = 0.01;
    /// Feature speed (m/s) at and above which the online update is skipped.
    pub const MAX_FEATURE_SPEED: f64 = 0.3;
}
