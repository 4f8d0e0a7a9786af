//! Limits on a gripper's command: speed limits, workspace box, locked axes, the arm's force
//! and torque limits, and the taut-rope guard.
//!
//! Pure functions of the command, the gripper position and the load the gripper feels; the
//! last stage of the data flow before the command reaches the kinematic body.
//!
//! # Force limits
//! The gripper is a kinematic body: it goes where its velocity takes it, whatever holds it
//! back. A real arm stalls at its force limit. [`stall`] makes the kinematic gripper do the
//! same, once every physics step, from the wrench its weld transmitted in the step before:
//! reaching the limit, the part of the command that would push the load further (along the
//! force the gripper exerts) stops; stalled, the gripper's speed along the load is regulated so
//! the load settles at the limit (it yields while over it), at a rate set by how the rope's
//! free span resists motion in one step (its axial stiffness and Kelvin-Voigt damping,
//! `EA / span (dt + damping_time)`, see [`crate::sim::Dlo::free_span`]). Below the limit the
//! command is untouched, so a run that never reaches the limit is the same, bit for bit, as
//! without one. The limit lags one physics step: the load can pass it by what one step's
//! motion adds.
//!
//! Rapier's weld between the kinematic gripper and the rope is solved iteratively, and under a
//! load its iterations cannot balance it creeps: the grasp slips. [`slip_stall`] stalls a
//! gripper whose grasp has slipped past half the weld tolerance of the invariants: it drops
//! its command and follows the slip, as an arm that feels the cable slide through its fingers
//! stops and gives way, so the weld-gap invariant only fires for a weld that truly gives way.
//! The stepper stops every gripper on the rope when one grasp slips, and a slipping gripper
//! follows back both its offsets, along the rope and in turn: the other gripper's motion and
//! the turn a gripper holds load the same weld.

use crate::scene::{GripperSpec, TautGuardSpec, Vec3};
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
    /// Largest force the gripper exerts on the rope, N; beyond it the gripper stalls
    /// ([`stall`]). `None`: unlimited.
    pub max_force: Option<f32>,
    /// Largest torque a rotating gripper exerts on the rope, N m; beyond it its rotation
    /// stalls. `None`: unlimited. A translating gripper cannot turn, so cannot yield to a
    /// torque.
    pub max_torque: Option<f32>,
    /// The taut-rope guard: pulling removed from the command while the rope is taut.
    pub taut_guard: Option<TautGuard>,
}

/// The taut-rope guard, a limit any controller can run under: the command's pulling component
/// (along the force the gripper exerts on the rope, and along the chord from the nearest held
/// point to the gripper) is removed while the rope is taut, so the gripper never leans on a
/// straight rope or on its own force limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TautGuard {
    /// Tension above which the pull along the gripper's force is removed, N.
    pub tension: f32,
    /// The rope counts as straight when the chord from the nearest held point to the gripper
    /// is longer than `(1 - margin)` of the rope between them; then the pull along the chord
    /// is removed.
    pub straightness_margin: f32,
}

impl From<&TautGuardSpec> for TautGuard {
    fn from(g: &TautGuardSpec) -> Self {
        TautGuard {
            tension: g.tension.get(),
            straightness_margin: g.straightness_margin.get(),
        }
    }
}

/// What the taut-rope guard sees of the rope at one gripper: the force the gripper exerts on
/// it, N, and the chord from the nearest held point to the gripper with the length of rope
/// between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TautState {
    /// Force the gripper exerts on the rope, N, world axes.
    pub force: Vector,
    /// From the nearest point held in place along the rope to the gripper, m.
    pub chord: Vector,
    /// Rope between them, m.
    pub span: f32,
}

