//! The IPPC-2006/2008 client–server protocol, as mdpsim 2.2 (the server) and mGPT (a client)
//! speak it (`../shared/reference/ippc-protocol.md`): one TCP connection per session, each
//! message one XML element. [`play`] is the client (`tsc plan DOMAIN PROBLEM --server
//! HOST:PORT`); [`serve_session`] is one session of the server (`tsc serve`).
//!
//! The server draws a round's initial state and every outcome from one stream in the order
//! [`super::rounds::run_rounds_turns`] does, so a client that acts as the local rounds do gets
//! the same rounds from `tsc serve --seed S` as `tsc plan --seed S` gets on its own.

use super::model::Model;
use super::rounds::RoundsReport;
use crate::ppddl::task::{Metric, State, Task};
use crate::rng::Rng;
use std::collections::HashMap;
use std::io::{self, BufRead, Write};
use std::time::{Duration, Instant};

/// One XML element of a message: its name, its child elements, its text (all text nodes
/// joined, whitespace kept). Attributes are read and dropped, as mdpsim does.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Node {
    /// The element's name (case-sensitive).
    pub name: String,
    /// The child elements, in order.
    pub children: Vec<Node>,
    /// The text directly inside the element.
    pub text: String,
}

impl Node {
    /// The first child of this name.
    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }

    /// The text of the first child of this name.
    pub fn child_text(&self, name: &str) -> Option<&str> {
        self.child(name).map(|c| c.text.as_str())
    }
}

/// The most bytes a message may take (a state of a large problem is some hundred kB).
const MAX_MESSAGE: usize = 64 << 20;
/// The deepest nesting a message may have (mdpsim's are five deep).
const MAX_DEPTH: usize = 32;

fn bad(why: impl Into<String>) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, why.into())
}

struct Reader<'a, R: BufRead> {
    r: &'a mut R,
    read: usize,
}

impl<R: BufRead> Reader<'_, R> {
    fn byte(&mut self) -> io::Result<Option<u8>> {
        let b = match self.r.fill_buf()?.first() {
            Some(&b) => b,
            None => return Ok(None),
        };
        self.r.consume(1);
        self.read += 1;
        if self.read > MAX_MESSAGE {
            return Err(bad("a message longer than 64 MB"));
        }
        Ok(Some(b))
    }

    fn need(&mut self) -> io::Result<u8> {
        self.byte()?
            .ok_or_else(|| bad("the connection ended inside a message"))
    }

    /// The element whose `<` was just read.
    fn element(&mut self, depth: usize) -> io::Result<Node> {
        if depth > MAX_DEPTH {
            return Err(bad("a message nested more than 32 deep"));
        }
        let mut name = Vec::new();
        let mut b = self.need()?;
        while !(b.is_ascii_whitespace() || b == b'/' || b == b'>') {
            name.push(b);
            b = self.need()?;
        }
        let name = String::from_utf8(name).map_err(|_| bad("an element name not in UTF-8"))?;
        if name.is_empty() || name.starts_with(['?', '!']) {
            return Err(bad(format!("not an element: `<{name}`")));
        }
        // Attributes: skipped up to the tag's end (a `>` inside a quoted value included).
        let mut last = 0u8;
        let mut quote: Option<u8> = None;
        while b != b'>' || quote.is_some() {
            match quote {
                Some(q) if b == q => quote = None,
                None if b == b'"' || b == b'\'' => quote = Some(b),
                _ => {}
            }
            last = b;
            b = self.need()?;
        }
        let mut node = Node {
            name,
            ..Node::default()
        };
        if last == b'/' {
            return Ok(node);
        }
        let mut text = Vec::new();
        loop {
            let b = self.need()?;
            if b != b'<' {
                text.push(b);
                continue;
            }
            if self.r.fill_buf()?.first() == Some(&b'/') {
                // The closing tag (its name is not checked, as in mdpsim).
                while self.need()? != b'>' {}
                node.text = String::from_utf8_lossy(&text).into_owned();
                return Ok(node);
            }
            node.children.push(self.element(depth + 1)?);
        }
    }
}

