//! What happened during a run, typed, for reports and for a viewer's event log.

/// What happened.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum EventKind {
    /// The perturbation switched on.
    PerturbationOn,
    /// A joint's torque was clamped at its limit for the first time.
    Saturated {
        /// The joint index.
        joint: usize,
        /// The torque limit, N m.
        limit: f64,
    },
    /// The sliding variable's norm entered the band and stayed in it to the end.
    Reached {
        /// The sliding variable's name ("s" or "sigma").
        symbol: &'static str,
        /// The band, in the sliding variable's units.
        band: f64,
    },
    /// The run stopped early.
    Stopped {
        /// Why, in words.
        reason: String,
    },
}

/// One event of a run, at simulated time `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
}

impl Event {
    /// Whether this event ends the run early.
    pub fn is_stop(&self) -> bool {
        matches!(self.kind, EventKind::Stopped { .. })
    }
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.t;
        match &self.kind {
            EventKind::PerturbationOn => write!(f, "perturbation switched on at t = {t:.3} s"),
            EventKind::Saturated { joint, limit } => {
                write!(f, "joint {joint} torque saturated at +-{limit} N m")
            }
            EventKind::Reached { symbol, band } => write!(
                f,
                "||{symbol}|| entered the band {band} and stayed in it from t = {t:.4} s"
            ),
            EventKind::Stopped { reason } => write!(f, "run stopped: {reason}"),
        }
    }
}
