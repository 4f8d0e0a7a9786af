//! Perspective 3D pictures of a run, without a window: the rope as a shaded tube of its real
//! thickness, every obstacle, the gripper and the clamp, the features, the target feature and
//! its desired point, a desired path and the nails. One moment ([`draw_scene`]), several
//! moments overlaid ([`draw_sequence`]) or a GIF of the whole run ([`draw_animation`]).
//!
//! This module composes the pictures (what is drawn, in which colours, the legend and the
//! title); `raster` is the small z-buffer rasteriser they are drawn with: obstacles are
//! flat-shaded polygons (back faces culled), the rope a chain of spheres ray-cast per pixel (a
//! tube with highlights), lines are depth-tested and markers drawn on top; plotters writes the
//! image and the text. Reads a scene and plain geometry; writes image files; imports nothing
//! from the simulation.

mod raster;

pub(crate) use raster::ObstacleSurface;

use super::plot::{PlotError, colors, register_font};
use glam::Vec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use rapier_dlo::scene::Scene;
use rapier_dlo::scene::mesh::MeshError;
use raster::{Camera, Canvas, Rgb, paler};
use std::path::Path;

/// The rope and its markers at one moment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Moment {
    /// Time, s.
    pub t: f64,
    /// Points along the rope's centre line, from the fixed end.
    pub centre_line: Vec<Vec3>,
    /// Feature positions.
    pub features: Vec<Vec3>,
    /// The target feature's position and its desired position (tasks).
    pub target: Option<(Vec3, Vec3)>,
    /// Every target feature's position and its desired position (shape tasks).
    pub shape_goal: Vec<(Vec3, Vec3)>,
    /// Nailed points.
    pub nails: Vec<Vec3>,
    /// The gripper, if the rope is held.
    pub gripper: Option<Vec3>,
}

/// Frames the scene: the rope over the moments, its fixed end and the obstacles smaller
/// than the rope, seen from the front left and above.
fn framing(
    scene: &Scene,
    surfaces: &[ObstacleSurface],
    moments: &[&Moment],
    size: (u32, u32),
) -> Camera {
    let mut lo = Vec3::splat(f32::MAX);
    let mut hi = Vec3::splat(f32::MIN);
    let mut add = |p: Vec3| {
        lo = lo.min(p);
        hi = hi.max(p);
    };
    // The rope's reach; obstacles larger than that (a table) are cut at the frame.
    add(Vec3::from(scene.dlo.fixed_end));
    for m in moments {
        m.centre_line.iter().copied().for_each(&mut add);
    }
    let reach = scene.dlo.length.get();
    for o in surfaces {
        let (a, b) = o.bounds_at(0.0);
        if (b - a).max_element() < reach {
            add(a);
            add(b);
        }
    }
    let at = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(0.05);
    let direction = Vec3::new(0.35, -1.0, 0.6).normalize();
    let fov = 40.0f32;
    let distance = 1.15 * radius / (0.5 * fov.to_radians()).tan();
    Camera::looking(at + distance * direction, at, size, fov)
}

/// The colour of the rope (the figures' first series colour).
pub const ROPE: Rgb = colors::FIRST;
const FEATURE: Rgb = (20, 50, 140);
const GRIPPER: Rgb = (70, 70, 70);

/// Adds the scene's static parts: floor, fixed obstacles, clamp, desired path.
fn add_scene(canvas: &mut Canvas, scene: &Scene, surfaces: &[ObstacleSurface], path: &[Vec3]) {
    let fixed = Vec3::from(scene.dlo.fixed_end);
    let reach = scene.dlo.length.get();
    let (mut lo, mut hi) = (fixed - Vec3::splat(0.2 * reach), fixed + Vec3::splat(reach));
    for o in surfaces {
        let (a, b) = o.bounds_at(0.0);
        lo = lo.min(a);
        hi = hi.max(b);
        if !o.moves() {
            canvas.obstacle(o, 0.0, 1.0);
        }
    }
    canvas.floor(lo, hi);
    // A held near end moves with its gripper, drawn with the rope instead.
    if scene.near_gripper.is_none() {
        let clamp = 0.02 * reach;
        canvas.cuboid(
            fixed - Vec3::splat(clamp),
            fixed + Vec3::splat(clamp),
            GRIPPER,
        );
    }
    canvas.polyline(path, colors::ORANGE, 2);
}