/// Reads one message: bytes before its `<` are skipped; `None` when the connection ends
/// before one starts.
pub fn read_message(r: &mut impl BufRead) -> io::Result<Option<Node>> {
    let mut rd = Reader { r, read: 0 };
    loop {
        match rd.byte()? {
            None => return Ok(None),
            Some(b'<') => return rd.element(0).map(Some),
            Some(_) => {}
        }
    }
}

/// `s` with `&`, `<` and `>` written as entities (a name never holds them in PPDDL; a
/// client's label might).
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `(name a b)` → ("name", ["a", "b"]).
fn split_name(s: &str) -> (String, Vec<String>) {
    let inner = s.trim().trim_start_matches('(').trim_end_matches(')');
    let mut it = inner.split_whitespace().map(str::to_string);
    let head = it.next().unwrap_or_default();
    (head, it.collect())
}

/// A value as an exact rational where a small denominator gives it (`-1/2`, `19/2`, `3`),
/// as mdpsim writes fluents; otherwise the shortest decimal that reads back.
pub fn rational(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        return format!("{}", v as i64);
    }
    for d in 2..=1_000_000i64 {
        let n = v * d as f64;
        if (n - n.round()).abs() < 1e-9 && n.abs() < 1e15 {
            return format!("{}/{}", n.round() as i64, d);
        }
    }
    format!("{v}")
}

/// Reads `n`, `n/d` or a decimal.
pub fn parse_rational(s: &str) -> Option<f64> {
    let s = s.trim();
    match s.split_once('/') {
        Some((n, d)) => {
            let (n, d) = (n.trim().parse::<f64>().ok()?, d.trim().parse::<f64>().ok()?);
            (d != 0.0).then_some(n / d)
        }
        None => s.parse().ok(),
    }
}

/// The state message's atoms and fluents: the true atoms of `s`, then the reward.
fn state_body(task: &Task, s: &State, reward: Option<f64>) -> String {
    let mut out = String::new();
    for a in s.atoms() {
        let (p, terms) = split_name(&task.atoms[a as usize]);
        out.push_str("<atom><predicate>");
        out.push_str(&escape(&p));
        out.push_str("</predicate>");
        for t in terms {
            out.push_str("<term>");
            out.push_str(&escape(&t));
            out.push_str("</term>");
        }
        out.push_str("</atom>");
    }
    if let Some(r) = reward {
        out.push_str("<fluent><function>reward</function><value>");
        out.push_str(&rational(r));
        out.push_str("</value></fluent>");
    }
    out
}

/// The atoms of the task by name (lowercase), for the states a server sends.
fn atom_index(task: &Task) -> HashMap<String, u32> {
    task.atoms
        .iter()
        .enumerate()
        .map(|(i, a)| (a.to_ascii_lowercase(), i as u32))
        .collect()
}

/// A received `<state>` as a state of `task`: atoms the task does not have (static or
/// unreachable ones, which it decided when grounding) are left out. Also gives the reward
/// fluent's value, when sent.
fn read_state(task: &Task, index: &HashMap<String, u32>, n: &Node) -> (State, Option<f64>) {
    let mut s = State::empty(task.num_atoms());
    let mut reward = None;
    for c in &n.children {
        match c.name.as_str() {
            "atom" => {
                let mut name = String::from("(");
                name.push_str(c.child_text("predicate").unwrap_or("").trim());
                for t in c.children.iter().filter(|t| t.name == "term") {
                    name.push(' ');
                    name.push_str(t.text.trim());
                }
                name.push(')');
                if let Some(&a) = index.get(&name.to_ascii_lowercase()) {
                    s.set(a, true);
                }
            }
            "fluent" if c.child_text("function").map(str::trim) == Some("reward") => {
                reward = c.child_text("value").and_then(parse_rational);
            }
            _ => {}
        }
    }
    (s, reward)
}

