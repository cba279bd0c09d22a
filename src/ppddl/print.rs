//! The canonical printer: AST → PPDDL text that mdpsim, mGPT and this parser read.
//!
//! Takes: a [`Domain`] or a [`Problem`] (parsed, or built by a program). Gives: text in one
//! canonical layout: sections in the order of the PPDDL BNF, keywords in lower case, names and
//! numbers as written, two spaces of indentation, and a form on one line when it fits in
//! [`WIDTH`] columns. Parsing the output gives back an equal AST (spans aside).

use super::ast::*;

/// Lines are kept within this many columns where a form can be broken.
pub const WIDTH: usize = 96;

/// A printable tree: a token, a parenthesised list, or a run of items on one line.
enum Doc {
    Text(String),
    /// `head` items stay on the first line; the others go one to a line when it is too long.
    List {
        items: Vec<Doc>,
        head: usize,
    },
    /// Items joined by spaces; only the last may break.
    Seq(Vec<Doc>),
}

fn text(s: impl Into<String>) -> Doc {
    Doc::Text(s.into())
}

fn list(head: usize, items: Vec<Doc>) -> Doc {
    Doc::List { items, head }
}

impl Doc {
    fn flat(&self, out: &mut String) {
        match self {
            Doc::Text(s) => out.push_str(s),
            Doc::List { items, .. } => {
                out.push('(');
                for (i, d) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    d.flat(out);
                }
                out.push(')');
            }
            Doc::Seq(items) => {
                for (i, d) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    d.flat(out);
                }
            }
        }
    }

    fn flat_len(&self) -> usize {
        let mut s = String::new();
        self.flat(&mut s);
        s.len()
    }

    /// Writes the doc starting at column `col`, with `indent` the indentation of its line.
    fn pretty(&self, out: &mut String, col: usize, indent: usize) {
        if col + self.flat_len() <= WIDTH {
            self.flat(out);
            return;
        }
        match self {
            Doc::Text(s) => out.push_str(s),
            Doc::Seq(items) => {
                let mut c = col;
                for (i, d) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                        c += 1;
                    }
                    if i + 1 == items.len() {
                        d.pretty(out, c, indent);
                    } else {
                        let mut s = String::new();
                        d.flat(&mut s);
                        c += s.len();
                        out.push_str(&s);
                    }
                }
            }
            Doc::List { items, head } => {
                out.push('(');
                let mut c = col + 1;
                let head = (*head).min(items.len());
                for (i, d) in items[..head].iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                        c += 1;
                    }
                    let start = out.len();
                    d.pretty(out, c, indent);
                    c += out.len() - start;
                }
                let inner = indent + 2;
                for d in &items[head..] {
                    out.push('\n');
                    out.push_str(&" ".repeat(inner));
                    d.pretty(out, inner, inner);
                }
                out.push(')');
            }
        }
    }
}

fn render(doc: &Doc) -> String {
    let mut out = String::new();
    doc.pretty(&mut out, 0, 0);
    out.push('\n');
    out
}

/// A domain in canonical PPDDL.
pub fn domain(d: &Domain) -> String {
    render(&domain_doc(d))
}

/// A problem in canonical PPDDL.
pub fn problem(p: &Problem) -> String {
    render(&problem_doc(p))
}

/// A condition on one line, as in a diagnostic or a plan listing.
pub fn formula(f: &Formula) -> String {
    let mut s = String::new();
    formula_doc(f).flat(&mut s);
    s
}

/// An effect on one line.
pub fn effect(e: &Effect) -> String {
    let mut s = String::new();
    effect_doc(e).flat(&mut s);
    s
}

fn domain_doc(d: &Domain) -> Doc {
    let mut items = vec![
        text("define"),
        list(2, vec![text("domain"), text(&d.name.text)]),
    ];
    if !d.requirements.is_empty() {
        items.push(requirements_doc(&d.requirements));
    }
    if !d.types.is_empty() {
        items.push(section(":types", typed_docs(&d.types, false)));
    }
    if !d.constants.is_empty() {
        items.push(section(":constants", typed_docs(&d.constants, false)));
    }
    if !d.predicates.is_empty() {
        let mut v = vec![text(":predicates")];
        v.extend(d.predicates.iter().map(signature_doc));
        items.push(list(1, v));
    }
    if !d.functions.is_empty() {
        let mut v = vec![text(":functions")];
        v.extend(d.functions.iter().map(signature_doc));
        items.push(list(1, v));
    }
    for a in &d.actions {
        items.push(action_doc(a));
    }
    list(2, items)
}

fn requirements_doc(reqs: &[Requirement]) -> Doc {
    let mut v = vec![text(":requirements")];
    v.extend(reqs.iter().map(|r| text(format!(":{}", r.name))));
    list(1, v)
}

/// `(:key items...)` with the items filling lines.
fn section(key: &str, items: Vec<Doc>) -> Doc {
    let mut v = vec![text(key)];
    v.extend(items);
    list(1, v)
}

