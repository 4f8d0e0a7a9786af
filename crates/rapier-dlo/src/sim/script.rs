//! Open-loop gripper scripts: waypoints or velocity segments turned into a velocity command.
//!
//! A script is a function of time and the gripper position only; it never reads the DLO.

use crate::scene::{Motion, Vec3};
use rapier3d::math::Vector;

/// A gripper script ready to be sampled once per control step.
#[derive(Clone, Debug)]
pub struct Script {
    motion: Motion,
    start: Vector,
}

impl Script {
    /// A script starting from gripper position `start` at time 0.
    pub fn new(motion: Motion, start: Vector) -> Self {
        Script { motion, start }
    }

    /// The desired gripper position at time `t` (waypoints), or `None` for velocity scripts.
    pub fn position_at(&self, t: f32) -> Option<Vector> {
        let Motion::Waypoints(points) = &self.motion else {
            return None;
        };
        let mut prev = (0.0, self.start);
        for &(tw, p) in points {
            let p = v(p);
            if t <= tw {
                let span = tw - prev.0;
                let a = if span > 0.0 {
                    ((t - prev.0) / span).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                return Some(prev.1 + (p - prev.1) * a);
            }
            prev = (tw, p);
        }
        Some(prev.1)
    }

    /// Where the script has taken its point by time `t`: along the waypoints, or the
    /// velocities integrated from `start` (at rest after the last segment).
    pub fn scripted_position(&self, t: f32) -> Vector {
        match &self.motion {
            Motion::Waypoints(_) => self.position_at(t).expect("waypoint script"),
            Motion::Velocities(segments) => {
                let (mut position, mut begin) = (self.start, 0.0);
                for &(duration, vel) in segments {
                    let held = (t - begin).clamp(0.0, duration.get());
                    position += v(vel) * held;
                    begin += duration.get();
                }
                position
            }
        }
    }

    /// The velocity to command at time `t` for one control period `period`, with the gripper
    /// at `r`. Waypoint scripts aim at where the path is at `t + period`, which also corrects any
    /// drift of the gripper from the path.
    pub fn command(&self, t: f32, r: Vector, period: f32) -> Vector {
        match &self.motion {
            Motion::Waypoints(_) => {
                let target = self.position_at(t + period).expect("waypoint script");
                (target - r) / period
            }
            Motion::Velocities(segments) => {
                let mut end = 0.0;
                for &(duration, vel) in segments {
                    end += duration.get();
                    if t < end - 1e-6 {
                        return v(vel);
                    }
                }
                Vector::ZERO
            }
        }
    }
}

fn v(a: Vec3) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_from_start() {
        let s = Script::new(
            Motion::Waypoints(vec![(2.0, [1.0, 0.0, 0.0])]),
            Vector::ZERO,
        );
        assert_eq!(s.position_at(1.0), Some(Vector::new(0.5, 0.0, 0.0)));
        assert_eq!(s.position_at(5.0), Some(Vector::new(1.0, 0.0, 0.0)));
        let u = s.command(0.0, Vector::ZERO, 0.1);
        assert!((u.x - 0.5).abs() < 1e-5);
    }

    #[test]
    fn velocities_integrate_to_positions() {
        let segments = vec![
            (crate::scene::Positive::new(2.0).unwrap(), [0.1, 0.0, 0.0]),
            (crate::scene::Positive::new(1.0).unwrap(), [0.0, -0.2, 0.0]),
        ];
        let s = Script::new(Motion::Velocities(segments), Vector::new(0.0, 0.0, 1.0));
        assert_eq!(s.scripted_position(-1.0), Vector::new(0.0, 0.0, 1.0));
        assert!((s.scripted_position(1.0) - Vector::new(0.1, 0.0, 1.0)).length() < 1e-6);
        assert!((s.scripted_position(9.0) - Vector::new(0.2, -0.2, 1.0)).length() < 1e-6);
    }
}