/// What the server said of a session, beside the rounds as the client counts them.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ServerScore {
    /// The session's id.
    pub session: String,
    /// Rounds the server ran.
    pub rounds: usize,
    /// Rounds whose final state satisfied the goal (`goals/reached/successes`).
    pub successes: usize,
    /// `metric-average`: the problem's metric, averaged over the rounds.
    pub metric_average: Option<f64>,
    /// Actions the server rejected (`<error>`: an unknown or disabled action).
    pub errors: usize,
}

/// A client's session, after the server's `<session-init>`: what the server set.
pub struct Client<S: io::Read + Write> {
    r: io::BufReader<S>,
    /// Rounds the session has.
    pub rounds: usize,
    /// Actions a round may take.
    pub turns: usize,
    /// The session's time (all rounds), as the server set it.
    pub time: Duration,
    /// The session's id.
    pub session: String,
}

impl<S: io::Read + Write> Client<S> {
    /// Asks for `problem` under the label `name` and reads the server's setting.
    pub fn connect(stream: S, problem: &str, name: &str) -> io::Result<Self> {
        let mut r = io::BufReader::new(stream);
        send(
            r.get_mut(),
            &format!(
                "<session-request><name>{}</name><problem>{}</problem></session-request>",
                escape(name),
                escape(&problem.to_ascii_lowercase())
            ),
        )?;
        let init = expect(&mut r)?;
        if init.name == "error" {
            return Err(bad(format!("the server says: {}", init.text.trim())));
        }
        if init.name != "session-init" {
            return Err(bad(format!("expected <session-init>, got <{}>", init.name)));
        }
        let setting = init.child("setting");
        let number = |k: &str| -> Option<u64> {
            setting
                .and_then(|s| s.child_text(k))
                .and_then(|t| t.trim().parse::<u64>().ok())
        };
        let rounds = number("rounds").ok_or_else(|| bad("<session-init> without its rounds"))?;
        Ok(Client {
            r,
            rounds: rounds.min(usize::MAX as u64) as usize,
            turns: number("allowed-turns")
                .unwrap_or(i32::MAX as u64)
                .min(usize::MAX as u64) as usize,
            time: Duration::from_millis(number("allowed-time").unwrap_or(u64::MAX)),
            session: init
                .child_text("sessionID")
                .unwrap_or("")
                .trim()
                .to_string(),
        })
    }

