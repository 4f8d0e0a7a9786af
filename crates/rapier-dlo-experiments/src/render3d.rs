//! Perspective 3D pictures of a run, without a window: the rope as a shaded tube of its real
//! thickness, every obstacle, the gripper and the clamp, the features, the target feature and
//! its desired point, a desired path and the nails. One moment ([`draw_scene`]), several
//! moments overlaid ([`draw_sequence`]) or a GIF of the whole run ([`draw_animation`]).
//!
//! The picture itself (what is drawn, from where, in which colours) is the library's
//! [`rapier_dlo::render`], which an environment's `rgb_array` frame shares; this module adds
//! the heading and the legend and writes the file with plotters. Reads a scene and plain
//! geometry; writes image files; imports nothing from the simulation.

pub use rapier_dlo::render::{Moment, ObstacleSurface, centre_line_from_poses, render_rgb};

use super::plot::{PlotError, colors, register_font};
use glam::Vec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use rapier_dlo::render::{FEATURE, GRIPPER, Image, ROPE, Rgb, View};
use rapier_dlo::scene::Scene;
use std::path::Path;

fn legend(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    entries: &[(&str, Rgb)],
) -> Result<(), Box<dyn std::error::Error>> {
    for (k, (label, (r, g, b))) in entries.iter().enumerate() {
        let y = 40 + 18 * k as i32;
        area.draw(&Circle::new((16, y), 5, RGBColor(*r, *g, *b).filled()))?;
        area.draw(&Text::new(
            label.to_string(),
            (28, y - 7),
            ("sans-serif", 14).into_font(),
        ))?;
    }
    Ok(())
}

fn legend_entries(
    scene: &Scene,
    moment: &Moment,
    path: Option<&'static str>,
) -> Vec<(&'static str, Rgb)> {
    let mut entries = vec![("rope", ROPE), ("features", FEATURE)];
    if moment.target.is_some() {
        entries.push(("target feature", colors::MEASURED));
        entries.push(("desired position", colors::SECOND));
    } else if !moment.shape_goal.is_empty() {
        entries.push(("target features", colors::MEASURED));
        entries.push(("desired shape", colors::SECOND));
    }
    if let Some(label) = path {
        entries.push((label, colors::ORANGE));
    }
    if !moment.nails.is_empty() {
        entries.push(("nails", (0, 0, 0)));
    }
    entries.push(match (&scene.near_gripper, &scene.gripper) {
        (Some(_), Some(_)) => ("grippers", GRIPPER),
        (Some(_), None) => ("gripper", GRIPPER),
        _ => ("clamp, gripper", GRIPPER),
    });
    if !scene.obstacles.is_empty() {
        entries.push(("obstacles", colors::OBSTACLE));
    }
    entries
}

/// What the orange line is: a task's desired path, or a scripted run's gripper path.
fn path_label(scene: &Scene, path: &[Vec3]) -> Option<&'static str> {
    match (path.is_empty(), scene.task.is_some()) {
        (true, _) => None,
        (false, true) => Some("desired path"),
        (false, false) => Some("gripper path"),
    }
}

const SIZE: (u32, u32) = (800, 600);

/// Simulated seconds between the frames of a run's animation.
pub const ANIMATION_FRAME_SECONDS: f32 = 0.5;
/// Display time of one animation frame, ms (the animation plays at 5x real time).
pub const ANIMATION_FRAME_MS: u32 = 100;

fn plot_error(path: &Path) -> impl Fn(Box<dyn std::error::Error>) -> PlotError + '_ {
    move |e| PlotError {
        file: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Draws the scene at one moment in perspective: obstacles, clamp, rope, gripper, features,
/// target and desired point, `path` (a task's desired path, a scripted run's gripper path)
/// and nails.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn draw_scene(
    file: &Path,
    scene: &Scene,
    title: &str,
    moment: &Moment,
    path: &[Vec3],
) -> Result<(), PlotError> {
    let heading = format!("{title}, t = {:.1} s", moment.t);
    draw_picture(file, scene, &heading, std::slice::from_ref(moment), path)
}

/// Draws several moments overlaid in one perspective picture, earlier ones paler, with the
/// markers of the last (the paper's sequence figures).
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn draw_sequence(
    file: &Path,
    scene: &Scene,
    title: &str,
    moments: &[Moment],
    path: &[Vec3],
) -> Result<(), PlotError> {
    let times: Vec<String> = moments.iter().map(|m| format!("{:.1}", m.t)).collect();
    let heading = format!("{title}: t = {} s (paler = earlier)", times.join(", "));
    draw_picture(file, scene, &heading, moments, path)
}

/// The moments overlaid (the last in the rope's full colour, with its markers), a heading and
/// a legend.
fn draw_picture(
    file: &Path,
    scene: &Scene,
    heading: &str,
    moments: &[Moment],
    path: &[Vec3],
) -> Result<(), PlotError> {
    register_font();
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(file, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let all: Vec<&Moment> = moments.iter().collect();
        let view = View::framing(scene, &all, SIZE)?;
        paint(&view.picture(&all, path), &root)?;
        root.draw(&Text::new(
            heading.to_string(),
            (12, 8),
            ("sans-serif", 18).into_font(),
        ))?;
        if let Some(last) = moments.last() {
            legend(&root, &legend_entries(scene, last, path_label(scene, path)))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(plot_error(file))
}

/// Writes a GIF of the moments, one frame each, `frame_ms` apart, with the time shown. The
/// camera is fixed for the whole run.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn draw_animation(
    file: &Path,
    scene: &Scene,
    title: &str,
    moments: &[Moment],
    desired_path: &[Vec3],
    frame_ms: u32,
) -> Result<(), PlotError> {
    register_font();
    let size = (640, 480);
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let all: Vec<&Moment> = moments.iter().collect();
        let view = View::framing(scene, &all, size)?;
        let root = BitMapBackend::gif(file, size, frame_ms)?.into_drawing_area();
        for moment in moments {
            root.fill(&WHITE)?;
            paint(&view.picture(&[moment], desired_path), &root)?;
            root.draw(&Text::new(
                format!("{title}, t = {:5.1} s", moment.t),
                (12, 8),
                ("sans-serif", 18).into_font(),
            ))?;
            root.present()?;
        }
        Ok(())
    };
    draw().map_err(plot_error(file))
}

/// Copies a picture onto a plotters drawing area (white is left as the background).
fn paint(
    image: &Image,
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
) -> Result<(), Box<dyn std::error::Error>> {
    let width = image.width as usize;
    for (i, &(r, g, b)) in image.pixels.iter().enumerate() {
        if (r, g, b) != (255, 255, 255) {
            let (x, y) = ((i % width) as i32, (i / width) as i32);
            area.draw_pixel((x, y), &RGBColor(r, g, b))?;
        }
    }
    Ok(())
}
