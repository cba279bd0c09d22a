//! `tsc serve`: an IPPC server (the protocol mdpsim 2.2 speaks) on tsc's grounding and
//! simulation, so that any IPPC client (mGPT, `tsc plan --server`) can be scored on it.

use crate::plan::ippc::{self, Limits, Served, SessionLog};
use clap::Parser;
use std::io::Write;
use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// The flags of `tsc serve`.
#[derive(Debug, Parser)]
pub struct Args {
    /// PPDDL files: problems, each in a file with its domain or with a domain file given too
    /// (each client asks for a problem by name); or one world (`.tw`), compiled with `--seed`
    /// as `tsc compile WORLD --seed S` compiles it, whose rounds run in the world itself
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The TCP port (0: any free one; the first line on stdout names it)
    #[arg(long, default_value_t = 2323)]
    pub port: u16,
    /// The address to bind: loopback unless told otherwise
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Rounds of a session
    #[arg(long, default_value_t = 30, value_name = "N")]
    pub rounds: usize,
    /// Actions a round may take (mdpsim's default: no limit, 2147483647)
    #[arg(long, default_value_t = 2_147_483_647, value_name = "T")]
    pub turns: usize,
    /// Seconds a session has, all its rounds together (mdpsim's default: 900); a client
    /// silent that long loses its session
    #[arg(long, default_value_t = 900.0, value_name = "S")]
    pub time_limit: f64,
    /// Seed of the server's one random stream (initial states and outcomes, all sessions)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Append each session's messages (as mdpsim logs them) to DIR/CLIENT-PROBLEM
    #[arg(long, value_name = "DIR")]
    pub log_dir: Option<PathBuf>,
    /// Stop after this many sessions (default: serve until killed)
    #[arg(long, value_name = "N")]
    pub sessions: Option<usize>,
}

/// A client's label or a problem's name as a file name: what is not a letter, a digit, `-`
/// or `_` becomes `_`.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A compiled world behind its learned task: a round resets the world, an action runs its
/// operator's option there, and the state sent is the learned symbols of what the world
/// then shows (the model's outcome that explains it, else the observation's own symbols), as
/// tsc's own rollouts read them.
struct TwWorld<'a> {
    sim: &'a crate::sim::Simulator,
    compiled: &'a crate::abstraction::pipeline::Compiled,
    task: &'a crate::ppddl::task::Task,
    binding: crate::abstraction::closed_loop::Binding,
}

struct TwRound<'a> {
    w: &'a TwWorld<'a>,
    state: crate::sim::State,
    obs: Vec<f64>,
    symbols: Vec<usize>,
}

impl ippc::World for TwWorld<'_> {
    fn round(&self, rng: &mut crate::rng::Rng) -> Box<dyn ippc::Round + '_> {
        use crate::sim::env::Env;
        let state = self.sim.reset(rng);
        let mut obs = Vec::new();
        self.sim.observe(&state, &mut obs);
        Box::new(TwRound {
            w: self,
            state,
            obs,
            // The round starts where the problem does (its init), as a rollout does.
            symbols: self.compiled.model.init.clone(),
        })
    }
}

impl ippc::Round for TwRound<'_> {
    fn state(&self) -> crate::ppddl::task::State {
        self.w.binding.state(self.w.task, &self.symbols)
    }

    fn is_goal(&self) -> bool {
        use crate::sim::env::Env;
        self.w.sim.goal(&self.state)
    }

    fn act(&mut self, a: usize, rng: &mut crate::rng::Rng) -> f64 {
        use crate::abstraction::closed_loop;
        use crate::sim::env::Env;
        let (c, op) = (self.w.compiled, self.w.binding.operator_of_action[a]);
        if op == usize::MAX {
            return 0.0;
        }
        let part = &c.model.partitioning.partitions[c.model.operators[op].partition];
        let run = crate::discover::execute(
            self.w.sim,
            c.options[part.option],
            &mut self.state,
            rng,
            crate::discover::DEFAULT_STEP_CAP,
        );
        self.w.sim.observe(&self.state, &mut self.obs);
        self.symbols = if run.ended == crate::discover::Ended::CannotStart {
            closed_loop::abstract_observation(c, &self.obs)
        } else {
            closed_loop::symbols_after(c, &self.symbols, op, &self.obs)
        };
        -(run.steps as f64)
    }
}

/// Whether the files are one world to serve.
fn one_world(files: &[PathBuf]) -> bool {
    files.len() == 1 && files[0].extension().is_some_and(|e| e == "tw")
}

