//! Perspective pictures of a scene in memory, without a window or a graphics library: the
//! rope as a shaded tube of its real thickness, every obstacle, the gripper and the clamp, the
//! features, the target feature and its desired point, a desired path and the nails. An
//! environment's `rgb_array` frame is one ([`render_rgb`]); the experiment harness writes them
//! to image files with a heading and a legend.
//!
//! This module composes a picture (what is drawn, in which colours, from where); `raster` is
//! the small z-buffer rasteriser it is drawn with. Reads a scene and plain geometry (a
//! [`Moment`]), plus the obstacles' surfaces from the simulation's shape code; imports no
//! Rapier world and no controller.

mod raster;

use crate::scene::Scene;
use crate::scene::mesh::MeshError;
use glam::Vec3;
use raster::{Camera, Canvas, paler};
pub use raster::{ObstacleSurface, Rgb};

/// The colours of the pictures, shared with the experiment harness's plots so a run looks the
/// same in both.
pub mod colors {
    /// Measured data.
    pub const MEASURED: (u8, u8, u8) = (214, 39, 40);
    /// First model / run.
    pub const FIRST: (u8, u8, u8) = (31, 119, 180);
    /// Second model / run.
    pub const SECOND: (u8, u8, u8) = (44, 160, 44);
    /// Neutral drawing (rope, obstacles).
    pub const GREY: (u8, u8, u8) = (110, 110, 110);
    /// Highlights (targets).
    pub const ORANGE: (u8, u8, u8) = (255, 127, 14);
    /// Obstacles (tables, cylinders, balls, boxes, capsules).
    pub const OBSTACLE: (u8, u8, u8) = (140, 86, 75);
}

/// The colour of the rope (the figures' first series colour).
pub const ROPE: Rgb = colors::FIRST;
/// The colour of the feature markers.
pub const FEATURE: Rgb = (20, 50, 140);
/// The colour of the grippers and the clamp.
pub const GRIPPER: Rgb = (70, 70, 70);
/// The colour of the scene's other rods.
pub const OTHER_ROD: Rgb = colors::GREY;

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
    /// The centre lines of the scene's `other_rods`, in its order (empty: not drawn).
    pub other_rods: Vec<Vec<Vec3>>,
}

/// A picture's colours, row by row from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width * height` colours, row by row from the top; white is background.
    pub pixels: Vec<Rgb>,
}

impl Image {
    /// The pixels as `3 * width * height` bytes, `r, g, b` per pixel.
    pub fn rgb_bytes(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|&(r, g, b)| [r, g, b])
            .collect()
    }
}

/// A scene seen from one camera: pictures drawn with it share their framing (an animation's
/// frames, an episode's frames).
pub struct View<'a> {
    scene: &'a Scene,
    surfaces: Vec<ObstacleSurface<'a>>,
    camera: Camera,
    size: (u32, u32),
}

impl<'a> View<'a> {
    /// A camera of `size` pixels that frames the rope over `moments`, its fixed end and the
    /// obstacles smaller than the rope, seen from the front left and above.
    ///
    /// # Errors
    /// The [`MeshError`] of an obstacle mesh file that cannot be read or is refused.
    pub fn framing(
        scene: &'a Scene,
        moments: &[&Moment],
        size: (u32, u32),
    ) -> Result<View<'a>, MeshError> {
        let surfaces = ObstacleSurface::of(scene)?;
        let camera = framing(scene, &surfaces, moments, size);
        Ok(View {
            scene,
            surfaces,
            camera,
            size,
        })
    }

    /// The obstacles' surfaces, as drawn.
    pub fn surfaces(&self) -> &[ObstacleSurface<'a>] {
        &self.surfaces
    }

    /// The scene with `moments` overlaid, earlier ones paler, and the markers of the last;
    /// `path` (a task's desired path, a scripted run's gripper path) drawn as a line.
    pub fn picture(&self, moments: &[&Moment], path: &[Vec3]) -> Image {
        let mut canvas = Canvas::new(self.camera, self.size);
        add_scene(&mut canvas, self.scene, &self.surfaces, path);
        for (k, moment) in moments.iter().enumerate() {
            let weight = 0.25 + 0.75 * (k + 1) as f32 / moments.len() as f32;
            let last = k + 1 == moments.len();
            add_moment(
                &mut canvas,
                self.scene,
                &self.surfaces,
                moment,
                weight,
                last,
            );
        }
        Image {
            width: self.size.0,
            height: self.size.1,
            pixels: canvas.color,
        }
    }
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
    for (line, other) in moment.other_rods.iter().zip(&scene.other_rods) {
        canvas.rope(line, other.rod.radius.get(), paler(OTHER_ROD, weight));
    }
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
    let framed: &[&Moment] = if framing_moments.is_empty() {
        &[moment]
    } else {
        framing_moments
    };
    let view = View::framing(scene, framed, size)?;
    Ok(view.picture(&[moment], path).rgb_bytes())
}

/// The centre line of a rope from its links' poses (7 values per link: centre, then the
/// quaternion `x, y, z, w`; [`crate::sim::Dlo::link_poses`]), each link `link_length` long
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

    /// One obstacle of every kind, one of them turned and one moving (the workspace's fixture,
    /// which the harness's plots are tested on too).
    fn every_obstacle_kind() -> Scene {
        let file = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/every_obstacle_kind.ron"
        );
        Scene::load(file).expect("a valid scene")
    }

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
        let scene = every_obstacle_kind();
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
