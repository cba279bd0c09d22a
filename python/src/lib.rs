//! `tsc._tsc`: the Rust side of the Python package `tsc` (distribution `tsc-worlds`).
//!
//! A [`World`] is a checked `.tw` world; a [`Sim`] runs one episode of it at a time, with its
//! own random stream, as `tsc simulate` does; [`compile`] is `tsc compile` on a world file.
//! The Python package (`tsc/__init__.py`) builds the Gymnasium environment on [`Sim`].
//! Work that takes long (a compile) runs with the GIL released.

use pyo3::create_exception;
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};
use tsc::diag::{Diagnostic, SourceMap};
use tsc::sim::env::Env;
use tsc::sim::{Simulator, State};

mod gym;
mod passes;

use passes::{Compiled, Experience, GymWorld, Source};

create_exception!(
    _tsc,
    DiagnosticError,
    PyValueError,
    "A world or file that does not check: `str(e)` is the diagnostics as `tsc check` renders \
     them; `e.diagnostics` lists them as dicts (code, severity, message, file, line, column, \
     help, notes)."
);

/// The diagnostics as a Python exception: rendered as `tsc check` renders them, and as dicts.
pub(crate) fn diagnostics_error(py: Python<'_>, map: &SourceMap, diags: &[Diagnostic]) -> PyErr {
    let text = tsc::diag::render_plain(map, diags);
    let err = DiagnosticError::new_err(text.trim_end().to_string());
    let list: Vec<String> = diags
        .iter()
        .map(|d| tsc::diag::to_json(map, d).to_string())
        .collect();
    let attach = || -> PyResult<()> {
        let json = py.import("json")?;
        let items = PyList::empty(py);
        for j in &list {
            items.append(json.call_method1("loads", (j,))?)?;
        }
        err.value(py).setattr("diagnostics", items)?;
        Ok(())
    };
    match attach() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A `.tw` world, checked.
#[pyclass(module = "tsc._tsc", frozen)]
struct World {
    sim: Simulator,
    name: String,
}

#[pymethods]
impl World {
    /// Loads and checks the world in file `path`; raises `DiagnosticError` when it does not
    /// check.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<World> {
        match tsc::world::load_path(&path) {
            Ok((w, _)) => Ok(World {
                sim: Simulator::new(w),
                name: path.display().to_string(),
            }),
            Err((map, diags)) => Err(diagnostics_error(py, &map, &diags)),
        }
    }

    /// Checks a world given as text (`name` is the file name its diagnostics give).
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_source(py: Python<'_>, text: &str, name: &str) -> PyResult<World> {
        let mut map = SourceMap::new();
        let id = map.add(name, text);
        match tsc::world::load(&mut map, id) {
            Ok(w) => Ok(World {
                sim: Simulator::new(w),
                name: name.to_string(),
            }),
            Err(diags) => Err(diagnostics_error(py, &map, &diags)),
        }
    }

    /// The file it was read from (or the name given to `from_source`).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The primitives' names, in the action numbering of [`Sim`].
    #[getter]
    fn primitives(&self) -> Vec<String> {
        passes::primitive_names(&self.sim)
    }

    /// The observed variables' names (the `observe` block), in order.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.sim.variables().to_vec()
    }

    /// Per observed variable, its least and greatest possible value (possibly infinite), from
    /// an interval analysis of the world (`tsc::world::bounds`): the `Box` bounds of the
    /// Gymnasium environment.
    #[getter]
    fn observation_bounds(&self) -> Vec<(f64, f64)> {
        tsc::world::bounds::observed_bounds(self.sim.world())
    }

    /// The names of the world's whole state (`agent.x`, `agent.y`, then every slot).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.sim.full_state_names()
    }

    /// Option discovery (the seed paper's Algorithm 1) as `tsc discover --seed SEED` and the
    /// compile run it: per option, a dict of its primitive, the primitive whose becoming
    /// available stops it (`None`: it runs to its end), the runs that ended as it and the
    /// primitive step it was first found at.
    #[pyo3(signature = (seed = 0))]
    fn discover<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyList>> {
        let config = tsc::abstraction::pipeline::CompileConfig::default().discover;
        let sim = &self.sim;
        let found =
            py.allow_threads(|| tsc::discover::discover(sim, &config, &mut tsc::rng::seeded(seed)));
        passes::options_list(py, &self.sim, &found)
    }

    /// Exploration as `tsc explore --seed SEED` runs it (its defaults): `options` (labels
    /// or the dicts of [`World::discover`]; default: discovery's), `episodes` of
    /// `options_per_episode` option runs, up to `batches` batches while the goal is not
    /// reached. [`Experience::save`] writes what `tsc explore -o` writes.
    #[pyo3(signature = (options = None, seed = 0, episodes = 40, options_per_episode = 1000, batches = tsc::abstraction::pipeline::EXPLORE_BATCHES))]
    fn explore(
        &self,
        py: Python<'_>,
        options: Option<&Bound<'_, PyAny>>,
        seed: u64,
        episodes: usize,
        options_per_episode: usize,
        batches: usize,
    ) -> PyResult<Experience> {
        passes::explore(
            py,
            Source::Tw(std::sync::Arc::new(self.sim.clone())),
            &self.name,
            options,
            seed,
            episodes,
            options_per_episode,
            batches,
        )
    }

    /// A simulator of this world: one episode at a time, its own random stream.
    fn simulator(&self) -> Sim {
        Sim {
            sim: self.sim.clone(),
            state: None,
            rng: tsc::rng::seeded(0),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "World({:?}: {} primitives, {} observed variables)",
            self.name,
            self.sim.primitives().len(),
            self.sim.variables().len()
        )
    }
}

