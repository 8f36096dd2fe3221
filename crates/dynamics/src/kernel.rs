//! Which fixed-size dynamics a model gets ([`Kernel`]): its closed form where it has one, else
//! the chain kernel of an axis-aligned chain, else none (the general path); and the same choice
//! over the lanes of a batch ([`LanesKernel`]). Plants, batches and model-based laws all pick
//! their kernel here, so that they pick the same one.

use crate::{ChainKernel, ChainKernelLanes, ClosedFormKernel, ClosedFormLanes, Model};

/// A fixed-size kernel of the model's size: the closed form of a model of at most 4 joints
/// (where it exists: [`ClosedFormKernel::new`]), else the chain kernel of an axis-aligned chain
/// of at most 8 joints. Built once per plant and held boxed, so that the variants' different
/// sizes cost nothing.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum Kernel {
    /// The closed form of 1 joint.
    F1(ClosedFormKernel<1>),
    /// The closed form of 2 joints.
    F2(ClosedFormKernel<2>),
    /// The closed form of 3 joints.
    F3(ClosedFormKernel<3>),
    /// The closed form of 4 joints.
    F4(ClosedFormKernel<4>),
    /// The chain kernel of 1 joint.
    C1(ChainKernel<1>),
    /// The chain kernel of 2 joints.
    C2(ChainKernel<2>),
    /// The chain kernel of 3 joints.
    C3(ChainKernel<3>),
    /// The chain kernel of 4 joints.
    C4(ChainKernel<4>),
    /// The chain kernel of 5 joints.
    C5(ChainKernel<5>),
    /// The chain kernel of 6 joints.
    C6(ChainKernel<6>),
    /// The chain kernel of 7 joints.
    C7(ChainKernel<7>),
    /// The chain kernel of 8 joints.
    C8(ChainKernel<8>),
}

/// `$body` with `$k` bound to the kernel inside `$kernel` (a `&Kernel`), whatever its variant:
/// the body is compiled once per size and kind (a generic function over
/// [`crate::FixedDynamics`] is the usual body).
#[macro_export]
macro_rules! on_kernel {
    ($kernel:expr, $k:ident => $body:expr) => {
        match $kernel {
            $crate::Kernel::F1($k) => $body,
            $crate::Kernel::F2($k) => $body,
            $crate::Kernel::F3($k) => $body,
            $crate::Kernel::F4($k) => $body,
            $crate::Kernel::C1($k) => $body,
            $crate::Kernel::C2($k) => $body,
            $crate::Kernel::C3($k) => $body,
            $crate::Kernel::C4($k) => $body,
            $crate::Kernel::C5($k) => $body,
            $crate::Kernel::C6($k) => $body,
            $crate::Kernel::C7($k) => $body,
            $crate::Kernel::C8($k) => $body,
        }
    };
}

impl Kernel {
    /// Whether `other` is a kernel of the same size, kind and structure, so that both can share
    /// a batch (see [`ChainKernel::same_structure`], [`ClosedFormKernel::same_structure`]).
    pub fn same_structure(&self, other: &Kernel) -> bool {
        match (self, other) {
            (Kernel::F1(a), Kernel::F1(b)) => a.same_structure(b),
            (Kernel::F2(a), Kernel::F2(b)) => a.same_structure(b),
            (Kernel::F3(a), Kernel::F3(b)) => a.same_structure(b),
            (Kernel::F4(a), Kernel::F4(b)) => a.same_structure(b),
            (Kernel::C1(a), Kernel::C1(b)) => a.same_structure(b),
            (Kernel::C2(a), Kernel::C2(b)) => a.same_structure(b),
            (Kernel::C3(a), Kernel::C3(b)) => a.same_structure(b),
            (Kernel::C4(a), Kernel::C4(b)) => a.same_structure(b),
            (Kernel::C5(a), Kernel::C5(b)) => a.same_structure(b),
            (Kernel::C6(a), Kernel::C6(b)) => a.same_structure(b),
            (Kernel::C7(a), Kernel::C7(b)) => a.same_structure(b),
            (Kernel::C8(a), Kernel::C8(b)) => a.same_structure(b),
            _ => false,
        }
    }

