//! The typed syntax tree of a `.tw` file, with byte spans into its source.

use std::ops::Range;

/// A byte range in a file's source text.
pub type Span = Range<usize>;

/// A name as written, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name's text.
    pub name: String,
    /// Where the name is written.
    pub span: Span,
}

/// One parsed `.tw` file: a world or a module.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// The top-level items, in source order.
    pub items: Vec<Item>,
}

/// A top-level item of a file.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `use NAME`: loads the stdlib module of that name.
    Use(Ident),
    /// `tile NAME { solid empty }`.
    Tile(TileDecl),
    /// `kind NAME { … }`.
    Kind(KindDecl),
    /// `primitive NAME [reverse R] [once] { … }`.
    Primitive(PrimDecl),
    /// `let NAME = EXPR`.
    Let(LetDecl),
    /// `map { … }`.
    Map(MapDecl),
    /// `agent { … }`.
    Agent(AgentDecl),
    /// `place NAME: KIND at (COL, ROW) { … }`.
    Place(PlaceDecl),
    /// `couple S -> T, …` or `couple S => T, …`.
    Couple(CoupleDecl),
    /// `set KIND.PARAM = EXPR`.
    Set(SetDecl),
    /// `start { … }`: the block that places the agent.
    Start(Block),
    /// `goal EXPR`.
    Goal(Expr),
    /// `observe { NAME = EXPR … }`.
    Observe(ObserveDecl),
    /// `gravity AMOUNT when EXPR`.
    Gravity(GravityDecl),
    /// `every step { … }`: the block run after every primitive's effect.
    Every(Block),
}

impl Item {
    /// A short name of the item's keyword, for messages.
    pub fn keyword(&self) -> &'static str {
        match self {
            Item::Use(_) => "use",
            Item::Tile(_) => "tile",
            Item::Kind(_) => "kind",
            Item::Primitive(_) => "primitive",
            Item::Let(_) => "let",
            Item::Map(_) => "map",
            Item::Agent(_) => "agent",
            Item::Place(_) => "place",
            Item::Couple(_) => "couple",
            Item::Set(_) => "set",
            Item::Start(_) => "start",
            Item::Goal(_) => "goal",
            Item::Observe(_) => "observe",
            Item::Gravity(_) => "gravity",
            Item::Every(_) => "every",
        }
    }
}

/// `tile NAME { solid empty }`: a kind of map cell.
#[derive(Debug, Clone, PartialEq)]
pub struct TileDecl {
    /// The tile's name, used in map legends, `at(…)` and `any_at(…)`.
    pub name: Ident,
    /// `solid`: the tile blocks and supports the agent.
    pub solid: bool,
    /// `empty`: the tile is open space for gravity (`empty(dx, dy)`, `all_empty(…)`).
    pub empty: bool,
    /// Its `draw` declarations.
    pub draws: Vec<DrawDecl>,
}

/// `kind NAME { … }`: a kind of object, placed by `place`.
#[derive(Debug, Clone, PartialEq)]
pub struct KindDecl {
    /// The kind's name.
    pub name: Ident,
    /// `state` declarations: the variables each placed object has and changes.
    pub states: Vec<VarDecl>,
    /// `param` declarations: values fixed per placement (numbers, truth values, or objects).
    pub params: Vec<VarDecl>,
    /// `radius EXPR`: the interact reach, in pixels from the object's centre to the agent's.
    pub radius: Option<Expr>,
    /// `solid when EXPR`: while it holds, the object's cell blocks and supports like a wall.
    pub solid: Option<Expr>,
    /// `let` declarations local to the kind.
    pub lets: Vec<LetDecl>,
    /// `on EVENT, … [when GUARD] { … }` handlers.
    pub handlers: Vec<Handler>,
    /// Its `draw` declarations, in order.
    pub draws: Vec<DrawDecl>,
    /// The whole declaration.
    pub span: Span,
}

/// `draw SHAPE "#colour" [glyph "G"] [hand NUMBER] [when CONDITION]`: how the renderer draws a tile or an
/// object.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawDecl {
    /// The shape's name.
    pub shape: Ident,
    /// The colour as written (without quotes), and its span.
    pub colour: (String, Span),
    /// A glyph drawn over the shape (without quotes), and its span.
    pub glyph: Option<(String, Span)>,
    /// `hand EXPR`: a hand at that share of a half turn (objects only).
    pub hand: Option<Expr>,
    /// When it applies (objects only).
    pub when: Option<Expr>,
    /// The whole declaration.
    pub span: Span,
}

