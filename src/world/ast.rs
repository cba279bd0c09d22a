//! The typed syntax tree of a `.tw` file, with byte spans into its source.

use std::ops::Range;

pub type Span = Range<usize>;

#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Use(Ident),
    Tile(TileDecl),
    Kind(KindDecl),
    Primitive(PrimDecl),
    Let(LetDecl),
    Map(MapDecl),
    Agent(AgentDecl),
    Place(PlaceDecl),
    Couple(CoupleDecl),
    Set(SetDecl),
    Start(Block),
    Goal(Expr),
    Observe(ObserveDecl),
    Gravity(GravityDecl),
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

#[derive(Debug, Clone, PartialEq)]
pub struct TileDecl {
    pub name: Ident,
    pub solid: bool,
    pub empty: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct KindDecl {
    pub name: Ident,
    pub states: Vec<VarDecl>,
    pub params: Vec<VarDecl>,
    pub radius: Option<Expr>,
    pub solid: Option<Expr>,
    pub lets: Vec<LetDecl>,
    pub handlers: Vec<Handler>,
    pub span: Span,
}

/// `state NAME: TYPE = EXPR`, `param NAME: TYPE = EXPR`, `var NAME: TYPE = EXPR`.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    pub name: Ident,
    pub ty: Ident,
    pub init: Option<Expr>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Init(Span),
    Interact(Span),
    Change(Ident),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Handler {
    pub events: Vec<Event>,
    pub guard: Option<Expr>,
    pub body: Block,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PrimDecl {
    pub name: Ident,
    pub reverse: Option<Ident>,
    pub once: bool,
    pub available: Vec<Expr>,
    pub effect: Vec<Block>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LetDecl {
    pub name: Ident,
    pub value: Expr,
}

#[derive(Debug, Clone, PartialEq)]
pub struct MapDecl {
    pub cell: Option<(f64, Span)>,
    pub legend: Vec<LegendEntry>,
    pub rows: Vec<(String, Span)>,
    pub has_rows: bool,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub ch: char,
    pub ch_span: Span,
    pub tile: Ident,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AgentDecl {
    pub size: Option<(f64, f64, Span)>,
    pub vars: Vec<VarDecl>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlaceDecl {
    pub name: Ident,
    pub kind: Ident,
    pub col: (i64, Span),
    pub row: (i64, Span),
    pub inits: Vec<(Ident, Expr)>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct VarPath {
    pub object: Ident,
    pub field: Ident,
}

impl VarPath {
    pub fn span(&self) -> Span {
        self.object.span.start..self.field.span.end
    }
}

/// `couple [!]S -> T, …` (two-way) or `couple [!]S => T, …` (one-way).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupleDecl {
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

#[derive(Debug, Clone, PartialEq)]
pub struct SetDecl {
    pub path: VarPath,
    pub value: Expr,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ObserveDecl {
    pub entries: Vec<(Ident, Expr)>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GravityDecl {
    pub amount: Expr,
    pub when: Expr,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    Assign {
        target: Vec<Ident>,
        value: Expr,
        span: Span,
    },
    Call {
        name: Ident,
        args: Vec<Expr>,
        span: Span,
    },
    If {
        cond: Expr,
        then: Block,
        els: Option<Block>,
        span: Span,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Not,
    Neg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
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

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    Num(f64),
    Bool(bool),
    /// `name` or `object.field`.
    Path(Vec<Ident>),
    Call(Ident, Vec<Expr>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    If(Box<Expr>, Box<Expr>, Box<Expr>),
}
