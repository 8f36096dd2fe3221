//! Mechanical energy of the model: kinetic (1/2) dq^T H dq and gravitational potential.

use crate::data::Data;
use crate::error::ModelError;
use crate::model::Model;

impl Model {
    /// Kinetic energy (1/2) dq^T H(q) dq, J.
    pub fn kinetic_energy(
        &self,
        data: &mut Data,
        q: &[f64],
        dq: &[f64],
    ) -> Result<f64, ModelError> {
        self.check_len("dq", dq.len())?;
        let h = self.crba(data, q)?;
        let mut e = 0.0;
        for i in 0..dq.len() {
            for j in 0..dq.len() {
                e += 0.5 * dq[i] * h[(i, j)] * dq[j];
            }
        }
        Ok(e)
    }

    /// Gravitational potential energy -sum_b m_b g . c_b (zero at the world origin), J.
    pub fn potential_energy(&self, data: &mut Data, q: &[f64]) -> Result<f64, ModelError> {
        self.forward_kinematics(data, q)?;
        Ok(self
            .constants()
            .iter()
            .zip(data.bodies())
            .map(|(body, kinematics)| -body.mass * self.world_gravity().dot(&kinematics.world_com))
            .sum())
    }
}
