//! A run's samples as numpy arrays over time, for `simulate`'s result:
//! the run writes each sample's values straight into the columns of one
//! block (reserved for the whole run), which becomes one numpy array
//! without a copy, each result array a view of it.

use crate::convert::value_error;
use delta_dyn::Error;
use delta_dyn::sim::{Sample, Sink};
use numpy::IntoPyArray;
use numpy::ndarray::Array1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice};

/// The arrays of three values a step, in the order `record` fills them:
/// the sample's vectors.
const VECTORS: [&str; 9] = [
    "q", "q_ref", "qd", "qd_ref", "x", "x_ref", "tau", "tau_pd", "tau_nn",
];

/// The learning state's arrays, a value a joint (NaN while no network
/// runs): `q`, the largest `c` of the error's MFs, the smallest and the
/// largest consequent, the guards' total.
const LEARNING: [&str; 5] = [
    "learning_q",
    "learning_c_e_max",
    "learning_f_min",
    "learning_f_max",
    "learning_guards",
];

/// Arrays above this size are checked against the memory the system has
/// available before they are made: 256 MiB (about 760,000 steps).
const ASK_ABOVE_BYTES: u128 = 256 << 20;

/// Columns a row: `t`, `payload`, then three a step for each vector and
/// each learning value.
const WIDTH: usize = 2 + 3 * (VECTORS.len() + LEARNING.len());

/// A sink that keeps the values `simulate` returns, in columns of one
/// block: `t`, `payload`, then each of `VECTORS` and `LEARNING` (three
/// values a row), each column `cap` rows long.
///
/// One block, not a vector a column: freed, a block of a run's size raises
/// the allocator's thresholds (glibc's grow with the largest block freed)
/// so the next run's block comes from memory the process already holds,
/// where sixteen columns of 64–190 kB each were handed back to the system
/// and faulted in again on every call (600 page faults a sim-1 run).
pub(crate) struct Columns {
    cap: usize,
    len: usize,
    block: Vec<f64>,
}

impl Columns {
    /// Columns for a run of `steps` control steps, or the error saying
    /// what they would take when that is more memory than the system has
    /// available (or than it can allocate): an estimate before the run,
    /// never an abort in its middle.
    pub(crate) fn for_run(steps: usize) -> Result<Self, String> {
        let cap = steps.max(1);
        let bytes = (WIDTH * 8) as u128 * cap as u128;
        let too_much = |have: String| {
            format!(
                "keeping the arrays of {steps} control steps would take about {:.1} GB{have}: shorten `duration`, lengthen `dt`, or write an MCAP log (`mcap=`) of a shorter run",
                bytes as f64 / 1e9
            )
        };
        // The system is asked (a read of /proc/meminfo) only for arrays
        // large enough to matter: a paper-length run's 2.8 MB is not worth
        // a file read on every call, and the allocation below still
        // refuses what cannot be had.
        if bytes > ASK_ABOVE_BYTES
            && let Some(free) = delta_files::available_memory()
            && bytes > free as u128
        {
            return Err(too_much(format!(
                ", and {:.1} GB of memory is available",
                free as f64 / 1e9
            )));
        }
        let mut block = Vec::new();
        block
            .try_reserve_exact(WIDTH * cap)
            .map_err(|_| too_much(", more than can be allocated".into()))?;
        block.resize(WIDTH * cap, 0.0);
        Ok(Self { cap, len: 0, block })
    }

    /// Where column `k` (0 `t`, 1 `payload`, then three-wide ones) starts.
    fn start(&self, k: usize) -> usize {
        if k < 2 {
            k * self.cap
        } else {
            (2 + 3 * (k - 2)) * self.cap
        }
    }

    /// Twice the rows, the values kept (a run longer than announced).
    fn grow(&mut self) {
        let mut bigger = Self {
            cap: 2 * self.cap.max(1),
            len: self.len,
            block: vec![0.0; WIDTH * 2 * self.cap.max(1)],
        };
        for k in 0..2 + VECTORS.len() + LEARNING.len() {
            let w = if k < 2 { 1 } else { 3 };
            let (from, to) = (self.start(k), bigger.start(k));
            bigger.block[to..to + w * self.len]
                .copy_from_slice(&self.block[from..from + w * self.len]);
        }
        *self = bigger;
    }