    /// Plays every round the server gives, choosing with `choose(state, turns left)`
    /// (`None`: give the round up with `<done/>`). Gives the rounds as the client counts
    /// them and the server's score.
    pub fn play(
        &mut self,
        model: &Model,
        choose: &mut dyn FnMut(&State, usize) -> Option<usize>,
    ) -> io::Result<(RoundsReport, ServerScore)> {
        let task = model.task;
        let index = atom_index(task);
        let (rounds, turns) = (self.rounds, self.turns);
        let r = &mut self.r;
        let mut score = ServerScore {
            session: self.session.clone(),
            ..ServerScore::default()
        };
        let mut rep = RoundsReport {
            rounds: 0,
            turn_limit: turns,
            ..RoundsReport::default()
        };
        let (mut turn_sum, mut reward_sum) = (0usize, 0.0);
        let mut acts = Vec::new();
        let mut ended = false;
        'rounds: for _ in 0..rounds {
            send(r.get_mut(), "<round-request/>")?;
            let m = expect(r)?;
            if m.name == "end-session" {
                end_session(&m, &mut score);
                ended = true;
                break;
            }
            if m.name != "round-init" {
                return Err(bad(format!("expected <round-init>, got <{}>", m.name)));
            }
            rep.rounds += 1;
            let mut used = 0usize;
            let mut gave_up: Option<bool> = None;
            loop {
                let m = expect(r)?;
                match m.name.as_str() {
                    "state" => {
                        let (s, _) = read_state(task, &index, &m);
                        let a = choose(&s, turns.saturating_sub(used))
                            .filter(|&a| model.applicable(a, &s));
                        match a {
                            Some(a) => {
                                let (head, args) = split_name(&task.actions[a].name);
                                let mut msg =
                                    format!("<act><action><name>{}</name>", escape(&head));
                                for t in args {
                                    msg.push_str(&format!("<term>{}</term>", escape(&t)));
                                }
                                msg.push_str("</action></act>");
                                send(r.get_mut(), &msg)?;
                                used += 1;
                            }
                            None => {
                                model.applicable_actions(&s, &mut acts);
                                gave_up = Some(acts.is_empty());
                                send(r.get_mut(), "<done/>")?;
                            }
                        }
                    }
                    "error" => score.errors += 1,
                    "end-round" => {
                        let reached = m.child("goal-reached").is_some()
                            || m.child("state")
                                .is_some_and(|s| s.child("is-goal").is_some());
                        let turns_used = m
                            .child_text("turns-used")
                            .and_then(|t| t.trim().parse::<usize>().ok())
                            .unwrap_or(used);
                        let reward = m.child("state").and_then(|s| read_state(task, &index, s).1);
                        if reached {
                            rep.reached_goal += 1;
                            turn_sum += turns_used;
                        } else {
                            match gave_up {
                                Some(true) => rep.dead_ends += 1,
                                Some(false) => rep.left_policy += 1,
                                None => rep.turn_limit_hit += 1,
                            }
                        }
                        reward_sum +=
                            reward.unwrap_or(if reached { task.goal_reward } else { 0.0 });
                        break;
                    }
                    "end-session" => {
                        end_session(&m, &mut score);
                        ended = true;
                        break 'rounds;
                    }
                    other => return Err(bad(format!("unexpected <{other}> in a round"))),
                }
            }
        }
        if !ended {
            let m = expect(r)?;
            if m.name != "end-session" {
                return Err(bad(format!("expected <end-session>, got <{}>", m.name)));
            }
            end_session(&m, &mut score);
        }
        if rep.reached_goal > 0 {
            rep.mean_turns = Some(turn_sum as f64 / rep.reached_goal as f64);
        }
        if rep.rounds > 0 {
            rep.mean_reward = reward_sum / rep.rounds as f64;
        }
        Ok((rep, score))
    }
}

fn end_session(m: &Node, score: &mut ServerScore) {
    let num = |n: Option<&Node>, k: &str| {
        n.and_then(|n| n.child_text(k))
            .and_then(|t| t.trim().parse::<usize>().ok())
    };
    score.rounds = num(Some(m), "rounds").unwrap_or(0);
    score.successes = num(
        m.child("goals").and_then(|g| g.child("reached")),
        "successes",
    )
    .unwrap_or(0);
    score.metric_average = m.child_text("metric-average").and_then(parse_rational);
}

fn expect(r: &mut impl BufRead) -> io::Result<Node> {
    read_message(r)?.ok_or_else(|| bad("the server closed the connection"))
}

fn send(w: &mut impl Write, msg: &str) -> io::Result<()> {
    w.write_all(msg.as_bytes())?;
    w.write_all(b"\n")?;
    w.flush()
}

/// A problem the server holds: its task and what the server plays it by.
pub struct Served<'t> {
    /// The model of the task (its ground actions, applicability, outcomes).
    pub model: Model<'t>,
    /// The ground actions by name, lowercase: `(move-car n2 n1)`.
    pub actions: HashMap<String, usize>,
    /// The world the rounds run in, when the task is a learned model of one (`tsc serve
    /// WORLD.tw`): each action runs its option there, and the state sent is what the world
    /// then shows, in the task's atoms. `None`: the task's own outcomes are drawn.
    pub world: Option<&'t dyn World>,
}