/// Adds the moving obstacles, the rope and its markers at one moment, all `weight` pale
/// (1: full colour).
fn add_moment(
    canvas: &mut Canvas,
    scene: &Scene,
    surfaces: &[ObstacleSurface],
    moment: &Moment,
    weight: f32,
    markers: bool,
) {
    for o in surfaces.iter().filter(|o| o.moves()) {
        canvas.obstacle(o, moment.t, weight);
    }
    let rope = paler(ROPE, weight);
    let radius = scene.dlo.radius.get();
    canvas.rope(&moment.centre_line, radius, rope);
    let size = 0.02 * scene.dlo.length.get();
    let near = scene
        .near_gripper
        .as_ref()
        .and(moment.centre_line.first().copied());
    for g in moment.gripper.into_iter().chain(near) {
        canvas.cuboid(g - Vec3::splat(size), g + Vec3::splat(size), GRIPPER);
    }
    if !markers {
        return;
    }
    for &n in &moment.nails {
        canvas.marker(n, 6, (0, 0, 0));
    }
    for &f in &moment.features {
        canvas.marker(f, 3, FEATURE);
    }
    for &(actual, desired) in moment.target.iter().chain(&moment.shape_goal) {
        canvas.polyline(&[actual, desired], colors::MEASURED, 1);
        // Drawn after the nails: in a sequence the target may sit on a nailed feature.
        canvas.marker(actual, 4, colors::MEASURED);
        canvas.marker(desired, 5, colors::SECOND);
    }
}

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
        let surfaces = ObstacleSurface::of(scene)?;
        let mut canvas = Canvas::new(framing(scene, &surfaces, &all, SIZE), SIZE);
        add_scene(&mut canvas, scene, &surfaces, path);
        for (k, moment) in moments.iter().enumerate() {
            let w = 0.25 + 0.75 * (k + 1) as f32 / moments.len() as f32;
            let last = k + 1 == moments.len();
            add_moment(&mut canvas, scene, &surfaces, moment, w, last);
        }
        canvas.paint(&root)?;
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

