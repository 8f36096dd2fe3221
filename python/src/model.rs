//! `smc_arm.Model`: a URDF's rigid-body model and its terms, NumPy float64 out.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::vector;
use crate::error::error;

/// A manipulator's rigid-body model (joint space, SI units, radians).
///
/// Model.from_urdf(path, lock=None, balance_inertia=False) or Model.crs_a465(); every term takes
/// and returns float64 arrays of the model's `dof` entries (matrices dof x dof).
#[pyclass(name = "Model", module = "smc_arm")]
pub struct Model {
    pub(crate) inner: dynamics::Model,
    data: dynamics::Data,
}

impl Model {
    pub(crate) fn new(inner: dynamics::Model) -> Self {
        let data = dynamics::Data::new(&inner);
        Self { inner, data }
    }
}

fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    // Every row has ncols entries: from_vec2 cannot fail.
    PyArray2::from_vec2(py, &rows).unwrap_or_else(|_| PyArray2::zeros(py, [0, 0], false))
}

#[pymethods]
impl Model {
    /// Loads a URDF. `lock` maps joint names to positions (rad or m) at which they are held
    /// (a gripper's fingers); `balance_inertia` loads links whose inertia no rigid body has with
    /// every principal moment set to their mean (MuJoCo's balanceinertia), with a warning;
    /// `density` (kg/m^3) or `mass` (kg, in all) gives each moving link without an <inertial>
    /// the body of its geometry (MuJoCo's inertiafromgeom), with a warning per link.
    #[staticmethod]
    #[pyo3(signature = (path, lock=None, balance_inertia=false, density=None, mass=None))]
    fn from_urdf(
        path: PathBuf,
        lock: Option<std::collections::BTreeMap<String, f64>>,
        balance_inertia: bool,
        density: Option<f64>,
        mass: Option<f64>,
    ) -> PyResult<Self> {
        let inertia_from_geometry = match (density, mass) {
            (None, None) => None,
            (Some(d), None) => Some(dynamics::InertiaFromGeometry::Density(d)),
            (None, Some(m)) => Some(dynamics::InertiaFromGeometry::TotalMass(m)),
            (Some(_), Some(_)) => {
                return Err(pyo3::exceptions::PyValueError::new_err(
                    "Model.from_urdf: give `density` (kg/m^3) or `mass` (kg) for the inertia from geometry, not both",
                ));
            }
        };
        if let Some(mode) = inertia_from_geometry {
            mode.check().map_err(|why| {
                pyo3::exceptions::PyValueError::new_err(format!("Model.from_urdf: {why}"))
            })?;
        }
        let options = dynamics::UrdfOptions {
            balance_inertia,
            inertia_from_geometry,
            packages: dynamics::PackagePaths::from_env(),
        };
        let mut model = dynamics::Model::from_urdf_file_with(&path, &options).map_err(error)?;
        if let Some(lock) = lock {
            let lock: Vec<(String, f64)> = lock.into_iter().collect();
            model = model.locked(&lock).map_err(error)?;
        }
        Ok(Self::new(model))
    }

    /// The bundled CRS A465 (3 joints), the paper's arm.
    #[staticmethod]
    fn crs_a465() -> PyResult<Self> {
        Ok(Self::new(dynamics::sample::crs_a465().map_err(error)?))
    }

    /// The number of coordinates: the moving joints but those that mimic another.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The coordinates' joint names, in order (a joint with a URDF `<mimic>` is none of them).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The joints that mimic another, as `(name, follows, multiplier, offset)`: joint `name`
    /// is at `multiplier * q[joint_names.index(follows)] + offset`. Empty without mimic joints.
    #[getter]
    fn mimic_joints(&self) -> Vec<(String, String, f64, f64)> {
        let model = &self.inner;
        model
            .tree_joints()
            .iter()
            .zip(model.tree_coordinates())
            .filter(|(j, _)| j.mimic.is_some())
            .map(|(j, (c, m, o))| (j.name.clone(), model.joints()[c].name.clone(), m, o))
            .collect()
    }

    /// Each joint's viscous damping D (N m s/rad or N s/m).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.damping())
    }

    /// Each joint's effort rating from the URDF (N m or N).
    #[getter]
    fn effort<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e: Vec<f64> = self
            .inner
            .joints()
            .iter()
            .map(|j| j.limits.effort)
            .collect();
        PyArray1::from_vec(py, e)
    }

    /// H(q), the joint-space inertia matrix (armature on its diagonal), dof x dof.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = vector(q, "q", self.inner.dof())?;
        let h = self.inner.crba(&mut self.data, &q).map_err(error)?;
        Ok(matrix(py, h))
    }

    /// Inverse dynamics: H(q) ddq + C(q, dq) dq + g(q) (no friction), N m.
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        ddq: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.dof();
        let (q, dq, ddq) = (
            vector(q, "q", n)?,
            vector(dq, "dq", n)?,
            vector(ddq, "ddq", n)?,
        );
        let tau = self
            .inner
            .rnea(&mut self.data, &q, &dq, &ddq)
            .map_err(error)?;
        Ok(PyArray1::from_slice(py, tau))
    }

    /// g(q), the gravity torques, N m.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vector(q, "q", self.inner.dof())?;
        let g = self.inner.gravity(&mut self.data, &q).map_err(error)?;
        Ok(PyArray1::from_slice(py, g))
    }

    /// C(q, dq) dq + g(q), N m.
    fn bias<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.dof();
        let (q, dq) = (vector(q, "q", n)?, vector(dq, "dq", n)?);
        let b = self.inner.bias(&mut self.data, &q, &dq).map_err(error)?;
        Ok(PyArray1::from_slice(py, b))
    }

    /// C(q, dq), the Coriolis and centrifugal matrix from the Christoffel symbols of H (so
    /// that dH/dt - 2C is skew-symmetric), dof x dof.
    fn coriolis<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let (q, dq) = (vector(q, "q", n)?, vector(dq, "dq", n)?);
        let c = self
            .inner
            .coriolis_matrix(&mut self.data, &q, &dq)
            .map_err(error)?;
        Ok(matrix(py, c))
    }

    /// Forward dynamics: ddq solving H ddq + C dq + D dq + g = tau (D the joint damping), as
    /// the analytic plant integrates it.
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.dof();
        let (q, dq, tau) = (
            vector(q, "q", n)?,
            vector(dq, "dq", n)?,
            vector(tau, "tau", n)?,
        );
        let ddq = self
            .inner
            .forward_dynamics(&mut self.data, &q, &dq, &tau)
            .map_err(error)?;
        Ok(PyArray1::from_slice(py, ddq))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, dof={}, joints={:?})",
            self.inner.name(),
            self.inner.dof(),
            self.joint_names()
        )
    }
}
