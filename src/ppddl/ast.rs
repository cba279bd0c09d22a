//! The PPDDL abstract syntax tree: what the parser gives, the checker and the grounder read,
//! and the printer writes back as canonical PPDDL.
//!
//! Every node carries a [`Span`] into the source it came from. Spans are not part of a node's
//! meaning: two nodes that differ only in where they were written compare equal, so that
//! "print, then parse" can be tested with `==`. A node built by a program (the abstraction
//! pass emits domains from scratch) uses `Span::default()`; the builders below do that.

use crate::diag::FileId;
use std::ops::Range;

/// Where a node was written: a file and a byte range. Always equal to any other span.
#[derive(Debug, Clone, Copy, Default)]
pub struct Span {
    pub file: FileId,
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Self {
        Span { file, start, end }
    }

    pub fn range(&self) -> Range<usize> {
        self.start..self.end
    }
}

impl PartialEq for Span {
    fn eq(&self, _: &Span) -> bool {
        true
    }
}

/// A name as written (predicates, types, objects, actions; variables without their `?`).
#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

impl Name {
    pub fn new(text: impl Into<String>) -> Self {
        Name {
            text: text.into(),
            span: Span::default(),
        }
    }

    pub fn at(text: impl Into<String>, span: Span) -> Self {
        Name {
            text: text.into(),
            span,
        }
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// A number as written (`3/4`, `0.772`, `-2`): the text is kept so that the printer writes it
/// back unchanged and the checker can sum probabilities exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    pub text: String,
    pub value: f64,
    pub span: Span,
}

impl Number {
    /// Parses an integer, a decimal or a rational; None when the text is none of them.
    pub fn parse(text: &str, span: Span) -> Option<Number> {
        let value = match text.split_once('/') {
            Some((n, d)) => {
                let n: f64 = n.parse().ok()?;
                let d: f64 = d.parse().ok()?;
                n / d
            }
            None => text.parse().ok()?,
        };
        Some(Number {
            text: text.to_string(),
            value,
            span,
        })
    }

    /// A number from a value: the shortest decimal that reads back as the same `f64`.
    pub fn from_f64(value: f64) -> Number {
        let mut text = format!("{value}");
        if text.contains('e') || text.contains("inf") || text.contains("NaN") {
            text = format!("{value:.17}");
        }
        Number {
            text,
            value,
            span: Span::default(),
        }
    }

    /// The exact value as a fraction `num / den` (den > 0), when it fits in 128 bits.
    pub fn rational(&self) -> Option<(i128, i128)> {
        let t = self.text.as_str();
        let (neg, t) = match t.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, t),
        };
        let (num, den) = if let Some((n, d)) = t.split_once('/') {
            (n.parse::<i128>().ok()?, d.parse::<i128>().ok()?)
        } else if let Some((i, f)) = t.split_once('.') {
            let digits = format!("{i}{f}");
            let num = if digits.is_empty() {
                0
            } else {
                digits.parse::<i128>().ok()?
            };
            (num, 10i128.checked_pow(u32::try_from(f.len()).ok()?)?)
        } else {
            (t.parse::<i128>().ok()?, 1)
        };
        if den == 0 {
            return None;
        }
        Some((if neg { -num } else { num }, den))
    }
}

/// A requirement flag, without its colon, in lower case: `probabilistic-effects`.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirement {
    pub name: String,
    pub span: Span,
}

impl Requirement {
    pub fn new(name: impl Into<String>) -> Self {
        Requirement {
            name: name.into(),
            span: Span::default(),
        }
    }
}

/// A type: one name, or `(either t1 t2 ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Type {
    pub names: Vec<Name>,
    pub span: Span,
}

impl Type {
    pub fn named(name: impl Into<String>) -> Self {
        Type {
            names: vec![Name::new(name)],
            span: Span::default(),
        }
    }
}

/// A name with its type, as in `?b - block` or `b1 - block`; `ty` is None when none is given.
#[derive(Debug, Clone, PartialEq)]
pub struct Typed {
    pub name: Name,
    pub ty: Option<Type>,
}

impl Typed {
    pub fn untyped(name: impl Into<String>) -> Self {
        Typed {
            name: Name::new(name),
            ty: None,
        }
    }

