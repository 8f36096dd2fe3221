//! A sweep's fingerprint: what its rows depend on, hashed, so that a resumed file, a shard or
//! a merge of shards can refuse rows of another sweep (an axis or a gain changed, another
//! model, shards of two versions of the code).
//!
//! The hash covers exactly what sets a row: the results version below, the plant, the model's
//! joints (kinematics, inertia, damping, armature, limits, mimic) and gravity, the base
//! scenario's task, simulation settings and plant settings, every controller's label, law and
//! gains, the seed, the samples per grid point and every axis (key, setting, values). It leaves
//! out what does not: the sweep's name and description, file paths (so that shards run in other
//! folders or on other machines merge), the model's visuals and its warnings. Collision shapes
//! are left out too: the rapier plant's colliders are massless and never in contact.
//!
//! The text hashed is each part's `Debug` form, which writes every `f64` so that it reads back
//! to the same bits, and the gains as JSON; the hash is SHA-256, of which the first 16 hex
//! digits are kept (64 bits: two different sweeps sharing one is not a practical concern).

use super::Sweep;
use crate::benchmark::sha256_hex;

/// The version of the results: bumped by a change to the code that changes any row for the
/// same sweep (a law's arithmetic, a metric, the integrator), so that a file written before it
/// is not resumed or merged with rows written after.
pub const RESULTS_VERSION: u32 = 1;

impl Sweep {
    /// The sweep's fingerprint: 16 hex digits (see the module's documentation).
    pub fn fingerprint(&self) -> String {
        let s = &self.scenario;
        let laws: Vec<String> = self
            .laws
            .iter()
            .map(|(label, law)| {
                let gains = serde_json::to_string(law).unwrap_or_else(|e| format!("{e}"));
                format!("{label}={gains}")
            })
            .collect();
        let text = format!(
            "results {RESULTS_VERSION}\nplant {:?}\njoints {:?}\ngravity {:?}\ntask {:?}\n\
             config {:?}\nplants {:?}\nlaws {laws:?}\nseed {}\nsamples {}\naxes {:?}\n",
            self.plant,
            s.model.joints(),
            s.model.world_gravity(),
            s.task,
            s.config,
            s.plants,
            self.seed,
            self.samples,
            self.axes,
        );
        sha256_hex(text.as_bytes())[..16].to_string()
    }
}