    /// The fastest fixed-size kernel of `model`: its closed form (at most 4 joints and 160
    /// terms; about half the chain kernel's time on the CRS A465), else the chain kernel of an
    /// axis-aligned chain of at most 8 joints; `None`: the general path.
    pub fn of(model: &Model) -> Option<Self> {
        let closed = match model.dof() {
            1 => ClosedFormKernel::new(model).map(Kernel::F1),
            2 => ClosedFormKernel::new(model).map(Kernel::F2),
            3 => ClosedFormKernel::new(model).map(Kernel::F3),
            4 => ClosedFormKernel::new(model).map(Kernel::F4),
            _ => None,
        };
        closed.or_else(|| Self::chain_kernel_of(model))
    }

    /// The chain kernel of an axis-aligned chain of at most 8 joints, where it is faster than
    /// the general path.
    pub fn chain_kernel_of(model: &Model) -> Option<Self> {
        fn aligned<const N: usize>(model: &Model) -> Option<ChainKernel<N>> {
            ChainKernel::new(model).filter(ChainKernel::is_axis_aligned)
        }
        Some(match model.dof() {
            1 => Kernel::C1(aligned(model)?),
            2 => Kernel::C2(aligned(model)?),
            3 => Kernel::C3(aligned(model)?),
            4 => Kernel::C4(aligned(model)?),
            5 => Kernel::C5(aligned(model)?),
            6 => Kernel::C6(aligned(model)?),
            7 => Kernel::C7(aligned(model)?),
            8 => Kernel::C8(aligned(model)?),
            _ => return None,
        })
    }

    /// Whether both are closed forms of one size computing the same H and C dq + g to the bit
    /// ([`ClosedFormKernel::same_terms`]).
    pub fn same_terms(&self, other: &Kernel) -> bool {
        match (self, other) {
            (Kernel::F1(a), Kernel::F1(b)) => a.same_terms(b),
            (Kernel::F2(a), Kernel::F2(b)) => a.same_terms(b),
            (Kernel::F3(a), Kernel::F3(b)) => a.same_terms(b),
            (Kernel::F4(a), Kernel::F4(b)) => a.same_terms(b),
            _ => false,
        }
    }

    /// Whether this is a closed form whose pattern of terms is compiled in
    /// ([`ClosedFormKernel::is_compiled`]).
    pub fn is_compiled_closed_form(&self) -> bool {
        match self {
            Kernel::F1(k) => k.is_compiled(),
            Kernel::F2(k) => k.is_compiled(),
            Kernel::F3(k) => k.is_compiled(),
            Kernel::F4(k) => k.is_compiled(),
            _ => false,
        }
    }

    /// Whether this is a closed form (else a chain kernel).
    pub fn is_closed_form(&self) -> bool {
        matches!(
            self,
            Kernel::F1(_) | Kernel::F2(_) | Kernel::F3(_) | Kernel::F4(_)
        )
    }
}

/// The batch's fixed-size kernel over its lanes (each lane its own model's constants).
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum LanesKernel<const W: usize> {
    /// The closed form of 1 joint, over the lanes.
    F1(ClosedFormLanes<1, W>),
    /// The closed form of 2 joints, over the lanes.
    F2(ClosedFormLanes<2, W>),
    /// The closed form of 3 joints, over the lanes.
    F3(ClosedFormLanes<3, W>),
    /// The closed form of 4 joints, over the lanes.
    F4(ClosedFormLanes<4, W>),
    /// The chain kernel of 1 joint, over the lanes.
    C1(ChainKernelLanes<1, W>),
    /// The chain kernel of 2 joints, over the lanes.
    C2(ChainKernelLanes<2, W>),
    /// The chain kernel of 3 joints, over the lanes.
    C3(ChainKernelLanes<3, W>),
    /// The chain kernel of 4 joints, over the lanes.
    C4(ChainKernelLanes<4, W>),
    /// The chain kernel of 5 joints, over the lanes.
    C5(ChainKernelLanes<5, W>),
    /// The chain kernel of 6 joints, over the lanes.
    C6(ChainKernelLanes<6, W>),
    /// The chain kernel of 7 joints, over the lanes.
    C7(ChainKernelLanes<7, W>),
    /// The chain kernel of 8 joints, over the lanes.
    C8(ChainKernelLanes<8, W>),
}

