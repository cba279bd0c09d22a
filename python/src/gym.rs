//! A user's own Gymnasium environment behind tsc's [`Env`]: the paper's pipeline (discovery,
//! exploration, abstraction, planning, rollouts) on a world that is not written in `.tw`.
//!
//! The contract: a `Discrete` action space (the primitives), an observation that flattens to
//! a fixed number of floats, the available primitives as `info[mask_key]` (after `reset` and
//! after every `step`; non-zero entries are available), and the goal as a Python callable on
//! an observation. An episode that terminates or is truncated leaves nothing available.
//!
//! A Python environment holds one state and cannot go back to an earlier one, so only the
//! passes that run forward from resets use it: discovery, uniform exploration, the compile and
//! the rollouts. (Novelty-seeking exploration and refinement return to recorded states; they
//! are not run here.) Every state the adapter hands out carries a number, and a step from any
//! state but the environment's current one is an error rather than a silent wrong answer.
//!
//! Python errors raised by the environment or the goal are kept (the first one) and every
//! state after one has nothing available, so the pass ends at once; the caller raises it.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use tsc::rng::Rng;
use tsc::sim::env::{Env, PrimSet, PrimitiveInfo};

/// A state of the wrapped environment, as the passes see it.
#[derive(Clone, Debug)]
pub struct GymState {
    obs: Vec<f64>,
    avail: PrimSet,
    goal: bool,
    /// Which state of the environment this is (the adapter numbers them).
    id: u64,
}

impl PartialEq for GymState {
    /// Two states are the same when they look the same (the number aside).
    fn eq(&self, other: &Self) -> bool {
        self.obs == other.obs && self.avail == other.avail && self.goal == other.goal
    }
}

/// A Gymnasium environment and its goal, as a tsc world.
pub struct GymEnv {
    env: Py<PyAny>,
    goal: Py<PyAny>,
    mask_key: String,
    prims: Vec<PrimitiveInfo>,
    vars: Vec<String>,
    /// The number of the environment's current state; the next number to give.
    current: AtomicU64,
    next: AtomicU64,
    error: Mutex<Option<PyErr>>,
}

/// The flattened float64 values of an observation or a mask.
fn floats(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float64")?;
    np.call_method("asarray", (x,), Some(&kw))?
        .call_method0("ravel")?
        .call_method0("tolist")?
        .extract()
}

impl GymEnv {
    /// Wraps `env`: `primitives` names its actions (default `a0`, `a1`, …; the number from
    /// `env.action_space.n`), `variables` its observation's entries (default `x0`, …; the
    /// number from a reset), `once` the primitives that act once (an option of one lasts one
    /// step), `reverse` pairs of primitives that undo each other.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        py: Python<'_>,
        env: Py<PyAny>,
        goal: Py<PyAny>,
        primitives: Option<Vec<String>>,
        variables: Option<Vec<String>>,
        once: Vec<String>,
        reverse: Vec<(String, String)>,
        mask_key: String,
        seed: u64,
    ) -> PyResult<GymEnv> {
        let e = env.bind(py);
        if !goal.bind(py).is_callable() {
            return Err(PyValueError::new_err(
                "goal: a callable taking an observation and returning whether the goal holds",
            ));
        }
        let space = e.getattr("action_space")?;
        let n: usize = space.getattr("n").and_then(|n| n.extract()).map_err(|_| {
            PyValueError::new_err(
                "the environment's action space is not Discrete: tsc needs discrete primitives",
            )
        })?;
        if n == 0 || n > 64 {
            return Err(PyValueError::new_err(format!(
                "the environment has {n} actions; tsc takes 1 to 64 primitives"
            )));
        }
        let names = match primitives {
            Some(p) if p.len() != n => {
                return Err(PyValueError::new_err(format!(
                    "primitives: {} names for {n} actions",
                    p.len()
                )))
            }
            Some(p) => p,
            None => (0..n).map(|i| format!("a{i}")).collect(),
        };
        for (i, a) in names.iter().enumerate() {
            let ok = !a.is_empty()
                && a.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !a.contains("_until_");
            if !ok || names[..i].contains(a) {
                return Err(PyValueError::new_err(format!(
                    "primitive name {a:?}: names are distinct, of letters, digits and `_`, without `_until_`"
                )));
            }
        }
        let index = |a: &str, what: &str| {
            names.iter().position(|n| n == a).ok_or_else(|| {
                PyValueError::new_err(format!("{what}: {a:?} is not one of the primitives"))
            })
        };
        let mut prims: Vec<PrimitiveInfo> = names
            .iter()
            .map(|n| PrimitiveInfo {
                name: n.clone(),
                reverse: None,
                once: false,
            })
            .collect();
        for a in &once {
            prims[index(a, "once")?].once = true;
        }
        for (a, b) in &reverse {
            let (i, j) = (index(a, "reverse")?, index(b, "reverse")?);
            prims[i].reverse = Some(j);
            prims[j].reverse = Some(i);
        }
        // One reset tells the observation's size and checks the mask is there.
        let kw = PyDict::new(py);
        kw.set_item("seed", seed)?;
        let out = e.call_method("reset", (), Some(&kw))?;
        let (obs, info) = out.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?;
        let k = floats(py, &obs)?.len();
        mask_of(py, &info, &mask_key, n)?;
        let vars = match variables {
            Some(v) if v.len() != k => {
                return Err(PyValueError::new_err(format!(
                    "variables: {} names for an observation of {k} values",
                    v.len()
                )))
            }
            Some(v) => v,
            None => (0..k).map(|i| format!("x{i}")).collect(),
        };
        Ok(GymEnv {
            env,
            goal,
            mask_key,
            prims,
            vars,
            current: AtomicU64::new(0),
            next: AtomicU64::new(1),
            error: Mutex::new(None),
        })
    }

    /// The first Python error a pass met, taken out.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    fn failed(&self) -> bool {
        self.error.lock().map_or(true, |e| e.is_some())
    }

    fn fail(&self, err: PyErr) {
        if let Ok(mut e) = self.error.lock() {
            e.get_or_insert(err);
        }
    }

    /// A state with nothing available (after an error).
    fn dead(&self) -> GymState {
        GymState {
            obs: vec![0.0; self.vars.len()],
            avail: 0,
            goal: false,
            id: u64::MAX,
        }
    }

    fn numbered(&self, obs: Vec<f64>, avail: PrimSet, goal: bool) -> GymState {
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        self.current.store(id, Ordering::Relaxed);
        GymState {
            obs,
            avail,
            goal,
            id,
        }
    }

    /// The observation as a checked vector, and the goal on it.
    fn read(&self, py: Python<'_>, obs: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, bool)> {
        let v = floats(py, obs)?;
        if v.len() != self.vars.len() {
            return Err(PyValueError::new_err(format!(
                "the environment gave an observation of {} values, then one of {}",
                self.vars.len(),
                v.len()
            )));
        }
        let goal = self.goal_on(py, &v)?;
        Ok((v, goal))
    }

    fn goal_on(&self, py: Python<'_>, obs: &[f64]) -> PyResult<bool> {
        let np = py.import("numpy")?;
        let arr = np.call_method1("array", (obs.to_vec(),))?;
        self.goal.bind(py).call1((arr,))?.is_truthy()
    }
}

