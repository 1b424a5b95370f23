//! The firmware's modules form no circle: each names only modules below it, so each can
//! be read (and tested) after those it uses. `ahrs` ↔ `dcm` closed one once, through
//! `euler_zyx`; a new `use` that closes another fails here with the circle named.

use std::collections::{BTreeMap, BTreeSet};

/// The crate's modules (the files of `src/` but `lib.rs`) and the ones each names
/// through `crate::` or `super::`, its tests left out.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
    let mut texts = BTreeMap::new();
    for entry in std::fs::read_dir(src).expect("src/") {
        let path = entry.expect("entry").path();
        let Some(name) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rs") && name != "lib" {
            let text = std::fs::read_to_string(&path).expect("source");
            texts.insert(name.to_owned(), text);
        }
    }
    let modules: BTreeSet<String> = texts.keys().cloned().collect();
    texts
        .iter()
        .map(|(name, text)| {
            let code = text.split("#[cfg(test)]").next().unwrap_or_default();
            let mut uses = BTreeSet::new();
            for line in code.lines().map(str::trim) {
                if line.starts_with("//") {
                    continue;
                }
                for prefix in ["crate::", "super::"] {
                    for (i, _) in line.match_indices(prefix) {
                        let rest = &line[i + prefix.len()..];
                        // `crate::{a, b::C}` names a and b; `crate::a::B` names a.
                        let names = match rest.strip_prefix('{') {
                            Some(group) => group.split('}').next().unwrap_or_default(),
                            None => rest.split("::").next().unwrap_or_default(),
                        };
                        for word in names.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
                            if word != name && modules.contains(word) {
                                uses.insert(word.to_owned());
                            }
                        }
                    }
                }
            }
            (name.clone(), uses)
        })
        .collect()
}

/// A circle reachable from `at`, if there is one: depth first, the path so far on a stack.
fn circle(
    graph: &BTreeMap<String, BTreeSet<String>>,
    at: &str,
    path: &mut Vec<String>,
    done: &mut BTreeSet<String>,
) -> Option<Vec<String>> {
    if let Some(start) = path.iter().position(|m| m == at) {
        let mut c = path[start..].to_vec();
        c.push(at.to_owned());
        return Some(c);
    }
    if done.contains(at) {
        return None;
    }
    path.push(at.to_owned());
    for next in graph.get(at).into_iter().flatten() {
        if let Some(c) = circle(graph, next, path, done) {
            return Some(c);
        }
    }
    path.pop();
    done.insert(at.to_owned());
    None
}

#[test]
fn the_firmware_modules_form_no_circle() {
    let graph = module_graph();
    assert!(graph.len() > 20, "read the modules: {:?}", graph.keys());
    // The reading finds the uses it must: the attitude filter uses both DCM modules.
    let ahrs = &graph["ahrs"];
    assert!(
        ahrs.contains("dcm") && ahrs.contains("dcm_filter"),
        "{ahrs:?}"
    );
    let mut done = BTreeSet::new();
    for module in graph.keys() {
        let found = circle(&graph, module, &mut Vec::new(), &mut done);
        assert!(
            found.is_none(),
            "a circle: {}",
            found.unwrap_or_default().join(" → ")
        );
    }
}