impl TautGuard {
    /// `u` without the components that pull a taut rope in `state`, `u` being held for
    /// `horizon` seconds: the pull along the force when the tension is over the threshold,
    /// and the pull along the chord when `u` would take the chord past `(1 - margin)` of the
    /// rope within the horizon.
    ///
    /// ```
    /// use rapier_dlo::sim::{TautGuard, TautState};
    /// use rapier3d::math::Vector;
    /// let guard = TautGuard { tension: 5.0, straightness_margin: 0.02 };
    /// // 0.485 m of chord on 0.5 m of rope, 0.005 m more in the next 0.1 s: straight enough;
    /// // moving away along the chord is removed, moving across it kept.
    /// let state = TautState { force: Vector::ZERO, chord: Vector::new(0.485, 0.0, 0.0), span: 0.5 };
    /// let u = guard.apply(Vector::new(0.05, 0.02, 0.0), &state, 0.1);
    /// assert_eq!(u, Vector::new(0.0, 0.02, 0.0));
    /// ```
    pub fn apply(&self, u: Vector, state: &TautState, horizon: f32) -> Vector {
        let mut u = u;
        if state.force.length() > self.tension {
            u = without_push(u, state.force.normalize());
        }
        let chord = state.chord.length();
        let reach = (1.0 - self.straightness_margin) * state.span;
        if chord > 0.0 && (state.chord + u * horizon).length() > reach {
            u = without_push(u, state.chord / chord);
        }
        u
    }
}

/// `v` scaled down to `limit` if it is faster (none: as it is).
fn scaled_to(v: Vector, limit: Option<f32>) -> Vector {
    match limit {
        Some(limit) if v.length() > limit => v * (limit / v.length()),
        _ => v,
    }
}

/// `u` without its component along the unit `direction`, if that component is positive.
fn without_push(u: Vector, direction: Vector) -> Vector {
    u - direction * u.dot(direction).max(0.0)
}

/// How far below its limit the load of a stalled gripper on an inextensible rope must fall
/// before it pulls again, as a fraction of the limit (an extensible rope's stall regulates the
/// load instead, see [`stall`]).
pub const STALL_HYSTERESIS: f32 = 0.25;

/// The velocity a force-limited gripper moves at for the command `u`, and its stall, when it
/// exerted `load` (a force or a torque) in the last physics step; see the module docs.
///
/// `stalled` is the stall so far: `None` while the gripper follows its command, else the
/// speed it may move at along the load. Reaching `limit` stops the pull (speed 0); while
/// stalled, the speed moves by `yield_rate` (m/s per N, or rad/s per N m) times how far the
/// load is below the limit, negative over it, so the gripper settles where its load is the
/// limit; `yield_rate` is half the inverse of how much the load changes per unit of speed in
/// one step (0 for an inextensible rope: it then stalls until the load falls
/// [`STALL_HYSTERESIS`] below the limit). The gripper never yields faster than `max_speed`
/// (its speed limit: a rate estimated too high must not fling it). The stall ends when the
/// command asks no more than that speed and the load is below the limit.
///
/// ```
/// use rapier_dlo::sim::stall;
/// use rapier3d::math::Vector;
/// let (u, load, limit, rate) = (Vector::new(0.1, 0.05, 0.0), Vector::new(31.0, 0.0, 0.0), 30.0, 0.01);
/// // Reaching 30 N: the pull stops, the sideways motion goes on.
/// let (v, stalled) = stall(u, load, limit, rate, 0.1, None);
/// assert_eq!((v, stalled), (Vector::new(0.0, 0.05, 0.0), Some(0.0)));
/// // Still 1 N over: it yields back at 0.01 m/s.
/// let (v, stalled) = stall(u, load, limit, rate, 0.1, stalled);
/// assert!((v.x + 0.01).abs() < 1e-6 && stalled.is_some());
/// // 100 N over: it yields at its 0.1 m/s speed limit, not at 1 m/s.
/// let (v, _) = stall(u, Vector::new(130.0, 0.0, 0.0), limit, rate, 0.1, stalled);
/// assert!((v.x + 0.1).abs() < 1e-6);
/// // Below the limit with a command it can follow: the stall ends.
/// let (v, stalled) = stall(Vector::new(-0.02, 0.0, 0.0), Vector::new(20.0, 0.0, 0.0), limit, rate, 0.1, stalled);
/// assert_eq!((v, stalled), (Vector::new(-0.02, 0.0, 0.0), None));
/// ```
pub fn stall(
    u: Vector,
    load: Vector,
    limit: f32,
    yield_rate: f32,
    max_speed: f32,
    stalled: Option<f32>,
) -> (Vector, Option<f32>) {
    let magnitude = load.length();
    // A non-finite load (a weld that blew up) never moves the gripper: the monitor reports it.
    if !magnitude.is_finite() || (stalled.is_none() && magnitude < limit) {
        return (u, None);
    }
    let direction = if magnitude > 0.0 {
        load / magnitude
    } else {
        Vector::ZERO
    };
    let along = u.dot(direction);
    let Some(speed) = stalled else {
        return (u - direction * along.max(0.0), Some(0.0));
    };
    let speed = (speed + yield_rate * (limit - magnitude)).max(-max_speed);
    let released = if yield_rate > 0.0 {
        magnitude < limit && along <= speed
    } else {
        along <= 0.0 || magnitude < (1.0 - STALL_HYSTERESIS) * limit
    };
    if released {
        return (u, None);
    }
    let speed = speed.min(along);
    (u + direction * (speed - along), Some(speed))
}

