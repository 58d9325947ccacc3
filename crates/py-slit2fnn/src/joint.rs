//! `slit2fnn.Slit2fnn` and `slit2fnn.T1fnn`: one joint's controller, with a
//! run-time choice of MFs per input (2 to 5 each).

use crate::convert::{dict_to_json, from_json, value_error};
use it2fnn::{Config, MF_COUNTS, MfGrid, Params, Slit2fnn, with_mf_grid};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What Python needs of a `Slit2fnn<f64, I, J>` whatever `I` and `J`.
pub(crate) trait Joint: Send + Sync {
    fn step(
        &mut self,
        e: f64,
        de: f64,
        dt: f64,
        saturated: bool,
    ) -> Result<it2fnn::Output<f64>, it2fnn::Error>;
    fn step_feedback(&mut self, fb: it2fnn::Feedback<f64>, dt: f64) -> Result<f64, it2fnn::Error>;
    fn forward<'py>(&self, py: Python<'py>, e: f64, de: f64) -> PyResult<Bound<'py, PyDict>>;
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>>;
    fn load_state(&mut self, d: &Bound<'_, PyDict>) -> PyResult<()>;
    fn freeze(&mut self, frozen: bool);
    fn is_frozen(&self) -> bool;
    fn reset(&mut self);
    fn stats(&self) -> it2fnn::GuardStats;
    fn reset_stats(&mut self);
    fn mfs(&self) -> (usize, usize);
    fn config(&self) -> Config<f64>;
    fn view(&self) -> delta_dyn::control::NetworkView;
}

fn arr1<'py, const N: usize>(py: Python<'py>, a: [f64; N]) -> Bound<'py, PyAny> {
    Array1::from_vec(a.to_vec()).into_pyarray(py).into_any()
}

fn arr2<'py, const I: usize, const J: usize>(
    py: Python<'py>,
    a: &[[f64; J]; I],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = a.iter().flatten().copied().collect();
    Ok(Array2::from_shape_vec((I, J), flat)
        .map_err(value_error)?
        .into_pyarray(py)
        .into_any())
}

fn get<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("state has no `{key}`")))
}

fn read_vec<const N: usize>(d: &Bound<'_, PyDict>, key: &str) -> PyResult<[f64; N]> {
    let a: PyReadonlyArrayDyn<'_, f64> = get(d, key)?
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("`{key}` must be a float64 array")))?;
    if a.shape() != [N] {
        return Err(PyTypeError::new_err(format!(
            "`{key}` must have shape ({N},), got {:?}",
            a.shape()
        )));
    }
    let v = a.as_array();
    Ok(core::array::from_fn(|k| v[[k]]))
}

impl<const I: usize, const J: usize> Joint for Slit2fnn<f64, I, J> {
    fn step(
        &mut self,
        e: f64,
        de: f64,
        dt: f64,
        saturated: bool,
    ) -> Result<it2fnn::Output<f64>, it2fnn::Error> {
        Slit2fnn::step_with_saturation(self, e, de, dt, saturated)
    }

    fn step_feedback(&mut self, fb: it2fnn::Feedback<f64>, dt: f64) -> Result<f64, it2fnn::Error> {
        Slit2fnn::step_feedback(self, fb, dt)
    }

