//! The registry of diagnostic codes: one code, one meaning, across the whole tool.
//!
//! Every code a diagnostic carries is listed here with a title and a page that
//! `tsc explain CODE` prints. `docs/errors.md` is [`markdown`] of this table, and a test
//! (`tests/error_codes.rs`) keeps the table, that file and the codes the sources use in step.
//!
//! Families: `E00`–`E07` the `.tw` language (`E035x` objects and the start), `E08` the inputs
//! of runs (primitive and option lists, experience directories), `E09` plans checked against a
//! task, `E04` the PPDDL front end, `E05` grounding. `W` codes are warnings of the same family.

/// Where a code's diagnostics come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// A file of any kind that cannot be read.
    Files,
    /// The `.tw` world language (`tsc check`, and every command that loads a world).
    World,
    /// The inputs of runs: primitive lists, option lists, experience directories.
    Runs,
    /// Plans checked against a task (`tsc validate`).
    Plans,
    /// The PPDDL front end: syntax and checks.
    Ppddl,
    /// Grounding a PPDDL problem into a task.
    Grounding,
}

impl Family {
    /// Its heading in `docs/errors.md` and its name on a code's page (`tsc explain CODE`).
    pub fn title(self) -> &'static str {
        match self {
            Family::Files => "Files",
            Family::World => "The `.tw` world language",
            Family::Runs => "Inputs of runs",
            Family::Plans => "Plans",
            Family::Ppddl => "PPDDL",
            Family::Grounding => "Grounding",
        }
    }
}

/// One diagnostic code.
#[derive(Debug, Clone, Copy)]
pub struct Code {
    /// `E` (error) or `W` (warning) and four digits.
    pub code: &'static str,
    /// The group of codes it belongs to.
    pub family: Family,
    /// One line: what the code means.
    pub title: &'static str,
    /// The page: what triggers it and how to fix it (plain text, paragraphs split by blank
    /// lines, code in backquotes).
    pub text: &'static str,
}

use Family::*;