    /// Sets the arrays in `d`: `t` (N,), `q`, `q_ref`, `qd`, `qd_ref`, `x`,
    /// `x_ref`, `tau`, `tau_pd`, `tau_nn` (N, 3), `payload` (N,), and the
    /// learning state's `learning_*` (N, 3; NaN while no network runs):
    /// views of one numpy array, which owns the block.
    pub(crate) fn into_arrays<'py>(self, py: Python<'py>, d: &Bound<'py, PyDict>) -> PyResult<()> {
        let n = self.len;
        let starts: Vec<usize> = (0..2 + VECTORS.len() + LEARNING.len())
            .map(|k| self.start(k))
            .collect();
        let block = Array1::from_vec(self.block).into_pyarray(py).into_any();
        let view = |k: usize, w: usize| -> PyResult<Bound<'py, PyAny>> {
            let from = isize::try_from(starts[k]).map_err(value_error)?;
            let to = isize::try_from(starts[k] + w * n).map_err(value_error)?;
            let flat = block.get_item(PySlice::new(py, from, to, 1))?;
            if w == 1 {
                Ok(flat)
            } else {
                flat.call_method1("reshape", ((n, w),))
            }
        };
        d.set_item("t", view(0, 1)?)?;
        d.set_item("payload", view(1, 1)?)?;
        for (i, key) in VECTORS.iter().chain(&LEARNING).enumerate() {
            d.set_item(*key, view(2 + i, 3)?)?;
        }
        Ok(())
    }
}

impl Sink for Columns {
    // Written out, not looped over `VECTORS` and `LEARNING`: the run calls
    // it every step, and the tables' functions would be calls through
    // pointers.
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        if self.len == self.cap {
            self.grow();
        }
        let (cap, i) = (self.cap, self.len);
        let b = &mut self.block;
        b[i] = s.t;
        b[cap + i] = s.payload_kg;
        let mut at = 2 * cap + 3 * i;
        for v in [
            &s.q, &s.q_ref, &s.qd, &s.qd_ref, &s.x, &s.x_ref, &s.tau, &s.tau_pd, &s.tau_nn,
        ] {
            b[at..at + 3].copy_from_slice(v.as_slice());
            at += 3 * cap;
        }
        let learned = |f: fn(&delta_dyn::control::JointLearning) -> f64| match &s.learning {
            Some(l) => l.each_ref().map(f),
            None => [f64::NAN; 3],
        };
        for v in [
            learned(|j| j.q),
            learned(|j| j.c_e[1]),
            learned(|j| j.f[0]),
            learned(|j| j.f[1]),
            learned(|j| j.guards.total() as f64),
        ] {
            b[at..at + 3].copy_from_slice(&v);
            at += 3 * cap;
        }
        self.len += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use delta_dyn::Vector3;

    fn sample(i: usize) -> Sample {
        let v = |k: usize| Vector3::from_fn(|j, _| (100 * i + 10 * k + j) as f64);
        Sample {
            t: i as f64,
            q: v(0),
            q_ref: v(1),
            qd: v(2),
            qd_ref: v(3),
            x: v(4),
            x_ref: v(5),
            tau: v(6),
            tau_pd: v(7),
            tau_nn: v(8),
            payload_kg: -(i as f64),
            controller: 0,
            learning: None,
            actuator: Default::default(),
        }
    }

    /// Every value lands in its column's row, also past the announced
    /// length (the block grows, the rows before kept).
    #[test]
    fn each_value_lands_in_its_column_and_row() {
        let mut c = Columns::for_run(2).unwrap();
        for i in 0..7 {
            c.record(&sample(i)).unwrap();
        }
        assert_eq!(c.len, 7);
        for i in 0..7 {
            assert_eq!(c.block[c.start(0) + i], i as f64);
            assert_eq!(c.block[c.start(1) + i], -(i as f64));
            for k in 0..VECTORS.len() {
                for j in 0..3 {
                    let want = (100 * i + 10 * k + j) as f64;
                    assert_eq!(c.block[c.start(2 + k) + 3 * i + j], want, "{}", VECTORS[k]);
                }
            }
            for k in 0..LEARNING.len() {
                let at = c.start(2 + VECTORS.len() + k) + 3 * i;
                assert!(c.block[at..at + 3].iter().all(|v| v.is_nan()));
            }
        }
    }
}