/// One run of a world: reset, then primitive steps, as `tsc simulate` runs them.
#[pyclass(module = "tsc._tsc")]
struct Sim {
    sim: Simulator,
    state: Option<State>,
    rng: tsc::rng::Rng,
}

impl Sim {
    fn state(&self) -> PyResult<&State> {
        self.state
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before step()"))
    }

    fn observation(&self, s: &State) -> Vec<f64> {
        let mut obs = Vec::new();
        self.sim.observe(s, &mut obs);
        obs
    }
}

#[pymethods]
impl Sim {
    /// Starts an episode from a reset drawn with a fresh random stream of `seed` (the stream
    /// `tsc simulate --seed` uses); returns the observation.
    fn reset(&mut self, seed: u64) -> Vec<f64> {
        self.rng = tsc::rng::seeded(seed);
        let s = self.sim.reset(&mut self.rng);
        let obs = self.observation(&s);
        self.state = Some(s);
        obs
    }

    /// Runs primitive `action` for one step when it is available (an unavailable one leaves
    /// the state as it is); returns (observation, goal reached, it ran).
    fn step(&mut self, action: usize) -> PyResult<(Vec<f64>, bool, bool)> {
        let n = self.sim.primitives().len();
        if action >= n {
            return Err(PyIndexError::new_err(format!(
                "action {action}: the world has {n} primitives"
            )));
        }
        // In place: a step a call is the hot path.
        let Some(s) = self.state.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before step()"));
        };
        let ran = self.sim.available(s) & (1 << action) != 0;
        if ran {
            self.sim.step(s, action, &mut self.rng);
        }
        let mut obs = Vec::new();
        self.sim.observe(s, &mut obs);
        Ok((obs, self.sim.goal(s), ran))
    }

    /// Runs the option o(`primitive`, `until`) to its end, as `tsc simulate --options` runs
    /// one: `primitive` repeated while it is available, until `until` becomes newly available
    /// (`None`: until it stops), at most `step_cap` steps. Returns (observation, goal reached,
    /// how it ended: `until`, `unavailable`, `once`, `cap` or `cannot-start`, steps).
    #[pyo3(signature = (primitive, until = None, step_cap = tsc::discover::DEFAULT_STEP_CAP))]
    fn run_option(
        &mut self,
        primitive: usize,
        until: Option<usize>,
        step_cap: usize,
    ) -> PyResult<(Vec<f64>, bool, &'static str, usize)> {
        let n = self.sim.primitives().len();
        if let Some(a) = std::iter::once(primitive).chain(until).find(|&a| a >= n) {
            return Err(PyIndexError::new_err(format!(
                "primitive {a}: the world has {n} primitives"
            )));
        }
        let mut s = self.state()?.clone();
        let opt = tsc::discover::Opt::new(primitive, until);
        let run = tsc::discover::execute(&self.sim, opt, &mut s, &mut self.rng, step_cap);
        let obs = self.observation(&s);
        let goal = self.sim.goal(&s);
        self.state = Some(s);
        Ok((obs, goal, run.ended.as_str(), run.steps))
    }

    /// `n` steps of the random policy of [`Sim::random_action`], stopping at the goal or
    /// where no primitive is available; returns the steps run and whether the goal holds.
    fn run_random(&mut self, py: Python<'_>, n: u64) -> PyResult<(u64, bool)> {
        let mut s = self.state()?.clone();
        let (sim, rng) = (&self.sim, &mut self.rng);
        let (steps, goal, s) = py.allow_threads(move || {
            let mut steps = 0;
            while steps < n {
                if sim.goal(&s) {
                    break;
                }
                let av = sim.available(&s);
                if av == 0 {
                    break;
                }
                let k = tsc::rng::below(rng, u64::from(av.count_ones())) as u32;
                sim.step(&mut s, nth_bit(av, k), rng);
                steps += 1;
            }
            let goal = sim.goal(&s);
            (steps, goal, s)
        });
        self.state = Some(s);
        Ok((steps, goal))
    }

    /// Runs `actions` in turn as [`Sim::step`] does, stopping after the step that reaches the
    /// goal; returns the steps' observations (float32, row by row), goal flags and ran flags
    /// (one byte a step each), and the steps run. The batched way to step from Python.
    fn step_many<'py>(&mut self, py: Python<'py>, actions: Vec<usize>) -> PyResult<Batch<'py>> {
        let n = self.sim.primitives().len();
        if let Some(&a) = actions.iter().find(|&&a| a >= n) {
            return Err(PyIndexError::new_err(format!(
                "action {a}: the world has {n} primitives"
            )));
        }
        let mut s = self.state()?.clone();
        let (sim, rng) = (&self.sim, &mut self.rng);
        let (obs, goals, ran, s) = py.allow_threads(move || {
            let k = sim.variables().len();
            let mut obs: Vec<u8> = Vec::with_capacity(actions.len() * k * 4);
            let mut goals = Vec::with_capacity(actions.len());
            let mut ran = Vec::with_capacity(actions.len());
            let mut o = Vec::with_capacity(k);
            for &a in &actions {
                let runs = sim.available(&s) & (1 << a) != 0;
                if runs {
                    sim.step(&mut s, a, rng);
                }
                sim.observe(&s, &mut o);
                for &x in &o {
                    obs.extend_from_slice(&(x as f32).to_ne_bytes());
                }
                let g = sim.goal(&s);
                goals.push(u8::from(g));
                ran.push(u8::from(runs));
                if g {
                    break;
                }
            }
            (obs, goals, ran, s)
        });
        self.state = Some(s);
        let steps = goals.len();
        Ok((
            PyBytes::new(py, &obs),
            PyBytes::new(py, &goals),
            PyBytes::new(py, &ran),
            steps,
        ))
    }

    /// The available primitives, as a bit mask (bit i: primitive i).
    fn available(&self) -> PyResult<u64> {
        Ok(self.sim.available(self.state()?))
    }

    /// A primitive chosen uniformly among the available ones from this run's random stream,
    /// as `tsc simulate --policy random` chooses (`None` when none is available).
    fn random_action(&mut self) -> PyResult<Option<usize>> {
        let av = self.sim.available(self.state()?);
        if av == 0 {
            return Ok(None);
        }
        let k = tsc::rng::below(&mut self.rng, u64::from(av.count_ones())) as u32;
        Ok(Some(nth_bit(av, k)))
    }

    /// The observation of the current state.
    fn observe(&self) -> PyResult<Vec<f64>> {
        Ok(self.observation(self.state()?))
    }

    /// Whether the world's goal holds.
    fn goal(&self) -> PyResult<bool> {
        Ok(self.sim.goal(self.state()?))
    }

    /// The world's whole state (the names of `World.state_names`).
    fn full_state(&self) -> PyResult<Vec<f64>> {
        let mut v = Vec::new();
        self.sim.full_state(self.state()?, &mut v);
        Ok(v)
    }

    /// The current state drawn as `tsc render` draws it: (height, width, RGBA bytes).
    fn render_rgba<'py>(&self, py: Python<'py>) -> PyResult<(u32, u32, Bound<'py, PyBytes>)> {
        let s = self.state()?;
        let layers = tsc::render::Layers::default();
        let svg = tsc::render::map_svg(&self.sim, s, &layers);
        let (h, w, data) = tsc::render::rgba(&svg).map_err(PyRuntimeError::new_err)?;
        Ok((h, w, PyBytes::new(py, &data)))
    }
}

