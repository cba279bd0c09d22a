//! Toy worlds behind `tsc::sim::Env` for the discovery, exploration and execution tests.
#![allow(dead_code)]

use tsc::rng::{self, Rng};
use tsc::sim::{Env, PrimSet, PrimitiveInfo};

pub const UP: usize = 0;
pub const DOWN: usize = 1;
pub const LEFT: usize = 2;
pub const RIGHT: usize = 3;
pub const INTERACT: usize = 4;

/// Two floors joined by a ladder. The lower floor runs over cells 0..=10 and has a door at
/// cell 5 (closed at the start) worked by a lever; the upper floor runs over cells 5..=9 at
/// height `height`. On the ladder (0 < y < height) only go_up / go_down are available, so
/// leaving the ladder at its top or foot makes go_left / go_right available on the very step
/// go_up / go_down ends. The goal: the upper floor's cell 9.
#[derive(Debug, Clone)]
pub struct Corridor {
    prims: Vec<PrimitiveInfo>,
    vars: Vec<String>,
    pub ladder: i32,
    pub lever: i32,
    /// The door's cell on the lower floor (outside 0..=10: no door).
    pub door: i32,
    pub height: i32,
    pub flip: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CState {
    pub x: i32,
    pub y: i32,
    pub door_open: bool,
    pub angle: f64,
}

fn prim(name: &str, reverse: Option<usize>, once: bool) -> PrimitiveInfo {
    PrimitiveInfo {
        name: name.to_string(),
        reverse,
        once,
    }
}

impl Corridor {
    pub fn new(flip: f64) -> Self {
        Self {
            prims: vec![
                prim("go_up", Some(DOWN), false),
                prim("go_down", Some(UP), false),
                prim("go_left", Some(RIGHT), false),
                prim("go_right", Some(LEFT), false),
                prim("interact", None, true),
            ],
            vars: vec!["x".into(), "y".into(), "lever".into()],
            ladder: 7,
            lever: 2,
            door: 5,
            height: 3,
            flip,
        }
    }

    fn span(&self, y: i32) -> (i32, i32) {
        if y == 0 {
            (0, 10)
        } else {
            (5, 9)
        }
    }

    fn on_floor(&self, s: &CState) -> bool {
        s.y == 0 || s.y == self.height
    }

    fn blocked(&self, s: &CState, to: i32) -> bool {
        s.y == 0 && to == self.door && !s.door_open
    }

    fn angle(open: bool, rng: &mut Rng) -> f64 {
        if open {
            rng::uniform(rng, 0.0, 0.15)
        } else {
            rng::uniform(rng, 0.85, 1.0)
        }
    }
}

impl Env for Corridor {
    type State = CState;

    fn primitives(&self) -> &[PrimitiveInfo] {
        &self.prims
    }

    fn variables(&self) -> &[String] {
        &self.vars
    }

    fn reset(&self, rng: &mut Rng) -> CState {
        CState {
            x: rng::below(rng, 2) as i32,
            y: 0,
            door_open: false,
            angle: Self::angle(false, rng),
        }
    }

    fn available(&self, s: &CState) -> PrimSet {
        let mut m = 0;
        if s.x == self.ladder && s.y < self.height {
            m |= 1 << UP;
        }
        if s.x == self.ladder && s.y > 0 {
            m |= 1 << DOWN;
        }
        if self.on_floor(s) {
            let (lo, hi) = self.span(s.y);
            if s.x > lo && !self.blocked(s, s.x - 1) {
                m |= 1 << LEFT;
            }
            if s.x < hi && !self.blocked(s, s.x + 1) {
                m |= 1 << RIGHT;
            }
        }
        if s.y == 0 && s.x == self.lever {
            m |= 1 << INTERACT;
        }
        m
    }

    fn step(&self, s: &mut CState, p: usize, rng: &mut Rng) {
        match p {
            UP => s.y += 1,
            DOWN => s.y -= 1,
            LEFT => s.x -= 1,
            RIGHT => s.x += 1,
            _ => {
                if rng::chance(rng, self.flip) {
                    s.door_open = !s.door_open;
                }
                s.angle = Self::angle(s.door_open, rng);
            }
        }
    }

    fn observe(&self, s: &CState, out: &mut Vec<f64>) {
        out.clear();
        out.push(f64::from(s.x) / 10.0);
        out.push(f64::from(s.y) / f64::from(self.height));
        out.push(s.angle);
    }

    fn goal(&self, s: &CState) -> bool {
        s.y == self.height && s.x == 9
    }

    fn goal_of_observation(&self, obs: &[f64]) -> Option<bool> {
        Some(obs[1] == 1.0 && obs[0] == 0.9)
    }
}

/// A world whose only primitive is always available and never changes anything observable
/// except a counter that wraps: an option in it never ends on its own (the step cap must).
#[derive(Debug, Clone)]
pub struct Treadmill {
    prims: Vec<PrimitiveInfo>,
    vars: Vec<String>,
}

impl Treadmill {
    pub fn new() -> Self {
        Self {
            prims: vec![prim("run", None, false)],
            vars: vec!["t".into()],
        }
    }
}

impl Env for Treadmill {
    type State = u64;

    fn primitives(&self) -> &[PrimitiveInfo] {
        &self.prims
    }

    fn variables(&self) -> &[String] {
        &self.vars
    }

    fn reset(&self, _rng: &mut Rng) -> u64 {
        0
    }

    fn available(&self, _s: &u64) -> PrimSet {
        1
    }

    fn step(&self, s: &mut u64, _p: usize, _rng: &mut Rng) {
        *s += 1;
    }

    fn observe(&self, s: &u64, out: &mut Vec<f64>) {
        out.clear();
        out.push(*s as f64);
    }

    fn goal(&self, _s: &u64) -> bool {
        false
    }

    fn goal_of_observation(&self, _obs: &[f64]) -> Option<bool> {
        Some(false)
    }
}
