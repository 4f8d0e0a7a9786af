//! Perspective 3D pictures of a run, without a window: the rope as a shaded tube of its real
//! thickness, every obstacle, the gripper and the clamp, the features, the target feature and
//! its desired point, a desired path and the nails. One moment ([`draw_scene`]), several
//! moments overlaid ([`draw_sequence`]) or a GIF of the whole run ([`draw_animation`]).
//!
//! A small z-buffer rasteriser: obstacles are flat-shaded polygons (back faces culled), the
//! rope a chain of spheres ray-cast per pixel (a tube with highlights), lines are depth-tested
//! and markers drawn on top; plotters writes the image and the text. Reads a scene and plain
//! geometry; writes image files; imports nothing from the simulation.

use super::plot::{PlotError, colors, register_font};
use glam::Vec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use rapier_dlo::scene::{Obstacle, Scene};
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

/// A pinhole camera with the world's z axis up.
#[derive(Clone, Copy, Debug)]
struct Camera {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    focal: f32,
    centre: (f32, f32),
}

impl Camera {
    fn looking(eye: Vec3, at: Vec3, size: (u32, u32), fov_deg: f32) -> Camera {
        let forward = (at - eye).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        let up = right.cross(forward);
        let focal = 0.5 * size.1 as f32 / (0.5 * fov_deg.to_radians()).tan();
        Camera {
            eye,
            right,
            up,
            forward,
            focal,
            centre: (0.5 * size.0 as f32, 0.5 * size.1 as f32),
        }
    }

    /// Frames the scene: the rope over the moments, its fixed end and the obstacles smaller
    /// than the rope, seen from the front left and above.
    fn framing(scene: &Scene, moments: &[&Moment], size: (u32, u32)) -> Camera {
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
        for o in &scene.obstacles {
            let (a, b) = obstacle_bounds(o);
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

    /// Pixel position and depth along the view, `None` behind the camera.
    fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z < 1e-3 {
            return None;
        }
        let x = self.centre.0 + self.focal * d.dot(self.right) / z;
        let y = self.centre.1 - self.focal * d.dot(self.up) / z;
        Some((x, y, z))
    }
}

/// An axis-aligned box around an obstacle.
fn obstacle_bounds(o: &Obstacle) -> (Vec3, Vec3) {
    match o {
        Obstacle::Table {
            center,
            top,
            size,
            thickness,
            ..
        } => (
            Vec3::new(
                center[0] - 0.5 * size[0].get(),
                center[1] - 0.5 * size[1].get(),
                top - thickness.get(),
            ),
            Vec3::new(
                center[0] + 0.5 * size[0].get(),
                center[1] + 0.5 * size[1].get(),
                *top,
            ),
        ),
        Obstacle::Cylinder {
            center,
            base,
            radius,
            height,
            ..
        } => (
            Vec3::new(center[0] - radius.get(), center[1] - radius.get(), *base),
            Vec3::new(
                center[0] + radius.get(),
                center[1] + radius.get(),
                base + height.get(),
            ),
        ),
        Obstacle::Ball { center, radius, .. } => (
            Vec3::from(*center) - Vec3::splat(radius.get()),
            Vec3::from(*center) + Vec3::splat(radius.get()),
        ),
        Obstacle::Cuboid {
            center,
            half_extents,
            ..
        } => {
            let h = Vec3::new(
                half_extents[0].get(),
                half_extents[1].get(),
                half_extents[2].get(),
            );
            (Vec3::from(*center) - h, Vec3::from(*center) + h)
        }
        Obstacle::Capsule { a, b, radius, .. } => {
            let (a, b) = (Vec3::from(*a), Vec3::from(*b));
            let r = Vec3::splat(radius.get());
            (a.min(b) - r, a.max(b) + r)
        }
    }
}

type Rgb = (u8, u8, u8);

fn scale(c: Rgb, k: f32) -> Rgb {
    let f = |v: u8| (v as f32 * k).clamp(0.0, 255.0) as u8;
    (f(c.0), f(c.1), f(c.2))
}

fn paler(c: Rgb, w: f32) -> Rgb {
    let f = |v: u8| (255.0 - w * (255.0 - v as f32)) as u8;
    (f(c.0), f(c.1), f(c.2))
}

/// A colour and depth buffer the shapes are rasterised into, nearest wins.
struct Canvas {
    camera: Camera,
    light: Vec3,
    width: usize,
    height: usize,
    color: Vec<Rgb>,
    depth: Vec<f32>,
}

impl Canvas {
    fn new(camera: Camera, size: (u32, u32)) -> Canvas {
        let n = size.0 as usize * size.1 as usize;
        Canvas {
            camera,
            light: Vec3::new(-0.3, -0.5, 1.0).normalize(),
            width: size.0 as usize,
            height: size.1 as usize,
            color: vec![(255, 255, 255); n],
            depth: vec![f32::INFINITY; n],
        }
    }

