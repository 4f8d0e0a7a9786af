//! The CSV log of a task run: one row per control step, readable as-is by pandas or NumPy.

use super::tasks::TaskRun;
use rapier_dlo::common::fs::{WriteError, write_atomically};
use rapier_dlo::learn::Layout;
use std::fmt::Write as _;
use std::path::Path;

/// Header of a run's CSV log for the features and grippers of `layout` (numbered from 1, as
/// everywhere): the paper's one translating gripper logs `u_x, u_y, u_z, r_x, r_y, r_z`, the
/// motion it achieved `a_x, a_y, a_z` and the rope's tension there `tension` (N); other
/// grippers their command and pose columns as in data sets (`u1_vx, .., g1_x, ..`), the
/// achieved motion as the command's columns with `a` for `u` (`a1_vx, ..`) and `tension1, ..`.
pub fn log_header(layout: &Layout) -> String {
    let mut h = String::from("t,target,yd_x,yd_y,yd_z,dy_x,dy_y,dy_z,dy_norm");
    if rapier_dlo::common::gripper_kinds::is_papers(&layout.grippers) {
        h.push_str(",u_x,u_y,u_z,r_x,r_y,r_z,a_x,a_y,a_z,tension");
    } else {
        let commands = layout.command_columns();
        for name in commands.iter().chain(&layout.pose_columns()) {
            let _ = write!(h, ",{name}");
        }
        for name in &commands {
            let _ = write!(h, ",a{}", name.strip_prefix('u').unwrap_or(name));
        }
        for g in 1..=layout.grippers.len() {
            let _ = write!(h, ",tension{g}");
        }
    }
    for i in 1..=layout.m {
        for a in ["x", "y", "z"] {
            let _ = write!(h, ",x{i}_{a}");
        }
    }
    h.push_str(",ew_norm");
    h
}

/// Header of the link-pose CSVs (`links.csv`, `links_*.csv`) for `n` links: time, then each
/// link's centre and orientation quaternion (`link1_x, link1_y, link1_z, link1_qx, ...`).
pub fn link_poses_header(n: usize) -> String {
    let mut h = String::from("t");
    for i in 1..=n {
        for a in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
            h.push_str(&format!(",link{i}_{a}"));
        }
    }
    h
}

/// Writes every link's pose at each control step of a run as CSV (atomically), with the
/// header of [`link_poses_header`].
///
/// # Errors
/// [`WriteError`] naming the file.
pub fn write_link_poses(path: &Path, run: &TaskRun, links: usize) -> Result<(), WriteError> {
    let mut text = link_poses_header(links);
    text.push('\n');
    for r in &run.log {
        let _ = write!(text, "{:.4}", r.t);
        for v in &r.link_poses {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    write_atomically(path, text.as_bytes())
}

/// Writes a run's log as CSV (atomically).
///
/// # Errors
/// [`WriteError`] naming the file.
pub fn write_log(path: &Path, run: &TaskRun, layout: &Layout) -> Result<(), WriteError> {
    let mut text = log_header(layout);
    text.push('\n');
    for r in &run.log {
        let _ = write!(text, "{:.4},{}", r.t, r.target + 1);
        for v in r.desired.to_array().iter().chain(&r.dy.to_array()) {
            let _ = write!(text, ",{v}");
        }
        let _ = write!(text, ",{}", r.dy.as_dvec3().length());
        for v in r.command.iter().chain(&r.grippers).chain(&r.achieved) {
            let _ = write!(text, ",{v}");
        }
        for v in &r.tension {
            let _ = write!(text, ",{v}");
        }
        for v in &r.features {
            let _ = write!(text, ",{v}");
        }
        let _ = writeln!(text, ",{}", r.model_error);
    }
    write_atomically(path, text.as_bytes())
}
