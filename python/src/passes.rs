//! The compiler's passes from Python, on a `.tw` world or on a user's Gymnasium environment
//! ([`GymWorld`]): discovery, exploration (an [`Experience`], as `tsc explore` writes it and
//! as data frames), the compile (a [`Compiled`]), and planning with the policy's options run
//! in the world. Each pass runs with the GIL released.

use crate::gym::GymEnv;
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;
use tsc::abstraction::naming::{Generic, Style, WorldNames};
use tsc::abstraction::pipeline::{self, CompileConfig, Strategy};
use tsc::discover::{DiscoverConfig, Opt};
use tsc::explore::ExploreConfig;
use tsc::sim::env::Env;
use tsc::sim::Simulator;

/// Where an experience or a model came from: a `.tw` world or a Python environment.
#[derive(Clone)]
pub enum Source {
    /// A checked `.tw` world.
    Tw(Arc<Simulator>),
    /// A Gymnasium environment.
    Gym(Arc<GymEnv>),
}

/// Runs `$body` with `$env` bound to the source's world, whichever kind it is.
macro_rules! with_env {
    ($source:expr, $env:ident => $body:expr) => {
        match $source {
            Source::Tw(sim) => {
                let $env = &**sim;
                $body
            }
            Source::Gym(g) => {
                let $env = &**g;
                $body
            }
        }
    };
}

impl Source {
    /// The first Python error the environment raised during a pass, as the pass's error.
    fn check(&self) -> PyResult<()> {
        match self {
            Source::Tw(_) => Ok(()),
            Source::Gym(g) => g.take_error().map_or(Ok(()), Err),
        }
    }
}

