//! Gains as scenario files give them (one value for every joint, or one per joint) and the
//! checks that turn them into per-joint values, once, when a scenario is read.

use serde::{Deserialize, Serialize};

/// A gain given as one value for every joint or as one value per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Gain {
    /// The same value on every joint.
    Scalar(f64),
    /// One value per joint.
    PerJoint(Vec<f64>),
}

/// Read by hand rather than as serde's untagged enum, whose error for a wrong value (`kv =
/// "abc"`) says only "data did not match any variant of untagged enum Gain": this one names what
/// was found and what is expected.
impl<'de> Deserialize<'de> for Gain {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Gain;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number, or an array of numbers (one per joint)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Gain, A::Error> {
                let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Gain::PerJoint(values))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl From<f64> for Gain {
    fn from(v: f64) -> Self {
        Gain::Scalar(v)
    }
}

impl From<Vec<f64>> for Gain {
    fn from(v: Vec<f64>) -> Self {
        Gain::PerJoint(v)
    }
}

/// A gain out of range: which gain, its value, what it must be.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("gain {gain} = {value}: expected {expected}")]
pub struct GainError {
    /// The gain's name as a scenario file writes it (with `[i]` for one joint's entry).
    pub gain: String,
    /// The offending value.
    pub value: String,
    /// What the gain must be.
    pub expected: String,
}

impl GainError {
    /// A gain error from its parts.
    pub fn new(gain: impl Into<String>, value: impl ToString, expected: impl Into<String>) -> Self {
        Self {
            gain: gain.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

/// The range a gain's values must lie in.
#[derive(Clone, Copy, Debug)]
pub enum Range {
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
    /// Finite, in the open interval (lo, hi).
    Between(f64, f64),
    /// Finite and > lo.
    Above(f64),
}

impl Range {
    fn contains(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Range::Positive => x > 0.0,
                Range::NonNegative => x >= 0.0,
                Range::Between(lo, hi) => x > lo && x < hi,
                Range::Above(lo) => x > lo,
            }
    }

    fn describe(self) -> String {
        match self {
            Range::Positive => "a finite value > 0".into(),
            Range::NonNegative => "a finite value >= 0".into(),
            Range::Between(lo, hi) => format!("a value in ({lo}, {hi})"),
            Range::Above(lo) => format!("a finite value > {lo}"),
        }
    }

    /// Checks one scalar parameter.
    pub fn check(self, gain: &str, x: f64) -> Result<f64, GainError> {
        if self.contains(x) {
            Ok(x)
        } else {
            Err(GainError::new(gain, x, self.describe()))
        }
    }
}

impl Gain {
    /// The gain's value on each of `n` joints, every one in `range`.
    pub fn resolve(&self, gain: &str, n: usize, range: Range) -> Result<Vec<f64>, GainError> {
        let values = match self {
            Gain::Scalar(v) => vec![*v; n],
            Gain::PerJoint(v) if v.len() == n => v.clone(),
            Gain::PerJoint(v) => {
                return Err(GainError::new(
                    gain,
                    format!("{v:?}"),
                    format!("one value or {n} values (one per joint)"),
                ));
            }
        };
        for (i, &x) in values.iter().enumerate() {
            if !range.contains(x) {
                let name = match self {
                    Gain::Scalar(_) => gain.to_string(),
                    Gain::PerJoint(_) => format!("{gain}[{i}]"),
                };
                return Err(GainError::new(name, x, range.describe()));
            }
        }
        Ok(values)
    }
}
