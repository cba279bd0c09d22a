//! Names a person can read, for operators and symbols.
//!
//! Takes the model; gives one name per symbol and per operator. Operators are named from the
//! option and the partition: `go_left_until_go_up_3` (partition 3 of that option), with a
//! suffix `_k` when the partition has several operators. Symbols are named from their
//! factor's variables and where the distribution lies; a [`Describe`] from the world turns
//! values into words (`agent_row4`, `agent_col9_11`, `handle0_up`, `key_held`), and without
//! one a variable's range is written in hundredths (`playerx_31_35`). Names are made unique
//! by a suffix `_b`, `_c`, … in symbol order. [`Style::Numeric`] gives the reference
//! implementation's names (`symbol_17`, `go_left_option-partition-0-3`) for comparison.

use super::Model;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    #[default]
    Readable,
    Numeric,
}

/// What the world can say about a factor's values.
pub trait Describe {
    /// A name for a symbol over `variables` whose kernel centres lie in `ranges`
    /// ((min, max, mean) per variable); `None` for the generic name.
    fn symbol(&self, variables: &[usize], ranges: &[(f64, f64, f64)]) -> Option<String>;
}

/// No world knowledge: generic names only.
pub struct Generic;

impl Describe for Generic {
    fn symbol(&self, _: &[usize], _: &[(f64, f64, f64)]) -> Option<String> {
        None
    }
}

/// Lower-case letters, digits and `_` only (PPDDL names start with a letter).
pub fn sanitize(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let out = out.trim_matches('_').to_string();
    if out.is_empty() || !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        format!("s_{out}")
    } else {
        out
    }
}

/// `(go_left, go_up)` → `go_left_until_go_up`; `(go_up, {})` → `go_up`.
pub fn option_ident(label: &str) -> String {
    let inner = label.trim().trim_start_matches('(').trim_end_matches(')');
    match inner.split_once(',') {
        Some((p, t)) => {
            let t = t.trim();
            if t == "{}" || t.is_empty() {
                sanitize(p)
            } else {
                format!("{}_until_{}", sanitize(p), sanitize(t))
            }
        }
        None => sanitize(inner),
    }
}

fn hundredths(v: f64) -> String {
    let h = (v * 100.0).round() as i64;
    if h < 0 {
        format!("m{}", -h)
    } else {
        h.to_string()
    }
}

/// Appends `_b`, `_c`, … to repeated names (the first keeps its name).
fn unique(names: &mut [String]) {
    let mut used: std::collections::BTreeSet<String> = names.iter().cloned().collect();
    let mut seen: std::collections::BTreeSet<String> = Default::default();
    for n in names.iter_mut() {
        if seen.insert(n.clone()) {
            continue;
        }
        let mut i = 2;
        loop {
            let cand = format!("{n}_{}", suffix(i));
            if used.insert(cand.clone()) {
                seen.insert(cand.clone());
                *n = cand;
                break;
            }
            i += 1;
        }
    }
}

fn suffix(i: usize) -> String {
    // 2 → b, 3 → c, … 26 → z, 27 → ab …
    let mut i = i - 1;
    let mut s = Vec::new();
    loop {
        s.push((b'a' + (i % 26) as u8) as char);
        i /= 26;
        if i == 0 {
            break;
        }
        i -= 1;
    }
    s.iter().rev().collect()
}

/// The names of the symbols and the operators, in model order.
pub struct Names {
    pub symbols: Vec<String>,
    pub operators: Vec<String>,
}

pub fn names(model: &Model, style: Style, describe: &dyn Describe) -> Names {
    let parts = &model.partitioning.partitions;
    let mut per_part = vec![0usize; parts.len()];
    for op in &model.operators {
        per_part[op.partition] += 1;
    }
    let operators: Vec<String> = model
        .operators
        .iter()
        .map(|op| {
            let part = &parts[op.partition];
            let ident = option_ident(&model.options[part.option]);
            match style {
                Style::Numeric => format!("{ident}_option-partition-{}-{}", part.index, op.index),
                Style::Readable if per_part[op.partition] == 1 => format!("{ident}_{}", part.index),
                Style::Readable => format!("{ident}_{}_{}", part.index, op.index),
            }
        })
        .collect();
    let mut symbols: Vec<String> = model
        .symbols
        .symbols
        .iter()
        .enumerate()
        .map(|(i, s)| match style {
            Style::Numeric => format!("symbol_{i}"),
            Style::Readable => {
                let f = &model.factors[s.factor];
                let summary: Vec<(f64, f64, f64)> = s
                    .density
                    .summary()
                    .iter()
                    .map(|&(m, lo, hi)| (lo, hi, m))
                    .collect();
                describe
                    .symbol(&f.variables, &summary)
                    .map(|n| sanitize(&n))
                    .unwrap_or_else(|| {
                        let mut n = String::new();
                        for (k, &v) in f.variables.iter().enumerate() {
                            if k > 0 {
                                n.push('_');
                            }
                            let (lo, hi, _) = summary[k];
                            let (a, b) = (hundredths(lo), hundredths(hi));
                            n.push_str(&sanitize(&model.variables[v]));
                            n.push('_');
                            n.push_str(&a);
                            if a != b {
                                n.push('_');
                                n.push_str(&b);
                            }
                        }
                        sanitize(&n)
                    })
            }
        })
        .collect();
    unique(&mut symbols);
    Names { symbols, operators }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idents_and_sanitizing() {
        assert_eq!(option_ident("(go_left, go_up)"), "go_left_until_go_up");
        assert_eq!(option_ident("(go_up, {})"), "go_up");
        assert_eq!(sanitize("Key X"), "key_x");
        assert_eq!(sanitize("9lives"), "s_9lives");
        assert_eq!(hundredths(-0.071), "m7");
    }

    #[test]
    fn repeated_names_get_letters() {
        let mut n = vec![
            "a".to_string(),
            "b".into(),
            "a".into(),
            "a".into(),
            "a_b".into(),
        ];
        unique(&mut n);
        assert_eq!(n, vec!["a", "b", "a_c", "a_d", "a_b"]);
        assert_eq!(suffix(2), "b");
        assert_eq!(suffix(26), "z");
        assert_eq!(suffix(27), "aa");
    }
}