/// The options as dicts, as `World.discover` gives them.
pub fn options_list<'py, E: Env>(
    py: Python<'py>,
    env: &E,
    found: &tsc::discover::Discovery,
) -> PyResult<Bound<'py, PyList>> {
    let prims = env.primitives();
    let out = PyList::empty(py);
    for f in &found.options {
        let d = PyDict::new(py);
        d.set_item("primitive", &prims[f.opt.primitive].name)?;
        d.set_item("until", f.opt.until.map(|u| prims[u].name.clone()))?;
        d.set_item("found", f.found)?;
        d.set_item("first_step", f.first_step)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The primitives' names of a world, in the action numbering.
pub fn primitive_names<E: Env>(env: &E) -> Vec<String> {
    env.primitives().iter().map(|p| p.name.clone()).collect()
}

/// Options given from Python: labels (`(go_left, go_up)`, `go_left_until_go_up`) or dicts
/// with `primitive` and `until` (as discovery gives them).
fn read_options<E: Env>(env: &E, given: &Bound<'_, PyAny>) -> PyResult<Vec<Opt>> {
    let prims = env.primitives();
    let mut out = Vec::new();
    for item in given.try_iter()? {
        let item = item?;
        let (p, t): (String, Option<String>) = if let Ok(text) = item.extract::<String>() {
            match tsc::discover::split_label(&text) {
                Some((p, t)) => (p.to_string(), t.map(str::to_string)),
                None => {
                    return Err(PyValueError::new_err(format!(
                        "option {text:?}: neither `(p, t)`, `(p, {{}})` nor `p_until_t`"
                    )))
                }
            }
        } else {
            let p = item.get_item("primitive")?.extract()?;
            let t = item.get_item("until")?.extract()?;
            (p, t)
        };
        let opt = Opt::from_names(prims, &p, t.as_deref())
            .map_err(|e| PyValueError::new_err(format!("option: {e}")))?;
        if !out.contains(&opt) {
            out.push(opt);
        }
    }
    if out.is_empty() {
        return Err(PyValueError::new_err("no options to explore with"));
    }
    if out.len() > tsc::explore::MAX_OPTIONS {
        return Err(PyValueError::new_err(format!(
            "{} options, an experience holds at most {}",
            out.len(),
            tsc::explore::MAX_OPTIONS
        )));
    }
    Ok(out)
}

/// Exploration as `tsc explore` runs it (its defaults), or, on a Python environment, uniform
/// exploration only (novelty-seeking returns to recorded states, which a Python environment
/// cannot).
#[allow(clippy::too_many_arguments)]
pub fn explore(
    py: Python<'_>,
    source: Source,
    name: &str,
    options: Option<&Bound<'_, PyAny>>,
    seed: u64,
    episodes: usize,
    options_per_episode: usize,
    batches: usize,
) -> PyResult<Experience> {
    if episodes == 0 || options_per_episode == 0 {
        return Err(PyValueError::new_err(
            "episodes and options_per_episode: at least 1",
        ));
    }
    let given = with_env!(&source, env => options.map(|o| read_options(env, o)).transpose())?;
    let strategy = match source {
        Source::Tw(_) => Strategy::Auto,
        Source::Gym(_) => Strategy::Uniform,
    };
    let config = ExploreConfig {
        episodes,
        options_per_episode,
        ..ExploreConfig::default()
    };
    let found = py.allow_threads(|| {
        with_env!(&source, env => {
            let opts = match given {
                Some(o) => o,
                None => tsc::discover::discover(env, &DiscoverConfig::default(), &mut tsc::rng::seeded(seed)).opts(),
            };
            if opts.is_empty() || opts.len() > tsc::explore::MAX_OPTIONS {
                return Err(opts.len());
            }
            let (mut exp, _) = pipeline::explore_by(env, &opts, &config, batches.max(1), strategy, seed);
            exp.world = name.to_string();
            exp.seed = seed;
            Ok(exp)
        })
    });
    source.check()?;
    match found {
        Ok(exp) => Ok(Experience {
            exp,
            source: Some((source, name.to_string())),
        }),
        Err(0) => Err(PyRuntimeError::new_err(format!(
            "{name}: discovery found no options"
        ))),
        Err(n) => Err(PyRuntimeError::new_err(format!(
            "{name}: {n} options found, an experience holds at most {}",
            tsc::explore::MAX_OPTIONS
        ))),
    }
}

/// The compile of `source` (from `experience` when given), as `tsc compile` runs it on a
/// `.tw` world; a Python environment's symbols get generic names and its exploration is
/// uniform.
pub fn compile(
    py: Python<'_>,
    source: Source,
    name: &str,
    seed: u64,
    experience: Option<tsc::explore::Experience>,
) -> PyResult<Compiled> {
    let result = py.allow_threads(|| match &source {
        Source::Tw(sim) => {
            let sim = &**sim;
            let names = WorldNames::new(sim.world());
            let config = CompileConfig {
                style: Style::Readable,
                ..Default::default()
            };
            pipeline::compile(sim, name, &names, &config, seed, experience, &|_, _, _| {})
        }
        Source::Gym(g) => {
            let config = CompileConfig {
                style: Style::Readable,
                strategy: Strategy::Uniform,
                ..Default::default()
            };
            pipeline::compile(
                &**g,
                name,
                &Generic,
                &config,
                seed,
                experience,
                &|_, _, _| {},
            )
        }
    });
    source.check()?;
    match result {
        Ok(c) => Ok(Compiled {
            c,
            source,
            name: name.to_string(),
            seed,
        }),
        Err(e) => Err(PyRuntimeError::new_err(format!("{name}: {e}"))),
    }
}

/// What exploration gathered: the experience `tsc explore` writes, readable as data frames.
#[pyclass(module = "tsc._tsc", frozen)]
pub struct Experience {
    pub exp: tsc::explore::Experience,
    /// The world it was gathered in, and its name (`None`: read from a directory).
    pub source: Option<(Source, String)>,
}

/// A column of reals, bits or whole numbers.
enum Column {
    Reals(Vec<f64>),
    Ints(Vec<i64>),
    Text(Vec<String>),
}

impl Experience {
    fn table(&self, which: &str) -> PyResult<Vec<(String, Column)>> {
        let exp = &self.exp;
        let [tn, inn, sn] = tsc::explore::io::column_names(exp);
        let k = exp.variables.len();
        let n_opts = exp.options.len();
        let bits = |set: u64, o: usize| i64::from(o < 64 && set >> o & 1 == 1);
        let mut cols: Vec<Column> = Vec::new();
        let names = match which {
            "transitions" => {
                let t = &exp.transitions;
                let idents: Vec<String> = exp
                    .options
                    .iter()
                    .map(|l| tsc::explore::io::option_ident(l))
                    .collect();
                cols.push(Column::Ints(t.iter().map(|r| r.episode.into()).collect()));
                cols.push(Column::Ints(t.iter().map(|r| r.step.into()).collect()));
                cols.push(Column::Ints(t.iter().map(|r| r.option as i64).collect()));
                cols.push(Column::Text(
                    t.iter().map(|r| idents[r.option].clone()).collect(),
                ));
                cols.push(Column::Reals(t.iter().map(|r| r.reward).collect()));
                cols.push(Column::Ints(t.iter().map(|r| i64::from(r.goal)).collect()));
                for v in 0..k {
                    cols.push(Column::Reals(t.iter().map(|r| r.state[v]).collect()));
                }
                for v in 0..k {
                    cols.push(Column::Reals(t.iter().map(|r| r.next_state[v]).collect()));
                }
                for v in 0..k {
                    cols.push(Column::Ints(
                        t.iter()
                            .map(|r| i64::from(r.mask.get(v).copied().unwrap_or(false)))
                            .collect(),
                    ));
                }
                for o in 0..n_opts {
                    cols.push(Column::Ints(
                        t.iter().map(|r| bits(r.next_can_start, o)).collect(),
                    ));
                }
                tn
            }
            "initiation" => {
                let t = &exp.initiation;
                cols.push(Column::Ints(t.iter().map(|r| r.episode.into()).collect()));
                cols.push(Column::Ints(t.iter().map(|r| r.step.into()).collect()));
                for v in 0..k {
                    cols.push(Column::Reals(t.iter().map(|r| r.state[v]).collect()));
                }
                for o in 0..n_opts {
                    cols.push(Column::Ints(
                        t.iter().map(|r| bits(r.can_start, o)).collect(),
                    ));
                }
                inn
            }
            "starts" => {
                cols.push(Column::Ints((0..exp.starts.len() as i64).collect()));
                for v in 0..k {
                    cols.push(Column::Reals(exp.starts.iter().map(|s| s[v]).collect()));
                }
                sn
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "table {other:?}: one of \"transitions\", \"initiation\", \"starts\""
                )))
            }
        };
        Ok(names.into_iter().zip(cols).collect())
    }
}

