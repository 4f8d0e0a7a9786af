//! Initial shapes given as space curves: where each joint of the rope starts; and which side
//! of a rope's centre line a peg lies on (routing tasks).
//!
//! Pure geometry on the scene's description (no physics): [`joint_points`] walks the curve of
//! an [`InitialShape`] in chords of one link, so the simulation can place its links on it and
//! validation can refuse a shape that passes through itself before anything is built.

use super::{DloSpec, InitialShape, Side};
use glam::Vec3;

/// Curve samples per link length: the chords are found on a polyline this fine, so a link's
/// end lies on the curve to a few micrometres for the radii a scene may use.
const SAMPLES_PER_LINK: usize = 64;

/// The positions of the rope's `N + 1` joints (the fixed end, then each link's far end) for a
/// shape given as a curve, each one link length from the one before; `None` for `Straight` and
/// `Arc`, which the simulation builds from their closed forms.
///
/// ```
/// use rapier_dlo::scene::{DloSpec, InitialShape, Positive, curve::joint_points};
/// let spec = DloSpec {
///     shape: InitialShape::Helix {
///         radius: Positive::new(0.05).unwrap(),
///         pitch: Positive::new(0.02).unwrap(),
///         towards: [0.0, 1.0, 0.0],
///     },
///     direction: [0.0, 0.0, 1.0],
///     ..DloSpec::default()
/// };
/// let points = joint_points(&spec).unwrap();
/// assert_eq!(points.len(), 21);
/// let link = spec.length.get() / 20.0;
/// assert!(points.windows(2).all(|p| (p[0].distance(p[1]) - link).abs() < 1e-5));
/// ```
pub fn joint_points(spec: &DloSpec) -> Option<Vec<Vec3>> {
    let start = Vec3::from(spec.fixed_end);
    let axis = Vec3::from(spec.direction).normalize();
    let curve: Box<dyn Fn(f32) -> Vec3> = match &spec.shape {
        InitialShape::Straight | InitialShape::Arc { .. } => return None,
        InitialShape::Polyline(points) if !spec.rest_arc_length.is_empty() => {
            return Some(stretched_joint_points(spec, start, points));
        }
        InitialShape::Polyline(points) => {
            let corners: Vec<Vec3> = std::iter::once(start)
                .chain(points.iter().map(|p| Vec3::from(*p)))
                .collect();
            let mut reach = 0.0;
            let ends: Vec<f32> = corners
                .windows(2)
                .map(|p| {
                    reach += p[0].distance(p[1]);
                    reach
                })
                .collect();
            Box::new(move |s: f32| along_polyline(&corners, &ends, s))
        }
        InitialShape::Helix {
            radius,
            pitch,
            towards,
        } => {
            let (radius, pitch) = (radius.get(), pitch.get());
            let towards = Vec3::from(*towards);
            let u = (towards - axis * towards.dot(axis)).normalize();
            let w = axis.cross(u);
            let centre = start + u * radius;
            // Parameter: the arc length along the helix.
            let per_turn = (std::f32::consts::TAU * radius).hypot(pitch);
            Box::new(move |s: f32| {
                let theta = std::f32::consts::TAU * s / per_turn;
                centre - u * (radius * theta.cos()) - w * (radius * theta.sin())
                    + axis * (pitch * s / per_turn)
            })
        }
    };
    let links = spec.links.get();
    let link = spec.length.get() / links as f32;
    // The chords are shorter than the arcs they span: sample past the rope's length.
    let span = 1.5 * spec.length.get();
    let samples = (span / link).ceil() as usize * SAMPLES_PER_LINK;
    let dense: Vec<Vec3> = (0..=samples)
        .map(|k| curve(span * k as f32 / samples as f32))
        .collect();
    let mut points = Vec::with_capacity(links + 1);
    points.push(start);
    let mut next = 1;
    while points.len() <= links {
        let from = *points.last().expect("starts with the fixed end");
        // The first sample a link length away, then the exact point on the segment before it.
        while next < dense.len() && dense[next].distance(from) < link {
            next += 1;
        }
        let (a, b) = (
            dense[next.min(dense.len() - 1) - 1],
            dense[next.min(dense.len() - 1)],
        );
        let d = b - a;
        let f = a - from;
        // |f + t d| = link, the root in [0, 1].
        let (qa, qb, qc) = (d.dot(d), 2.0 * f.dot(d), f.dot(f) - link * link);
        let t = ((-qb + (qb * qb - 4.0 * qa * qc).max(0.0).sqrt()) / (2.0 * qa)).clamp(0.0, 1.0);
        points.push(a + d * t);
    }
    Some(points)
}

