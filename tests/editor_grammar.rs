//! The VS Code grammar (`editors/vscode`) and `grammar/tw.pest` agree on the keywords: every
//! quoted word of the pest grammar is highlighted as a keyword, and the editor has no keyword
//! the language lacks.

use std::collections::BTreeSet;

fn pest_keywords() -> BTreeSet<String> {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/grammar/tw.pest")).unwrap();
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap();
        let mut rest = code;
        while let Some(i) = rest.find('"') {
            let after = &rest[i + 1..];
            let Some(j) = after.find('"') else { break };
            let lit = &after[..j];
            if lit.chars().any(|c| c.is_ascii_lowercase())
                && lit.chars().all(|c| c.is_ascii_lowercase() || c == '_')
            {
                out.insert(lit.to_string());
            }
            rest = &after[j + 1..];
        }
    }
    out
}

fn editor_keywords() -> BTreeSet<String> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/editors/vscode/syntaxes/tw.tmLanguage.json"
    );
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut out = BTreeSet::new();
    for (_, rule) in g["repository"].as_object().unwrap() {
        let name = rule["name"].as_str().unwrap_or("");
        if !(name.starts_with("keyword.declaration")
            || name.starts_with("keyword.control")
            || name.starts_with("keyword.other")
            || name.starts_with("constant.language"))
        {
            continue;
        }
        let m = rule["match"].as_str().unwrap();
        let inner = m.split('(').nth(1).unwrap().split(')').next().unwrap();
        out.extend(inner.split('|').map(str::to_string));
    }
    out
}

#[test]
fn editor_keywords_match_the_grammar() {
    let pest = pest_keywords();
    let editor = editor_keywords();
    assert!(pest.len() > 30, "{pest:?}");
    let missing: Vec<_> = pest.difference(&editor).collect();
    let extra: Vec<_> = editor.difference(&pest).collect();
    assert!(
        missing.is_empty(),
        "keywords of tw.pest the editor does not highlight: {missing:?}"
    );
    assert!(
        extra.is_empty(),
        "editor keywords that tw.pest does not have: {extra:?}"
    );
}

#[test]
fn the_extension_manifest_points_at_the_grammar() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/editors/vscode");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{root}/package.json")).unwrap())
            .unwrap();
    let g = &m["contributes"]["grammars"][0];
    assert_eq!(g["scopeName"], "source.tw");
    let path = g["path"].as_str().unwrap();
    assert!(std::path::Path::new(root).join(path).exists());
    assert_eq!(m["contributes"]["languages"][0]["extensions"][0], ".tw");
    // the PPDDL grammar, and the script that starts `tsc lsp`
    let g = &m["contributes"]["grammars"][1];
    assert_eq!(g["scopeName"], "source.ppddl");
    assert!(std::path::Path::new(root)
        .join(g["path"].as_str().unwrap())
        .exists());
    let langs = &m["contributes"]["languages"][1]["extensions"];
    assert_eq!(langs, &serde_json::json!([".ppddl", ".pddl"]));
    let main = std::fs::read_to_string(format!("{root}/{}", m["main"].as_str().unwrap())).unwrap();
    assert!(main.contains("args: [\"lsp\"]"), "{main}");
    for f in [
        "language-configuration.json",
        "ppddl-configuration.json",
        "syntaxes/ppddl.tmLanguage.json",
    ] {
        let t = std::fs::read_to_string(format!("{root}/{f}")).unwrap();
        serde_json::from_str::<serde_json::Value>(&t).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}