    fn forward<'py>(&self, py: Python<'py>, e: f64, de: f64) -> PyResult<Bound<'py, PyDict>> {
        let l = Slit2fnn::forward(self, e, de).map_err(value_error)?;
        let d = PyDict::new(py);
        d.set_item("mu_e_lower", arr1(py, l.mu_e_lower))?;
        d.set_item("mu_e_upper", arr1(py, l.mu_e_upper))?;
        d.set_item("mu_de_lower", arr1(py, l.mu_de_lower))?;
        d.set_item("mu_de_upper", arr1(py, l.mu_de_upper))?;
        d.set_item("w_lower", arr2(py, &l.w_lower)?)?;
        d.set_item("w_upper", arr2(py, &l.w_upper)?)?;
        d.set_item("y_lower", arr2(py, &l.y_lower)?)?;
        d.set_item("y_upper", arr2(py, &l.y_upper)?)?;
        d.set_item("w_lower_norm", arr2(py, &l.w_lower_norm)?)?;
        d.set_item("w_upper_norm", arr2(py, &l.w_upper_norm)?)?;
        d.set_item("y_l", l.y_l)?;
        d.set_item("y_r", l.y_r)?;
        d.set_item("tau_nn", l.tau_nn)?;
        Ok(d)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.params();
        let d = PyDict::new(py);
        for (name, mfs) in [("e", &p.mf_e[..]), ("de", &p.mf_de[..])] {
            let col = |f: fn(&it2fnn::TrapezoidIt2<f64>) -> f64| {
                Array1::from_vec(mfs.iter().map(f).collect()).into_pyarray(py)
            };
            d.set_item(format!("c_{name}_lower"), col(|m| m.c_lower))?;
            d.set_item(format!("c_{name}_upper"), col(|m| m.c_upper))?;
            d.set_item(format!("alpha_{name}_lower"), col(|m| m.alpha_lower))?;
            d.set_item(format!("alpha_{name}_upper"), col(|m| m.alpha_upper))?;
        }
        d.set_item("f", arr2(py, &p.f)?)?;
        d.set_item("q", p.q)?;
        Ok(d)
    }

    fn load_state(&mut self, d: &Bound<'_, PyDict>) -> PyResult<()> {
        // A key this controller does not have is a mistake (a state from
        // another version, a typo), not something to ignore.
        const KEYS: [&str; 10] = [
            "c_e_lower",
            "c_e_upper",
            "alpha_e_lower",
            "alpha_e_upper",
            "c_de_lower",
            "c_de_upper",
            "alpha_de_lower",
            "alpha_de_upper",
            "f",
            "q",
        ];
        for k in d.keys() {
            let k: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "state's keys must be str (allowed are {}), got {}",
                    KEYS.join(", "),
                    crate::convert::shown(&k).unwrap_or_else(|| "another type".into())
                ))
            })?;
            if !KEYS.contains(&k.as_str()) {
                return Err(PyKeyError::new_err(format!(
                    "state has an unknown key `{k}`: allowed are {}",
                    KEYS.join(", ")
                )));
            }
        }
        let mut p: Params<f64, I, J> = *self.params();
        let e = [
            read_vec::<I>(d, "c_e_lower")?,
            read_vec::<I>(d, "c_e_upper")?,
            read_vec::<I>(d, "alpha_e_lower")?,
            read_vec::<I>(d, "alpha_e_upper")?,
        ];
        let de = [
            read_vec::<J>(d, "c_de_lower")?,
            read_vec::<J>(d, "c_de_upper")?,
            read_vec::<J>(d, "alpha_de_lower")?,
            read_vec::<J>(d, "alpha_de_upper")?,
        ];
        for k in 0..I {
            p.mf_e[k] = it2fnn::TrapezoidIt2 {
                c_lower: e[0][k],
                c_upper: e[1][k],
                alpha_lower: e[2][k],
                alpha_upper: e[3][k],
            };
        }
        for k in 0..J {
            p.mf_de[k] = it2fnn::TrapezoidIt2 {
                c_lower: de[0][k],
                c_upper: de[1][k],
                alpha_lower: de[2][k],
                alpha_upper: de[3][k],
            };
        }
        let f: PyReadonlyArrayDyn<'_, f64> = get(d, "f")?
            .extract()
            .map_err(|_| PyTypeError::new_err("`f` must be a float64 array"))?;
        if f.shape() != [I, J] {
            return Err(PyTypeError::new_err(format!(
                "`f` must have shape ({I}, {J}), got {:?}",
                f.shape()
            )));
        }
        let fv = f.as_array();
        for i in 0..I {
            for j in 0..J {
                p.f[i][j] = fv[[i, j]];
            }
        }
        p.q = crate::convert::number("q", &get(d, "q")?)?;
        self.set_params(p).map_err(value_error)
    }

    fn freeze(&mut self, frozen: bool) {
        if frozen {
            Slit2fnn::freeze(self)
        } else {
            Slit2fnn::unfreeze(self)
        }
    }
    fn is_frozen(&self) -> bool {
        Slit2fnn::is_frozen(self)
    }
    fn reset(&mut self) {
        Slit2fnn::reset(self)
    }
    fn stats(&self) -> it2fnn::GuardStats {
        *Slit2fnn::stats(self)
    }
    fn reset_stats(&mut self) {
        Slit2fnn::reset_stats(self)
    }
    fn mfs(&self) -> (usize, usize) {
        (I, J)
    }
    fn config(&self) -> Config<f64> {
        *Slit2fnn::config(self)
    }
    fn view(&self) -> delta_dyn::control::NetworkView {
        self.params().into()
    }
}