#[pymethods]
impl Experience {
    /// Reads an experience directory (as `tsc explore -o DIR` or [`Experience::save`] wrote
    /// it); raises `DiagnosticError` at the file, line and column of what does not read.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Experience> {
        match tsc::explore::read_dir(&path) {
            Ok(exp) => Ok(Experience { exp, source: None }),
            Err(e) => {
                let mut map = tsc::diag::SourceMap::new();
                let d = e.to_diagnostic(&mut map);
                Err(crate::diagnostics_error(py, &map, &[d]))
            }
        }
    }

    /// Writes the experience to the directory `path` as `tsc explore -o` does; `tsc compile
    /// WORLD --from-experience PATH` reads it.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let mut extra = serde_json::Map::new();
        extra.insert("written_by".into(), "the Python package tsc-worlds".into());
        tsc::explore::write_dir_described(&self.exp, &extra, &path)
            .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))
    }

    /// The world it was gathered in, as its path reads (or the environment's name).
    #[getter]
    fn world(&self) -> &str {
        &self.exp.world
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.exp.seed
    }

    /// The observed variables' names.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.exp.variables.clone()
    }

    /// The options' labels in the paper's notation.
    #[getter]
    fn options(&self) -> Vec<String> {
        self.exp.options.clone()
    }

    /// Episodes run.
    #[getter]
    fn episodes(&self) -> usize {
        self.exp.starts.len()
    }

    /// The option runs (transitions).
    fn __len__(&self) -> usize {
        self.exp.transitions.len()
    }

    /// One table (`transitions`, `initiation` or `starts`) as a dict of columns, named and
    /// ordered as the CSV files `tsc explore` writes.
    #[pyo3(signature = (table = "transitions"))]
    fn columns<'py>(&self, py: Python<'py>, table: &str) -> PyResult<Bound<'py, PyDict>> {
        let np = py.import("numpy")?;
        let d = PyDict::new(py);
        for (name, col) in self.table(table)? {
            let arr = match col {
                Column::Reals(v) => np.call_method1("array", (v, "float64"))?,
                Column::Ints(v) => np.call_method1("array", (v, "int64"))?,
                Column::Text(v) => np.call_method1("array", (v, "object"))?,
            };
            d.set_item(name, arr)?;
        }
        Ok(d)
    }

    /// One table as a pandas DataFrame (pandas must be installed).
    #[pyo3(signature = (table = "transitions"))]
    fn to_pandas<'py>(&self, py: Python<'py>, table: &str) -> PyResult<Bound<'py, PyAny>> {
        let cols = self.columns(py, table)?;
        py.import("pandas")?.call_method1("DataFrame", (cols,))
    }

    /// One table as a pyarrow Table (pyarrow must be installed).
    #[pyo3(signature = (table = "transitions"))]
    fn to_arrow<'py>(&self, py: Python<'py>, table: &str) -> PyResult<Bound<'py, PyAny>> {
        let cols = self.columns(py, table)?;
        py.import("pyarrow")?.call_method1("table", (cols,))
    }

    fn __repr__(&self) -> String {
        format!(
            "Experience({:?}: {} transitions of {} options in {} episodes)",
            self.exp.world,
            self.exp.transitions.len(),
            self.exp.options.len(),
            self.exp.starts.len()
        )
    }
}