    fn plot(&mut self, x: i32, y: i32, depth: f32, color: Rgb) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return;
        }
        let i = y as usize * self.width + x as usize;
        if depth < self.depth[i] {
            self.depth[i] = depth;
            self.color[i] = color;
        }
    }

    /// A flat-shaded triangle (vertices in the world).
    fn triangle(&mut self, corners: [Vec3; 3], color: Rgb) {
        let Some(p) = corners
            .iter()
            .map(|&c| self.camera.project(c))
            .collect::<Option<Vec<_>>>()
        else {
            return;
        };
        let edge = |a: (f32, f32, f32), b: (f32, f32, f32), x: f32, y: f32| {
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
        };
        let area = edge(p[0], p[1], p[2].0, p[2].1);
        if area.abs() < 1e-6 {
            return;
        }
        let x0 = p.iter().map(|v| v.0).fold(f32::MAX, f32::min).max(0.0) as i32;
        let x1 = p
            .iter()
            .map(|v| v.0)
            .fold(f32::MIN, f32::max)
            .min(self.width as f32 - 1.0) as i32;
        let y0 = p.iter().map(|v| v.1).fold(f32::MAX, f32::min).max(0.0) as i32;
        let y1 = p
            .iter()
            .map(|v| v.1)
            .fold(f32::MIN, f32::max)
            .min(self.height as f32 - 1.0) as i32;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = edge(p[1], p[2], px, py) / area;
                let w1 = edge(p[2], p[0], px, py) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                // 1/z is linear on the screen.
                let inv = w0 / p[0].2 + w1 / p[1].2 + w2 / p[2].2;
                self.plot(x, y, 1.0 / inv, color);
            }
        }
    }

    /// A flat face with outward normal `normal`, lit and culled when it faces away.
    fn face(&mut self, corners: &[Vec3], normal: Vec3, color: Rgb) {
        let centre = corners.iter().copied().sum::<Vec3>() / corners.len() as f32;
        if normal.dot(self.camera.eye - centre) <= 0.0 {
            return;
        }
        let lit = 0.45 + 0.55 * normal.normalize().dot(self.light).max(0.0);
        let color = scale(color, lit);
        for k in 1..corners.len().saturating_sub(1) {
            self.triangle([corners[0], corners[k], corners[k + 1]], color);
        }
    }

    /// A sphere, ray-cast per pixel and lit with a highlight; at least `min_pixels` wide.
    fn sphere(&mut self, centre: Vec3, radius: f32, min_pixels: f32, color: Rgb) {
        let Some((cx, cy, z)) = self.camera.project(centre) else {
            return;
        };
        let radius = radius.max(min_pixels * z / self.camera.focal);
        let pixels = radius * self.camera.focal / z + 1.0;
        let eye = self.camera.eye;
        let to_eye = eye - centre;
        for y in (cy - pixels) as i32..=(cy + pixels) as i32 {
            for x in (cx - pixels) as i32..=(cx + pixels) as i32 {
                let (u, v) = (
                    (x as f32 + 0.5 - self.camera.centre.0) / self.camera.focal,
                    (self.camera.centre.1 - y as f32 - 0.5) / self.camera.focal,
                );
                let ray =
                    (self.camera.forward + u * self.camera.right + v * self.camera.up).normalize();
                let b = to_eye.dot(ray);
                let disc = b * b - (to_eye.length_squared() - radius * radius);
                if disc < 0.0 {
                    continue;
                }
                let t = -b - disc.sqrt();
                let hit = eye + t * ray;
                let normal = (hit - centre) / radius;
                let diffuse = normal.dot(self.light).max(0.0);
                let reflected = 2.0 * normal.dot(self.light) * normal - self.light;
                let specular = reflected.dot(-ray).max(0.0).powi(24);
                let lit = scale(color, 0.35 + 0.7 * diffuse);
                let shine = |c: u8| (c as f32 + 160.0 * specular).min(255.0) as u8;
                let depth = t * ray.dot(self.camera.forward);
                self.plot(x, y, depth, (shine(lit.0), shine(lit.1), shine(lit.2)));
            }
        }
    }

    /// A line `width` pixels wide, hidden where something is in front of it.
    fn polyline(&mut self, points: &[Vec3], color: Rgb, width: i32) {
        for pair in points.windows(2) {
            let (Some(a), Some(b)) = (self.camera.project(pair[0]), self.camera.project(pair[1]))
            else {
                continue;
            };
            let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as i32;
            for k in 0..=steps {
                let w = k as f32 / steps as f32;
                let (x, y) = (a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1));
                // Slightly in front, so a line on a surface shows.
                let depth = 1.0 / ((1.0 - w) / a.2 + w / b.2) * 0.998;
                for dy in 0..width {
                    for dx in 0..width {
                        self.plot(
                            x as i32 + dx - width / 2,
                            y as i32 + dy - width / 2,
                            depth,
                            color,
                        );
                    }
                }
            }
        }
    }

    /// A marker disc (white rim) in front of everything: features and targets stay visible.
    fn marker(&mut self, at: Vec3, pixels: i32, color: Rgb) {
        let Some((cx, cy, _)) = self.camera.project(at) else {
            return;
        };
        let (cx, cy) = (cx as i32, cy as i32);
        for y in -pixels - 1..=pixels + 1 {
            for x in -pixels - 1..=pixels + 1 {
                let d2 = x * x + y * y;
                let (px, py) = (cx + x, cy + y);
                let inside = px >= 0 && py >= 0 && (px as usize) < self.width;
                if d2 <= (pixels + 1) * (pixels + 1) && inside && (py as usize) < self.height {
                    // Markers overwrite each other in order, not by depth.
                    self.color[py as usize * self.width + px as usize] = if d2 <= pixels * pixels {
                        color
                    } else {
                        (255, 255, 255)
                    };
                }
            }
        }
    }

    fn cuboid(&mut self, lo: Vec3, hi: Vec3, color: Rgb) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { hi.x } else { lo.x },
                if y { hi.y } else { lo.y },
                if z { hi.z } else { lo.z },
            )
        };
        let (f, t) = (false, true);
        let faces = [
            ([p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)], Vec3::Z),
            ([p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f)], -Vec3::Z),
            ([p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)], Vec3::X),
            ([p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)], -Vec3::X),
            ([p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)], Vec3::Y),
            ([p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)], -Vec3::Y),
        ];
        for (corners, normal) in faces {
            self.face(&corners, normal, color);
        }
    }

    /// A cylinder of `radius` from `a` to `b`, with its end caps.
    fn cylinder(&mut self, a: Vec3, b: Vec3, radius: f32, color: Rgb, caps: bool) {
        let axis = (b - a).normalize_or(Vec3::Z);
        let helper = if axis.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
        let u = axis.cross(helper).normalize();
        let w = axis.cross(u);
        let sides = 48;
        let ring = |k: usize| {
            let angle = std::f32::consts::TAU * k as f32 / sides as f32;
            u * angle.cos() + w * angle.sin()
        };
        for k in 0..sides {
            let (r0, r1) = (ring(k), ring(k + 1));
            let corners = [
                a + radius * r0,
                a + radius * r1,
                b + radius * r1,
                b + radius * r0,
            ];
            self.face(&corners, r0 + r1, color);
        }
        if caps {
            let top: Vec<Vec3> = (0..sides).map(|k| b + radius * ring(k)).collect();
            self.face(&top, axis, color);
            let bottom: Vec<Vec3> = (0..sides).rev().map(|k| a + radius * ring(k)).collect();
            self.face(&bottom, -axis, color);
        }
    }

    fn obstacle(&mut self, o: &Obstacle) {
        let color = colors::OBSTACLE;
        match o {
            Obstacle::Table { .. } | Obstacle::Cuboid { .. } => {
                let (lo, hi) = obstacle_bounds(o);
                self.cuboid(lo, hi, paler(color, 0.6));
            }
            Obstacle::Cylinder {
                center,
                base,
                radius,
                height,
                ..
            } => {
                let a = Vec3::new(center[0], center[1], *base);
                self.cylinder(a, a + height.get() * Vec3::Z, radius.get(), color, true);
            }
            Obstacle::Ball { center, radius, .. } => {
                self.sphere(Vec3::from(*center), radius.get(), 2.0, color);
            }
            Obstacle::Capsule { a, b, radius, .. } => {
                let (a, b) = (Vec3::from(*a), Vec3::from(*b));
                self.cylinder(a, b, radius.get(), color, false);
                self.sphere(a, radius.get(), 2.0, color);
                self.sphere(b, radius.get(), 2.0, color);
            }
        }
    }

    /// The rope as overlapping spheres of its radius along the centre line: a tube.
    fn rope(&mut self, line: &[Vec3], radius: f32, color: Rgb) {
        let spacing = 0.5 * radius;
        for pair in line.windows(2) {
            let length = (pair[1] - pair[0]).length();
            let n = (length / spacing).ceil().max(1.0) as usize;
            for k in 0..n {
                let p = pair[0].lerp(pair[1], k as f32 / n as f32);
                self.sphere(p, radius, 1.5, color);
            }
        }
        if let Some(&last) = line.last() {
            self.sphere(last, radius, 1.5, color);
        }
    }

    /// The floor (z = 0) under the scene as a grid every 10 cm.
    fn floor(&mut self, lo: Vec3, hi: Vec3) {
        let step = 0.1;
        let (x0, x1) = ((lo.x / step).floor() * step, (hi.x / step).ceil() * step);
        let (y0, y1) = ((lo.y / step).floor() * step, (hi.y / step).ceil() * step);
        let grey = (205, 205, 205);
        let mut x = x0;
        while x <= x1 + 1e-4 {
            self.polyline(&[Vec3::new(x, y0, 0.0), Vec3::new(x, y1, 0.0)], grey, 1);
            x += step;
        }
        let mut y = y0;
        while y <= y1 + 1e-4 {
            self.polyline(&[Vec3::new(x0, y, 0.0), Vec3::new(x1, y, 0.0)], grey, 1);
            y += step;
        }
    }

    /// Copies the buffer onto a plotters drawing area.
    fn paint(
        self,
        area: &DrawingArea<BitMapBackend<'_>, Shift>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        for (i, &(r, g, b)) in self.color.iter().enumerate() {
            if (r, g, b) != (255, 255, 255) {
                let (x, y) = ((i % self.width) as i32, (i / self.width) as i32);
                area.draw_pixel((x, y), &RGBColor(r, g, b))?;
            }
        }
        Ok(())
    }
}

