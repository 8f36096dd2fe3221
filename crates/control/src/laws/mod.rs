//! The controllers: the paper's law, the reconstructed comparison law, and the usual
//! baselines, in one registry.
//!
//! Each law's module owns its name, its gains as a scenario file writes them ([`Law::Spec`]),
//! the check that turns them into per-joint gains ([`Law::parse`], run once when a scenario is
//! read) and its defaults. [`LawSpec`] and [`LawConfig`] list the laws; adding a law is one new
//! module and one line in the `registry!` call below.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::analytic_plant::{Kernel, on_kernel};
use dynamics::{Data, Model};

use crate::controller::{ControlError, Controller};
use crate::gain::GainError;

pub mod computed_torque;
pub(crate) mod lanes;
pub mod pd_gravity;
pub mod proposed;
pub mod sfssmc;
pub mod slotine_li;

/// A control law: its name, its gains and how it is built.
pub trait Law: Controller + Sized + Send + 'static {
    /// The law's name in scenario files and on the command line.
    const NAME: &'static str;
    /// The gains as a scenario file writes them: one value per gain or one per joint.
    type Spec: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned;
    /// The gains checked for a model's joint count: one value per joint, every one in range.
    type Gains: Clone + std::fmt::Debug + PartialEq + Serialize;
    /// The gains a scenario gets when it names the law without configuring it.
    fn default_spec() -> Self::Spec;
    /// Checks `spec` for `dof` joints: the one place the law's gains are validated.
    fn parse(spec: &Self::Spec, dof: usize) -> Result<Self::Gains, GainError>;
    /// The controller with checked gains; `model` is the nominal model of a model-based law.
    /// Fails only when the gains were checked for another joint count.
    fn new(gains: Self::Gains, model: &Model) -> Result<Self, ControlError>;
}

/// The nominal model of a model-based law, with its memory: the model, its fixed-size kernel
/// (the one the analytic plant would pick) and the last C(q, dq) dq + g(q) computed. A law that
/// adds those terms shows it through [`Controller::nominal`], so that a batch of runs can
/// compute them for all its runs at once ([`crate::simulate_batch`]).
#[derive(Clone, Debug)]
pub struct Nominal {
    pub(crate) model: Model,
    pub(crate) data: Data,
    /// The fixed-size kernel the analytic plant would pick (closed form or chain kernel), for
    /// the bias.
    pub(crate) kernel: Option<Box<Kernel>>,
    /// The last [`Nominal::bias`].
    pub(crate) bias: Vec<f64>,
}

impl Nominal {
    /// The nominal model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    pub(crate) fn new(model: &Model) -> Self {
        Self {
            model: model.clone(),
            data: Data::new(model),
            kernel: Kernel::of(model).map(Box::new),
            bias: vec![0.0; model.dof()],
        }
    }

    /// C(q, dq) dq + g(q) of the nominal model: by the fixed-size kernel where the analytic
    /// plant uses one (the closed form, or the chain kernel's recursions in body frames; both
    /// agree with the general RNEA to rounding), else by the general RNEA; into `self.bias`.
    pub(crate) fn bias(&mut self, q: &[f64], dq: &[f64]) -> Result<(), dynamics::ModelError> {
        fn fixed<const N: usize>(
            kernel: &impl dynamics::FixedDynamics<N>,
            q: &[f64],
            dq: &[f64],
            out: &mut [f64],
        ) -> bool {
            let (Ok(q), Ok(dq)) = (<&[f64; N]>::try_from(q), <&[f64; N]>::try_from(dq)) else {
                return false;
            };
            out.copy_from_slice(&kernel.bias(q, dq));
            true
        }
        let out = &mut self.bias;
        let done = match self.kernel.as_deref() {
            Some(kernel) => on_kernel!(kernel, k => fixed(k, q, dq, out)),
            None => false,
        };
        if done && out.iter().all(|v| v.is_finite()) {
            return Ok(());
        }
        // The general path (which also reports bad inputs with the model's own errors).
        let bias = self.model.bias(&mut self.data, q, dq)?;
        self.bias.copy_from_slice(bias);
        Ok(())
    }

    /// [`Nominal::bias`] given `given`, these terms at (q, dq) computed elsewhere to the same
    /// bits (by a batch, [`Controller::compute_with_bias`]): taken when it has one finite value
    /// per joint, else computed here (where a non-finite value goes on to the general path and
    /// its errors, as in [`Nominal::bias`]).
    pub(crate) fn bias_given(
        &mut self,
        q: &[f64],
        dq: &[f64],
        given: &[f64],
    ) -> Result<(), dynamics::ModelError> {
        if given.len() == self.bias.len() && given.iter().all(|v| v.is_finite()) {
            self.bias.copy_from_slice(given);
            return Ok(());
        }
        self.bias(q, dq)
    }
}