/// Every code, by family (the order of `docs/errors.md`).
pub const CODES: &[Code] = &[
    Code {
        code: "E0000",
        family: Files,
        title: "a file cannot be read",
        text:
            "The file does not exist, is a directory, or cannot be opened. The message gives the \
               operating system's reason.\n\nCheck the path; `tsc` reads worlds (`.tw`), PPDDL \
               files (`.ppddl`, `.pddl`, or any other name), plans and experience directories.",
    },
    Code {
        code: "E0001",
        family: World,
        title: "syntax error",
        text: "The parser met something the grammar (`grammar/tw.pest`) does not allow there: an \
               unexpected token, a missing brace, brackets nested more than the limit, or one \
               expression with too many operands.\n\nThe label says what was expected. \
               Statements need no separator; `;` is allowed between them.",
    },
    Code {
        code: "E0002",
        family: World,
        title: "unknown module",
        text: "`use NAME` names no module of the standard library. The modules are `platform` \
               (tiles, gravity, the four moves) and `objects` (door, lever, key, bolt, treasure, \
               `interact`).",
    },
    Code {
        code: "E0003",
        family: World,
        title: "a name defined twice, or a built-in name reused",
        text: "Kinds, tiles, primitives, objects, `let`s, states and parameters share one name \
               space per scope, with the modules a world uses. A name may be defined once and \
               may not be a built-in (`cell`, `width`, `agent`, the built-in functions, the types \
               `bool` and `num`).\n\nRename one of the two.",
    },
    Code {
        code: "E0004",
        family: World,
        title: "a world-only item in a module",
        text: "`map`, `place`, `couple`, `set`, `start`, `goal` and `observe` belong in a world. \
               A file without them is a module (kinds, tiles, primitives, `let`s).",
    },
    Code {
        code: "E0005",
        family: World,
        title: "a missing or repeated item",
        text:
            "A world needs one `map`, one `start` (setting `agent.x` and `agent.y`), one `goal`, \
               one `observe` block with at least one entry and at least one primitive (at most \
               64). A primitive needs one `effect` (and at most one `available`); a kind that can \
               be interacted with needs a `radius`; `gravity` is given at most once.",
    },
    Code {
        code: "E0006",
        family: World,
        title: "a module where a world is needed",
        text: "The command runs a world, and this file has no `map`, `start`, `goal` or \
               `observe`: it is a module. `tsc check` checks modules; the other commands need a \
               world that uses them.",
    },
    Code {
        code: "E0007",
        family: World,
        title: "an empty file",
        text: "The file holds nothing but blank space and comments. A world uses modules \
               (`use platform`) and adds a map, objects, a start, a goal and a state vector; see \
               `examples/treasure.tw`.",
    },
    Code {
        code: "E0008",
        family: World,
        title: "the formatter lost its place",
        text: "`tsc fmt` prints a `.tw` file token by token from its parse tree and found a token \
               other than the one it expected: a bug of the formatter, not of the file. The file \
               is left as it was; please report it with the file attached.",
    },
    Code {
        code: "E0101",
        family: World,
        title: "unknown kind",
        text: "`place NAME: KIND at (…)`, `set KIND.PARAM` or a parameter's type names no kind. \
               The help suggests a near name; `use objects` declares door, lever, key, bolt and \
               treasure.",
    },
    Code {
        code: "E0102",
        family: World,
        title: "unknown tile",
        text: "A legend entry or `at(dx, dy, TILE)` names no tile. `use platform` declares \
               `open`, `wall` and `ladder`; `tile NAME { solid }` declares one.",
    },
    Code {
        code: "E0103",
        family: World,
        title: "unknown object",
        text: "`OBJ.VAR` names no placed object. Objects are named by `place NAME: KIND at (…)`.",
    },
    Code {
        code: "E0104",
        family: World,
        title: "unknown field or variable",
        text: "The object, kind or agent has no state, parameter or field of this name. The \
               agent's fields are `x`, `y` (pixels), `row`, `col` (its cell), `w`, `h` and the \
               `var`s of `agent` blocks.",
    },
    Code {
        code: "E0105",
        family: World,
        title: "unknown primitive",
        text: "`reverse R` names no primitive of the world or its modules.",
    },
    Code {
        code: "E0106",
        family: World,
        title: "unknown function, statement or type",
        text: "A call names no built-in function (`uniform`, `normal`, `chance`, `round`, \
               `floor`, `abs`, `min`, `max`, `at`, `any_at`, `solid`, `empty`, `all_empty`, \
               `interactable`, `has`, `on_map`, `gone`), no statement (`move`, `interact`, \
               `take`, `consume`), or a state's type is not `bool` or `num`.",
    },
    Code {
        code: "E0107",
        family: World,
        title: "unknown name",
        text: "A name in an expression is not a `let`, a state or parameter in scope, an object \
               or a built-in constant (`cell`, `cols`, `rows`, `width`, `height`).",
    },
    Code {
        code: "E0108",
        family: World,
        title: "unknown parameter",
        text: "A `place … { NAME = … }` or `set KIND.NAME` names no parameter or state of the \
               kind.",
    },
    Code {
        code: "E0200",
        family: World,
        title: "wrong type",
        text: "A value of one type where another is needed: a number where a truth value is \
               expected (`if`, `&&`, `goal`, `available`), an object where a number is, two \
               branches of `if` of different types, a comparison of unlike values, a coupling of \
               a number (only truth values couple), or a state declared of a kind.",
    },
    Code {
        code: "E0201",
        family: World,
        title: "wrong number of arguments",
        text: "A built-in function or statement was given more or fewer arguments than it \
               takes; the help shows its signature.",
    },
    Code {
        code: "E0202",
        family: World,
        title: "a value that must be a constant or a whole number",
        text: "The offsets of the geometric built-ins (`at`, `solid`, `empty`, …) must be \
               constants (numbers, `cell`, `agent.w`, `agent.h` and arithmetic on them); the \
               agent's size must be whole pixels, at least 1; a range `y0 … y1` must not be \
               empty.",
    },
    Code {
        code: "E0203",
        family: World,
        title: "chance where none is allowed",
        text: "`uniform`, `normal` and `chance` draw random numbers. They may appear in effects, \
               handlers, `start` and initial values, but not in `available`, `solid when`, the \
               goal or the `observe` block: a condition must have one answer in a state.",
    },
    Code {
        code: "E0204",
        family: World,
        title: "an observed value is not finite at run time",
        text: "An entry of the `observe` block was NaN or infinite in some state the runs \
               reached (a division by a value that can be 0). The learner cannot place such a \
               state; `tsc compile` and `tsc plan` stop, pointing at the entry.\n\nKeep every \
               observed value finite, e.g. `max(d, 1)` under a division.",
    },
    Code {
        code: "W0205",
        family: World,
        title: "the goal reads a state that `observe` does not give",
        text: "The goal depends on a state variable (or `has(obj)`, or the agent's cell) that \
               no entry of the `observe` block determines. A learner tells where the goal holds \
               only from what it observes: it cannot learn this goal, and `tsc compile` says \
               so.\n\nObserve what the goal reads, e.g. `gold_x = gold.x / width` for \
               `has(gold)` (the treasure's position moves to the bag).",
    },
    Code {
        code: "E0300",
        family: World,
        title: "map rows of unequal length",
        text: "Every row of `map { rows { … } }` must have as many cells as the first.",
    },
    Code {
        code: "E0301",
        family: World,
        title: "unknown map character",
        text: "A map row holds a character the `legend` does not define. Add it, e.g. \
               `legend { '/' = wall 'L' = ladder ' ' = open }`.",
    },
    Code {
        code: "E0302",
        family: World,
        title: "a legend character given twice",
        text: "Each character of the legend means one tile.",
    },
    Code {
        code: "E0303",
        family: World,
        title: "a map without rows",
        text: "The map has no rows, or its first row is empty. Give one quoted string per row, \
               row 0 at the top.",
    },
    Code {
        code: "E0304",
        family: World,
        title: "a bad cell size",
        text: "`cell N` must be a whole number of pixels from 2 to 4096.",
    },
    Code {
        code: "W0305",
        family: World,
        title: "a ladder whose foot stands on a solid tile",
        text: "A run of `ladder` cells (the `platform` module's climbing tile) ends on a solid \
               tile, so its foot lies in a row the agent walks on. Climbing needs a ladder under \
               the agent's centre and `platform` allows no walking where both climbs are open, \
               as they are at such a foot: an agent that walks into it can only climb. With a \
               solid tile above the run too, it leads nowhere and the agent can never walk \
               again (discovery finds only the four moves); with an open top, the floor is cut \
               at that column and the ladder leads only up.\n\nA ladder that joins two floors \
               fills the wall row between them, above an open cell of the lower floor: put the \
               `L` in the wall row, not in the row the agent walks on. Doors count as open.",
    },
    Code {
        code: "E0350",
        family: World,
        title: "an object inside a solid tile",
        text: "`place … at (COL, ROW)` puts the object in a cell whose tile is solid (a wall). \
               Objects stand in open cells; columns and rows count from 0 at the top left.",
    },
    Code {
        code: "E0351",
        family: World,
        title: "an object off the map",
        text: "The column or row of `place … at (COL, ROW)` is outside the map.",
    },
    Code {
        code: "E0352",
        family: World,
        title: "an object without a required parameter",
        text: "The kind declares a parameter without a default (`param key: key`), and the \
               placement gives it no value: `place b: bolt at (1, 11) { key = k }`.",
    },
    Code {
        code: "E0353",
        family: World,
        title: "two solid objects in one cell",
        text: "Two objects that can be solid (doors) are placed in the same cell.",
    },
    Code {
        code: "E0354",
        family: World,
        title: "the start puts the agent inside a solid cell",
        text: "Some draw of the `start` block (64 are tried) puts the agent's body inside a \
               solid tile or object, or off the map. The agent could never move; discovery would \
               find no options.\n\nStart the agent in an open cell: `agent.x` is its centre, \
               `agent.y` its top edge, in pixels.",
    },
    Code {
        code: "W0501",
        family: World,
        title: "a reverse that is not mutual",
        text: "`primitive a reverse b`, but `b` does not name `a` as its reverse. Discovery \
               ignores the reverse of the primitive it runs; a one-sided pair is usually a slip.",
    },
    Code {
        code: "E0360",
        family: World,
        title: "a drawing that cannot be drawn",
        text: "`draw SHAPE \"#colour\" [glyph \"G\"] [hand NUMBER] [when CONDITION]` tells \
               `tsc render` how to draw a tile or the objects of a kind. The shape is one of \
               `fill`, `square`, `circle`, `diamond`, `ladder`, `bar`; the colour is `#rgb` or \
               `#rrggbb`; a glyph has one to three characters; a hand (objects only) is a \
               number, 0 pointing left, 0.5 up, 1 right. A tile has no state, so it is drawn \
               one way: one `draw`, without `when` or `hand`.",
    },
    Code {
        code: "E0600",
        family: World,
        title: "not assignable",
        text: "The left side of `=` is not a state variable of an object or kind, nor an \
               agent `var`. `agent.x` and `agent.y` are set only in `start`; the agent moves \
               with `move(dx, dy)`.",
    },
    Code {
        code: "E0601",
        family: World,
        title: "a statement or value out of place",
        text: "A statement used as a value, a value used as a statement, a statement where it \
               is not allowed (`move` outside effects and `every step`, `interact()` outside \
               effects), or a variable coupled to itself.",
    },
    Code {
        code: "E0602",
        family: World,
        title: "`!` before the source of a two-way coupling",
        text: "`couple S -> T` follows both changes of `S`; a `!` before `S` means nothing. \
               Negate the targets instead (`couple S -> !T`), or write a one-way trigger \
               (`couple !S => T`).",
    },
    Code {
        code: "E0603",
        family: World,
        title: "two couplings set one variable to different values",
        text: "On the same change of a source, two couplings set one target to opposite \
               values. Remove one, or make them agree.",
    },
    Code {
        code: "W0604",
        family: World,
        title: "the same coupling written twice",
        text: "A coupling repeats another; the second does nothing.",
    },
    Code {
        code: "W0605",
        family: World,
        title: "a one-way trigger on state that `observe` does not give",
        text: "`couple S => T` sets `T` when `S` changes one way and leaves it when `S` changes \
               back. When `S` can change back (a lever) and no entry of the `observe` block \
               gives back `T`, the learner sees the same state whether the trigger has acted or \
               not (a lever up, its door open or shut), and a model of what it sees plans \
               through a door that may be shut.\n\nObserve the target (`door_closed = \
               d.closed`), or make the coupling two-way (`->`) if the target should follow both \
               changes.",
    },
    Code {
        code: "E0700",
        family: World,
        title: "a definition in terms of itself",
        text: "A `let` uses itself, directly or through other `let`s, or a chain of `let`s is \
               nested more than 64 deep.",
    },
    Code {
        code: "E0801",
        family: Runs,
        title: "unknown primitive in a list of primitives",
        text: "A line of the primitive list given to `tsc simulate --script` names no primitive \
               of the world. One primitive a line; `#` starts a comment.",
    },
    Code {
        code: "E0810",
        family: Runs,
        title: "an experience directory that cannot be read",
        text: "A file of the directory given to `--from-experience` (as `tsc explore` writes \
               it: `run.json`, `transitions.csv`, `initiation.csv`, `starts.csv`) is missing, \
               malformed, or does not fit the world (other state variables or options). The \
               message says which file and where.",
    },
    Code {
        code: "E0820",
        family: Runs,
        title: "not an option",
        text: "A line of the option list given to `tsc simulate --options` is not \
               `(primitive, primitive)` or `(primitive, {})`. One option a line, as \
               `tsc discover` prints them; `#` starts a comment.",
    },
    Code {
        code: "E0821",
        family: Runs,
        title: "unknown primitive in an option",
        text: "An option of the list names a primitive the world does not declare.",
    },
    Code {
        code: "W0840",
        family: Runs,
        title: "the learned model does not predict the world",
        text: "`tsc plan WORLD` ran the plan's options in the world, and the rollouts reached \
               the goal at a rate the model's goal probability puts out of reach (a chance \
               below 1 in 1000 on a binomial count, and a gap over 0.1): the domain learned is \
               wrong for this world. The warning names the actions the world contradicted \
               most (options that could not start where the model said they could, outcomes \
               the model does not have); `--trace` records every run, and `tsc compile \
               --explain` shows what each of their partitions learned. More refinement \
               (`--refine N`), another `--seed`, or a longer exploration may learn it; a world \
               that stays wrong is worth a report, with the world and the seed.",
    },
    Code {
        code: "E0830",
        family: Runs,
        title: "a trace that cannot be drawn",
        text: "The trace given to `tsc render --trace` is not what `tsc plan WORLD --trace` \
               writes (one JSON object a line, each with its `rollout`), a line of the rollout \
               drawn lacks the world's states (`world_before`, `world_after`: a trace of an \
               older tsc) or names a variable the world does not have (a trace of another \
               world), or the trace holds no option of the rollout asked for.",
    },
    Code {
        code: "E0901",
        family: Plans,
        title: "not a ground action",
        text: "A line of a plan is not one ground action `(name arg …)`. One action a line; \
               `;` starts a comment.",
    },
    Code {
        code: "E0902",
        family: Plans,
        title: "no such ground action",
        text: "The plan names an action the grounded task does not have (a misspelt name, \
               wrong arguments, or an action whose precondition can never hold).",
    },
    Code {
        code: "W0901",
        family: Plans,
        title: "a step of the plan can fail",
        text: "The step's precondition is false with the given probability in the states the \
               plan reaches there.",
    },
    Code {
        code: "W0902",
        family: Plans,
        title: "the plan can end without the goal",
        text: "After the last step the goal does not hold with the given probability.",
    },
    Code {
        code: "E0401",
        family: Ppddl,
        title: "PPDDL syntax error",
        text: "An unexpected token, an unclosed parenthesis, or a form the PPDDL grammar does \
               not allow at that place (a keyword used as a name, parameters without \
               parentheses, an effect where none can be).",
    },
    Code {
        code: "E0402",
        family: Ppddl,
        title: "a section given twice",
        text: "A domain or problem gives a section (`:predicates`, `:init`, …) twice. Merge \
               them into one.",
    },
    Code {
        code: "E0403",
        family: Ppddl,
        title: "a problem that names no domain",
        text: "A problem needs `(:domain NAME)`.",
    },
    Code {
        code: "E0404",
        family: Ppddl,
        title: "parentheses nested too deep",
        text: "The file nests parentheses deeper than the parser's limit (a guard against \
               inputs that would exhaust the stack).",
    },
    Code {
        code: "E0410",
        family: Ppddl,
        title: "no problem to ground",
        text: "Grounding and planning need a `(define (problem …))`; the files given hold only \
               domains.",
    },
    Code {
        code: "E0411",
        family: Ppddl,
        title: "more than one problem",
        text: "Grounding and planning take one problem; give the one to solve.",
    },
    Code {
        code: "E0412",
        family: Ppddl,
        title: "a problem whose domain is not given",
        text: "The problem's `(:domain NAME)` names a domain that none of the files given \
               defines. Give the domain's file too, or correct the name.",
    },
    Code {
        code: "E0420",
        family: Ppddl,
        title: "unknown requirement",
        text: "A `:requirements` entry is not a PPDDL requirement.",
    },
    Code {
        code: "E0421",
        family: Ppddl,
        title: "defined twice",
        text: "A type, constant, predicate, function, action, object, domain or problem is \
               defined twice.",
    },
    Code {
        code: "E0422",
        family: Ppddl,
        title: "unknown type",
        text: "A type is used that `:types` does not declare (and is not `object`).",
    },
    Code {
        code: "E0423",
        family: Ppddl,
        title: "cyclic type hierarchy",
        text: "A type is its own ancestor through `:types`.",
    },
    Code {
        code: "E0424",
        family: Ppddl,
        title: "a variable declared twice",
        text: "Two parameters of an action, or two variables of one quantifier, share a name.",
    },
    Code {
        code: "E0426",
        family: Ppddl,
        title: "wrong number of arguments",
        text: "A predicate or function is used with more or fewer arguments than declared; `=` \
               takes two.",
    },
    Code {
        code: "E0427",
        family: Ppddl,
        title: "type mismatch",
        text: "An argument's type is not the declared type of that position (nor a subtype).",
    },
    Code {
        code: "E0428",
        family: Ppddl,
        title: "unknown variable",
        text: "`?x` is neither a parameter of the action nor a variable of an enclosing \
               quantifier.",
    },
    Code {
        code: "E0429",
        family: Ppddl,
        title: "unknown object",
        text: "A name is neither a constant of the domain nor an object of the problem.",
    },
    Code {
        code: "E0430",
        family: Ppddl,
        title: "unknown predicate",
        text: "A predicate is used that `:predicates` does not declare.",
    },
    Code {
        code: "E0431",
        family: Ppddl,
        title: "unknown function",
        text: "A function is used that `:functions` does not declare.",
    },
    Code {
        code: "E0432",
        family: Ppddl,
        title: "a reserved function out of place",
        text: "`reward`, `total-time` and `goal-achieved` are maintained by the planner: they \
               cannot be read in conditions or given an initial value.",
    },
    Code {
        code: "E0433",
        family: Ppddl,
        title: "must be a constant",
        text: "A probability, or a reward increment or decrement, must be a constant number.",
    },
    Code {
        code: "E0434",
        family: Ppddl,
        title: "a goal reward without `:rewards`",
        text: "`(:goal-reward …)` needs the `:rewards` requirement.",
    },
    Code {
        code: "E0436",
        family: Ppddl,
        title: "a probability outside [0, 1]",
        text: "Each probability of `(probabilistic p1 e1 …)` must lie in [0, 1].",
    },
    Code {
        code: "E0437",
        family: Ppddl,
        title: "outcome probabilities above 1",
        text: "The probabilities of one `probabilistic` effect add up to more than 1. (Less than \
               1 is allowed: the rest is the empty outcome.)",
    },
    Code {
        code: "E0438",
        family: Ppddl,
        title: "`=` as an effect",
        text: "Equality is not a fact that an effect can add or delete.",
    },
    Code {
        code: "E0439",
        family: Ppddl,
        title: "`(reward)` assigned or scaled",
        text: "Only `increase` and `decrease` change the reward (not `assign`, `scale-up` or \
               `scale-down`).",
    },
    Code {
        code: "E0440",
        family: Ppddl,
        title: "not a number",
        text: "A number is malformed, or a constant expression divides by zero.",
    },
    Code {
        code: "E0441",
        family: Ppddl,
        title: "a conditional or quantified effect in `:init`",
        text: "The initial state is a list of facts (and function values); `when` and `forall` \
               belong in actions.",
    },
    Code {
        code: "W0401",
        family: Ppddl,
        title: "a feature without its requirement",
        text: "The domain uses a feature (types, negative preconditions, probabilistic \
               effects, …) without declaring the requirement PPDDL asks for. `tsc` reads it \
               anyway; other planners may not. The help names the requirement to add.",
    },
    Code {
        code: "W0403",
        family: Ppddl,
        title: "a negative initial fact",
        text: "`(not (p))` in `:init` does nothing: facts not listed are false.",
    },
    Code {
        code: "W0404",
        family: Ppddl,
        title: "a problem without a goal",
        text: "Without a goal no state ends an episode; only rewards can guide a planner.",
    },
    Code {
        code: "W0405",
        family: Ppddl,
        title: "an object that is already a constant",
        text: "The problem declares an object the domain already has as a constant.",
    },
    Code {
        code: "W0406",
        family: Ppddl,
        title: "a reserved function declared",
        text: "`reward`, `total-time` and `goal-achieved` are built in; their declaration in \
               `:functions` is ignored.",
    },
    Code {
        code: "W0407",
        family: Ppddl,
        title: "changes of a function dropped when grounding",
        text: "The planner keeps the reward and no other numeric function: changes of this \
               function are not seen by any plan.",
    },
    Code {
        code: "W0408",
        family: Ppddl,
        title: "a metric the bundled planner cannot optimise",
        text: "Valid PPDDL, but `tsc ground` and `tsc plan` refuse it (E0502). Use \
               `(:metric maximize (reward))`, `(:metric maximize (goal-achieved))` or \
               `(:metric minimize (total-time))`.",
    },
    Code {
        code: "W0409",
        family: Ppddl,
        title: "an atom without parentheses",
        text: "A 0-ary predicate written bare, `dead` for `(dead)`, in a condition, an effect \
               or `:init`. The PPDDL 1.0 grammar (Younes et al., JAIR 24, 2005, Appendix A) \
               allows it and mdpsim reads it, and `tsc` reads it as the atom; many PDDL tools \
               read only `(dead)`, which `tsc fmt` prints. Silence it with `--allow W0409`.",
    },
    Code {
        code: "W0410",
        family: Ppddl,
        title: "a function without parentheses",
        text: "A 0-ary function written bare, `(decrease reward 1)` for `(decrease (reward) \
               1)`. The PPDDL 1.0 grammar allows it and mdpsim reads it, and `tsc` reads it as \
               the function term; many PDDL tools read only `(reward)`, which `tsc fmt` prints. \
               (`total-time` and `goal-achieved`, which the IPPC files write bare, get no \
               warning.) Silence it with `--allow W0410`.",
    },
    Code {
        code: "E0500",
        family: Grounding,
        title: "cannot ground the problem",
        text: "Grounding stopped; the diagnostics below it (E0501) say where.",
    },
    Code {
        code: "E0501",
        family: Grounding,
        title: "a grounding error",
        text: "A construct that cannot be grounded (for instance a numeric condition the \
               planner does not support), or a task too large to ground within the work limit.",
    },
    Code {
        code: "E0502",
        family: Grounding,
        title: "a metric that cannot be planned for",
        text: "The bundled planner optimises `maximize (reward)`, `maximize goal-achieved` or \
               `minimize total-time`; this metric is none of them.",
    },
];