/// The velocity of a gripper whose grasp slipped by `slip` (m, or rad for a turn) past
/// `limit`: its command dropped, and the gripper following the slip back by half the excess
/// a step of `dt`. `None`: not slipping, the command stands.
///
/// The whole command goes, not only its part along the slip: in the benchmark's failures the
/// slip grew while the gripper moved across it, dragging a taut rope whose held end it keeps
/// from turning. A slip of zero against a limit of zero is no slip.
///
/// ```
/// use rapier_dlo::sim::slip_stall;
/// use rapier3d::math::Vector;
/// // 1 mm past a 5 mm limit, steps of 0.01 s: back along the slip at 0.05 m/s.
/// let v = slip_stall(Vector::new(0.006, 0.0, 0.0), 0.005, 0.01).unwrap();
/// assert!((v - Vector::new(-0.05, 0.0, 0.0)).length() < 1e-6);
/// assert_eq!(slip_stall(Vector::new(0.004, 0.0, 0.0), 0.005, 0.01), None);
/// ```
pub fn slip_stall(slip: Vector, limit: f32, dt: f32) -> Option<Vector> {
    let magnitude = slip.length();
    // A non-finite slip (a weld that blew up) is the invariant monitor's to report.
    if !magnitude.is_finite() || magnitude < limit || magnitude == 0.0 {
        return None;
    }
    Some(slip * (-0.5 * (magnitude - limit) / (magnitude * dt)))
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
            max_force: g.max_force.map(|f| f.get()),
            max_torque: g.max_torque.map(|t| t.get()),
            taut_guard: g.taut_guard.as_ref().map(TautGuard::from),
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
        scaled_to(w, self.angular_speed_limit)
    }

    /// A velocity and angular velocity scaled down to the speed limits, directions kept.
    pub(crate) fn limit_speeds(&self, linear: Vector, angular: Vector) -> (Vector, Vector) {
        (
            self.limit_speed(linear),
            scaled_to(angular, self.angular_speed_limit),
        )
    }

    fn limit_speed(&self, u: Vector) -> Vector {
        scaled_to(u, self.speed_limit)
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
    fn below_the_limit_the_command_is_untouched_bit_for_bit() {
        let u = Vector::new(0.0123, -0.0456, 0.0789);
        let (v, stalled) = stall(u, Vector::new(29.9, 0.0, 0.0), 30.0, 1e-3, 1.0, None);
        assert_eq!(stalled, None);
        assert_eq!(
            v.to_array().map(f32::to_bits),
            u.to_array().map(f32::to_bits)
        );
        assert_eq!(slip_stall(Vector::new(0.0, 0.004, 0.0), 0.005, 0.01), None);
    }

    #[test]
    fn a_stall_settles_where_the_load_is_the_limit() {
        // A rope whose load is 20 N plus 100 N per m/s of pull: stalled, the gripper settles
        // at the 0.1 m/s that gives 30 N, below its 0.3 m/s command.
        let u = Vector::new(0.3, 0.0, 0.0);
        let (mut v, mut stalled) = (u, None);
        for _ in 0..60 {
            let load = Vector::new(20.0 + 100.0 * v.x, 0.0, 0.0);
            (v, stalled) = stall(u, load, 30.0, 0.5 / 100.0, 1.0, stalled);
        }
        assert!((v.x - 0.1).abs() < 1e-4, "{v}");
        assert!(stalled.is_some());
    }

    #[test]
    fn an_inextensible_stall_holds_until_the_load_eases() {
        let u = Vector::new(0.0, 0.0, 0.1);
        let (v, stalled) = stall(u, Vector::new(0.0, 0.0, 60.0), 30.0, 0.0, 1.0, None);
        assert_eq!((v, stalled), (Vector::ZERO, Some(0.0)));
        // 24 N is under the limit but within the band: still stalled.
        let (v, stalled) = stall(u, Vector::new(0.0, 0.0, 24.0), 30.0, 0.0, 1.0, stalled);
        assert_eq!((v, stalled), (Vector::ZERO, Some(0.0)));
        // Under 22.5 N: it pulls again.
        assert_eq!(
            stall(u, Vector::new(0.0, 0.0, 22.0), 30.0, 0.0, 1.0, stalled),
            (u, None)
        );
        // A non-finite load never makes the gripper move.
        assert_eq!(
            stall(u, Vector::splat(f32::NAN), 30.0, 0.0, 1.0, stalled),
            (u, None)
        );
    }

    #[test]
    fn a_slipping_grasp_drops_its_command_and_follows_the_slip() {
        let v = slip_stall(Vector::new(0.0, 0.0, 0.006), 0.005, 0.01).unwrap();
        // Half the 1 mm excess in 0.01 s: 0.05 m/s back, nothing across the slip.
        assert!((v - Vector::new(0.0, 0.0, -0.05)).length() < 1e-6);
        // With no limit any slip counts; none at all is no slip.
        assert!(slip_stall(Vector::new(0.0, 1e-4, 0.0), 0.0, 0.01).is_some());
        assert_eq!(slip_stall(Vector::ZERO, 0.0, 0.01), None);
        assert_eq!(slip_stall(Vector::splat(f32::NAN), 0.005, 0.01), None);
    }

    #[test]
    fn the_guard_removes_the_pull_of_a_tense_rope() {
        let guard = TautGuard {
            tension: 5.0,
            straightness_margin: 0.02,
        };
        let slack = TautState {
            force: Vector::new(6.0, 0.0, 0.0),
            chord: Vector::new(0.3, 0.0, 0.0),
            span: 0.5,
        };
        let u = Vector::new(0.05, 0.0, 0.01);
        assert_eq!(guard.apply(u, &slack, 0.1), Vector::new(0.0, 0.0, 0.01));
        let relaxed = TautState {
            force: Vector::new(4.0, 0.0, 0.0),
            ..slack
        };
        assert_eq!(guard.apply(u, &relaxed, 0.1), u);
    }

    #[test]
    fn nan_command_becomes_zero() {
        let limits = CommandLimits::default();
        let u = limits.apply(Vector::ZERO, Vector::new(f32::NAN, 1.0, 0.0), 0.1);
        assert_eq!(u, Vector::new(0.0, 1.0, 0.0));
    }
}