/// The colour of the rope (the figures' first series colour).
pub const ROPE: Rgb = colors::FIRST;
const FEATURE: Rgb = (20, 50, 140);
const GRIPPER: Rgb = (70, 70, 70);

/// Adds the scene's static parts: floor, obstacles, clamp, desired path.
fn add_scene(canvas: &mut Canvas, scene: &Scene, path: &[Vec3]) {
    let fixed = Vec3::from(scene.dlo.fixed_end);
    let reach = scene.dlo.length.get();
    let (mut lo, mut hi) = (fixed - Vec3::splat(0.2 * reach), fixed + Vec3::splat(reach));
    for o in &scene.obstacles {
        let (a, b) = obstacle_bounds(o);
        lo = lo.min(a);
        hi = hi.max(b);
        canvas.obstacle(o);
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

/// Adds the rope and its markers at one moment; `rope` is its colour.
fn add_moment(canvas: &mut Canvas, scene: &Scene, moment: &Moment, rope: Rgb, markers: bool) {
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
        let mut canvas = Canvas::new(Camera::framing(scene, &all, SIZE), SIZE);
        add_scene(&mut canvas, scene, path);
        for (k, moment) in moments.iter().enumerate() {
            let w = 0.25 + 0.75 * (k + 1) as f32 / moments.len() as f32;
            let last = k + 1 == moments.len();
            add_moment(&mut canvas, scene, moment, paler(ROPE, w), last);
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
        let camera = Camera::framing(scene, &all, size);
        let root = BitMapBackend::gif(file, size, frame_ms)?.into_drawing_area();
        for moment in moments {
            root.fill(&WHITE)?;
            let mut canvas = Canvas::new(camera, size);
            add_scene(&mut canvas, scene, desired_path);
            add_moment(&mut canvas, scene, moment, ROPE, true);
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

    /// Every obstacle kind puts its colour in the picture.
    #[test]
    fn every_obstacle_kind_is_drawn() {
        use rapier_dlo::scene::{NonNegative, Positive};
        let (p, f) = (
            |v: f32| Positive::new(v).unwrap(),
            NonNegative::new(0.5).unwrap(),
        );
        let obstacles = [
            Obstacle::Table {
                center: [0.0, 0.0],
                top: 0.0,
                size: [p(0.2), p(0.2)],
                thickness: p(0.02),
                friction: f,
            },
            Obstacle::Cylinder {
                center: [0.0, 0.0],
                base: -0.1,
                radius: p(0.03),
                height: p(0.2),
                friction: f,
            },
            Obstacle::Ball {
                center: [0.0; 3],
                radius: p(0.05),
                friction: f,
            },
            Obstacle::Cuboid {
                center: [0.0; 3],
                half_extents: [p(0.05), p(0.03), p(0.02)],
                friction: f,
            },
            Obstacle::Capsule {
                a: [-0.05, 0.0, 0.0],
                b: [0.05, 0.0, 0.0],
                radius: p(0.02),
                friction: f,
            },
        ];
        for o in &obstacles {
            let size = (200, 150);
            let camera = Camera::looking(Vec3::new(0.2, -0.5, 0.3), Vec3::ZERO, size, 40.0);
            let mut canvas = Canvas::new(camera, size);
            canvas.obstacle(o);
            let drawn = canvas
                .color
                .iter()
                .filter(|&&c| c != (255, 255, 255))
                .count();
            assert!(drawn > 300, "{o:?}: {drawn} pixels");
        }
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
