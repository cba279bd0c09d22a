//! The World IR: a checked world with every name resolved to an index, ready to simulate.
//!
//! Expressions live in one arena ([`World::exprs`]) and evaluate to `f64` (booleans are 0 and
//! 1). Object references are resolved when the world is checked, so the IR has no names left
//! except for display. All state that changes lives in one slot vector (see [`slot`]).

pub use super::ast::BinOp;

/// An expression: index into [`World::exprs`].
pub type ExprId = u32;

/// Where an object is: on its map cell, in the agent's bag, or used up.
pub mod loc {
    /// On its map cell.
    pub const MAP: f64 = 0.0;
    /// In the agent's bag (`take`).
    pub const BAG: f64 = 1.0;
    /// Used up (`consume`).
    pub const GONE: f64 = 2.0;
}

/// Fixed slots of every object, from its `base`; its declared state variables follow.
pub mod slot {
    /// Where the object is: a [`loc`](super::loc) value.
    pub const LOC: u32 = 0;
    /// Its column, in cells: its home column on the map, `cols - 1 - n` in the bag (n: the
    /// objects in the bag when it was taken), -1 when gone.
    pub const COL: u32 = 1;
    /// Its row, in cells: its home row on the map, `rows - 1` in the bag, -1 when gone.
    pub const ROW: u32 = 2;
    /// 1 while it is on the map and its `solid when` condition holds, else 0.
    pub const SOLID: u32 = 3;
    /// Its first declared state variable; the others follow in declaration order.
    pub const FIRST_STATE: u32 = 4;
}

/// A built-in function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fn1 {
    /// `round(x)`: to the nearest whole number, halves away from zero.
    Round,
    /// `floor(x)`.
    Floor,
    /// `abs(x)`.
    Abs,
    /// `chance(p)`: 1 with probability p, else 0 (a random draw).
    Chance,
}

/// A built-in function of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fn2 {
    /// `uniform(lo, hi)`: a random draw between the bounds.
    Uniform,
    /// `normal(mean, sd)`: a random draw.
    Normal,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
}

/// An expression node. Operands are [`ExprId`]s; object operands (`u32`) index
/// [`World::objects`]. Booleans are 1 and 0; any non-zero value is true.
#[derive(Debug, Clone, PartialEq)]
pub enum E {
    /// A constant: a literal, a built-in constant (`cell`, `width`, …), `agent.w`, `agent.h`.
    Const(f64),
    /// `agent.x`: the agent's horizontal centre, in pixels.
    AgentX,
    /// `agent.y`: the agent's top edge, in pixels.
    AgentY,
    /// `agent.row`: `(y + agent_h / 2) div cell`.
    AgentRow,
    /// `agent.col`: `x div cell`.
    AgentCol,
    /// The value of a slot of [`State::slots`](crate::sim::State::slots): an agent variable,
    /// an object's column or row, or a state variable.
    Var(u32),
    /// `obj.x`: the left edge of the object's current cell, in pixels.
    ObjX(u32),
    /// `obj.y`: the top edge of the object's current cell, in pixels.
    ObjY(u32),
    /// `has(obj)`: the object is in the bag.
    Has(u32),
    /// `on_map(obj)`: the object is on its map cell.
    OnMap(u32),
    /// `gone(obj)`: the object is used up.
    Gone(u32),
    /// `!a`: 1 when the operand is 0, else 0.
    Not(ExprId),
    /// `-a`.
    Neg(ExprId),
    /// `a OP b`; `&&` and `||` short-circuit.
    Bin(BinOp, ExprId, ExprId),
    /// `if c { a } else { b }`: condition, then, else.
    If(ExprId, ExprId, ExprId),
    /// A built-in function of one argument.
    F1(Fn1, ExprId),
    /// A built-in function of two arguments.
    F2(Fn2, ExprId, ExprId),
    /// The tile at the agent's point (x + dx, y + dy) is `tile` (and no solid object covers it).
    At {
        /// Horizontal offset from the agent's centre, in pixels.
        dx: i32,
        /// Vertical offset from the agent's top edge, in pixels.
        dy: i32,
        /// Index into [`World::tiles`].
        tile: u8,
    },
    /// Some point (x + dx, y + k), k in y0..=y1, is tile `tile`.
    AnyAt {
        /// Horizontal offset from the agent's centre, in pixels.
        dx: i32,
        /// First vertical offset from the agent's top edge, in pixels.
        y0: i32,
        /// Last vertical offset (included), in pixels.
        y1: i32,
        /// Index into [`World::tiles`].
        tile: u8,
    },
    /// A solid tile, a solid object, or off the map at (x + dx, y + dy).
    Solid {
        /// Horizontal offset from the agent's centre, in pixels.
        dx: i32,
        /// Vertical offset from the agent's top edge, in pixels.
        dy: i32,
    },
    /// An empty tile and no solid object at (x + dx, y + dy).
    Empty {
        /// Horizontal offset from the agent's centre, in pixels.
        dx: i32,
        /// Vertical offset from the agent's top edge, in pixels.
        dy: i32,
    },
    /// Every point (x + dx, y + k), k in y0..=y1, is empty.
    AllEmpty {
        /// Horizontal offset from the agent's centre, in pixels.
        dx: i32,
        /// First vertical offset from the agent's top edge, in pixels.
        y0: i32,
        /// Last vertical offset (included), in pixels.
        y1: i32,
    },
    /// Some object on the map within its radius of the agent's centre has an interact
    /// handler whose guard holds.
    Interactable,
    /// `uniform(lo, hi)` with constant bounds (made by the simulator's peephole pass).
    UniformC(f64, f64),
    /// A binary operation with a constant right operand (made by the simulator's peephole pass).
    BinC(BinOp, ExprId, f64),
}