/// What a compile learned: the PPDDL domain and problem (byte for byte as `tsc compile`
/// writes them), the options, symbols and operators. Reads as a mapping too
/// (`c["domain"]`).
#[pyclass(module = "tsc._tsc", frozen)]
pub struct Compiled {
    c: pipeline::Compiled,
    source: Source,
    name: String,
    seed: u64,
}

const KEYS: [&str; 8] = [
    "world",
    "seed",
    "domain",
    "problem",
    "options",
    "symbols",
    "operators",
    "transitions",
];

#[pymethods]
impl Compiled {
    #[getter]
    fn world(&self) -> &str {
        &self.name
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The PPDDL domain.
    #[getter]
    fn domain(&self) -> &str {
        &self.c.emitted.domain
    }

    /// The PPDDL problem (the start and the goal in the learned symbols).
    #[getter]
    fn problem(&self) -> &str {
        &self.c.emitted.problem
    }

    /// The options' labels.
    #[getter]
    fn options(&self) -> Vec<String> {
        self.c.model.options.clone()
    }

    /// The symbols' names, as the domain declares them.
    #[getter]
    fn symbols(&self) -> Vec<String> {
        self.c.names.symbols.clone()
    }

    /// The operators' names, as the domain declares them.
    #[getter]
    fn operators(&self) -> Vec<String> {
        self.c.names.operators.clone()
    }

    /// The option runs it learned from.
    #[getter]
    fn transitions(&self) -> usize {
        self.c.experience.transitions.len()
    }

    /// The symbols as dicts: `name`, `variables` (the observed variables it is over) and, per
    /// variable, the `mean`, `min` and `max` of its density's kernel centres in the world's
    /// units; `start` whether the start state has it.
    fn symbol_table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let m = &self.c.model;
        let out = PyList::empty(py);
        for (i, sym) in m.symbols.symbols.iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("name", &self.c.names.symbols[i])?;
            let vars = &sym.density.variables;
            d.set_item(
                "variables",
                vars.iter()
                    .map(|&v| m.variables[v].clone())
                    .collect::<Vec<_>>(),
            )?;
            // Per variable, in the world's units: (mean, min, max) of the kernel centres.
            let summary = sym.density.summary();
            for (key, pick) in [("mean", 0usize), ("min", 1), ("max", 2)] {
                let values: Vec<f64> = summary
                    .iter()
                    .enumerate()
                    .map(|(k, s)| {
                        let x = [s.0, s.1, s.2][pick];
                        self.c.scale.to_world(vars[k], x)
                    })
                    .collect();
                d.set_item(key, values)?;
            }
            d.set_item("start", m.init.contains(&i))?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The operators as dicts: `name`, `option` (its label), `precondition` (symbol names),
    /// `applicability`, and `outcomes`: each a dict of `probability`, `add` and `delete`
    /// (symbol names), `reward`, `failure`.
    fn operator_table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let m = &self.c.model;
        let names = |ids: &[usize]| -> Vec<String> {
            ids.iter()
                .map(|&s| self.c.names.symbols[s].clone())
                .collect()
        };
        let out = PyList::empty(py);
        for (i, op) in m.operators.iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("name", &self.c.names.operators[i])?;
            let option = m.partitioning.partitions[op.partition].option;
            d.set_item("option", &m.options[option])?;
            d.set_item("precondition", names(&op.precondition))?;
            d.set_item("applicability", op.applicability)?;
            let outcomes = PyList::empty(py);
            for o in &op.outcomes {
                let od = PyDict::new(py);
                od.set_item("probability", o.probability)?;
                od.set_item("add", names(&o.add))?;
                od.set_item("delete", names(&o.delete))?;
                od.set_item("reward", o.reward)?;
                od.set_item("failure", o.failure)?;
                outcomes.append(od)?;
            }
            d.set_item("outcomes", outcomes)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The experience it learned from.
    fn experience(&self) -> Experience {
        Experience {
            exp: self.c.experience.clone(),
            source: Some((self.source.clone(), self.name.clone())),
        }
    }

    fn keys(&self) -> Vec<&'static str> {
        KEYS.to_vec()
    }