/// The scene at `moment` as an RGB image in memory, `3 * width * height` bytes row by row from
/// the top, without heading or legend (a gymnasium `rgb_array` frame). The camera frames
/// `framing_moments` (`moment` itself when there are none), so frames framed on the same
/// moments (an episode's first, say) share one camera.
///
/// # Errors
/// The [`MeshError`] of an obstacle mesh file that cannot be read or is refused.
pub fn render_rgb(
    scene: &Scene,
    framing_moments: &[&Moment],
    moment: &Moment,
    path: &[Vec3],
    size: (u32, u32),
) -> Result<Vec<u8>, MeshError> {
    let all: Vec<&Moment> = if framing_moments.is_empty() {
        vec![moment]
    } else {
        framing_moments.to_vec()
    };
    let surfaces = ObstacleSurface::of(scene)?;
    let mut canvas = Canvas::new(framing(scene, &surfaces, &all, size), size);
    add_scene(&mut canvas, scene, &surfaces, path);
    add_moment(&mut canvas, scene, &surfaces, moment, 1.0, true);
    Ok(canvas
        .color
        .iter()
        .flat_map(|&(r, g, b)| [r, g, b])
        .collect())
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
        let surfaces = ObstacleSurface::of(scene)?;
        let camera = framing(scene, &surfaces, &all, size);
        let root = BitMapBackend::gif(file, size, frame_ms)?.into_drawing_area();
        for moment in moments {
            root.fill(&WHITE)?;
            let mut canvas = Canvas::new(camera, size);
            add_scene(&mut canvas, scene, &surfaces, desired_path);
            add_moment(&mut canvas, scene, &surfaces, moment, 1.0, true);
            canvas.paint(&root)?;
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

/// The centre line of a rope from its links' poses (7 values per link: centre, then the
/// quaternion `x, y, z, w`; [`rapier_dlo::sim::Dlo::link_poses`]), each link `link_length` long
/// along its local x axis.
pub fn centre_line_from_poses(poses: &[f32], link_length: f32) -> Vec<Vec3> {
    let half = 0.5 * link_length;
    let mut line = Vec::with_capacity(poses.len() / 7 + 1);
    for (k, p) in poses.chunks_exact(7).enumerate() {
        let centre = Vec3::new(p[0], p[1], p[2]);
        let axis = glam::Quat::from_xyzw(p[3], p[4], p[5], p[6]) * Vec3::X;
        if k == 0 {
            line.push(centre - half * axis);
        }
        line.push(centre + half * axis);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_ahead_projects_to_the_centre_and_one_behind_is_dropped() {
        let camera = Camera::looking(Vec3::new(0.0, -1.0, 0.0), Vec3::ZERO, (800, 600), 40.0);
        let (x, y, depth) = camera.project(Vec3::ZERO).unwrap();
        assert!((x - 400.0).abs() < 1e-3 && (y - 300.0).abs() < 1e-3);
        assert!((depth - 1.0).abs() < 1e-6);
        // Up is up on screen, right is right.
        assert!(camera.project(Vec3::Z * 0.1).unwrap().1 < 300.0);
        assert!(camera.project(Vec3::X * 0.1).unwrap().0 > 400.0);
        assert!(camera.project(Vec3::new(0.0, -2.0, 0.0)).is_none());
    }

    /// Every obstacle kind puts its colour in the picture, turned or not, and a moving one is
    /// drawn where its script has it.
    #[test]
    fn every_obstacle_kind_is_drawn() {
        let scene = crate::test_scenes::every_obstacle_kind();
        let surfaces = ObstacleSurface::of(&scene).unwrap();
        let size = (200, 150);
        // Each obstacle seen from the front left and above, filling about half the frame.
        let picture = |o: &ObstacleSurface, t: f64| {
            let (lo, hi) = o.bounds_at(0.0);
            let (at, reach) = (0.5 * (lo + hi), (hi - lo).length().min(0.5));
            let eye = at + 2.0 * reach * Vec3::new(0.35, -1.0, 0.6).normalize();
            let mut canvas = Canvas::new(Camera::looking(eye, at, size, 40.0), size);
            canvas.obstacle(o, t, 1.0);
            canvas.color
        };
        for o in &surfaces {
            let drawn = picture(o, 0.0)
                .iter()
                .filter(|&&c| c != (255, 255, 255))
                .count();
            assert!(drawn > 300, "{:?}: {drawn} pixels", o.obstacle);
        }
        let moving = surfaces.iter().find(|o| o.moves()).unwrap();
        assert_ne!(picture(moving, 0.0), picture(moving, 1.0));
    }

    #[test]
    fn centre_line_runs_through_the_link_ends() {
        // Two links along x, the second turned 90 degrees about z.
        let q = glam::Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let poses = [
            0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, //
            0.1, 0.05, 0.0, q.x, q.y, q.z, q.w,
        ];
        let line = centre_line_from_poses(&poses, 0.1);
        assert_eq!(line.len(), 3);
        assert!((line[0] - Vec3::ZERO).length() < 1e-6);
        assert!((line[1] - Vec3::new(0.1, 0.0, 0.0)).length() < 1e-6);
        assert!((line[2] - Vec3::new(0.1, 0.1, 0.0)).length() < 1e-6);
    }
}
