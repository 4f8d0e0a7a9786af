//! Confidence intervals for figures measured on a few independent draws (models trained from
//! different seeds): the percentile bootstrap of the mean, deterministic for a given input.
//!
//! Pure arithmetic on `f64` slices; used by the studies that repeat a measurement per seed.

use crate::common::rng::Rng;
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
    /// use rapier_dlo::experiments::intervals::Interval;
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
        Interval {
            mean,
            low: percentile(&means, 0.025),
            high: percentile(&means, 0.975),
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

/// Resamples of [`crossed_interval`].
const CROSSED_RESAMPLES: usize = 2_000;

/// The 95% percentile-bootstrap interval of `statistic` over a crossed design: `grid[d][t]` is
/// the value measured with model draw `d` on goal `t` (`None`: not run). Each resample draws
/// the models and the goals with replacement, independently, and applies `statistic` to the
/// values of every drawn (model, goal) pair, so both the spread across models and the spread
/// across goals widen the interval. With one draw it is the bootstrap over goals. `statistic`
/// gets the values in a scratch buffer it may reorder; infinite results (a median of failures)
/// pass through. Deterministic for a given grid.
///
/// ```
/// use rapier_dlo::experiments::intervals::{crossed_interval, mean};
/// // Two models, four goals: one model succeeds everywhere, the other half the time.
/// let grid = vec![vec![Some(1.0); 4], vec![Some(1.0), Some(0.0), Some(1.0), Some(0.0)]];
/// let [low, high] = crossed_interval(&grid, mean);
/// assert!(low < 0.75 && 0.75 < high && high <= 1.0);
/// ```
pub fn crossed_interval(
    grid: &[Vec<Option<f64>>],
    statistic: impl Fn(&mut [f64]) -> f64,
) -> [f64; 2] {
    let draws = grid.len();
    let goals = grid.iter().map(Vec::len).max().unwrap_or(0);
    if draws == 0 || goals == 0 {
        return [f64::NAN; 2];
    }
    let mut rng = Rng::new(0xc055_ed5e);
    let mut pick = |k: usize| ((rng.uniform() * k as f64) as usize).min(k - 1);
    let mut values = Vec::with_capacity(draws * goals);
    let mut chosen_goals = vec![0; goals];
    let mut stats: Vec<f64> = Vec::with_capacity(CROSSED_RESAMPLES);
    for _ in 0..CROSSED_RESAMPLES {
        chosen_goals.iter_mut().for_each(|g| *g = pick(goals));
        values.clear();
        for _ in 0..draws {
            let row = &grid[pick(draws)];
            values.extend(
                chosen_goals
                    .iter()
                    .filter_map(|&g| row.get(g).copied().flatten()),
            );
        }
        if !values.is_empty() {
            stats.push(statistic(&mut values));
        }
    }
    if stats.is_empty() {
        return [f64::NAN; 2];
    }
    stats.sort_by(f64::total_cmp);
    [percentile(&stats, 0.025), percentile(&stats, 0.975)]
}

/// The value at fraction `p` of the sorted, non-empty `sorted`, by nearest rank over
/// `0..len - 1`: the bootstrap's percentile.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let last = sorted.len() - 1;
    sorted[((p * last as f64).round() as usize).min(last)]
}

/// The mean of `values` (NaN for none): a statistic for [`crossed_interval`].
pub fn mean(values: &mut [f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// The median of `values` by nearest rank, the lower one of an even count (NaN for none;
/// infinite values count as the largest): a statistic for [`crossed_interval`].
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let rank = values.len().div_ceil(2) - 1;
    *values.select_nth_unstable_by(rank, f64::total_cmp).1
}

/// The exact two-sided McNemar test of paired successes: the probability, if both controllers
/// were equally good, of a split of the `only_first + only_second` discordant pairs at least
/// as uneven as this one (binomial with p = 1/2). 1 when no pair is discordant.
///
/// ```
/// use rapier_dlo::experiments::intervals::mcnemar_exact;
/// assert_eq!(mcnemar_exact(0, 0), 1.0);
/// assert!((mcnemar_exact(0, 6) - 2.0 / 64.0).abs() < 1e-12);
/// assert!(mcnemar_exact(10, 12) > 0.5);
/// ```
pub fn mcnemar_exact(only_first: usize, only_second: usize) -> f64 {
    let n = only_first + only_second;
    let k = only_first.min(only_second);
    // P(X <= k) for X ~ Binomial(n, 1/2), term by term from 0.5^n.
    let mut term = 0.5f64.powi(n as i32);
    let mut tail = 0.0;
    for i in 0..=k {
        tail += term;
        term *= (n - i) as f64 / (i + 1) as f64;
    }
    (2.0 * tail).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_cover_the_estimate_and_one_model_shows_no_spread_between_models() {
        // Two models that agree on every goal: the interval is the goals' alone.
        let agree = vec![vec![Some(1.0), Some(0.0), Some(1.0), Some(1.0)]; 2];
        // Two models that disagree on everything, with the same overall rate.
        let disagree = vec![
            vec![Some(1.0); 4],
            vec![Some(1.0), Some(0.0), Some(0.0), Some(1.0)],
        ];
        let [a_low, a_high] = crossed_interval(&agree, mean);
        let [d_low, d_high] = crossed_interval(&disagree, mean);
        assert!(a_low <= 0.75 && 0.75 <= a_high);
        assert!(d_low <= 0.75 && 0.75 <= d_high);
        // One model alone shows none of the spread between models.
        let [one_low, one_high] = crossed_interval(&disagree[..1], mean);
        assert_eq!([one_low, one_high], [1.0, 1.0]);
        // Missing runs are left out, and an empty grid has no interval.
        let sparse = vec![vec![Some(2.0), None], vec![None, Some(2.0)]];
        assert_eq!(crossed_interval(&sparse, median), [2.0, 2.0]);
        assert!(crossed_interval(&[], mean)[0].is_nan());
    }

    #[test]
    fn the_median_is_the_lower_middle_and_counts_failures_as_largest() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.0);
        assert_eq!(
            median(&mut [f64::INFINITY, 1.0, f64::INFINITY]),
            f64::INFINITY
        );
        assert!(median(&mut []).is_nan());
    }
}