/// What [`Sim::step_many`] returns: observations (float32 bytes), goal flags, ran flags, steps.
type Batch<'py> = (
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    usize,
);

/// The index of the `k`-th set bit of `set` (0-based).
fn nth_bit(set: tsc::sim::env::PrimSet, k: u32) -> usize {
    let mut left = set;
    for _ in 0..k {
        left &= left - 1;
    }
    left.trailing_zeros() as usize
}

/// `tsc compile`: of a world file (a path), a `World`, a `GymWorld`, or an `Experience`
/// (compiled in `world` when given, else in the world it was gathered in; `seed` defaults to
/// the experience's). A `Compiled`: the domain and problem byte for byte as `tsc compile`
/// writes them, with what was learned; it reads as a mapping too (`c["domain"]`). Raises
/// `DiagnosticError` when a world file does not check, `RuntimeError` when it does not
/// compile (the message says why).
#[pyfunction]
#[pyo3(signature = (source, seed = None, world = None))]
fn compile(
    py: Python<'_>,
    source: &Bound<'_, PyAny>,
    seed: Option<u64>,
    world: Option<&Bound<'_, PyAny>>,
) -> PyResult<Compiled> {
    if let Ok(exp) = source.downcast::<Experience>() {
        let w = world.map(|w| world_source(py, w)).transpose()?;
        return passes::compile_experience(py, &exp.borrow(), w, seed);
    }
    if world.is_some() {
        return Err(PyValueError::new_err(
            "world= goes with an experience: tsc.compile(experience, world=...)",
        ));
    }
    let (src, name) = world_source(py, source)?;
    passes::compile(py, src, &name, seed.unwrap_or(0), None)
}