/// The available primitives in `info[key]`, as bits.
fn mask_of(py: Python<'_>, info: &Bound<'_, PyAny>, key: &str, n: usize) -> PyResult<PrimSet> {
    let m = info.get_item(key).map_err(|_| {
        PyValueError::new_err(format!(
            "the environment's info has no {key:?}: tsc needs the available primitives as a mask there (after reset and after every step)"
        ))
    })?;
    let v = floats(py, &m)?;
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "info[{key:?}] has {} entries for {n} actions",
            v.len()
        )));
    }
    Ok(v.iter()
        .enumerate()
        .filter(|(_, &x)| x != 0.0)
        .fold(0, |m, (i, _)| m | (1 << i)))
}

impl Env for GymEnv {
    type State = GymState;

    fn primitives(&self) -> &[PrimitiveInfo] {
        &self.prims
    }

    fn variables(&self) -> &[String] {
        &self.vars
    }

    /// `env.reset(seed=…)`, the seed drawn from `rng`: the same stream, the same episodes.
    fn reset(&self, rng: &mut Rng) -> GymState {
        let seed = tsc::rng::below(rng, 1 << 31);
        if self.failed() {
            return self.dead();
        }
        let got = Python::with_gil(|py| -> PyResult<GymState> {
            let kw = PyDict::new(py);
            kw.set_item("seed", seed)?;
            let out = self.env.bind(py).call_method("reset", (), Some(&kw))?;
            let (obs, info) = out.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?;
            let (v, goal) = self.read(py, &obs)?;
            let avail = mask_of(py, &info, &self.mask_key, self.prims.len())?;
            Ok(self.numbered(v, avail, goal))
        });
        got.unwrap_or_else(|e| {
            self.fail(e);
            self.dead()
        })
    }

    fn available(&self, s: &GymState) -> PrimSet {
        s.avail
    }

    fn step(&self, s: &mut GymState, p: usize, _rng: &mut Rng) {
        if self.failed() {
            *s = self.dead();
            return;
        }
        if s.id != self.current.load(Ordering::Relaxed) {
            self.fail(pyo3::exceptions::PyRuntimeError::new_err(
                "a pass stepped an earlier state of the environment: a Python environment cannot go back (a bug of tsc)",
            ));
            *s = self.dead();
            return;
        }
        let got = Python::with_gil(|py| -> PyResult<GymState> {
            let out = self.env.bind(py).call_method1("step", (p,))?;
            let t = out.downcast::<PyTuple>()?;
            if t.len() != 5 {
                return Err(PyValueError::new_err(
                    "env.step gave no (observation, reward, terminated, truncated, info)",
                ));
            }
            let (v, goal) = self.read(py, &t.get_item(0)?)?;
            let ended = t.get_item(2)?.is_truthy()? || t.get_item(3)?.is_truthy()?;
            let avail = if ended {
                0
            } else {
                mask_of(py, &t.get_item(4)?, &self.mask_key, self.prims.len())?
            };
            Ok(self.numbered(v, avail, goal))
        });
        *s = got.unwrap_or_else(|e| {
            self.fail(e);
            self.dead()
        });
    }

    fn observe(&self, s: &GymState, out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(&s.obs);
    }

    fn goal(&self, s: &GymState) -> bool {
        s.goal
    }

    fn goal_of_observation(&self, obs: &[f64]) -> Option<bool> {
        if self.failed() {
            return None;
        }
        match Python::with_gil(|py| self.goal_on(py, obs)) {
            Ok(g) => Some(g),
            Err(e) => {
                self.fail(e);
                None
            }
        }
    }
}