/// Checks that gains made for `found` joints fit a model of `expected`.
pub(crate) fn check_dof(
    controller: &'static str,
    found: usize,
    expected: usize,
) -> Result<(), ControlError> {
    if found == expected {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            controller,
            what: "the gains",
            found,
            expected,
        })
    }
}

macro_rules! registry {
    ($($(#[doc = $doc:literal])* $variant:ident($law:ty) = $name:tt,)*) => {
        /// A law and its gains as a scenario file gives them: a `[[controllers]]` table with
        /// `law = "<name>"` and the law's gains.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "law")]
        pub enum LawSpec {
            $($(#[doc = $doc])* #[serde(rename = $name)] $variant(<$law as Law>::Spec),)*
        }

        /// A law with gains checked for a model's joint count: ready to build.
        #[derive(Clone, Debug, PartialEq, Serialize)]
        #[serde(tag = "law")]
        pub enum LawConfig {
            $($(#[doc = $doc])* #[serde(rename = $name)] $variant(<$law as Law>::Gains),)*
        }

        /// Every law's name, in registry order.
        pub const LAW_NAMES: &[&str] = &[$($name),*];

        impl LawSpec {
            /// The law's name.
            pub fn name(&self) -> &'static str {
                match self { $(Self::$variant(_) => <$law as Law>::NAME,)* }
            }

            /// The law `name` with its default gains, or `None` for an unknown name.
            pub fn default_for(name: &str) -> Option<Self> {
                $(if name == <$law as Law>::NAME {
                    return Some(Self::$variant(<$law as Law>::default_spec()));
                })*
                None
            }

            /// Checks the gains for `dof` joints.
            pub fn check(&self, dof: usize) -> Result<LawConfig, GainError> {
                Ok(match self {
                    $(Self::$variant(spec) => LawConfig::$variant(<$law as Law>::parse(spec, dof)?),)*
                })
            }
        }

        impl LawConfig {
            /// The law's name.
            pub fn name(&self) -> &'static str {
                match self { $(Self::$variant(_) => <$law as Law>::NAME,)* }
            }

            /// The controller; `model` is the nominal model of a model-based law.
            pub fn build(&self, model: &Model) -> Result<Box<dyn Controller + Send>, ControlError> {
                Ok(match self {
                    $(Self::$variant(gains) => Box::new(<$law as Law>::new(gains.clone(), model)?),)*
                })
            }
        }
    };
}

registry! {
    /// The paper's model-free fixed-time law (6)-(7).
    Proposed(proposed::Proposed) = "proposed",
    /// SFSSMC of the paper's reference \[3\] (this project's reconstruction).
    Sfssmc(sfssmc::Sfssmc) = "sfssmc",
    /// PD with gravity compensation.
    PdGravity(pd_gravity::PdGravity) = "pd_gravity",
    /// Computed torque (inverse dynamics + PD).
    ComputedTorque(computed_torque::ComputedTorque) = "computed_torque",
    /// Boundary-layer sliding-mode control in the style of Slotine and Li.
    SlotineLi(slotine_li::SlotineLi) = "slotine_li",
}

impl LawConfig {
    /// The proposed law's gains, when this is the proposed law (for Theorem 3.1).
    pub fn proposed(&self) -> Option<&proposed::ProposedGains> {
        match self {
            LawConfig::Proposed(g) => Some(g),
            _ => None,
        }
    }
}