/// A statement. Object operands (`u32`) index [`World::objects`].
#[derive(Debug, Clone, PartialEq)]
pub enum S {
    /// Sets a slot; a change runs the slot's change handlers and couplings.
    Set {
        /// A slot of [`State::slots`](crate::sim::State::slots).
        slot: u32,
        /// The value.
        value: ExprId,
    },
    /// `agent.x = EXPR` (only in `start`), rounded to a pixel.
    SetAgentX(ExprId),
    /// `agent.y = EXPR` (only in `start`), rounded to a pixel.
    SetAgentY(ExprId),
    /// `move(dx, dy)`: adds (dx, dy), rounded, to the step's motion, in pixels.
    Move(ExprId, ExprId),
    /// `interact()`: runs the interact handlers whose guard holds, of every object on the map
    /// within its radius of the agent's centre.
    Interact,
    /// `take(obj)`: puts the object into the bag.
    Take(u32),
    /// `consume(obj)`: takes the object out of play.
    Consume(u32),
    /// `if c { … } else { … }`: condition, then, else.
    If(ExprId, Vec<S>, Vec<S>),
}

/// A kind of map cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    /// Its name.
    pub name: String,
    /// It blocks and supports the agent.
    pub solid: bool,
    /// It is open space (`empty`, `all_empty`, and so gravity).
    pub empty: bool,
    /// How `tsc render` draws it (`None`: by the renderer's default for its solidity).
    pub draw: Option<Draw>,
}

/// A shape `tsc render` draws in a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The whole cell.
    Fill,
    /// A square inset in the cell.
    Square,
    /// A circle in the cell.
    Circle,
    /// A diamond in the cell.
    Diamond,
    /// Two rails and rungs.
    Ladder,
    /// A vertical slab (a door).
    Bar,
}

impl Shape {
    /// Every shape, by its name in the language.
    pub const ALL: [(&'static str, Shape); 6] = [
        ("fill", Shape::Fill),
        ("square", Shape::Square),
        ("circle", Shape::Circle),
        ("diamond", Shape::Diamond),
        ("ladder", Shape::Ladder),
        ("bar", Shape::Bar),
    ];

    /// Its name in the language.
    pub fn name(self) -> &'static str {
        Shape::ALL
            .iter()
            .find(|(_, s)| *s == self)
            .map_or("fill", |(n, _)| n)
    }
}

/// A `draw` declaration: a shape, its colour, a glyph over it.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The shape.
    pub shape: Shape,
    /// Its colour (red, green, blue).
    pub colour: [u8; 3],
    /// Text drawn over it (at most three characters).
    pub glyph: Option<String>,
}

/// A `draw` declaration of an object's kind, for this object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectDraw {
    /// The drawing.
    pub draw: Draw,
    /// When it applies (`None`: always).
    pub when: Option<ExprId>,
    /// `hand EXPR`: a hand at that share of a half turn (0 left, 0.5 up, 1 right).
    pub hand: Option<ExprId>,
}

