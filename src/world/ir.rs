//! The World IR: a checked world with every name resolved to an index, ready to simulate.
//!
//! Expressions live in one arena ([`World::exprs`]) and evaluate to `f64` (booleans are 0 and
//! 1). Object references are resolved when the world is checked, so the IR has no names left
//! except for display. All state that changes lives in one slot vector (see [`Slot`]).

pub use super::ast::BinOp;

pub type ExprId = u32;

/// Where an object is: on its map cell, in the agent's bag, or used up.
pub mod loc {
    pub const MAP: f64 = 0.0;
    pub const BAG: f64 = 1.0;
    pub const GONE: f64 = 2.0;
}

/// Fixed slots of every object, from its `base`; its declared state variables follow.
pub mod slot {
    pub const LOC: u32 = 0;
    pub const COL: u32 = 1;
    pub const ROW: u32 = 2;
    pub const SOLID: u32 = 3;
    pub const FIRST_STATE: u32 = 4;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fn1 {
    Round,
    Floor,
    Abs,
    Chance,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fn2 {
    Uniform,
    Normal,
    Min,
    Max,
}

#[derive(Debug, Clone, PartialEq)]
pub enum E {
    Const(f64),
    AgentX,
    AgentY,
    AgentRow,
    AgentCol,
    Var(u32),
    ObjX(u32),
    ObjY(u32),
    Has(u32),
    OnMap(u32),
    Gone(u32),
    Not(ExprId),
    Neg(ExprId),
    Bin(BinOp, ExprId, ExprId),
    If(ExprId, ExprId, ExprId),
    F1(Fn1, ExprId),
    F2(Fn2, ExprId, ExprId),
    /// The tile at the agent's point (x + dx, y + dy) is `tile` (and no solid object covers it).
    At {
        dx: i32,
        dy: i32,
        tile: u8,
    },
    /// Some point (x + dx, y + k), k in y0..=y1, is tile `tile`.
    AnyAt {
        dx: i32,
        y0: i32,
        y1: i32,
        tile: u8,
    },
    /// A solid tile, a solid object, or off the map at (x + dx, y + dy).
    Solid {
        dx: i32,
        dy: i32,
    },
    /// An empty tile and no solid object at (x + dx, y + dy).
    Empty {
        dx: i32,
        dy: i32,
    },
    /// Every point (x + dx, y + k), k in y0..=y1, is empty.
    AllEmpty {
        dx: i32,
        y0: i32,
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

#[derive(Debug, Clone, PartialEq)]
pub enum S {
    /// Sets a slot; a change runs the slot's change handlers and couplings.
    Set {
        slot: u32,
        value: ExprId,
    },
    SetAgentX(ExprId),
    SetAgentY(ExprId),
    Move(ExprId, ExprId),
    Interact,
    Take(u32),
    Consume(u32),
    If(ExprId, Vec<S>, Vec<S>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    pub name: String,
    pub solid: bool,
    pub empty: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub name: String,
    pub kind: usize,
    /// Its cell (column, row) on the map.
    pub home: (i32, i32),
    /// Index of its first slot.
    pub base: u32,
    pub states: Vec<String>,
    pub radius: Option<ExprId>,
    pub solid: Option<ExprId>,
    /// Interact handlers: guard (if any) and body.
    pub interact: Vec<(Option<ExprId>, Vec<S>)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    pub name: String,
    pub reverse: Option<usize>,
    pub once: bool,
    pub available: ExprId,
    pub effect: Vec<S>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The world file's name as given to the loader.
    pub name: String,
    pub cell: i32,
    pub cols: i32,
    pub rows: i32,
    pub tiles: Vec<Tile>,
    /// Tile index per cell, row-major.
    pub grid: Vec<u8>,
    /// Per cell: the object that can be solid there (a door), or `u32::MAX`.
    pub cell_obj: Vec<u32>,
    pub agent_w: i32,
    pub agent_h: i32,
    /// Display names of the slots (`agent.jump`, `door0.closed`, ...).
    pub slot_names: Vec<String>,
    pub kinds: Vec<String>,
    pub objects: Vec<Object>,
    pub primitives: Vec<Primitive>,
    pub exprs: Vec<E>,
    /// Initial values of the slots and the `on init` handlers, run at reset before `start`.
    pub init: Vec<S>,
    pub start: Vec<S>,
    pub goal: ExprId,
    pub observe: Vec<(String, ExprId)>,
    /// Where each state variable of `observe` is defined (for run-time diagnostics).
    pub observe_at: Vec<(crate::diag::FileId, std::ops::Range<usize>)>,
    /// Fall amount and condition.
    pub gravity: Option<(ExprId, ExprId)>,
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
    pub fn width(&self) -> i32 {
        self.cols * self.cell
    }

    pub fn height(&self) -> i32 {
        self.rows * self.cell
    }

    pub fn tile_index(&self, name: &str) -> Option<u8> {
        self.tiles
            .iter()
            .position(|t| t.name == name)
            .map(|i| i as u8)
    }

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

    pub fn number_of_slots(&self) -> usize {
        self.slot_names.len()
    }
}
