//! What one sample holds: how many features, and which grippers command the DLO.
//!
//! Owns the dimensions every data set, model and controller shares (`m` features of `l = 3`
//! coordinates, `n` command components from one or more grippers), the order of the command
//! and pose components, and the CSV column names that follow from them. Pure data.

pub use crate::common::GripperKind;
use crate::common::gripper_kinds as kinds;
use std::fmt::Write as _;

/// The dimensions of a sample: `m` features of 3 coordinates and the grippers, in command
/// order (gripper 1's components first).
///
/// ```
/// use rapier_dlo::learn::{GripperKind, Layout};
/// let dual_arm = Layout::new(10, vec![GripperKind::SixDof; 2]);
/// assert_eq!((dual_arm.n(), dual_arm.pose_dim()), (12, 14));
/// assert!(dual_arm.is_angular(3) && !dual_arm.is_angular(6));
/// assert!(Layout::paper(10).csv_header().starts_with("t,g1_x,g1_y,g1_z,u1_vx,u1_vy,u1_vz,x1_x"));
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Layout {
    /// Features m.
    pub m: usize,
    /// The grippers, in command order.
    pub grippers: Vec<GripperKind>,
}

/// Coordinates of a feature (`l`): features are points in space.
pub const FEATURE_DIM: usize = 3;

impl Layout {
    /// `m` features and `grippers`.
    pub fn new(m: usize, grippers: Vec<GripperKind>) -> Layout {
        Layout { m, grippers }
    }

    /// The paper's: `m` features, one translating gripper.
    pub fn paper(m: usize) -> Layout {
        Layout::new(m, vec![GripperKind::Translating])
    }

    /// Command components n.
    pub fn n(&self) -> usize {
        kinds::command_dim(&self.grippers)
    }

    /// Pose components of all grippers.
    pub fn pose_dim(&self) -> usize {
        kinds::pose_dim(&self.grippers)
    }

    /// Feature coordinates `m l`.
    pub fn feature_values(&self) -> usize {
        self.m * FEATURE_DIM
    }

    /// Grippers that rotate.
    pub fn rotating_grippers(&self) -> usize {
        kinds::rotating(&self.grippers)
    }

    /// Whether command component `c` is an angular velocity (rad/s).
    pub fn is_angular(&self, c: usize) -> bool {
        kinds::is_angular(&self.grippers, c)
    }

    /// The orientation quaternions `[qx, qy, qz, qw]` of the rotating grippers in `poses` (one
    /// sample's pose components), in gripper order.
    pub fn orientations<'a>(&'a self, poses: &'a [f32]) -> impl Iterator<Item = [f32; 4]> + 'a {
        let mut start = 0;
        self.grippers.iter().filter_map(move |g| {
            let at = start;
            start += g.pose_dim();
            (*g == GripperKind::SixDof)
                .then(|| [poses[at + 3], poses[at + 4], poses[at + 5], poses[at + 6]])
        })
    }

    /// Names of the pose columns: `g1_x, g1_y, g1_z` and, for a rotating gripper,
    /// `g1_qx, g1_qy, g1_qz, g1_qw`.
    pub fn pose_columns(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.pose_dim());
        for (k, g) in self.grippers.iter().enumerate() {
            let axes: &[&str] = match g {
                GripperKind::Translating => &["x", "y", "z"],
                GripperKind::SixDof => &["x", "y", "z", "qx", "qy", "qz", "qw"],
            };
            names.extend(axes.iter().map(|a| format!("g{}_{a}", k + 1)));
        }
        names
    }

    /// Names of the command columns: `u1_vx, u1_vy, u1_vz` and, for a rotating gripper,
    /// `u1_wx, u1_wy, u1_wz`.
    pub fn command_columns(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.n());
        for (k, g) in self.grippers.iter().enumerate() {
            let axes: &[&str] = match g {
                GripperKind::Translating => &["vx", "vy", "vz"],
                GripperKind::SixDof => &["vx", "vy", "vz", "wx", "wy", "wz"],
            };
            names.extend(axes.iter().map(|a| format!("u{}_{a}", k + 1)));
        }
        names
    }

    /// The CSV header of a data set: `t`, the gripper poses, the commands, the feature
    /// positions `x1_x .. xm_z`, their velocities `x1dot_x .. xmdot_z`, then `episode`.
    pub fn csv_header(&self) -> String {
        let mut h = String::from("t");
        for name in self.pose_columns().iter().chain(&self.command_columns()) {
            let _ = write!(h, ",{name}");
        }
        for suffix in ["", "dot"] {
            for i in 1..=self.m {
                for a in ["x", "y", "z"] {
                    let _ = write!(h, ",x{i}{suffix}_{a}");
                }
            }
        }
        h.push_str(",episode");
        h
    }
}