/// The entry of `code` (case-insensitive).
pub fn lookup(code: &str) -> Option<&'static Code> {
    CODES.iter().find(|c| c.code.eq_ignore_ascii_case(code))
}

/// Whether `code` looks like a diagnostic code (`E` or `W` and four digits).
pub fn is_code(code: &str) -> bool {
    let b = code.as_bytes();
    b.len() == 5
        && matches!(b[0].to_ascii_uppercase(), b'E' | b'W')
        && b[1..].iter().all(u8::is_ascii_digit)
}

/// The page `tsc explain CODE` prints.
pub fn page(c: &Code) -> String {
    let kind = if c.code.starts_with('W') {
        "warning"
    } else {
        "error"
    };
    let mut out = format!("{}: {} ({kind}, {})\n\n", c.code, c.title, c.family.title());
    out.push_str(&wrap(c.text, 88));
    out
}

/// The index: one line a code.
pub fn index() -> String {
    let mut out = String::new();
    for c in CODES {
        out.push_str(&format!("{}  {}\n", c.code, c.title));
    }
    out
}

/// `docs/errors.md`: the registry as one page, by family.
pub fn markdown() -> String {
    let mut out = String::from(
        "# Diagnostic codes\n\n\
         Every diagnostic of `tsc` carries one of these codes; `tsc explain CODE` prints its \
         entry. This page is generated from `src/codes.rs` (`tsc explain --markdown`); a test \
         keeps the two, and the codes the sources use, in step.\n",
    );
    let families = [Files, World, Runs, Plans, Ppddl, Grounding];
    for f in families {
        out.push_str(&format!("\n## {}\n", f.title()));
        for c in CODES.iter().filter(|c| c.family == f) {
            out.push_str(&format!("\n### {}: {}\n\n", c.code, c.title));
            for (i, para) in c.text.split("\n\n").enumerate() {
                if i > 0 {
                    out.push('\n');
                }
                out.push_str(&wrap(para, 96));
            }
        }
    }
    out
}

