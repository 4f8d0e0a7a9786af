//! Feature points along the DLO and their velocities.
//!
//! Owns the arc-length layout of the m features and the finite-difference velocity estimate;
//! it reads positions from a [`super::Dlo`] and touches nothing in the Rapier world.

use crate::scene::FeatureSpec;
use rapier3d::math::Vector;

/// Arc lengths of `spec.count` features evenly spaced along a DLO of `length`.
///
/// ```
/// use rapier_dlo::{scene::FeatureSpec, sim::feature_arc_lengths};
/// let ends = feature_arc_lengths(&FeatureSpec::default(), 0.5);
/// assert_eq!(ends.len(), 10);
/// assert_eq!((ends[0], ends[9]), (0.0, 0.5));
/// ```
pub fn feature_arc_lengths(spec: &FeatureSpec, length: f32) -> Vec<f32> {
    let m = spec.count.get();
    if spec.include_ends {
        (0..m).map(|k| length * k as f32 / (m - 1) as f32).collect()
    } else {
        (0..m)
            .map(|k| length * (k + 1) as f32 / (m + 1) as f32)
            .collect()
    }
}

/// Feature positions and velocities, updated once per control step.
///
/// Velocities are backward finite differences over the control period, optionally smoothed by
/// an exponential moving average `v = (1 - a) v + a (dx / dt)` with `a = smoothing`
/// (`a = 1`: raw differences). Allocates only in [`FeatureTracker::new`].
#[derive(Clone, Debug)]
pub struct FeatureTracker {
    arc_lengths: Vec<f32>,
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    scratch: Vec<Vector>,
    /// The same positions and velocities as flat `x1, y1, z1, x2, ...` arrays: the shape
    /// vector phi that controllers and the network read.
    flat_positions: Vec<f32>,
    flat_velocities: Vec<f32>,
    smoothing: f32,
    updates: u64,
}

impl FeatureTracker {
    /// A tracker for features at `arc_lengths` with EMA weight `smoothing` in (0, 1].
    pub fn new(arc_lengths: Vec<f32>, smoothing: f32) -> Self {
        let m = arc_lengths.len();
        FeatureTracker {
            arc_lengths,
            positions: vec![Vector::ZERO; m],
            velocities: vec![Vector::ZERO; m],
            scratch: vec![Vector::ZERO; m],
            flat_positions: vec![0.0; 3 * m],
            flat_velocities: vec![0.0; 3 * m],
            smoothing,
            updates: 0,
        }
    }

    /// Reads new positions through `read(arc_lengths, out)` a control period `dt` after the
    /// previous call, and updates the velocities. The first call only records positions; the
    /// second sets the raw difference; later ones smooth.
    pub fn update(&mut self, dt: f32, read: impl FnOnce(&[f32], &mut [Vector])) {
        read(&self.arc_lengths, &mut self.scratch);
        let a = if self.updates <= 1 {
            1.0
        } else {
            self.smoothing
        };
        for ((v, new), old) in self
            .velocities
            .iter_mut()
            .zip(&self.scratch)
            .zip(&self.positions)
        {
            *v = if self.updates == 0 {
                Vector::ZERO
            } else {
                *v * (1.0 - a) + (*new - *old) * (a / dt)
            };
        }
        std::mem::swap(&mut self.positions, &mut self.scratch);
        flatten(&self.positions, &mut self.flat_positions);
        flatten(&self.velocities, &mut self.flat_velocities);
        self.updates += 1;
    }

    /// Forgets the velocity history (e.g. after the DLO was moved by hand).
    pub fn reset(&mut self) {
        self.updates = 0;
        self.velocities.fill(Vector::ZERO);
        self.flat_velocities.fill(0.0);
    }

    /// Feature arc lengths.
    pub fn arc_lengths(&self) -> &[f32] {
        &self.arc_lengths
    }

    /// Latest positions.
    pub fn positions(&self) -> &[Vector] {
        &self.positions
    }

    /// Latest velocity estimates.
    pub fn velocities(&self) -> &[Vector] {
        &self.velocities
    }

    /// Latest positions as one flat `3 m` array (x1, y1, z1, x2, ...).
    pub fn flat_positions(&self) -> &[f32] {
        &self.flat_positions
    }

    /// Latest velocities as one flat `3 m` array.
    pub fn flat_velocities(&self) -> &[f32] {
        &self.flat_velocities
    }
}

fn flatten(points: &[Vector], out: &mut [f32]) {
    for (dst, p) in out.chunks_exact_mut(3).zip(points) {
        dst.copy_from_slice(&p.to_array());
    }
}
