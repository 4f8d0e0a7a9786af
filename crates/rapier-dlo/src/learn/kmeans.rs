//! k-means (Lloyd, k-means++ seeding, restarts) to place the RBFN's neurons.
//!
//! Pure computation on a flat array of points; used by [`mod@super::train`] only. A plain
//! implementation: the crates that offer k-means either need nightly or bring a second ndarray.

use super::linalg::gemm;
use crate::common::rng::Rng;

/// How the neurons are placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KMeansConfig {
    /// Clusters, one per neuron (q).
    pub clusters: usize,
    /// Rows drawn at random for clustering, at most.
    pub samples: usize,
    /// Restarts; the lowest inertia wins.
    pub restarts: usize,
    /// Largest number of Lloyd iterations per restart.
    pub iterations: usize,
    /// Each width is this times its cluster's RMS member distance.
    pub width_scale: f32,
}

/// Squared distances from every point (`n x d`) to every centre (`k x d`) into `out` (`n x k`).
fn squared_distances(points: &[f32], centres: &[f32], d: usize, out: &mut [f32]) {
    let k = centres.len() / d;
    let n = points.len() / d;
    let centre_norms: Vec<f32> = centres
        .chunks_exact(d)
        .map(|c| c.iter().map(|v| v * v).sum())
        .collect();
    // out = points centres^T, then |p|^2 + |c|^2 - 2 p.c
    gemm(n, d, k, points, (d, 1), centres, (1, d), 0.0, out, k);
    for (p, row) in points.chunks_exact(d).zip(out.chunks_exact_mut(k)) {
        let p2: f32 = p.iter().map(|v| v * v).sum();
        for (o, c2) in row.iter_mut().zip(&centre_norms) {
            *o = (p2 + c2 - 2.0 * *o).max(0.0);
        }
    }
}

/// k-means++ seeding: each new centre is drawn with probability proportional to its squared
/// distance to the nearest centre so far.
fn seed_centres(points: &[f32], d: usize, k: usize, rng: &mut Rng) -> Vec<f32> {
    let n = points.len() / d;
    let mut centres = Vec::with_capacity(k * d);
    let first = rng.below(n);
    centres.extend_from_slice(&points[first * d..(first + 1) * d]);
    let mut nearest: Vec<f32> = vec![f32::MAX; n];
    for c in 1..k {
        let last = &centres[(c - 1) * d..c * d];
        let mut total = 0.0f64;
        for (p, near) in points.chunks_exact(d).zip(&mut nearest) {
            let dist: f32 = p.iter().zip(last).map(|(a, b)| (a - b) * (a - b)).sum();
            *near = near.min(dist);
            total += *near as f64;
        }
        let mut pick = rng.uniform() * total;
        let mut chosen = n - 1;
        for (i, near) in nearest.iter().enumerate() {
            pick -= *near as f64;
            if pick <= 0.0 {
                chosen = i;
                break;
            }
        }
        centres.extend_from_slice(&points[chosen * d..(chosen + 1) * d]);
    }
    centres
}

/// The result of one k-means run.
struct Clustering {
    centres: Vec<f32>,
    assignment: Vec<usize>,
    inertia: f64,
}

