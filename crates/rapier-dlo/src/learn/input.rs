//! What the network sees of the DLO: the input representations a model can be trained on.
//!
//! Owns the map from one observation (feature positions and gripper poses) to the network
//! input `phi` (before normalisation), its two groups of components, and the rope-length proxy
//! that scales angular Jacobian columns. Pure functions on flat arrays. The setting itself is
//! parsed with the training spec ([`crate::scene::TrainSpec::input`]).

use super::layout::{FEATURE_DIM, Layout};
pub use crate::scene::InputRepresentation;

impl InputRepresentation {
    /// Input dimension for `layout`: `3 m` shape values and 6 per rotating gripper.
    pub fn dim(self, layout: &Layout) -> usize {
        self.shape_dim(layout) + 6 * layout.rotating_grippers()
    }

    /// Components of the shape group (the first ones); the rest are orientations.
    pub fn shape_dim(self, layout: &Layout) -> usize {
        layout.feature_values()
    }

    /// The smallest feature count the representation works with.
    pub fn min_features(self) -> usize {
        match self {
            InputRepresentation::WorldPositions => 1,
            InputRepresentation::Relative => 2,
        }
    }

    /// Writes `phi` of one observation into `out` (length [`InputRepresentation::dim`]).
    /// `features` holds `3 m` positions, `poses` the grippers' pose components. Never NaN:
    /// coincident features give a zero unit vector.
    pub fn encode(self, layout: &Layout, features: &[f32], poses: &[f32], out: &mut [f32]) {
        let shape = self.shape_dim(layout);
        match self {
            InputRepresentation::WorldPositions => out[..shape].copy_from_slice(features),
            InputRepresentation::Relative => {
                let point = |i: usize| &features[FEATURE_DIM * i..FEATURE_DIM * i + FEATURE_DIM];
                let m = layout.m;
                for i in 0..m.saturating_sub(1) {
                    unit_between(point(i), point(i + 1), &mut out[3 * i..3 * i + 3]);
                }
                unit_between(point(0), point(m - 1), &mut out[shape - 3..shape]);
            }
        }
        for (k, q) in layout.orientations(poses).enumerate() {
            let at = shape + 6 * k;
            rotation_columns(q, &mut out[at..at + 6]);
        }
    }
}

/// The length of the polyline through the features: the rope-length proxy an observation
/// itself gives, by which angular Jacobian columns are scaled when a model asks for it.
pub fn feature_polyline_length(features: &[f32]) -> f32 {
    features
        .chunks_exact(FEATURE_DIM)
        .zip(features.chunks_exact(FEATURE_DIM).skip(1))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(p, q)| (q - p) * (q - p))
                .sum::<f32>()
                .sqrt()
        })
        .sum()
}

fn unit_between(a: &[f32], b: &[f32], out: &mut [f32]) {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let inv = if len > 0.0 { 1.0 / len } else { 0.0 };
    for (o, v) in out.iter_mut().zip(d) {
        *o = v * inv;
    }
}

/// The first two columns of the rotation of the quaternion `[qx, qy, qz, qw]` (normalised
/// first; a zero quaternion gives the identity's).
fn rotation_columns(q: [f32; 4], out: &mut [f32]) {
    let norm = q.iter().map(|v| v * v).sum::<f32>().sqrt();
    let [x, y, z, w] = if norm > 0.0 {
        q.map(|v| v / norm)
    } else {
        [0.0, 0.0, 0.0, 1.0]
    };
    out.copy_from_slice(&[
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y + w * z),
        2.0 * (x * z - w * y),
        2.0 * (x * y - w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z + w * x),
    ]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::layout::GripperKind;

    #[test]
    fn relative_input_ignores_position_and_size() {
        let layout = Layout::paper(3);
        let shape = [0.0, 0.0, 0.3, 0.1, 0.0, 0.3, 0.2, 0.1, 0.3];
        let moved_and_grown: Vec<f32> = shape
            .iter()
            .enumerate()
            .map(|(i, v)| 2.0 * v + [0.5, -0.2, 0.1][i % 3])
            .collect();
        let mut a = vec![0.0; 9];
        let mut b = vec![0.0; 9];
        let rep = InputRepresentation::Relative;
        rep.encode(&layout, &shape, &[0.0; 3], &mut a);
        rep.encode(&layout, &moved_and_grown, &[0.0; 3], &mut b);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6, "{a:?} vs {b:?}");
        }
        assert_eq!(&a[..3], &[1.0, 0.0, 0.0]);
        assert!(
            (feature_polyline_length(&moved_and_grown) - 2.0 * (0.1 + 0.02f32.sqrt())).abs() < 1e-5
        );
    }

    #[test]
    fn orientation_columns_of_a_quarter_turn_about_z() {
        let layout = Layout::new(1, vec![GripperKind::SixDof]);
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let pose = [0.0, 0.0, 0.0, 0.0, 0.0, h, h];
        let mut out = vec![0.0; InputRepresentation::WorldPositions.dim(&layout)];
        InputRepresentation::WorldPositions.encode(&layout, &[1.0, 2.0, 3.0], &pose, &mut out);
        let expected = [1.0, 2.0, 3.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0];
        for (a, b) in out.iter().zip(expected) {
            assert!((a - b).abs() < 1e-6, "{out:?}");
        }
    }
}