/// A world behind a served task (see [`Served::world`]).
pub trait World: Sync {
    /// A new round, from a start drawn with `rng`.
    fn round(&self, rng: &mut Rng) -> Box<dyn Round + '_>;
}

/// One round in a [`World`].
pub trait Round {
    /// The task state a client is sent.
    fn state(&self) -> State;
    /// Whether the world's goal holds.
    fn is_goal(&self) -> bool;
    /// Runs task action `a` in the world (drawing on `rng`); its reward.
    fn act(&mut self, a: usize, rng: &mut Rng) -> f64;
}

impl<'t> Served<'t> {
    /// Serves `task`.
    pub fn new(task: &'t Task) -> Self {
        let actions = task
            .actions
            .iter()
            .enumerate()
            .map(|(i, a)| (a.name.to_ascii_lowercase(), i))
            .collect();
        Served {
            model: Model::new(task),
            actions,
            world: None,
        }
    }

    /// Serves `task`, a learned model of `world`, with the rounds played in the world.
    pub fn in_world(task: &'t Task, world: &'t dyn World) -> Self {
        Served {
            world: Some(world),
            ..Served::new(task)
        }
    }
}

/// The limits of a session.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Rounds a session has.
    pub rounds: usize,
    /// Actions a round may take.
    pub turns: usize,
    /// The session's time, all rounds together.
    pub time: Duration,
}

/// Access to the server's random stream: `draw(f)` runs `f` on it (locked while it runs).
pub type Draw<'a> = &'a mut dyn FnMut(&mut dyn FnMut(&mut Rng));

/// What one session gave, for the server's log and its summary line.
#[derive(Debug, Clone, Default)]
pub struct SessionLog {
    /// The client's label.
    pub client: String,
    /// The problem asked for.
    pub problem: String,
    /// Every message the server sent but the states, in order (mdpsim's log lines).
    pub lines: Vec<String>,
    /// Rounds played and rounds that reached the goal.
    pub rounds: usize,
    /// Rounds that reached the goal.
    pub successes: usize,
    /// How it ended, when not with `end-session`: what the client did.
    pub broken: Option<String>,
}

/// Serves one session on `stream`: the session request, then the rounds, as mdpsim does.
/// `problems` are looked up by name (lowercase, exactly); `draw` is the session's random
/// stream (the server's one stream, locked, for several sessions at once). A client that
/// breaks the protocol ends its session: the connection is closed, the log says why.
pub fn serve_session<S: io::Read + Write>(
    stream: S,
    problems: &[Served],
    id: u64,
    limits: Limits,
    draw: Draw,
) -> SessionLog {
    let mut log = SessionLog::default();
    let mut r = io::BufReader::new(stream);
    match session(&mut r, problems, id, limits, draw, &mut log) {
        Ok(()) => {}
        Err(e) => log.broken = Some(e.to_string()),
    }
    log
}

