//! How many lanes a batch computes ([`Width`]): four (one 256-bit AVX2 register of f64) for a
//! batch of at most four runs, else eight ([`BATCH_LANES`]; two AVX2 registers, or one AVX-512
//! register, per operation, whose independent chains of operations hide each other's latency).
//! A small batch so costs half as much as a full one. Every batched computation (the plant's
//! RK4 over lanes, the nominal terms of a batch's laws) holds its lanes as a [`Width`] of its
//! own lane type, and reaches them with [`on_width!`](crate::on_width).

/// The most lanes of a batch.
pub const BATCH_LANES: usize = 8;

/// The lanes a batch of at most this many runs computes.
pub const NARROW_LANES: usize = 4;

/// A type of `W` lanes, for every width a batch may have: `Family::Of<W>`.
pub trait LaneFamily {
    /// The lanes of width `W`.
    type Of<const W: usize>;
}

/// `F`'s lanes, four or eight wide (boxed: a batch's lanes are large and moved rarely).
pub enum Width<F: LaneFamily> {
    /// [`NARROW_LANES`] lanes, for a batch of at most that many runs.
    Narrow(Box<F::Of<NARROW_LANES>>),
    /// [`BATCH_LANES`] lanes.
    Full(Box<F::Of<BATCH_LANES>>),
}

impl<F: LaneFamily> Clone for Width<F>
where
    F::Of<NARROW_LANES>: Clone,
    F::Of<BATCH_LANES>: Clone,
{
    fn clone(&self) -> Self {
        match self {
            Width::Narrow(w) => Width::Narrow(w.clone()),
            Width::Full(w) => Width::Full(w.clone()),
        }
    }
}

impl<F: LaneFamily> std::fmt::Debug for Width<F>
where
    F::Of<NARROW_LANES>: std::fmt::Debug,
    F::Of<BATCH_LANES>: std::fmt::Debug,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Width::Narrow(w) => f.debug_tuple("Narrow").field(w).finish(),
            Width::Full(w) => f.debug_tuple("Full").field(w).finish(),
        }
    }
}

/// `$body` with `$w` bound to the lanes inside `$width` (a `&Width<F>` or `&mut Width<F>`),
/// whatever their width: the body is compiled once per width.
#[macro_export]
macro_rules! on_width {
    ($width:expr, $w:ident => $body:expr) => {
        match $width {
            $crate::Width::Narrow($w) => $body,
            $crate::Width::Full($w) => $body,
        }
    };
}