    fn __getitem__(&self, py: Python<'_>, key: &str) -> PyResult<PyObject> {
        Ok(match key {
            "world" => self.world().into_pyobject(py)?.into_any().unbind(),
            "seed" => self.seed.into_pyobject(py)?.into_any().unbind(),
            "domain" => self.domain().into_pyobject(py)?.into_any().unbind(),
            "problem" => self.problem().into_pyobject(py)?.into_any().unbind(),
            "options" => self.options().into_pyobject(py)?.into_any().unbind(),
            "symbols" => self.symbols().into_pyobject(py)?.into_any().unbind(),
            "operators" => self.operators().into_pyobject(py)?.into_any().unbind(),
            "transitions" => self.transitions().into_pyobject(py)?.into_any().unbind(),
            _ => return Err(PyKeyError::new_err(key.to_string())),
        })
    }

    /// Plans the learned task with the bundled planner and runs the policy's options in the
    /// world `rollouts` times (replanning around surprises, as `tsc plan WORLD` does with
    /// `--refine 0`); a dict with `tsc plan --format json`'s keys for what it measures.
    #[pyo3(signature = (seed = 0, rollouts = 50, time_limit = 60.0, max_options = 200))]
    fn plan(
        &self,
        py: Python<'_>,
        seed: u64,
        rollouts: usize,
        time_limit: f64,
        max_options: usize,
    ) -> PyResult<PyObject> {
        crate::check_time_limit(time_limit)?;
        let task = tsc::refine::ground(&self.c).map_err(|_| {
            PyRuntimeError::new_err(format!(
                "{}: the compiled domain does not ground (a bug of tsc)",
                self.name
            ))
        })?;
        let cfg = tsc::refine::RunConfig {
            rollouts,
            seed,
            time_limit,
            max_options,
            emit_policy: false,
        };
        let c = &self.c;
        let json = py.allow_threads(|| {
            with_env!(&self.source, env => {
                let run = tsc::refine::run_in_world(env, c, &task, &cfg, &mut |_, _| {}, &mut |_, _| {});
                tsc::cli::plan_world::run_json(&self.name, &run, &task).to_string()
            })
        });
        self.source.check()?;
        Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
    }

    fn __repr__(&self) -> String {
        format!(
            "Compiled({:?}: {} options, {} symbols, {} operators)",
            self.name,
            self.c.model.options.len(),
            self.c.names.symbols.len(),
            self.c.names.operators.len()
        )
    }
}

/// A user's Gymnasium environment as a world for tsc's passes (see the module `gym`).
#[pyclass(module = "tsc._tsc", frozen)]
pub struct GymWorld {
    env: Arc<GymEnv>,
    name: String,
}

