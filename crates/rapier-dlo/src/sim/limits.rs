//! Limits on a gripper's command: speed limits, workspace box, locked axes.
//!
//! Pure functions of the command and the gripper position; the last stage of the data flow
//! before the command reaches the kinematic body.

use crate::scene::{GripperSpec, Vec3};
use rapier3d::math::Vector;

/// Bounds applied to every command of one gripper.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CommandLimits {
    /// Largest speed, m/s.
    pub speed_limit: Option<f32>,
    /// Workspace the gripper may not leave: (min, max).
    pub workspace: Option<(Vec3, Vec3)>,
    /// Axes whose linear command is forced to zero.
    pub locked: [bool; 3],
    /// Largest angular speed of a rotating gripper, rad/s.
    pub angular_speed_limit: Option<f32>,
    /// World axes whose angular command is forced to zero.
    pub locked_angular: [bool; 3],
}

impl From<&GripperSpec> for CommandLimits {
    fn from(g: &GripperSpec) -> Self {
        let a = &g.locked_axes;
        CommandLimits {
            speed_limit: g.speed_limit.map(|s| s.get()),
            workspace: g.workspace.map(|w| (w.min, w.max)),
            locked: [a.x, a.y, a.z],
            angular_speed_limit: g.angular_speed_limit.map(|s| s.get()),
            locked_angular: [a.rx, a.ry, a.rz],
        }
    }
}

impl CommandLimits {
    /// The command actually applied for `u` when the gripper is at `position` and the command
    /// is held for `horizon` seconds: non-finite components and locked axes zeroed, the speed
    /// scaled down to the limit (direction kept), each axis clipped so the gripper stays in (or
    /// heads back into) the workspace, locked axes zeroed again, and the speed limited once
    /// more (heading back into the workspace may ask for more). The result never exceeds the
    /// speed limit.
    ///
    /// This is the one place where the speed limit and locked axes act: controllers see the
    /// locked axes through their observation and need not limit anything themselves.
    ///
    /// ```
    /// use rapier_dlo::sim::CommandLimits;
    /// use rapier3d::math::Vector;
    /// let limits = CommandLimits { speed_limit: Some(0.1), locked: [false, false, true], ..Default::default() };
    /// let u = limits.apply(Vector::ZERO, Vector::new(0.3, 0.0, 1.0), 0.1);
    /// assert!((u - Vector::new(0.1, 0.0, 0.0)).length() < 1e-6);
    /// ```
    pub fn apply(&self, position: Vector, u: Vector, horizon: f32) -> Vector {
        let mut u = u;
        for i in 0..3 {
            if !u[i].is_finite() {
                u[i] = 0.0;
            }
        }
        for i in 0..3 {
            if self.locked[i] {
                u[i] = 0.0;
            }
        }
        u = self.limit_speed(u);
        if let Some((min, max)) = self.workspace {
            for i in 0..3 {
                let next = position[i] + u[i] * horizon;
                if next > max[i] {
                    u[i] = ((max[i] - position[i]) / horizon).min(0.0_f32.max(u[i]));
                } else if next < min[i] {
                    u[i] = ((min[i] - position[i]) / horizon).max(0.0_f32.min(u[i]));
                }
            }
        }
        for i in 0..3 {
            if self.locked[i] {
                u[i] = 0.0;
            }
        }
        self.limit_speed(u)
    }

    /// The angular command actually applied for `w` (rad/s): non-finite components and locked
    /// axes zeroed, the speed scaled down to the angular limit (direction kept).
    pub fn apply_angular(&self, w: Vector) -> Vector {
        let mut w = w;
        for i in 0..3 {
            if !w[i].is_finite() || self.locked_angular[i] {
                w[i] = 0.0;
            }
        }
        match self.angular_speed_limit {
            Some(limit) if w.length() > limit => w * (limit / w.length()),
            _ => w,
        }
    }

    fn limit_speed(&self, u: Vector) -> Vector {
        match self.speed_limit {
            Some(limit) if u.length() > limit => u * (limit / u.length()),
            _ => u,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_at_workspace_walls() {
        let limits = CommandLimits {
            speed_limit: None,
            workspace: Some(([0.0; 3], [1.0; 3])),
            locked: [false; 3],
            ..CommandLimits::default()
        };
        let u = limits.apply(
            Vector::new(0.95, 0.5, 0.02),
            Vector::new(1.0, 0.1, -1.0),
            0.1,
        );
        assert!((u.x - 0.5).abs() < 1e-5, "{u}");
        assert!((u.y - 0.1).abs() < 1e-6);
        assert!((u.z + 0.2).abs() < 1e-5, "{u}");
        // Outside already: never pushed further out.
        let u = limits.apply(Vector::new(1.2, 0.5, 0.5), Vector::new(0.3, 0.0, 0.0), 0.1);
        assert!(u.x <= 0.0);
    }

    #[test]
    fn returning_into_the_workspace_respects_the_speed_limit() {
        let limits = CommandLimits {
            speed_limit: Some(0.1),
            workspace: Some(([0.0; 3], [1.0; 3])),
            locked: [false; 3],
            ..CommandLimits::default()
        };
        let u = limits.apply(Vector::new(1.5, 0.5, 0.5), Vector::ZERO, 0.1);
        assert!(u.x < 0.0 && u.length() <= 0.1 + 1e-6, "{u}");
    }

    #[test]
    fn nan_command_becomes_zero() {
        let limits = CommandLimits::default();
        let u = limits.apply(Vector::ZERO, Vector::new(f32::NAN, 1.0, 0.0), 0.1);
        assert_eq!(u, Vector::new(0.0, 1.0, 0.0));
    }
}
