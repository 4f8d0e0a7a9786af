//! Feature numbering, shared by every layer.

use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use std::num::NonZeroUsize;

/// One of the feature points along the DLO, numbered from 1 at the fixed end, as in the paper
/// ("the 5th feature"). Scene files, goals, logs and CSV headers all use this number;
/// [`Feature::index`] is its position in arrays of feature values.
///
/// ```
/// use rapier_dlo::Feature;
/// let fifth = Feature::new(5).unwrap();
/// assert_eq!((fifth.number(), fifth.index()), (5, 4));
/// assert_eq!(Feature::from_index(4), fifth);
/// assert!(Feature::new(0).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(transparent)]
pub struct Feature(NonZeroUsize);

impl Feature {
    /// Feature number `number` (1-based); `None` for 0.
    pub const fn new(number: usize) -> Option<Feature> {
        match NonZeroUsize::new(number) {
            Some(n) => Some(Feature(n)),
            None => None,
        }
    }

    /// The feature at array position `index` (0-based).
    pub const fn from_index(index: usize) -> Feature {
        Feature(NonZeroUsize::MIN.saturating_add(index))
    }

    /// The 1-based number.
    pub const fn number(self) -> usize {
        self.0.get()
    }

    /// The 0-based position in arrays of feature values.
    pub const fn index(self) -> usize {
        self.0.get() - 1
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "feature {}", self.0)
    }
}

impl<'de> Deserialize<'de> for Feature {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        usize::try_from(v)
            .ok()
            .and_then(Feature::new)
            .ok_or_else(|| {
                serde::de::Error::custom(format!("features are numbered from 1, got {v}"))
            })
    }
}