/// A placed object.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Its name.
    pub name: String,
    /// Its kind: index into [`World::kinds`].
    pub kind: usize,
    /// Its cell (column, row) on the map.
    pub home: (i32, i32),
    /// Index of its first slot.
    pub base: u32,
    /// Names of its state variables, in slot order from `base + slot::FIRST_STATE`.
    pub states: Vec<String>,
    /// Its interact reach, in pixels from its centre to the agent's.
    pub radius: Option<ExprId>,
    /// Its `solid when` condition.
    pub solid: Option<ExprId>,
    /// Interact handlers: guard (if any) and body.
    pub interact: Vec<(Option<ExprId>, Vec<S>)>,
    /// Its kind's `draw` declarations with their conditions: the renderer draws the first
    /// whose condition holds (none: a default circle with the kind's initial).
    pub draws: Vec<ObjectDraw>,
}

/// An action of the agent.
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    /// Its name.
    pub name: String,
    /// Its declared reverse: index into [`World::primitives`].
    pub reverse: Option<usize>,
    /// `once`: an option running it lasts one step.
    pub once: bool,
    /// When it can run (the constant 1 when the source gives no `available`).
    pub available: ExprId,
    /// What one step of it does.
    pub effect: Vec<S>,
}

/// A checked world.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The world file's name as given to the loader.
    pub name: String,
    /// The cell size, in pixels.
    pub cell: i32,
    /// The map's width, in cells.
    pub cols: i32,
    /// The map's height, in cells.
    pub rows: i32,
    /// The tiles, indexed by the values of `grid`.
    pub tiles: Vec<Tile>,
    /// Tile index per cell, row-major.
    pub grid: Vec<u8>,
    /// Per cell, row-major: the object that can be solid there (a door; index into
    /// `objects`), or `u32::MAX`.
    pub cell_obj: Vec<u32>,
    /// The agent's width, in pixels.
    pub agent_w: i32,
    /// The agent's height, in pixels.
    pub agent_h: i32,
    /// Display names of the slots (`agent.jump`, `door0.closed`, ...).
    pub slot_names: Vec<String>,
    /// Names of every declared kind, placed or not.
    pub kinds: Vec<String>,
    /// The placed objects, in declaration order.
    pub objects: Vec<Object>,
    /// The primitives, in declaration order (at most 64: a [`PrimSet`](crate::sim::PrimSet)
    /// holds one bit each).
    pub primitives: Vec<Primitive>,
    /// The expression arena, indexed by [`ExprId`].
    pub exprs: Vec<E>,
    /// Initial values of the slots and the `on init` handlers, run at reset before `start`.
    pub init: Vec<S>,
    /// The `start` block: places the agent.
    pub start: Vec<S>,
    /// The goal condition.
    pub goal: ExprId,
    /// The state vector: each variable's name and expression, in order.
    pub observe: Vec<(String, ExprId)>,
    /// Where each state variable of `observe` is defined (for run-time diagnostics).
    pub observe_at: Vec<(crate::diag::FileId, std::ops::Range<usize>)>,
    /// Fall amount and condition.
    pub gravity: Option<(ExprId, ExprId)>,
    /// The `every step` blocks, run after every primitive's effect.
    pub every: Vec<S>,
    /// Per slot: change handlers.
    pub on_change: Vec<Vec<Vec<S>>>,
    /// Per slot: its couplings, `[when it becomes false, when it becomes true]`, each a list of
    /// (target slot, value it is set to), in declaration order. A two-way `couple a -> b`
    /// is in both lists; a one-way `couple a => b` in one.
    pub couplings: Vec<[Vec<(u32, f64)>; 2]>,
    /// Per slot: owning object, or `u32::MAX` for agent variables.
    pub slot_obj: Vec<u32>,
}

impl World {
    /// The map's width, in pixels.
    pub fn width(&self) -> i32 {
        self.cols * self.cell
    }

    /// The map's height, in pixels.
    pub fn height(&self) -> i32 {
        self.rows * self.cell
    }

    /// The tile of this name: index into `tiles`.
    pub fn tile_index(&self, name: &str) -> Option<u8> {
        self.tiles
            .iter()
            .position(|t| t.name == name)
            .map(|i| i as u8)
    }

    /// The object of this name: index into `objects`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }

    /// The tile at a cell, or `None` off the map.
    pub fn tile_at_cell(&self, col: i32, row: i32) -> Option<&Tile> {
        if col < 0 || row < 0 || col >= self.cols || row >= self.rows {
            return None;
        }
        Some(&self.tiles[self.grid[(row * self.cols + col) as usize] as usize])
    }

    /// How many slots a state has.
    pub fn number_of_slots(&self) -> usize {
        self.slot_names.len()
    }
}
