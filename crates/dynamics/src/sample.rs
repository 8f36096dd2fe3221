//! Sample models bundled with the crate, so that a program or a test has a real arm without a
//! file path: the 3-DOF CRS A465 of the paper (`assets/crs_a465/crs_a465.urdf` in the
//! repository, compiled in).

use crate::error::ModelError;
use crate::model::Model;

/// The URDF text of the simplified 3-DOF CRS A465 (waist, shoulder, elbow; the wrist locked
/// and merged into the forearm). See `docs/model.md` for where its numbers come from.
pub const CRS_A465_URDF: &str = include_str!("../../../assets/crs_a465/crs_a465.urdf");

/// The model of [`CRS_A465_URDF`]; its origin in error messages is `crs_a465.urdf (bundled)`.
pub fn crs_a465() -> Result<Model, ModelError> {
    Model::from_urdf_str_with_origin(CRS_A465_URDF, "crs_a465.urdf (bundled)")
}