    pub fn of_type(name: impl Into<String>, ty: impl Into<String>) -> Self {
        Typed {
            name: Name::new(name),
            ty: Some(Type::named(ty)),
        }
    }
}

/// An argument: an object or constant, or a variable (its name without the `?`).
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    Object(Name),
    Var(Name),
}

impl Term {
    pub fn name(&self) -> &Name {
        match self {
            Term::Object(n) | Term::Var(n) => n,
        }
    }

    pub fn span(&self) -> Span {
        self.name().span
    }
}

/// `(pred t1 t2 ...)`; the predicate `=` is equality.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    pub predicate: Name,
    pub args: Vec<Term>,
    pub span: Span,
}

impl Atom {
    /// A ground atom over objects: `Atom::new("on", &["b1", "b2"])`.
    pub fn new(predicate: impl Into<String>, args: &[&str]) -> Self {
        Atom {
            predicate: Name::new(predicate),
            args: args.iter().map(|a| Term::Object(Name::new(*a))).collect(),
            span: Span::default(),
        }
    }

    pub fn with_args(predicate: impl Into<String>, args: Vec<Term>) -> Self {
        Atom {
            predicate: Name::new(predicate),
            args,
            span: Span::default(),
        }
    }

    pub fn is_equality(&self) -> bool {
        self.predicate.text == "="
    }
}

/// A predicate or function declaration: `(on ?b1 ?b2 - block)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    pub name: Name,
    pub params: Vec<Typed>,
    pub span: Span,
}