/// `state NAME: TYPE = EXPR`, `param NAME: TYPE = EXPR`, `var NAME: TYPE = EXPR`.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    /// The variable's name.
    pub name: Ident,
    /// The type as written: `bool`, `num`, or (for a `param`) a kind's name.
    pub ty: Ident,
    /// The default or initial value (always given for `var`).
    pub init: Option<Expr>,
}

/// An event a kind's handler runs on.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// `init`: at reset; the span of the keyword.
    Init(Span),
    /// `interact`: when `interact()` runs with the agent within the object's radius; the span
    /// of the keyword.
    Interact(Span),
    /// `change(VAR)`: when the named state variable changes value.
    Change(Ident),
}

/// `on EVENT, … [when GUARD] { … }` in a kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Handler {
    /// The events it runs on, in source order.
    pub events: Vec<Event>,
    /// `when GUARD`: the body runs only while it holds.
    pub guard: Option<Expr>,
    /// The statements it runs.
    pub body: Block,
}

/// `primitive NAME [reverse R] [once] { available EXPR  effect { … } }`: an action of the agent.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimDecl {
    /// The primitive's name.
    pub name: Ident,
    /// `reverse R`: its opposite (discovery ignores the reverse of the primitive it runs).
    pub reverse: Option<Ident>,
    /// `once`: an option running it lasts one step.
    pub once: bool,
    /// Every `available` clause, in source order; more than one is an error (E0005), none
    /// means always available.
    pub available: Vec<Expr>,
    /// Every `effect` block, in source order; the checker wants exactly one (E0005).
    pub effect: Vec<Block>,
    /// The whole declaration.
    pub span: Span,
}

/// `let NAME = EXPR`: a named expression, evaluated where it is used.
#[derive(Debug, Clone, PartialEq)]
pub struct LetDecl {
    /// The name.
    pub name: Ident,
    /// The expression it stands for.
    pub value: Expr,
}

/// `map { cell N  legend { … }  rows { … } }`: the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct MapDecl {
    /// `cell N`: the cell size in pixels (0 if the number does not parse), and the number's
    /// span.
    pub cell: Option<(f64, Span)>,
    /// The `legend` entries, in source order.
    pub legend: Vec<LegendEntry>,
    /// Each row of `rows`, top first: its text without the quotes, and the span of that text.
    pub rows: Vec<(String, Span)>,
    /// Whether a `rows` block is written (it may be empty).
    pub has_rows: bool,
    /// The whole `map` item.
    pub span: Span,
}

/// `'c' = TILE` in a map's legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// The character that stands for the tile in the rows.
    pub ch: char,
    /// The quoted character, quotes included.
    pub ch_span: Span,
    /// The tile's name.
    pub tile: Ident,
}

/// `agent { size W H  var NAME: TYPE = EXPR … }`.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentDecl {
    /// `size W H`: the agent's width and height in pixels (0 if a number does not parse),
    /// and the clause's span.
    pub size: Option<(f64, f64, Span)>,
    /// `var` declarations: the agent's extra variables.
    pub vars: Vec<VarDecl>,
}

/// `place NAME: KIND at (COL, ROW) { VAR = EXPR, … }`: an object on the map.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceDecl {
    /// The object's name.
    pub name: Ident,
    /// The name of its kind.
    pub kind: Ident,
    /// Its column (cells, 0 at the left; `i64::MAX` if the number does not fit), and span.
    pub col: (i64, Span),
    /// Its row (cells, 0 at the top; `i64::MAX` if the number does not fit), and span.
    pub row: (i64, Span),
    /// Initial values of states and values of parameters, in source order.
    pub inits: Vec<(Ident, Expr)>,
    /// The whole declaration.
    pub span: Span,
}

/// `OBJECT.FIELD` in a `couple` or `set` (for `set`, the object is a kind's name).
#[derive(Debug, Clone, PartialEq)]
pub struct VarPath {
    /// The name before the dot.
    pub object: Ident,
    /// The name after the dot.
    pub field: Ident,
}

impl VarPath {
    /// From the start of the object's name to the end of the field's.
    pub fn span(&self) -> Span {
        self.object.span.start..self.field.span.end
    }
}