#[pymethods]
impl GymWorld {
    /// `env` a `gymnasium.Env` with a `Discrete` action space and the available actions as
    /// `info[mask_key]`; `goal` a callable on an observation (a float64 array). `primitives`
    /// and `variables` name the actions and the observation's entries; `once` lists the
    /// primitives that act once; `reverse` pairs that undo each other.
    #[new]
    #[pyo3(signature = (env, goal, primitives = None, variables = None, once = Vec::new(), reverse = Vec::new(), mask_key = "action_mask".to_string(), name = "env".to_string()))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        env: Py<PyAny>,
        goal: Py<PyAny>,
        primitives: Option<Vec<String>>,
        variables: Option<Vec<String>>,
        once: Vec<String>,
        reverse: Vec<(String, String)>,
        mask_key: String,
        name: String,
    ) -> PyResult<GymWorld> {
        let env = GymEnv::new(
            py, env, goal, primitives, variables, once, reverse, mask_key, 0,
        )?;
        Ok(GymWorld {
            env: Arc::new(env),
            name,
        })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The primitives' names, in the action numbering.
    #[getter]
    fn primitives(&self) -> Vec<String> {
        primitive_names(&*self.env)
    }

    /// The observation's entries' names.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.env.variables().to_vec()
    }

    /// Option discovery (the seed paper's Algorithm 1) in the environment: `episodes` resets
    /// of `steps` primitive steps; the options as `World.discover` gives them.
    #[pyo3(signature = (seed = 0, episodes = 100, steps = 2000, step_cap = tsc::discover::DEFAULT_STEP_CAP))]
    fn discover<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
        episodes: usize,
        steps: usize,
        step_cap: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        let config = DiscoverConfig {
            episodes,
            steps,
            step_cap,
        };
        let env = &*self.env;
        let found =
            py.allow_threads(|| tsc::discover::discover(env, &config, &mut tsc::rng::seeded(seed)));
        if let Some(e) = self.env.take_error() {
            return Err(e);
        }
        options_list(py, env, &found)
    }

    /// Uniform exploration with `options` (default: discovery's at its default budget).
    #[pyo3(signature = (options = None, seed = 0, episodes = 40, options_per_episode = 1000, batches = pipeline::EXPLORE_BATCHES))]
    fn explore(
        &self,
        py: Python<'_>,
        options: Option<&Bound<'_, PyAny>>,
        seed: u64,
        episodes: usize,
        options_per_episode: usize,
        batches: usize,
    ) -> PyResult<Experience> {
        explore(
            py,
            Source::Gym(self.env.clone()),
            &self.name,
            options,
            seed,
            episodes,
            options_per_episode,
            batches,
        )
    }

    /// The compile: from `experience` when given (its options must be this environment's),
    /// else discovery and uniform exploration first.
    #[pyo3(signature = (experience = None, seed = 0))]
    fn compile(
        &self,
        py: Python<'_>,
        experience: Option<PyRef<'_, Experience>>,
        seed: u64,
    ) -> PyResult<Compiled> {
        compile(
            py,
            Source::Gym(self.env.clone()),
            &self.name,
            seed,
            experience.map(|e| e.exp.clone()),
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "GymWorld({:?}: {} primitives, {} observed variables)",
            self.name,
            self.env.primitives().len(),
            self.env.variables().len()
        )
    }
}

/// The world an experience read back (or given one) is compiled in.
pub fn compile_experience(
    py: Python<'_>,
    exp: &Experience,
    world: Option<(Source, String)>,
    seed: Option<u64>,
) -> PyResult<Compiled> {
    let (source, name) = match world.or_else(|| exp.source.clone()) {
        Some(w) => w,
        None => {
            return Err(PyValueError::new_err(
                "an experience read from a directory compiles in a world: tsc.compile(experience, world=...)",
            ))
        }
    };
    compile(
        py,
        source,
        &name,
        seed.unwrap_or(exp.exp.seed),
        Some(exp.exp.clone()),
    )
}

/// The source of a `GymWorld`.
pub fn gym_source(w: &GymWorld) -> (Source, String) {
    (Source::Gym(w.env.clone()), w.name.clone())
}