/// `text` wrapped at `width` columns, paragraphs (split by blank lines) kept apart.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    for (i, para) in text.split("\n\n").enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let mut line = String::new();
        for word in para.split_whitespace() {
            if !line.is_empty() && line.len() + 1 + word.len() > width {
                out.push_str(&line);
                out.push('\n');
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        if !line.is_empty() {
            out.push_str(&line);
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_well_formed() {
        let mut seen = std::collections::BTreeSet::new();
        for c in CODES {
            assert!(seen.insert(c.code), "{} is in the table twice", c.code);
            assert!(is_code(c.code), "{}", c.code);
            assert!(!c.title.is_empty() && !c.text.is_empty(), "{}", c.code);
        }
    }

    #[test]
    fn lookup_ignores_case_and_rejects_unknown_codes() {
        assert_eq!(lookup("e0412").map(|c| c.code), Some("E0412"));
        assert!(lookup("E9999").is_none());
        assert!(is_code("w0205") && !is_code("E041") && !is_code("X0412"));
    }

    #[test]
    fn a_page_names_the_code_its_kind_and_wraps_its_text() {
        let p = page(lookup("W0205").unwrap());
        assert!(p.starts_with("W0205: the goal reads"), "{p}");
        assert!(p.contains("(warning, The `.tw` world language)"), "{p}");
        assert!(p.lines().skip(1).all(|l| l.chars().count() <= 88), "{p}");
    }
}