/// A world given from Python: a path to a `.tw` file, a `World` or a `GymWorld`.
fn world_source(py: Python<'_>, w: &Bound<'_, PyAny>) -> PyResult<(Source, String)> {
    if let Ok(g) = w.downcast::<GymWorld>() {
        return Ok(passes::gym_source(&g.borrow()));
    }
    if let Ok(tw) = w.downcast::<World>() {
        let tw = tw.borrow();
        return Ok((
            Source::Tw(std::sync::Arc::new(tw.sim.clone())),
            tw.name.clone(),
        ));
    }
    let path: std::path::PathBuf = w.extract().map_err(|_| {
        PyValueError::new_err(
            "a world is a path to a .tw file, a tsc.World or a tsc.GymWorld (a gymnasium.Env goes through tsc.GymWorld(env, goal=...))",
        )
    })?;
    match tsc::world::load_path(&path) {
        Ok((w, _)) => Ok((
            Source::Tw(std::sync::Arc::new(Simulator::new(w))),
            path.display().to_string(),
        )),
        Err((map, diags)) => Err(diagnostics_error(py, &map, &diags)),
    }
}

/// `tsc plan PATH --format json` as a dict: compile (refining `refine` rounds), plan with the
/// bundled planner, run the policy's options in the world `rollouts` times; the same keys and
/// values as the command prints (the seconds aside). Raises `DiagnosticError` when the world
/// does not check, `RuntimeError` when it does not compile or ground.
#[pyfunction]
#[pyo3(signature = (path, seed = 0, rollouts = tsc::cli::plan::ROLLOUTS, refine = tsc::cli::plan::REFINE, time_limit = 60.0, max_options = 200))]
fn plan(
    py: Python<'_>,
    path: std::path::PathBuf,
    seed: u64,
    rollouts: usize,
    refine: usize,
    time_limit: f64,
    max_options: usize,
) -> PyResult<PyObject> {
    check_time_limit(time_limit)?;
    let (world, _) = match tsc::world::load_path(&path) {
        Ok(x) => x,
        Err((map, diags)) => return Err(diagnostics_error(py, &map, &diags)),
    };
    let name = path.display().to_string();
    let summary = py.allow_threads(|| -> Result<String, String> {
        let t0 = std::time::Instant::now();
        let rcfg = tsc::refine::RefineConfig {
            rounds: refine,
            ..tsc::refine::RefineConfig::default()
        };
        let run_cfg = tsc::refine::RunConfig {
            rollouts,
            seed,
            time_limit,
            max_options,
            emit_policy: false,
        };
        let refining = (refine > 0).then_some(tsc::cli::compile::Refining {
            refine: &rcfg,
            run: &run_cfg,
        });
        let loaded = tsc::cli::compile::compile_loaded(
            Simulator::new(world),
            &name,
            seed,
            None,
            tsc::abstraction::naming::Style::Readable,
            refining,
            &|_, _, _| {},
        )
        .map_err(|b| match b.1 {
            tsc::refine::RefineError::Compile(e) => format!("{name}: {e}"),
            tsc::refine::RefineError::Ground(..) => {
                format!("{name}: the compiled domain does not ground (a bug of tsc)")
            }
        })?;
        let compile_s = t0.elapsed().as_secs_f64();
        let task = tsc::refine::ground(&loaded.compiled)
            .map_err(|_| format!("{name}: the compiled domain does not ground (a bug of tsc)"))?;
        let cfg = tsc::refine::RunConfig {
            time_limit: (time_limit - loaded.planning_s).max(0.0),
            ..run_cfg.clone()
        };
        let run = tsc::refine::run_in_world(
            &loaded.sim,
            &loaded.compiled,
            &task,
            &cfg,
            &mut |_, _| {},
            &mut |_, _| {},
        );
        Ok(tsc::cli::plan_world::summary_json(&name, &loaded, &run, &task, compile_s).to_string())
    });
    let text = summary.map_err(PyRuntimeError::new_err)?;
    let json = py.import("json")?;
    Ok(json.call_method1("loads", (text,))?.unbind())
}

/// A `time_limit` argument: a positive number of seconds.
pub(crate) fn check_time_limit(time_limit: f64) -> PyResult<()> {
    if time_limit.is_finite() && time_limit > 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "time_limit {time_limit}: a positive number of seconds"
        )))
    }
}

/// The version of tsc this package was built from.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _tsc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<World>()?;
    m.add_class::<Sim>()?;
    m.add_class::<Experience>()?;
    m.add_class::<Compiled>()?;
    m.add_class::<GymWorld>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("DiagnosticError", m.py().get_type::<DiagnosticError>())?;
    Ok(())
}