fn lloyd(points: &[f32], d: usize, k: usize, iterations: usize, rng: &mut Rng) -> Clustering {
    let n = points.len() / d;
    let mut centres = seed_centres(points, d, k, rng);
    let mut dist = vec![0.0f32; n * k];
    let mut assignment = vec![usize::MAX; n];
    let mut inertia = 0.0;
    for _ in 0..iterations {
        squared_distances(points, &centres, d, &mut dist);
        let mut changed = false;
        inertia = 0.0;
        for (i, row) in dist.chunks_exact(k).enumerate() {
            let (best, best_d) =
                row.iter().enumerate().fold(
                    (0, f32::MAX),
                    |acc, (j, &v)| if v < acc.1 { (j, v) } else { acc },
                );
            inertia += best_d as f64;
            changed |= assignment[i] != best;
            assignment[i] = best;
        }
        let mut sums = vec![0.0f64; k * d];
        let mut counts = vec![0usize; k];
        for (p, &a) in points.chunks_exact(d).zip(&assignment) {
            counts[a] += 1;
            for (s, v) in sums[a * d..(a + 1) * d].iter_mut().zip(p) {
                *s += *v as f64;
            }
        }
        for j in 0..k {
            if counts[j] > 0 {
                for (c, s) in centres[j * d..(j + 1) * d]
                    .iter_mut()
                    .zip(&sums[j * d..(j + 1) * d])
                {
                    *c = (*s / counts[j] as f64) as f32;
                }
            } else {
                // An empty cluster takes the point worst served by its centre.
                let far = (0..n)
                    .max_by(|&a, &b| {
                        dist[a * k + assignment[a]].total_cmp(&dist[b * k + assignment[b]])
                    })
                    .unwrap_or(0);
                centres[j * d..(j + 1) * d].copy_from_slice(&points[far * d..(far + 1) * d]);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    Clustering {
        centres,
        assignment,
        inertia,
    }
}

/// Centres and widths of `config.clusters` Gaussian neurons from k-means on up to
/// `config.samples` rows of `points` (`d` values per row). Each width is
/// `config.width_scale` times its cluster's RMS member distance; clusters with fewer than two
/// members take the median width.
pub fn init_neurons(
    points: &[f32],
    d: usize,
    config: &KMeansConfig,
    rng: &mut Rng,
) -> (Vec<f32>, Vec<f32>) {
    let n = points.len() / d;
    let k = config.clusters.min(n);
    let mut rows: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut rows);
    rows.truncate(config.samples.min(n));
    rows.sort_unstable();
    let sample: Vec<f32> = rows
        .iter()
        .flat_map(|&r| points[r * d..(r + 1) * d].iter().copied())
        .collect();
    let best = (0..config.restarts)
        .map(|_| lloyd(&sample, d, k, config.iterations, rng))
        .min_by(|a, b| a.inertia.total_cmp(&b.inertia))
        .expect("at least one restart");
    let mut sum2 = vec![0.0f64; k];
    let mut counts = vec![0usize; k];
    for (p, &a) in sample.chunks_exact(d).zip(&best.assignment) {
        let c = &best.centres[a * d..(a + 1) * d];
        sum2[a] += p
            .iter()
            .zip(c)
            .map(|(x, y)| ((x - y) * (x - y)) as f64)
            .sum::<f64>();
        counts[a] += 1;
    }
    let rms: Vec<Option<f32>> = (0..k)
        .map(|j| {
            let r = (sum2[j] / counts[j].max(1) as f64).sqrt() as f32;
            (counts[j] >= 2 && r > 0.0).then_some(r)
        })
        .collect();
    let mut known: Vec<f32> = rms.iter().flatten().copied().collect();
    known.sort_by(f32::total_cmp);
    let median = known.get(known.len() / 2).copied().unwrap_or(1.0);
    let sigma = rms
        .iter()
        .map(|r| config.width_scale * r.unwrap_or(median))
        .collect();
    (best.centres, sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_well_separated_clusters() {
        let mut rng = Rng::new(5);
        let truth = [[0.0f32, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let points: Vec<f32> = (0..300)
            .flat_map(|i| {
                let c = truth[i % 3];
                [
                    c[0] + 0.1 * rng.normal() as f32,
                    c[1] + 0.1 * rng.normal() as f32,
                ]
            })
            .collect();
        let config = KMeansConfig {
            clusters: 3,
            samples: 1000,
            restarts: 2,
            iterations: 100,
            width_scale: 1.0,
        };
        let (centres, sigma) = init_neurons(&points, 2, &config, &mut Rng::new(1));
        for t in truth {
            let nearest = centres
                .chunks_exact(2)
                .map(|c| ((c[0] - t[0]).powi(2) + (c[1] - t[1]).powi(2)).sqrt())
                .fold(f32::MAX, f32::min);
            assert!(nearest < 0.1, "no centre near {t:?}: {centres:?}");
        }
        // RMS distance of a 2-D normal sample with 0.1 per axis: 0.1 sqrt(2).
        assert!(sigma.iter().all(|s| (s - 0.141).abs() < 0.03), "{sigma:?}");
    }
}