fn type_doc(t: &Type) -> Doc {
    if t.names.len() == 1 {
        text(&t.names[0].text)
    } else {
        let mut v = vec![text("either")];
        v.extend(t.names.iter().map(|n| text(&n.text)));
        list(usize::MAX, v)
    }
}

fn same_type(a: &Option<Type>, b: &Option<Type>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

/// A typed list as groups `a b - t`, one doc per group. An untyped name followed by typed
/// ones is written `- object`, which PPDDL reads the same way.
fn typed_docs(list: &[Typed], vars: bool) -> Vec<Doc> {
    let show = |n: &Name| {
        if vars {
            format!("?{}", n.text)
        } else {
            n.text.clone()
        }
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < list.len() {
        let mut j = i;
        while j < list.len() && same_type(&list[j].ty, &list[i].ty) {
            j += 1;
        }
        let mut group: Vec<Doc> = list[i..j].iter().map(|t| text(show(&t.name))).collect();
        match &list[i].ty {
            Some(ty) => {
                group.push(text("-"));
                group.push(type_doc(ty));
            }
            None if j < list.len() => {
                group.push(text("-"));
                group.push(text("object"));
            }
            None => {}
        }
        out.push(Doc::Seq(group));
        i = j;
    }
    out
}

fn typed_vars(list: &[Typed]) -> Doc {
    let docs = typed_docs(list, true);
    if docs.is_empty() {
        return text("()");
    }
    Doc::List {
        items: docs,
        head: usize::MAX,
    }
}

fn signature_doc(s: &Signature) -> Doc {
    let mut v = vec![text(&s.name.text)];
    v.extend(typed_docs(&s.params, true));
    list(usize::MAX, v)
}

fn term_text(t: &Term) -> String {
    match t {
        Term::Object(n) => n.text.clone(),
        Term::Var(n) => format!("?{}", n.text),
    }
}

fn atom_doc(a: &Atom) -> Doc {
    let mut v = vec![text(&a.predicate.text)];
    v.extend(a.args.iter().map(|t| text(term_text(t))));
    list(usize::MAX, v)
}

fn action_doc(a: &Action) -> Doc {
    let mut items = vec![text(":action"), text(&a.name.text)];
    items.push(Doc::Seq(vec![
        text(":parameters"),
        typed_vars(&a.parameters),
    ]));
    if let Some(p) = &a.precondition {
        items.push(Doc::Seq(vec![text(":precondition"), formula_doc(p)]));
    }
    if let Some(e) = &a.effect {
        items.push(Doc::Seq(vec![text(":effect"), effect_doc(e)]));
    }
    list(2, items)
}

fn formula_doc(f: &Formula) -> Doc {
    match &f.kind {
        FormulaKind::Atom(a) => atom_doc(a),
        FormulaKind::And(fs) | FormulaKind::Or(fs) => {
            let kw = if matches!(f.kind, FormulaKind::And(_)) {
                "and"
            } else {
                "or"
            };
            let mut v = vec![text(kw)];
            v.extend(fs.iter().map(formula_doc));
            list(1, v)
        }
        FormulaKind::Not(g) => list(1, vec![text("not"), formula_doc(g)]),
        FormulaKind::Imply(a, b) => list(1, vec![text("imply"), formula_doc(a), formula_doc(b)]),
        FormulaKind::Exists(vs, body) | FormulaKind::Forall(vs, body) => {
            let kw = if matches!(f.kind, FormulaKind::Exists(..)) {
                "exists"
            } else {
                "forall"
            };
            list(2, vec![text(kw), typed_vars(vs), formula_doc(body)])
        }
        FormulaKind::Compare(op, a, b) => {
            list(1, vec![text(op.as_str()), f_exp_doc(a), f_exp_doc(b)])
        }
    }
}

fn effect_doc(e: &Effect) -> Doc {
    match &e.kind {
        EffectKind::Add(a) => atom_doc(a),
        EffectKind::Del(a) => list(1, vec![text("not"), atom_doc(a)]),
        EffectKind::And(es) => {
            let mut v = vec![text("and")];
            v.extend(es.iter().map(effect_doc));
            list(1, v)
        }
        EffectKind::Forall(vs, body) => {
            list(2, vec![text("forall"), typed_vars(vs), effect_doc(body)])
        }
        EffectKind::When(c, body) => list(1, vec![text("when"), formula_doc(c), effect_doc(body)]),
        EffectKind::Prob(bs) => {
            let mut v = vec![text("probabilistic")];
            v.extend(
                bs.iter()
                    .map(|(p, x)| Doc::Seq(vec![text(&p.text), effect_doc(x)])),
            );
            list(1, v)
        }
        EffectKind::Update(op, h, value) => {
            list(1, vec![text(op.as_str()), f_head_doc(h), f_exp_doc(value)])
        }
    }
}

fn init_doc(e: &Effect) -> Doc {
    match &e.kind {
        EffectKind::Update(UpdateOp::Assign, h, value) => {
            list(usize::MAX, vec![text("="), f_head_doc(h), f_exp_doc(value)])
        }
        EffectKind::And(es) => {
            let mut v = vec![text("and")];
            v.extend(es.iter().map(init_doc));
            list(1, v)
        }
        EffectKind::Prob(bs) => {
            let mut v = vec![text("probabilistic")];
            v.extend(
                bs.iter()
                    .map(|(p, x)| Doc::Seq(vec![text(&p.text), init_doc(x)])),
            );
            list(1, v)
        }
        _ => effect_doc(e),
    }
}

fn f_head_doc(h: &FHead) -> Doc {
    let bare = h.args.is_empty()
        && (h.name.text.eq_ignore_ascii_case("total-time")
            || h.name.text.eq_ignore_ascii_case("goal-achieved"));
    if bare {
        return text(&h.name.text);
    }
    let mut v = vec![text(&h.name.text)];
    v.extend(h.args.iter().map(|t| text(term_text(t))));
    list(usize::MAX, v)
}

fn f_exp_doc(e: &FExp) -> Doc {
    match &e.kind {
        FExpKind::Number(n) => text(&n.text),
        FExpKind::Head(h) => f_head_doc(h),
        FExpKind::Binary(op, a, b) => list(1, vec![text(op.as_str()), f_exp_doc(a), f_exp_doc(b)]),
        FExpKind::Neg(a) => list(1, vec![text("-"), f_exp_doc(a)]),
    }
}

fn problem_doc(p: &Problem) -> Doc {
    let mut items = vec![
        text("define"),
        list(2, vec![text("problem"), text(&p.name.text)]),
        list(2, vec![text(":domain"), text(&p.domain.text)]),
    ];
    if !p.requirements.is_empty() {
        items.push(requirements_doc(&p.requirements));
    }
    if !p.objects.is_empty() {
        items.push(section(":objects", typed_docs(&p.objects, false)));
    }
    let mut init = vec![text(":init")];
    init.extend(p.init.iter().map(init_doc));
    items.push(list(1, init));
    if let Some(g) = &p.goal {
        items.push(list(2, vec![text(":goal"), formula_doc(g)]));
    }
    if let Some(r) = &p.goal_reward {
        items.push(list(2, vec![text(":goal-reward"), f_exp_doc(r)]));
    }
    if let Some(m) = &p.metric {
        let o = match m.optimization {
            Optimization::Maximize => "maximize",
            Optimization::Minimize => "minimize",
        };
        items.push(list(3, vec![text(":metric"), text(o), f_exp_doc(&m.expr)]));
    }
    list(3, items)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_domain_built_by_a_program_prints_and_parses_back() {
        let mut d = Domain::new("TreasureGame");
        d.requirements = vec![
            Requirement::new("strips"),
            Requirement::new("probabilistic-effects"),
            Requirement::new("rewards"),
        ];
        d.predicates = vec![
            Signature::new("symbol_0", vec![]),
            Signature::new("notfailed", vec![]),
        ];
        let mut a = Action::new("go_left-partition-0-0");
        a.precondition = Some(Formula::and(vec![
            Formula::atom(Atom::new("notfailed", &[])),
            Formula::atom(Atom::new("symbol_0", &[])),
        ]));
        a.effect = Some(Effect::prob(vec![
            (0.772, Effect::del(Atom::new("notfailed", &[]))),
            (
                0.228,
                Effect::and(vec![
                    Effect::del(Atom::new("symbol_0", &[])),
                    Effect::reward(-48.59),
                ]),
            ),
        ]));
        d.actions.push(a);
        let text = domain(&d);
        assert!(text.contains("(decrease (reward) 48.59)"), "{text}");
        assert!(text.contains("0.772 (not (notfailed))"), "{text}");
        let back = super::super::parse::parse_file(0, &text).unwrap();
        assert_eq!(back.domains, vec![d]);
    }

    #[test]
    fn untyped_names_before_typed_ones_keep_their_meaning() {
        let list = vec![Typed::untyped("x"), Typed::of_type("y", "block")];
        let mut s = String::new();
        for d in typed_docs(&list, true) {
            d.flat(&mut s);
            s.push(' ');
        }
        assert_eq!(s.trim(), "?x - object ?y - block");
    }

    #[test]
    fn long_forms_break_within_the_width() {
        let mut d = Domain::new("d");
        let atoms: Vec<Formula> = (0..40)
            .map(|i| Formula::atom(Atom::new(format!("p{i}"), &[])))
            .collect();
        let mut a = Action::new("a");
        a.precondition = Some(Formula::and(atoms));
        d.actions.push(a);
        let text = domain(&d);
        assert!(text.lines().all(|l| l.len() <= WIDTH), "{text}");
        assert!(text.lines().count() > 40);
    }
}