fn session<S: io::Read + Write>(
    r: &mut io::BufReader<S>,
    problems: &[Served],
    id: u64,
    limits: Limits,
    draw: Draw,
    log: &mut SessionLog,
) -> io::Result<()> {
    let req = read_message(r)?.ok_or_else(|| bad("no session request"))?;
    let (name, problem) = (
        req.child_text("name").unwrap_or(""),
        req.child_text("problem").unwrap_or(""),
    );
    if req.name != "session-request" || name.is_empty() || problem.is_empty() {
        return Err(bad("not a session request with a name and a problem"));
    }
    log.client = name.to_string();
    log.problem = problem.to_string();
    let Some(p) = problems
        .iter()
        .find(|p| p.model.task.problem.to_ascii_lowercase() == problem)
    else {
        let m = format!("<error>bad problem \"{}\"</error>", escape(problem));
        say(r, log, &m, true)?;
        return Ok(());
    };
    let task = p.model.task;
    let rewards = task.metric == Metric::MaximizeReward;
    let time_ms = limits.time.as_millis().min(u64::MAX as u128) as u64;
    say(
        r,
        log,
        &format!(
            "<session-init><sessionID>{id}</sessionID><setting><rounds>{}</rounds><allowed-time>{time_ms}</allowed-time><allowed-turns>{}</allowed-turns></setting></session-init>",
            limits.rounds, limits.turns
        ),
        true,
    )?;
    let start = Instant::now();
    let left_ms = |start: Instant| time_ms.saturating_sub(start.elapsed().as_millis() as u64);
    let (mut successes, mut metric_sum, mut time_sum) = (0usize, 0.0, 0u64);
    for k in 1..=limits.rounds {
        let m = read_message(r)?.ok_or_else(|| bad("the client left before a round request"))?;
        if m.name != "round-request" {
            return Err(bad(format!("<{}> where a round request was due", m.name)));
        }
        let round_left = left_ms(start);
        say(
            r,
            log,
            &format!(
                "<round-init><sessionID>{id}</sessionID><round>{k}</round><time-left>{round_left}</time-left><rounds-left>{}</rounds-left></round-init>",
                limits.rounds - k
            ),
            true,
        )?;
        let round_start = Instant::now();
        let mut s = State::empty(task.num_atoms());
        let mut world_round: Option<Box<dyn Round + '_>> = None;
        draw(&mut |rng| match p.world {
            Some(w) => {
                let r = w.round(rng);
                s = r.state();
                world_round = Some(r);
            }
            None => {
                if !task.init.is_empty() {
                    s = super::rounds::sample_state(&task.init, rng).clone();
                }
            }
        });
        let mut reward = 0.0;
        let mut turns = 0usize;
        let mut goal = false;
        // No time left: the round ends before its first state, as in mdpsim.
        while round_left > 0 && !goal {
            let at_goal = match &world_round {
                Some(w) => w.is_goal(),
                None => p.model.is_goal(&s),
            };
            if at_goal {
                goal = true;
                reward += task.goal_reward;
                break;
            }
            if turns >= limits.turns {
                break;
            }
            let body = state_body(task, &s, rewards.then_some(reward));
            say(r, log, &format!("<state>{body}</state>"), false)?;
            let m = read_message(r)?.ok_or_else(|| bad("the client left in a round"))?;
            let a = match m.name.as_str() {
                "done" => break,
                "act" => {
                    let action = m
                        .child("action")
                        .ok_or_else(|| bad("<act> without an <action>"))?;
                    let mut it = action.children.iter();
                    let mut name = String::from("(");
                    name.push_str(&it.next().map(|c| c.text.clone()).unwrap_or_default());
                    for c in it {
                        name.push(' ');
                        name.push_str(&c.text);
                    }
                    name.push(')');
                    match p.actions.get(&name.to_ascii_lowercase()) {
                        None => {
                            let m = format!("<error>bad action \"{}\"</error>", escape(&name));
                            say(r, log, &m, true)?;
                            break;
                        }
                        Some(&a) if !p.model.applicable(a, &s) => {
                            let m = format!("<error>disabled action \"{}\"</error>", escape(&name));
                            say(r, log, &m, true)?;
                            break;
                        }
                        Some(&a) => a,
                    }
                }
                other => return Err(bad(format!("<{other}> where an action was due"))),
            };
            if left_ms(start) == 0 {
                // The session's time ran out while the client thought: not applied.
                break;
            }
            if let Some(w) = world_round.as_mut() {
                turns += 1;
                draw(&mut |rng| reward += w.act(a, rng));
                s = w.state();
                continue;
            }
            let outs = p.model.outcomes(a, &s);
            turns += 1;
            if outs.is_empty() {
                continue;
            }
            let mut pick = outs.len() - 1;
            draw(&mut |rng| pick = super::rounds::pick_outcome(&outs, rng));
            reward += outs[pick].reward;
            s = outs[pick].apply(&s);
        }
        let spent = (round_start.elapsed().as_millis() as u64).min(round_left);
        let body = state_body(task, &s, rewards.then_some(reward));
        let is_goal = if goal { "<is-goal/>" } else { "" };
        let reached = if goal { "<goal-reached/>" } else { "" };
        say(
            r,
            log,
            &format!(
                "<end-round><sessionID>{id}</sessionID><round>{k}</round><state>{is_goal}{body}</state>{reached}<time-spent>{spent}</time-spent><turns-used>{turns}</turns-used></end-round>"
            ),
            true,
        )?;
        log.rounds += 1;
        if goal {
            successes += 1;
            time_sum += spent;
        }
        metric_sum += match task.metric {
            Metric::MaximizeReward => reward,
            Metric::MaximizeGoalProbability => f64::from(u8::from(goal)),
            Metric::MinimizeSteps => -(turns as f64),
        };
    }
    log.successes = successes;
    let reached = if successes > 0 {
        format!(
            "<successes>{successes}</successes><time-average>{}</time-average>",
            short(time_sum as f64 / successes as f64)
        )
    } else {
        "<successes>0</successes>".to_string()
    };
    let metric = if limits.rounds > 0 {
        format!(
            "<metric-average>{}</metric-average>",
            short(metric_sum / limits.rounds as f64)
        )
    } else {
        String::new()
    };
    say(
        r,
        log,
        &format!(
            "<end-session><sessionID>{id}</sessionID><rounds>{}</rounds><goals><failed>{}</failed><reached>{reached}</reached></goals>{metric}</end-session>",
            limits.rounds,
            limits.rounds - successes
        ),
        true,
    )
}

