//! Where the links start: the rest layout along the scene's initial shape, a stretched start,
//! and the link frames along a curve.

use super::*;

pub(super) fn v(a: Vec3) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// The root frame (local x along the DLO's first tangent), each joint's initial rotation (a
/// rotation vector in its parent's frame; joint 0's parent is the root), and how far each
/// joint starts stretched, m (zero but for a rope laid stretched, `dlo.rest_arc_length`: see
/// [`stretched_layout`]).
pub(super) fn initial_layout(spec: &DloSpec) -> (Rotation, Vec<Vector>, Vec<f32>) {
    let unstretched = vec![0.0; spec.links.get()];
    if let Some(points) = crate::scene::curve::joint_points(spec) {
        let (tangents, stretch) = match spec.rest_arc_length.is_empty() {
            true => (chord_tangents(&points), unstretched),
            false => stretched_layout(spec, &points),
        };
        let (root, turns) = frames_along(&tangents);
        return (root, turns, stretch);
    }
    let chord = v(spec.direction).normalize();
    let (tangent, turn_towards, bend) = match &spec.shape {
        &InitialShape::Arc { bend_deg, bulge } => {
            let bend = bend_deg.get().to_radians();
            let side = v(bulge) - chord * v(bulge).dot(chord);
            let side = side.normalize();
            // Leave towards the bulge by half the bend, then turn back across the chord.
            let tangent = chord * (0.5 * bend).cos() + side * (0.5 * bend).sin();
            let across = side * (0.5 * bend).cos() - chord * (0.5 * bend).sin();
            (tangent, -across, bend)
        }
        // (Curves returned above.)
        InitialShape::Straight | InitialShape::Helix { .. } | InitialShape::Polyline(_) => {
            (chord, chord.any_orthonormal_vector(), 0.0)
        }
    };
    let x = tangent;
    let y = (turn_towards - x * turn_towards.dot(x)).normalize();
    let z = x.cross(y);
    let rotation = Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(x, y, z));
    // A planar arc: every joint turns about its local z, the clamp (half a link) by half.
    let turn = bend / spec.links.get() as f32;
    let turns = (0..spec.links.get())
        .map(|j| Vector::new(0.0, 0.0, if j == 0 { 0.5 } else { 1.0 } * turn))
        .collect();
    (rotation, turns, unstretched)
}

/// Each link's axis and each joint's stretch for a rope laid stretched through the joint
/// positions `points` (`dlo.rest_arc_length`).
///
/// A joint slides along its parent's axis, so the link after it starts `stretch` beyond the
/// parent's end, on the parent's line. Laid link by link from the fixed end, each joint's
/// midpoint (halfway across its stretch) lands exactly on its point: link `k` points from its
/// start to point `k + 1`, and joint `k + 1`'s stretch is twice what is left of that span past
/// the link. Pointing each link along its chord instead, with each joint's stretch between
/// link centres, pulls a bent rope inwards by about half its strain times each joint's turn,
/// summed along the curve (0.9 mm over a half-turn of a 50-link cable at 1.3% strain).
fn stretched_layout(spec: &DloSpec, points: &[Vector]) -> (Vec<Vector>, Vec<f32>) {
    let links = spec.links.get();
    let link = spec.length.get() / links as f32;
    let span = |k: usize| points[k + 1].distance(points[k]);
    // Joint 1 stretched by its two spans' mean strain, which the rest follow: each later
    // joint's stretch is fixed by where its midpoint must land, and an error in one comes back
    // with its sign turned in the next, not grown. The clamp takes what joint 1 leaves of the
    // first span.
    let second = if links > 1 {
        0.5 * (span(0) + span(1)) - link
    } else {
        span(0) - link
    };
    let mut stretch = vec![span(0) - link - 0.5 * second];
    let mut tangents = Vec::with_capacity(links);
    let mut start = points[0] + (points[1] - points[0]).normalize() * stretch[0];
    for k in 0..links {
        let tangent = (points[k + 1] - start).normalize();
        tangents.push(tangent);
        if k + 1 < links {
            let joint = 2.0 * (points[k + 1].distance(start) - link);
            stretch.push(joint);
            start = points[k + 1] + tangent * (0.5 * joint);
        }
    }
    (tangents, stretch)
}

/// The unit tangent of each link laid from joint point to joint point.
fn chord_tangents(points: &[Vector]) -> Vec<Vector> {
    points
        .windows(2)
        .map(|p| (p[1] - p[0]).normalize())
        .collect()
}

/// The frames of links with unit axes `tangents`: the root along the first link, then each
/// link's frame carried to the next by the smallest rotation between their tangents (parallel
/// transport, so the rope starts without twist).
fn frames_along(tangents: &[Vector]) -> (Rotation, Vec<Vector>) {
    let x = tangents[0];
    let y = x.any_orthonormal_vector();
    let root = Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(x, y, x.cross(y)));
    let mut frame = root;
    let mut turns = vec![Vector::ZERO];
    for pair in tangents.windows(2) {
        let next = (smallest_rotation(pair[0], pair[1]) * frame).normalize();
        turns.push((frame.inverse() * next).to_scaled_axis());
        frame = next;
    }
    (root, turns)
}

/// The smallest rotation taking unit vector `from` to `to`. glam's `from_rotation_arc` returns
/// the identity below about 7e-4 rad (its `dot > 1 − 2ε` test), which drops the turns of a
/// gentle curve cut into many links; the angle from the cross product keeps them.
pub(super) fn smallest_rotation(from: Vector, to: Vector) -> Rotation {
    let axis = from.cross(to);
    let sin = axis.length();
    // Above glam's threshold its answer stands (and the shapes of before keep their bits);
    // below `NOISE` the turn is the rounding of two tangents of one straight piece.
    const NOISE: f32 = 2e-5;
    if from.dot(to) <= 1.0 - 2.0 * f32::EPSILON || sin <= NOISE {
        return Rotation::from_rotation_arc(from, to);
    }
    Rotation::from_axis_angle(axis / sin, sin.atan2(from.dot(to)))
}