/// `couple [!]S -> T, …` (two-way) or `couple [!]S => T, …` (one-way).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupleDecl {
    /// The variable whose changes act on the targets.
    pub source: VarPath,
    /// A `!` before the source, and its span (an error on a two-way coupling).
    pub source_not: Option<Span>,
    /// `=>`: the targets are set only when the source becomes true (false with `!`).
    pub one_way: bool,
    /// The arrow's span.
    pub arrow: Span,
    /// Each target: negated (`!`), and its path.
    pub targets: Vec<(bool, VarPath)>,
}

impl CoupleDecl {
    /// The span of a target with its `!`.
    pub fn target_span(&self, i: usize) -> Span {
        let (neg, p) = &self.targets[i];
        let s = p.span();
        if *neg {
            s.start.saturating_sub(1)..s.end
        } else {
            s
        }
    }
}

/// `set KIND.PARAM = EXPR`: the default of a kind's parameter for the whole world.
#[derive(Debug, Clone, PartialEq)]
pub struct SetDecl {
    /// The kind and the parameter.
    pub path: VarPath,
    /// The default.
    pub value: Expr,
}

/// `observe { NAME = EXPR … }`: the state vector a learner sees.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserveDecl {
    /// Each state variable's name and expression, in the vector's order.
    pub entries: Vec<(Ident, Expr)>,
    /// The whole item.
    pub span: Span,
}

/// `gravity AMOUNT when EXPR`.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityDecl {
    /// The fall per step, in pixels.
    pub amount: Expr,
    /// The condition under which the agent falls.
    pub when: Expr,
    /// The whole item.
    pub span: Span,
}

/// `{ … }`: statements run in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The statements, in source order.
    pub stmts: Vec<Stmt>,
    /// The block, braces included.
    pub span: Span,
}

/// A statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// `VAR = EXPR`, `obj.state = EXPR` or `agent.var = EXPR`.
    Assign {
        /// The assigned path: one name, or object (or `agent`) and field.
        target: Vec<Ident>,
        /// The value.
        value: Expr,
        /// The whole statement.
        span: Span,
    },
    /// `NAME(ARGS)`: `move`, `interact`, `take` or `consume` (the checker rejects others).
    Call {
        /// The statement's name.
        name: Ident,
        /// The arguments.
        args: Vec<Expr>,
        /// The whole statement.
        span: Span,
    },
    /// `if C { … } else { … }`.
    If {
        /// The condition.
        cond: Expr,
        /// Run when the condition holds.
        then: Block,
        /// Run otherwise; an `else if` is a block holding the one `if`.
        els: Option<Block>,
        /// The whole statement.
        span: Span,
    },
}

/// A prefix operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    /// `!`: logical not.
    Not,
    /// `-`: negation.
    Neg,
}

/// An infix operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `||`
    Or,
    /// `&&`
    And,
    /// `==`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl BinOp {
    /// The operation on values: booleans are 1.0 and 0.0, any non-zero value is true. The one
    /// definition that the simulator and the checker's constant folding share.
    #[inline(always)]
    pub fn apply(self, x: f64, y: f64) -> f64 {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        match self {
            BinOp::Add => x + y,
            BinOp::Sub => x - y,
            BinOp::Mul => x * y,
            BinOp::Div => x / y,
            BinOp::Lt => b(x < y),
            BinOp::Le => b(x <= y),
            BinOp::Gt => b(x > y),
            BinOp::Ge => b(x >= y),
            BinOp::Eq => b(x == y),
            BinOp::Ne => b(x != y),
            BinOp::And => b(x != 0.0 && y != 0.0),
            BinOp::Or => b(x != 0.0 || y != 0.0),
        }
    }

    /// The operator as written in source.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Or => "||",
            BinOp::And => "&&",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
}

/// An expression and its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What the expression is.
    pub kind: ExprKind,
    /// The whole expression.
    pub span: Span,
}

/// The forms of an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A number literal (NaN if it does not parse).
    Num(f64),
    /// `true` or `false`.
    Bool(bool),
    /// `name` or `object.field`.
    Path(Vec<Ident>),
    /// `NAME(ARGS)`: a call of a built-in function.
    Call(Ident, Vec<Expr>),
    /// A prefix operator and its operand.
    Unary(UnOp, Box<Expr>),
    /// An infix operator and its operands, left then right.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `if C { A } else { B }`: condition, then, else.
    If(Box<Expr>, Box<Expr>, Box<Expr>),
}