impl Signature {
    pub fn new(name: impl Into<String>, params: Vec<Typed>) -> Self {
        Signature {
            name: Name::new(name),
            params,
            span: Span::default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparator {
    Lt,
    Le,
    Eq,
    Ge,
    Gt,
}

impl Comparator {
    pub fn as_str(self) -> &'static str {
        match self {
            Comparator::Lt => "<",
            Comparator::Le => "<=",
            Comparator::Eq => "=",
            Comparator::Ge => ">=",
            Comparator::Gt => ">",
        }
    }
}

/// A goal description: preconditions, `when` conditions, goals.
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    pub kind: FormulaKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum FormulaKind {
    Atom(Atom),
    And(Vec<Formula>),
    Or(Vec<Formula>),
    Not(Box<Formula>),
    Imply(Box<Formula>, Box<Formula>),
    Exists(Vec<Typed>, Box<Formula>),
    Forall(Vec<Typed>, Box<Formula>),
    Compare(Comparator, FExp, FExp),
}

impl Formula {
    pub fn new(kind: FormulaKind) -> Self {
        Formula {
            kind,
            span: Span::default(),
        }
    }

    pub fn atom(atom: Atom) -> Self {
        Self::new(FormulaKind::Atom(atom))
    }

    pub fn and(parts: Vec<Formula>) -> Self {
        Self::new(FormulaKind::And(parts))
    }

    pub fn or(parts: Vec<Formula>) -> Self {
        Self::new(FormulaKind::Or(parts))
    }

    #[allow(clippy::should_implement_trait)]
    pub fn not(f: Formula) -> Self {
        Self::new(FormulaKind::Not(Box::new(f)))
    }
}

/// An effect.
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    pub kind: EffectKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum EffectKind {
    Add(Atom),
    Del(Atom),
    And(Vec<Effect>),
    Forall(Vec<Typed>, Box<Effect>),
    When(Formula, Box<Effect>),
    /// Outcomes with their probabilities; what is left up to 1 is the empty outcome.
    Prob(Vec<(Number, Effect)>),
    /// `(increase (reward) 5)`; in `:init`, `(= (f) 3)` is an `Assign`.
    Update(UpdateOp, FHead, FExp),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateOp {
    Increase,
    Decrease,
    Assign,
}

impl UpdateOp {
    pub fn as_str(self) -> &'static str {
        match self {
            UpdateOp::Increase => "increase",
            UpdateOp::Decrease => "decrease",
            UpdateOp::Assign => "assign",
        }
    }
}

impl Effect {
    pub fn new(kind: EffectKind) -> Self {
        Effect {
            kind,
            span: Span::default(),
        }
    }

    pub fn add(atom: Atom) -> Self {
        Self::new(EffectKind::Add(atom))
    }

    pub fn del(atom: Atom) -> Self {
        Self::new(EffectKind::Del(atom))
    }

    pub fn and(parts: Vec<Effect>) -> Self {
        Self::new(EffectKind::And(parts))
    }

    /// `(probabilistic p1 e1 p2 e2 ...)`.
    pub fn prob(branches: Vec<(f64, Effect)>) -> Self {
        Self::new(EffectKind::Prob(
            branches
                .into_iter()
                .map(|(p, e)| (Number::from_f64(p), e))
                .collect(),
        ))
    }

    /// `(increase (reward) r)` for r ≥ 0, `(decrease (reward) -r)` otherwise.
    pub fn reward(r: f64) -> Self {
        let (op, v) = if r < 0.0 {
            (UpdateOp::Decrease, -r)
        } else {
            (UpdateOp::Increase, r)
        };
        Self::new(EffectKind::Update(
            op,
            FHead::new("reward", vec![]),
            FExp::number(v),
        ))
    }
}

/// A function term: `(reward)`, `(fuel ?a)`; `total-time` is written without parentheses.
#[derive(Debug, Clone, PartialEq)]
pub struct FHead {
    pub name: Name,
    pub args: Vec<Term>,
    pub span: Span,
}

impl FHead {
    pub fn new(name: impl Into<String>, args: Vec<Term>) -> Self {
        FHead {
            name: Name::new(name),
            args,
            span: Span::default(),
        }
    }
}

/// A numeric expression.
#[derive(Debug, Clone, PartialEq)]
pub struct FExp {
    pub kind: FExpKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum FExpKind {
    Number(Number),
    Head(FHead),
    Binary(BinOp, Box<FExp>, Box<FExp>),
    Neg(Box<FExp>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    pub fn as_str(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
}

impl FExp {
    pub fn number(v: f64) -> Self {
        FExp {
            kind: FExpKind::Number(Number::from_f64(v)),
            span: Span::default(),
        }
    }

    pub fn head(h: FHead) -> Self {
        FExp {
            kind: FExpKind::Head(h),
            span: Span::default(),
        }
    }
}

/// A `(:action ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    pub name: Name,
    pub parameters: Vec<Typed>,
    pub precondition: Option<Formula>,
    pub effect: Option<Effect>,
    pub span: Span,
}

impl Action {
    pub fn new(name: impl Into<String>) -> Self {
        Action {
            name: Name::new(name),
            parameters: Vec::new(),
            precondition: None,
            effect: None,
            span: Span::default(),
        }
    }
}

/// A `(define (domain ...))`.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    pub name: Name,
    pub requirements: Vec<Requirement>,
    pub types: Vec<Typed>,
    pub constants: Vec<Typed>,
    pub predicates: Vec<Signature>,
    pub functions: Vec<Signature>,
    pub actions: Vec<Action>,
    pub span: Span,
}

impl Domain {
    pub fn new(name: impl Into<String>) -> Self {
        Domain {
            name: Name::new(name),
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
            span: Span::default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Optimization {
    Maximize,
    Minimize,
}

/// `(:metric maximize (reward))`.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSpec {
    pub optimization: Optimization,
    pub expr: FExp,
    pub span: Span,
}

/// A `(define (problem ...))`.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub name: Name,
    pub domain: Name,
    pub requirements: Vec<Requirement>,
    pub objects: Vec<Typed>,
    /// The initial state: atoms, `(probabilistic ...)` elements (effects over no variables) and
    /// fluent values (`(= (f) 3)`, an `Assign` update).
    pub init: Vec<Effect>,
    pub goal: Option<Formula>,
    pub goal_reward: Option<FExp>,
    pub metric: Option<MetricSpec>,
    pub span: Span,
}

impl Problem {
    pub fn new(name: impl Into<String>, domain: impl Into<String>) -> Self {
        Problem {
            name: Name::new(name),
            domain: Name::new(domain),
            requirements: Vec::new(),
            objects: Vec::new(),
            init: Vec::new(),
            goal: None,
            goal_reward: None,
            metric: None,
            span: Span::default(),
        }
    }
}