/// The joints of a rope laid stretched along a polyline (`dlo.rest_arc_length`): each where
/// its rest arc length lands, interpolated between the corners; past the last corner the
/// rope goes on unstretched along the last piece.
fn stretched_joint_points(spec: &DloSpec, start: Vec3, points: &[[f32; 3]]) -> Vec<Vec3> {
    let corners: Vec<Vec3> = std::iter::once(start)
        .chain(points.iter().map(|p| Vec3::from(*p)))
        .collect();
    let rest: Vec<f32> = std::iter::once(0.0)
        .chain(spec.rest_arc_length.iter().copied())
        .collect();
    let links = spec.links.get();
    let link = spec.length.get() / links as f32;
    (0..=links)
        .map(|k| {
            let s = k as f32 * link;
            let piece = rest[1..]
                .partition_point(|&end| end < s)
                .min(rest.len() - 2);
            let (a, b) = (corners[piece], corners[piece + 1]);
            let (s0, s1) = (rest[piece], rest[piece + 1]);
            if s <= s1 {
                a + (b - a) * ((s - s0) / (s1 - s0))
            } else {
                b + (b - a).normalize() * (s - s1)
            }
        })
        .collect()
}

/// The point at arc length `s` along the polyline `corners` (at least two, no two equal in a
/// row; `ends[k]` the arc length at corner `k + 1`), continuing straight past its end.
fn along_polyline(corners: &[Vec3], ends: &[f32], s: f32) -> Vec3 {
    let piece = ends.partition_point(|&end| end < s).min(ends.len() - 1);
    let (a, b) = (corners[piece], corners[piece + 1]);
    let start = if piece == 0 { 0.0 } else { ends[piece - 1] };
    // Past the last corner the last piece goes on: `t` above 1.
    a + (b - a) * ((s - start) / (ends[piece] - start))
}

/// The closest two links at least `apart` links apart along the rope (`i + apart <= j`) come
/// to each other on the polyline `points` (joint positions): `(i, j, distance between their
/// axes)`, for the validation of a shape that must not start inside itself.
pub(super) fn closest_links(points: &[Vec3], apart: usize) -> Option<(usize, usize, f32)> {
    let axes: Vec<(Vec3, Vec3)> = points.windows(2).map(|p| (p[0], p[1])).collect();
    closest_segments_apart(&axes, apart)
}

/// How far apart along a rope of `radius` in links of `link_length` two links must be to
/// touch: links `i` and `i + k` for the smallest such `k` (at least 2, neighbours share a
/// joint). Two points of a rope can only touch when the rope between them is at least a
/// hairpin, `pi r` long, so links whose facing ends are closer than that along the rope
/// (`(k - 1) l < pi r`) never do.
pub fn first_touching_apart(radius: f32, link_length: f32) -> usize {
    let hairpin = std::f32::consts::PI * radius;
    (2..)
        .find(|&k| (k - 1) as f32 * link_length >= hairpin)
        .expect("a link has a length")
}

/// The two segments of a chain at least `apart` apart in it (`i + apart <= j`; 2 for every
/// pair that is not neighbours) that come closest, and their distance; `None` where no pair
/// is that far apart. Every pair is measured, so the cost is quadratic in the segments.
///
/// ```
/// use glam::Vec3;
/// use rapier_dlo::scene::curve::closest_segments_apart;
/// // A hairpin: the first and last of three segments lie 1 apart.
/// let segments = [
///     (Vec3::ZERO, Vec3::X),
///     (Vec3::X, Vec3::new(1.0, 1.0, 0.0)),
///     (Vec3::new(1.0, 1.0, 0.0), Vec3::Y),
/// ];
/// assert_eq!(closest_segments_apart(&segments, 2), Some((0, 2, 1.0)));
/// assert_eq!(closest_segments_apart(&segments, 3), None);
/// ```
pub fn closest_segments_apart(
    segments: &[(Vec3, Vec3)],
    apart: usize,
) -> Option<(usize, usize, f32)> {
    let mut closest: Option<(usize, usize, f32)> = None;
    for (i, a) in segments.iter().enumerate() {
        for (j, b) in segments.iter().enumerate().skip(i + apart) {
            let d = segment_distance(*a, *b);
            if closest.is_none_or(|(_, _, best)| d < best) {
                closest = Some((i, j, d));
            }
        }
    }
    closest
}