/// `$body` with `$k` bound to the kernel inside `$kernel` (a `&LanesKernel<W>` or
/// `&mut LanesKernel<W>`), whatever its variant: the body is compiled once per size and kind (a
/// generic function over [`crate::FixedDynamicsLanes`] is the usual body).
#[macro_export]
macro_rules! on_lanes_kernel {
    ($kernel:expr, $k:ident => $body:expr) => {
        match $kernel {
            $crate::LanesKernel::F1($k) => $body,
            $crate::LanesKernel::F2($k) => $body,
            $crate::LanesKernel::F3($k) => $body,
            $crate::LanesKernel::F4($k) => $body,
            $crate::LanesKernel::C1($k) => $body,
            $crate::LanesKernel::C2($k) => $body,
            $crate::LanesKernel::C3($k) => $body,
            $crate::LanesKernel::C4($k) => $body,
            $crate::LanesKernel::C5($k) => $body,
            $crate::LanesKernel::C6($k) => $body,
            $crate::LanesKernel::C7($k) => $body,
            $crate::LanesKernel::C8($k) => $body,
        }
    };
}

impl<const W: usize> LanesKernel<W> {
    /// Every lane `kernel`.
    pub fn of(kernel: &Kernel) -> Self {
        match kernel {
            Kernel::F1(k) => LanesKernel::F1(ClosedFormLanes::new(k)),
            Kernel::F2(k) => LanesKernel::F2(ClosedFormLanes::new(k)),
            Kernel::F3(k) => LanesKernel::F3(ClosedFormLanes::new(k)),
            Kernel::F4(k) => LanesKernel::F4(ClosedFormLanes::new(k)),
            Kernel::C1(k) => LanesKernel::C1(ChainKernelLanes::new(k)),
            Kernel::C2(k) => LanesKernel::C2(ChainKernelLanes::new(k)),
            Kernel::C3(k) => LanesKernel::C3(ChainKernelLanes::new(k)),
            Kernel::C4(k) => LanesKernel::C4(ChainKernelLanes::new(k)),
            Kernel::C5(k) => LanesKernel::C5(ChainKernelLanes::new(k)),
            Kernel::C6(k) => LanesKernel::C6(ChainKernelLanes::new(k)),
            Kernel::C7(k) => LanesKernel::C7(ChainKernelLanes::new(k)),
            Kernel::C8(k) => LanesKernel::C8(ChainKernelLanes::new(k)),
        }
    }

    /// Lane `lane` takes `kernel`'s constants; `false` for another size, kind or structure.
    pub fn set_lane(&mut self, lane: usize, kernel: &Kernel) -> bool {
        match (self, kernel) {
            (LanesKernel::F1(l), Kernel::F1(k)) => l.set_lane(lane, k),
            (LanesKernel::F2(l), Kernel::F2(k)) => l.set_lane(lane, k),
            (LanesKernel::F3(l), Kernel::F3(k)) => l.set_lane(lane, k),
            (LanesKernel::F4(l), Kernel::F4(k)) => l.set_lane(lane, k),
            (LanesKernel::C1(l), Kernel::C1(k)) => l.set_lane(lane, k),
            (LanesKernel::C2(l), Kernel::C2(k)) => l.set_lane(lane, k),
            (LanesKernel::C3(l), Kernel::C3(k)) => l.set_lane(lane, k),
            (LanesKernel::C4(l), Kernel::C4(k)) => l.set_lane(lane, k),
            (LanesKernel::C5(l), Kernel::C5(k)) => l.set_lane(lane, k),
            (LanesKernel::C6(l), Kernel::C6(k)) => l.set_lane(lane, k),
            (LanesKernel::C7(l), Kernel::C7(k)) => l.set_lane(lane, k),
            (LanesKernel::C8(l), Kernel::C8(k)) => l.set_lane(lane, k),
            _ => false,
        }
    }
}
