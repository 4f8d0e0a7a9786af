//! The checked value types of scene files: positive, non-negative and count newtypes that
//! refuse bad values while parsing, and plain vectors and boxes.

use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;

/// A 3-vector as written in scene files: `(x, y, z)`.
pub type Vec3 = [f32; 3];

/// A value refused by one of the checked types ([`Positive`], [`NonNegative`], [`Count`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// Zero, negative, NaN or infinite where a positive finite number is needed.
    #[error("must be a positive finite number, got {0}")]
    NotPositive(f64),
    /// Negative, NaN or infinite where a finite number >= 0 is needed.
    #[error("must be a finite number >= 0, got {0}")]
    Negative(f64),
    /// Zero (or negative) where a count of at least one is needed.
    #[error("must be at least 1, got {0}")]
    ZeroCount(i128),
}

macro_rules! checked_number {
    ($(#[$doc:meta])* $name:ident, $ok:expr, $err:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
        #[serde(transparent)]
        pub struct $name(f32);

        impl $name {
            /// The checked value, or why it is refused.
            pub fn new(v: f32) -> Result<Self, ValueError> {
                let ok: fn(f32) -> bool = $ok;
                if ok(v) { Ok($name(v)) } else { Err(ValueError::$err(v as f64)) }
            }

            /// A literal known to be valid (the defaults).
            pub(crate) fn lit(v: f32) -> Self {
                $name::new(v).expect("a valid literal")
            }

            /// The value.
            pub fn get(self) -> f32 {
                self.0
            }
        }

        impl TryFrom<f32> for $name {
            type Error = ValueError;
            fn try_from(v: f32) -> Result<Self, ValueError> {
                $name::new(v)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $name::new(f32::deserialize(d)?).map_err(serde::de::Error::custom)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

checked_number!(
    /// A strictly positive, finite number. Refused at parse time otherwise.
    ///
    /// ```
    /// use rapier_dlo::scene::Positive;
    /// assert_eq!(Positive::new(0.5).unwrap().get(), 0.5);
    /// assert!(Positive::new(-1.0).is_err() && Positive::new(f32::NAN).is_err());
    /// ```
    Positive,
    |v| v.is_finite() && v > 0.0,
    NotPositive
);

checked_number!(
    /// A finite number that is zero or more.
    NonNegative,
    |v| v.is_finite() && v >= 0.0,
    Negative
);

impl NonNegative {
    /// Whether it is zero (a field off by default leaves itself out of a written scene).
    pub fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

/// A count of one or more.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(transparent)]
pub struct Count(usize);

impl Count {
    /// The checked count, or [`ValueError::ZeroCount`].
    pub fn new(v: usize) -> Result<Self, ValueError> {
        if v >= 1 {
            Ok(Count(v))
        } else {
            Err(ValueError::ZeroCount(v as i128))
        }
    }

    /// A literal known to be at least 1 (the defaults).
    pub(crate) fn lit(v: usize) -> Self {
        Count::new(v).expect("a valid literal")
    }

    /// The count.
    pub fn get(self) -> usize {
        self.0
    }
}

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(CountVisitor)
    }
}

/// Reads any number so that `20.5` or `-3` is refused for what it is, not as a syntax error.
struct CountVisitor;

impl serde::de::Visitor<'_> for CountVisitor {
    type Value = Count;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a whole number of at least 1")
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Count, E> {
        usize::try_from(v)
            .map_err(|_| E::custom(format!("{v} is too large")))
            .and_then(|v| Count::new(v).map_err(E::custom))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Count, E> {
        match u64::try_from(v) {
            Ok(v) => self.visit_u64(v),
            Err(_) => Err(E::custom(ValueError::ZeroCount(v as i128))),
        }
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Count, E> {
        Err(E::custom(format!("must be a whole number, got {v}")))
    }
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Aabb {
    /// Whether `p` is inside (boundary included).
    pub fn contains(&self, p: Vec3) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }
}

pub(crate) fn norm(v: Vec3) -> f32 {
    dot(v, v).sqrt()
}

pub(crate) fn dot(a: Vec3, b: Vec3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn normalize(v: Vec3) -> Vec3 {
    let n = norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}
