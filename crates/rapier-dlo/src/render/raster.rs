//! The rasteriser of the perspective pictures: a pinhole camera, and a colour and depth buffer
//! into which flat-shaded polygons (back faces culled), ray-cast spheres (the rope's tube),
//! depth-tested lines and markers on top are drawn. Knows shapes and colours, not runs: the
//! pictures are composed in the module above.

use super::colors;
use crate::scene::mesh::{MeshError, TriangleMesh};
use crate::scene::{Obstacle, Scene};
use crate::sim::{obstacle_frame, obstacle_surface};
use glam::Vec3;

/// A pinhole camera with the world's z axis up.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Camera {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    focal: f32,
    centre: (f32, f32),
}

impl Camera {
    pub(crate) fn looking(eye: Vec3, at: Vec3, size: (u32, u32), fov_deg: f32) -> Camera {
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

    /// Pixel position and depth along the view, `None` behind the camera.
    pub(crate) fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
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

/// An obstacle's surface, made once for a picture and placed where the obstacle is at any
/// time.
pub struct ObstacleSurface<'a> {
    /// The obstacle.
    pub obstacle: &'a Obstacle,
    /// Its surface in its own frame.
    pub surface: TriangleMesh,
}

impl<'a> ObstacleSurface<'a> {
    /// The surfaces of the scene's obstacles, in its order.
    pub fn of(scene: &'a Scene) -> Result<Vec<ObstacleSurface<'a>>, MeshError> {
        scene
            .obstacles
            .iter()
            .map(|obstacle| {
                Ok(ObstacleSurface {
                    obstacle,
                    surface: obstacle_surface(obstacle)?,
                })
            })
            .collect()
    }

    /// Whether the obstacle moves (it is then drawn at each moment rather than once).
    pub fn moves(&self) -> bool {
        self.obstacle.motion().is_some()
    }

    /// The surface's vertices where the obstacle is at time `t`.
    pub fn vertices_at(&self, t: f64) -> Vec<Vec3> {
        let frame = obstacle_frame(self.obstacle, t as f32);
        self.surface
            .vertices
            .iter()
            .map(|v| frame.transform_point(Vec3::from(*v)))
            .collect()
    }

    /// The axis-aligned box around the obstacle at time `t`.
    pub fn bounds_at(&self, t: f64) -> (Vec3, Vec3) {
        self.vertices_at(t).iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        )
    }
}

/// A colour, `(r, g, b)`.
pub type Rgb = (u8, u8, u8);

/// `c` with every channel times `k`.
pub(crate) fn scale(c: Rgb, k: f32) -> Rgb {
    let f = |v: u8| (v as f32 * k).clamp(0.0, 255.0) as u8;
    (f(c.0), f(c.1), f(c.2))
}

/// `c` mixed with white: `w` = 1 is `c`, 0 is white.
pub(crate) fn paler(c: Rgb, w: f32) -> Rgb {
    let f = |v: u8| (255.0 - w * (255.0 - v as f32)) as u8;
    (f(c.0), f(c.1), f(c.2))
}

/// A colour and depth buffer the shapes are rasterised into, nearest wins.
pub(crate) struct Canvas {
    camera: Camera,
    light: Vec3,
    width: usize,
    height: usize,
    /// The colour buffer, row by row.
    pub(crate) color: Vec<Rgb>,
    depth: Vec<f32>,
}

impl Canvas {
    pub(crate) fn new(camera: Camera, size: (u32, u32)) -> Canvas {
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

    pub(crate) fn plot(&mut self, x: i32, y: i32, depth: f32, color: Rgb) {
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
    pub(crate) fn triangle(&mut self, corners: [Vec3; 3], color: Rgb) {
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
    pub(crate) fn face(&mut self, corners: &[Vec3], normal: Vec3, color: Rgb) {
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
    pub(crate) fn sphere(&mut self, centre: Vec3, radius: f32, min_pixels: f32, color: Rgb) {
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
    pub(crate) fn polyline(&mut self, points: &[Vec3], color: Rgb, width: i32) {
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
    pub(crate) fn marker(&mut self, at: Vec3, pixels: i32, color: Rgb) {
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

    pub(crate) fn cuboid(&mut self, lo: Vec3, hi: Vec3, color: Rgb) {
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

    /// An obstacle where it is at time `t`, lit from both sides (a mesh need not be closed
    /// nor consistently wound); a ball is ray-cast, the rest drawn from its triangles, slabs
    /// (tables, boxes, heightfields) paler. `weight` pales it further (1: full colour).
    pub(crate) fn obstacle(&mut self, o: &ObstacleSurface, t: f64, weight: f32) {
        let color = match o.obstacle {
            Obstacle::Table { .. } | Obstacle::Cuboid { .. } | Obstacle::Heightfield { .. } => {
                paler(colors::OBSTACLE, 0.6)
            }
            _ => colors::OBSTACLE,
        };
        let color = paler(color, weight);
        if let Obstacle::Ball { radius, .. } = o.obstacle {
            let centre = obstacle_frame(o.obstacle, t as f32).translation;
            self.sphere(centre, radius.get(), 2.0, color);
            return;
        }
        let vertices = o.vertices_at(t);
        for triangle in &o.surface.triangles {
            let corners = triangle.map(|i| vertices[i as usize]);
            let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
            let towards_eye = if normal.dot(self.camera.eye - corners[0]) < 0.0 {
                -normal
            } else {
                normal
            };
            self.face(&corners, towards_eye, color);
        }
    }

    /// The rope as overlapping spheres of its radius along the centre line: a tube.
    pub(crate) fn rope(&mut self, line: &[Vec3], radius: f32, color: Rgb) {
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
    pub(crate) fn floor(&mut self, lo: Vec3, hi: Vec3) {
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
}
