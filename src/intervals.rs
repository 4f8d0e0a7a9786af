//! Confidence intervals for figures measured on a few independent draws (models trained from
//! different seeds): the percentile bootstrap of the mean, deterministic for a given input.
//!
//! Pure arithmetic on `f64` slices; used by the studies that repeat a measurement per seed.

use rapier_dlo::common::rng::Rng;
use serde::Serialize;

/// Bootstrap resamples per interval.
const RESAMPLES: usize = 10_000;

/// A mean over draws, its 95% percentile-bootstrap interval and the draws' range.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Interval {
    /// Mean over the draws.
    pub mean: f64,
    /// 2.5th percentile of the bootstrapped means.
    pub low: f64,
    /// 97.5th percentile of the bootstrapped means.
    pub high: f64,
    /// Smallest draw.
    pub min: f64,
    /// Largest draw.
    pub max: f64,
    /// The draws.
    pub draws: Vec<f64>,
}

impl Interval {
    /// The interval of the mean of `draws` (all equal to `mean` for one draw; zeros for none).
    ///
    /// ```
    /// use rapier_dlo_experiments::intervals::Interval;
    /// let i = Interval::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
    /// assert_eq!((i.mean, i.min, i.max), (3.0, 1.0, 5.0));
    /// assert!(i.low > 1.0 && i.low < 3.0 && i.high > 3.0 && i.high < 5.0);
    /// ```
    pub fn of(draws: &[f64]) -> Interval {
        if draws.is_empty() {
            return Interval::default();
        }
        let k = draws.len();
        let mean = draws.iter().sum::<f64>() / k as f64;
        // A fixed seed: the same draws always give the same interval.
        let mut rng = Rng::new(0x5eed_b007);
        let mut means: Vec<f64> = (0..RESAMPLES)
            .map(|_| {
                (0..k)
                    .map(|_| draws[((rng.uniform() * k as f64) as usize).min(k - 1)])
                    .sum::<f64>()
                    / k as f64
            })
            .collect();
        means.sort_by(f64::total_cmp);
        let at = |p: f64| means[((p * (RESAMPLES - 1) as f64).round() as usize).min(RESAMPLES - 1)];
        Interval {
            mean,
            low: at(0.025),
            high: at(0.975),
            min: draws.iter().copied().fold(f64::INFINITY, f64::min),
            max: draws.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            draws: draws.to_vec(),
        }
    }

    /// Whether the whole interval lies below `bound`.
    pub fn below(&self, bound: f64) -> bool {
        self.high < bound
    }
}