/// A number as C++'s default stream format writes it (6 significant digits, no trailing
/// zeros): `0.5`, `4.75`, `1202`.
fn short(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let digits = 6 - 1 - x.abs().log10().floor() as i32;
    let mut s = format!("{:.*}", digits.max(0) as usize, x);
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    s
}

fn say<S: io::Read + Write>(
    r: &mut io::BufReader<S>,
    log: &mut SessionLog,
    msg: &str,
    logged: bool,
) -> io::Result<()> {
    if logged {
        log.lines.push(msg.to_string());
    }
    send(r.get_mut(), msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Option<Node> {
        read_message(&mut io::Cursor::new(s.as_bytes()))
            .ok()
            .flatten()
    }

    #[test]
    fn messages_parse_as_mdpsim_reads_them() {
        let n = parse("junk\n<act><action><name>go</name><term>a</term></action></act>").unwrap();
        assert_eq!(n.name, "act");
        let a = n.child("action").unwrap();
        assert_eq!(a.child_text("name"), Some("go"));
        assert_eq!(a.children.len(), 2);
        assert_eq!(parse("<round-request/>").unwrap().name, "round-request");
        assert_eq!(parse("<done></done>").unwrap().name, "done");
        let n = parse("<x a=\"1>2\" b='q'><y /></x>").unwrap();
        assert_eq!(n.children[0].name, "y");
        assert!(parse("<?xml version=\"1.0\"?><x/>").is_none());
        assert!(parse("<x><y>").is_none(), "a message cut off is an error");
        assert!(parse("").is_none());
        let deep = "<a>".repeat(40);
        assert!(parse(&deep).is_none());
    }

    #[test]
    fn values_print_as_mdpsim_prints_them() {
        assert_eq!(rational(-0.5), "-1/2");
        assert_eq!(rational(9.5), "19/2");
        assert_eq!(rational(3.0), "3");
        assert_eq!(parse_rational("-1/2"), Some(-0.5));
        assert_eq!(parse_rational("7"), Some(7.0));
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(4.75), "4.75");
        assert_eq!(short(1202.0), "1202");
        assert_eq!(short(2.0 / 3.0), "0.666667");
    }
}