/// Builds a joint of `mfs_e × mfs_de` rules.
pub(crate) fn build(
    type1: bool,
    mfs_e: usize,
    mfs_de: usize,
    cfg: Config<f64>,
) -> PyResult<Box<dyn Joint>> {
    struct Make(bool, Config<f64>);
    impl MfGrid for Make {
        type Output = Result<Box<dyn Joint>, it2fnn::Error>;
        fn build<const I: usize, const J: usize>(self) -> Self::Output {
            Ok(Box::new(if self.0 {
                Slit2fnn::<f64, I, J>::new_type1(self.1)?
            } else {
                Slit2fnn::<f64, I, J>::new(self.1)?
            }))
        }
    }
    with_mf_grid(mfs_e, mfs_de, Make(type1, cfg))
        .and_then(|r| r)
        .map_err(value_error)
}

/// Keyword arguments → (mfs_e, mfs_de, it2fnn config).
fn config(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<(usize, usize, Config<f64>)> {
    config_json(match kwargs {
        Some(d) => dict_to_json(d)?,
        None => serde_json::Value::Object(Default::default()),
    })
}

/// Settings as JSON (the keyword arguments of `Slit2fnn`) → (mfs_e,
/// mfs_de, it2fnn config), validated.
pub(crate) fn config_json(mut v: serde_json::Value) -> PyResult<(usize, usize, Config<f64>)> {
    let obj = v
        .as_object_mut()
        .ok_or_else(|| PyTypeError::new_err("keyword arguments expected"))?;
    let mut take = |k: &str| -> PyResult<usize> {
        match obj.remove(k) {
            None => Ok(2),
            Some(x) => x.as_u64().map(|n| n as usize).ok_or_else(|| {
                value_error(format!(
                    "invalid configuration: `{k}` must be an integer in {}..={}",
                    MF_COUNTS.start(),
                    MF_COUNTS.end()
                ))
            }),
        }
    };
    let (i, j) = (take("mfs_e")?, take("mfs_de")?);
    let cfg: Config<f64> = crate::convert::deserialize(None, v)
        .map_err(|e| value_error(format!("invalid configuration: {e}")))?;
    cfg.validate().map_err(value_error)?;
    Ok((i, j, cfg))
}

macro_rules! joint_class {
    ($name:ident, $py:literal, $type1:expr, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(name = $py, module = "slit2fnn._native")]
        pub(crate) struct $name {
            inner: Box<dyn Joint>,
        }

        impl $name {
            /// What this joint has learned, as a run's `network_end` holds
            /// it (for `membership_curves`).
            pub(crate) fn view(&self) -> delta_dyn::control::NetworkView {
                self.inner.view()
            }

            /// This joint's settings as the three joints of a run's
            /// controller (every joint with the same settings).
            pub(crate) fn controller_spec(&self) -> delta_dyn::control::ControllerSpec {
                let (mfs_e, mfs_de) = self.inner.mfs();
                let n = delta_dyn::control::NetworkConfig {
                    mfs_e,
                    mfs_de,
                    it2fnn: self.inner.config(),
                };
                if $type1 {
                    delta_dyn::control::ControllerSpec::T1fnn(n)
                } else {
                    delta_dyn::control::ControllerSpec::Slit2fnn(n)
                }
            }
        }

        #[pymethods]
        impl $name {
            #[new]
            #[pyo3(signature = (**config))]
            fn new(config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                let (i, j, cfg) = self::config(config)?;
                Ok(Self {
                    inner: build($type1, i, j, cfg)?,
                })
            }

            /// One control step at e (rad), de (rad/s), dt (s): returns
            /// (tau, tau_pd, tau_nn) in N·m, with tau = tau_pd − tau_nn;
            /// `saturated` (the actuator did not apply what it was last
            /// commanded) freezes learning for the step (anti-windup).
            #[pyo3(signature = (e, de, dt, saturated = false))]
            fn step(
                &mut self,
                e: f64,
                de: f64,
                dt: f64,
                saturated: bool,
            ) -> PyResult<(f64, f64, f64)> {
                let o = self.inner.step(e, de, dt, saturated).map_err(value_error)?;
                Ok((o.tau, o.tau_pd, o.tau_nn))
            }

            /// Beside an existing controller whose command is `tau_fb`
            /// (N·m): returns the network's torque tau_nn (apply
            /// tau_fb − tau_nn) and learns from tau_fb; `saturated` (the
            /// actuator did not apply what it was commanded) freezes
            /// learning for the step (anti-windup).
            #[pyo3(signature = (e, de, tau_fb, dt, saturated = false))]
            fn step_feedback(
                &mut self,
                e: f64,
                de: f64,
                tau_fb: f64,
                dt: f64,
                saturated: bool,
            ) -> PyResult<f64> {
                self.inner
                    .step_feedback(
                        it2fnn::Feedback {
                            e,
                            de,
                            tau_fb,
                            saturated,
                        },
                        dt,
                    )
                    .map_err(value_error)
            }

            /// Every layer's output at (e, de), without learning.
            fn forward<'py>(
                &self,
                py: Python<'py>,
                e: f64,
                de: f64,
            ) -> PyResult<Bound<'py, PyDict>> {
                self.inner.forward(py, e, de)
            }

            /// The learned parameters: c and alpha (lower, upper) per input
            /// as arrays, f as an (I, J) array, and q.
            #[getter]
            fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                self.inner.state(py)
            }

            /// Restores parameters from a dict like `state`; validated first,
            /// nothing changes on an error.
            fn load_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
                self.inner.load_state(state)
            }

            /// Stops learning.
            fn freeze(&mut self) {
                self.inner.freeze(true)
            }

            /// Resumes learning.
            fn unfreeze(&mut self) {
                self.inner.freeze(false)
            }

            /// Whether learning is frozen.
            #[getter]
            fn frozen(&self) -> bool {
                self.inner.is_frozen()
            }

            /// Back to the initial network; clears the history and counters.
            fn reset(&mut self) {
                self.inner.reset()
            }

            /// How often each guard acted (a dict of counters).
            #[getter]
            fn guard_counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                from_json(
                    py,
                    &serde_json::to_value(self.inner.stats()).map_err(value_error)?,
                )
            }

            /// Sets the guard counters to zero.
            fn reset_guard_counts(&mut self) {
                self.inner.reset_stats()
            }

            /// MFs per input, (I, J).
            #[getter]
            fn mfs(&self) -> (usize, usize) {
                self.inner.mfs()
            }
        }
    };
}

joint_class!(
    PySlit2fnn,
    "Slit2fnn",
    false,
    "One joint's SLIT2FNN: PD and an interval type-2 FNN in parallel. Keyword arguments: `mfs_e`, `mfs_de` (2..5) and the fields of it2fnn's Config (kp N·m/rad, kd N·m·s/rad, beta N·m/s, delta N·m, c0_e rad, c0_de rad/s, alpha0_ratio, f0 N·m, q0, guards={...})."
);
joint_class!(
    PyT1fnn,
    "T1fnn",
    true,
    "The type-1 counterpart of Slit2fnn (FOU collapsed, the same laws on c and f); same arguments."
);