/// Runs `tsc serve`.
pub fn run(args: Args) -> u8 {
    if !(args.time_limit.is_finite() && args.time_limit > 0.0) {
        return super::usage("--time-limit: a positive number of seconds");
    }
    if one_world(&args.files) {
        let run_cfg = crate::refine::RunConfig {
            rollouts: 0,
            seed: args.seed,
            time_limit: 60.0,
            max_options: 200,
            emit_policy: false,
        };
        let (loaded, task, _) = match super::plan_world::compile_and_ground(
            &args.files[0],
            args.seed,
            None,
            super::Format::Text,
            0,
            &run_cfg,
        ) {
            Ok(x) => x,
            Err(code) => return code,
        };
        let world = TwWorld {
            sim: &loaded.sim,
            compiled: &loaded.compiled,
            task: &task,
            binding: crate::abstraction::closed_loop::Binding::new(&loaded.compiled, &task),
        };
        let served = vec![Served::in_world(&task, &world)];
        let note = format!(
            " (the world {}: the domain and problem of `tsc compile {} --seed {}`)",
            args.files[0].display(),
            args.files[0].display(),
            args.seed
        );
        return listen(&args, served, &note);
    }
    if args
        .files
        .iter()
        .any(|f| f.extension().is_some_and(|e| e == "tw"))
    {
        return super::usage(
            "a world (.tw) is served alone: `tsc serve WORLD.tw` (PPDDL files go together)",
        );
    }
    if let Err(code) = super::expect_ppddl(&args.files, "serve") {
        return code;
    }
    // Each file that holds a problem is grounded alone when it holds its domain too, else
    // with the first file that holds a domain.
    let mut kinds = Vec::new();
    for f in &args.files {
        let text = match std::fs::read_to_string(f) {
            Ok(t) => t,
            Err(e) => return super::fail(format!("cannot read {}: {e}", f.display())),
        };
        let (domains, problems) = match crate::ppddl::parse::parse_file(0, &text) {
            Ok(p) => (!p.domains.is_empty(), !p.problems.is_empty()),
            // Its errors are reported when it is grounded below.
            Err(_) => (false, true),
        };
        kinds.push((f.clone(), domains, problems));
    }
    let domain = kinds.iter().find(|k| k.1 && !k.2).map(|k| k.0.clone());
    let groups: Vec<Vec<PathBuf>> = kinds
        .iter()
        .filter(|k| k.2)
        .map(|(f, has_domain, _)| match (&domain, has_domain) {
            (Some(d), false) => vec![d.clone(), f.clone()],
            _ => vec![f.clone()],
        })
        .collect();
    if groups.is_empty() {
        return super::usage("no problem to serve among the files");
    }
    let mut tasks = Vec::new();
    for g in &groups {
        match super::plan::load(g, super::Format::Text) {
            Ok((_, t)) => tasks.push(t),
            Err(code) => return code,
        }
    }
    let served: Vec<Served> = tasks.iter().map(Served::new).collect();
    listen(&args, served, "")
}

/// Listens and serves `served` until killed or `--sessions` have started; `note` ends the
/// first line.
fn listen(args: &Args, served: Vec<Served>, note: &str) -> u8 {
    if let Some(dir) = &args.log_dir {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return super::fail(format!("cannot create {}: {e}", dir.display()));
        }
    }
    let listener = match TcpListener::bind((args.host.as_str(), args.port)) {
        Ok(l) => l,
        Err(e) => return super::fail(format!("cannot listen on {}:{}: {e}", args.host, args.port)),
    };
    let addr = match listener.local_addr() {
        Ok(a) => a,
        Err(e) => return super::fail(e),
    };
    let names: Vec<&str> = served
        .iter()
        .map(|s| s.model.task.problem.as_str())
        .collect();
    println!(
        "tsc is serving {} on {addr} ({} rounds, {} turns, {} s a session){note}",
        names.join(", "),
        args.rounds,
        args.turns,
        args.time_limit
    );
    let _ = std::io::stdout().flush();
    let limits = Limits {
        rounds: args.rounds,
        turns: args.turns,
        time: Duration::from_secs_f64(args.time_limit),
    };
    let rng = Mutex::new(crate::rng::seeded(args.seed));
    let next_id = AtomicU64::new(1);
    let started = AtomicUsize::new(0);
    let logs = Mutex::new(());
    std::thread::scope(|scope| {
        for conn in listener.incoming() {
            let Ok(stream) = conn else { continue };
            if args
                .sessions
                .is_some_and(|n| started.load(Ordering::SeqCst) >= n)
            {
                break;
            }
            started.fetch_add(1, Ordering::SeqCst);
            let (served, rng, next_id, logs) = (&served, &rng, &next_id, &logs);
            let log_dir = args.log_dir.clone();
            scope.spawn(move || {
                let id = next_id.fetch_add(1, Ordering::SeqCst);
                let _ = stream.set_nodelay(true);
                // A client silent for the whole session time loses it.
                let _ = stream.set_read_timeout(Some(limits.time + Duration::from_secs(1)));
                let peer = stream
                    .peer_addr()
                    .map_or_else(|_| "?".to_string(), |a| a.to_string());
                let mut draw = |f: &mut dyn FnMut(&mut crate::rng::Rng)| {
                    let mut g = rng.lock().unwrap_or_else(|p| p.into_inner());
                    f(&mut g);
                };
                let log = ippc::serve_session(&stream, served, id, limits, &mut draw);
                let _ = stream.shutdown(std::net::Shutdown::Both);
                let _guard = logs.lock().unwrap_or_else(|p| p.into_inner());
                summary(id, &peer, &log);
                if let Some(dir) = &log_dir {
                    write_log(dir, &log);
                }
            });
            if args
                .sessions
                .is_some_and(|n| started.load(Ordering::SeqCst) >= n)
            {
                break;
            }
        }
    });
    0
}

/// One line on stdout per session.
fn summary(id: u64, peer: &str, log: &SessionLog) {
    let how = match &log.broken {
        Some(why) => format!("broken off: {why}"),
        None => "complete".to_string(),
    };
    println!(
        "session {id} ({peer}, client `{}`, problem `{}`): {} rounds, {} reached the goal; {how}",
        log.client, log.problem, log.rounds, log.successes
    );
    let _ = std::io::stdout().flush();
}

/// Appends the session's lines to DIR/CLIENT-PROBLEM, as mdpsim does.
fn write_log(dir: &std::path::Path, log: &SessionLog) {
    if log.client.is_empty() {
        return;
    }
    let path = dir.join(format!(
        "{}-{}",
        file_part(&log.client),
        file_part(&log.problem)
    ));
    let mut text = log.lines.join("\n");
    text.push('\n');
    if let Some(why) = &log.broken {
        text.push_str(&format!("<!-- session broken off: {why} -->\n"));
    }
    let written = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .and_then(|mut f| f.write_all(text.as_bytes()));
    if let Err(e) = written {
        eprintln!("warning: cannot write the log {}: {e}", path.display());
    }
}
