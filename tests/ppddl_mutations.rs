//! Damaged PPDDL never makes the front end panic: tokens of real files (the valid fixture,
//! and a few corpus files when the corpus is there) are deleted, duplicated, swapped or
//! replaced at random (seeded), and every result goes through parse, check, print and ground.
//! Each must give a task or diagnostics; a file that checks must also ground or say why.

mod corpus;

use tsc::diag::SourceMap;
use tsc::rng;

fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for c in text.chars() {
        if c == '(' || c == ')' || c.is_whitespace() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            if !c.is_whitespace() {
                out.push(c.to_string());
            }
        } else {
            cur.push(c);
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

const REPLACEMENTS: &[&str] = &[
    "(",
    ")",
    "and",
    "or",
    "not",
    "when",
    "forall",
    "exists",
    "probabilistic",
    "?x",
    "-",
    "1.5",
    "-1",
    "0",
    "1/0",
    "(reward)",
    "increase",
    "=",
    ":typing",
    ":effect",
    "object",
    "either",
    "(either)",
    ";",
    "imply",
    "1/3",
    "?undeclared",
    "b1",
];

fn mutate(toks: &[String], r: &mut rng::Rng) -> String {
    let mut t = toks.to_vec();
    let edits = 1 + rng::below(r, 3);
    for _ in 0..edits {
        if t.is_empty() {
            break;
        }
        let i = rng::below(r, t.len() as u64) as usize;
        match rng::below(r, 4) {
            0 => {
                t.remove(i);
            }
            1 => {
                let x = t[i].clone();
                t.insert(i, x);
            }
            2 => {
                let j = rng::below(r, t.len() as u64) as usize;
                t.swap(i, j);
            }
            _ => {
                let k = rng::below(r, REPLACEMENTS.len() as u64) as usize;
                t[i] = REPLACEMENTS[k].to_string();
            }
        }
    }
    t.join(" ")
}

fn sources() -> Vec<Vec<String>> {
    let ok = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/ppddl/ok");
    let mut sets = vec![vec![
        std::fs::read_to_string(format!("{ok}/rooms-domain.ppddl")).unwrap(),
        std::fs::read_to_string(format!("{ok}/rooms-problem.ppddl")).unwrap(),
    ]];
    let corpus = corpus::corpus_dir();
    let picks: [&[&str]; 4] = [
        &[
            "ippc2006/blocksworld/domain.pddl",
            "ippc2006/blocksworld/p02.pddl",
        ],
        &["ippc2006/elevators/p01.pddl"],
        &["ippc2006/pitchcatch/p02.pddl"],
        &["ippc2006/schedule/p01.pddl"],
    ];
    if corpus.is_dir() {
        for pick in picks {
            let texts: Option<Vec<String>> = pick
                .iter()
                .map(|f| std::fs::read_to_string(corpus.join(f)).ok())
                .collect();
            sets.extend(texts);
        }
    } else {
        corpus::skipped(&format!(
            "the PPDDL corpus is not at `{}`: only the fixture was mutated",
            corpus.display()
        ));
    }
    sets
}

#[test]
fn mutated_inputs_give_diagnostics_not_panics() {
    let mut r = rng::seeded(4);
    let mut grounded = 0;
    let mut rejected = 0;
    let sets = sources();
    // The fixture alone is small enough that every mutation breaks it.
    let with_corpus = sets.len() > 1;
    for set in sets {
        let toks: Vec<Vec<String>> = set.iter().map(|t| tokens(t)).collect();
        for _ in 0..120 {
            let which = rng::below(&mut r, toks.len() as u64) as usize;
            let texts: Vec<String> = toks
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    if i == which {
                        mutate(t, &mut r)
                    } else {
                        t.join(" ")
                    }
                })
                .collect();
            let mut map = SourceMap::new();
            let ids: Vec<usize> = texts
                .iter()
                .enumerate()
                .map(|(i, t)| map.add(format!("m{i}.ppddl"), t.clone()))
                .collect();
            let run = std::panic::catch_unwind(|| {
                let diags = tsc::ppddl::check_sources(&map, &ids);
                let _ = tsc::diag::render_plain(&map, &diags);
                for &id in &ids {
                    let _ = tsc::ppddl::format_source(map.text(id), id);
                }
                let loaded = tsc::ppddl::load_task(&map, &ids);
                (tsc::diag::has_errors(&diags), loaded.is_ok())
            });
            match run {
                Ok((errors, loaded)) => {
                    if loaded {
                        grounded += 1;
                        assert!(
                            !errors,
                            "a task came out of files with errors:\n{}",
                            texts.join("\n")
                        );
                    } else {
                        rejected += 1;
                    }
                }
                Err(_) => panic!("panic on:\n{}", texts.join("\n---\n")),
            }
        }
    }
    assert!(
        rejected > 0 && (grounded > 0 || !with_corpus),
        "{grounded} grounded, {rejected} rejected"
    );
}