/// The distance between segments `p0 p1` and `q0 q1`: the minimum over both parameters of
/// `|p(s) - q(t)|`, each clamped to its segment (the usual two-step clamp, exact for parallel
/// segments too).
pub fn segment_distance((p0, p1): (Vec3, Vec3), (q0, q1): (Vec3, Vec3)) -> f32 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (c, b) = (d1.dot(r), d1.dot(d2));
    let denom = a * e - b * b;
    // Parallel (or degenerate) segments: any s works; take the first end's.
    let mut s = if denom > f32::EPSILON * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    ((p0 + d1 * s) - (q0 + d2 * t)).length()
}

/// How a polyline passes a vertical axis through `axis` (x, y), seen from above: the distance
/// from the axis to the closest point of the line (in x-y), and the side of the line the axis
/// lies on, walking along the line from its first point. `None` for fewer than two points.
///
/// ```
/// use glam::Vec3;
/// use rapier_dlo::scene::{Side, curve::pass_by};
/// // A line along +x at y = 0 has a peg at y = 0.1 on its left.
/// let line = [Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)];
/// let (distance, side) = pass_by(&line, [0.5, 0.1]).unwrap();
/// assert!((distance - 0.1).abs() < 1e-6 && side == Side::Left);
/// ```
pub fn pass_by(line: &[Vec3], axis: [f32; 2]) -> Option<(f32, Side)> {
    let p = glam::Vec2::from(axis);
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0].truncate(), w[1].truncate());
            let d = b - a;
            let t = if d.length_squared() > 0.0 {
                ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let closest = a + d * t;
            let side = if d.perp_dot(p - closest) >= 0.0 {
                Side::Left
            } else {
                Side::Right
            };
            (p.distance(closest), side)
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_covers_crossing_parallel_and_end_cases() {
        let seg = |a: [f32; 3], b: [f32; 3]| (Vec3::from(a), Vec3::from(b));
        let x = seg([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        // Crossing above: the gap between the lines.
        let over = seg([0.0, -1.0, 0.3], [0.0, 1.0, 0.3]);
        assert!((segment_distance(x, over) - 0.3).abs() < 1e-6);
        // Parallel and overlapping: the offset.
        let parallel = seg([0.5, 0.2, 0.0], [2.0, 0.2, 0.0]);
        assert!((segment_distance(x, parallel) - 0.2).abs() < 1e-6);
        // Collinear beyond the end: end to end.
        let beyond = seg([3.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        assert!((segment_distance(x, beyond) - 2.0).abs() < 1e-6);
        // Skew, nearest points at both ends.
        let corner = seg([2.0, 1.0, 0.0], [2.0, 3.0, 0.0]);
        assert!((segment_distance(x, corner) - 2.0_f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn a_helix_stays_on_its_cylinder_and_advances_its_pitch_per_turn() {
        let (radius, pitch) = (0.05_f32, 0.02_f32);
        let spec = DloSpec {
            length: super::super::Positive::lit(1.0),
            links: super::super::Count::lit(100),
            shape: InitialShape::Helix {
                radius: super::super::Positive::lit(radius),
                pitch: super::super::Positive::lit(pitch),
                towards: [1.0, 0.0, 0.0],
            },
            fixed_end: [0.0, 0.0, 0.0],
            direction: [0.0, 0.0, 1.0],
            ..DloSpec::default()
        };
        let points = joint_points(&spec).unwrap();
        let centre = Vec3::new(radius, 0.0, 0.0);
        for p in &points {
            let off_axis = (*p - centre).truncate().length();
            assert!(
                (off_axis - radius).abs() < 1e-5,
                "{p} is {off_axis} off the axis"
            );
        }
        // One turn's arc is hypot(2 pi r, pitch); the chords run a hair short of the arcs.
        let per_turn = (std::f32::consts::TAU * radius).hypot(pitch);
        let rise = points.last().unwrap().z;
        let expected = pitch * 1.0 / per_turn;
        assert!(
            (rise - expected).abs() / expected < 2e-3,
            "{rise} vs {expected}"
        );
        // Second neighbours are a link apart; links a third of a turn or more apart along the
        // rope are nearer the turn above or below than each other.
        let (_, _, neighbours) = closest_links(&points, 2).unwrap();
        assert!((neighbours - 0.01).abs() < 1e-4, "{neighbours}");
        let segment = |i: usize| (points[i], points[i + 1]);
        let turns = (0..100)
            .flat_map(|i| (i + 10..100).map(move |j| (i, j)))
            .map(|(i, j)| segment_distance(segment(i), segment(j)))
            .fold(f32::MAX, f32::min);
        assert!(turns > 0.9 * pitch, "turns {turns} apart");
    }
}
