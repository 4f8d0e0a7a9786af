//! The layering rules of the library crate (`crates/rapier-dlo`) hold: each layer imports only
//! the layers below it, the learning and control layers never touch Rapier, and no module
//! imports another that imports it back; nothing imports the experiments layer, which may
//! import every other. Read from the source text, so a new import that breaks a rule fails
//! here. That the library never imports the experiment harness, and that it builds without the
//! harness's plotting and command-line crates, cargo enforces: they are two crates.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Each layer and the layers it may import (besides itself).
const LAYERS: &[(&str, &[&str])] = &[
    ("common", &[]),
    ("scene", &["common"]),
    ("sim", &["common", "scene"]),
    ("learn", &["common", "scene"]),
    ("control", &["common", "scene", "learn"]),
    ("task", &["common", "scene", "control"]),
    ("collect", &["common", "scene", "sim", "learn"]),
    ("episode", &["common", "scene", "sim", "control", "task"]),
    ("plugin", &["common", "scene", "sim", "learn", "control"]),
    ("render", &["common", "scene", "sim"]),
    (
        "experiments",
        &[
            "common", "scene", "sim", "learn", "control", "task", "collect", "episode", "render",
        ],
    ),
];

/// Layers that must not depend on the physics engine.
const NO_PHYSICS: &[&str] = &["common", "scene", "learn", "control", "task"];

struct Source {
    /// `layer` or `layer::module`.
    module: String,
    /// Code lines, comments removed.
    code: Vec<String>,
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rapier-dlo/src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files
        .into_iter()
        .filter(|f| f.file_name().is_some_and(|n| n != "lib.rs"))
        .map(|f| {
            let rel = f.strip_prefix(&root).unwrap().with_extension("");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if parts.last().is_some_and(|p| p == "mod") {
                parts.pop();
            }
            let text = std::fs::read_to_string(&f).unwrap();
            let code = text
                .lines()
                .map(|l| l.split("//").next().unwrap_or("").to_string())
                .collect();
            Source {
                module: parts.join("::"),
                code,
            }
        })
        .collect()
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            walk(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn layer(module: &str) -> &str {
    module.split("::").next().unwrap()
}

/// Every `crate::a::b` path in the code, as the segments after `crate`.
fn crate_paths(code: &[String]) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    for line in code {
        let mut rest = line.as_str();
        while let Some(i) = rest.find("crate::") {
            let tail = &rest[i + "crate::".len()..];
            let path: Vec<String> = tail
                .split("::")
                .map(|s| {
                    s.chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect::<String>()
                })
                .take_while(|s| !s.is_empty())
                .collect();
            paths.push(path);
            rest = tail;
        }
    }
    paths
}

#[test]
fn layers_import_only_the_layers_below() {
    let rules: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    let mut broken = Vec::new();
    for src in sources() {
        let own = layer(&src.module);
        let allowed = rules
            .get(own)
            .unwrap_or_else(|| panic!("module `{}` is in no layer", src.module));
        for path in crate_paths(&src.code) {
            let Some(target) = path.first() else { continue };
            if target != own
                && rules.contains_key(target.as_str())
                && !allowed.contains(&target.as_str())
            {
                broken.push(format!("{} imports crate::{}", src.module, path.join("::")));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "layer rules broken:\n{}",
        broken.join("\n")
    );
}

#[test]
fn learning_and_control_never_touch_rapier() {
    let mut broken = Vec::new();
    for src in sources() {
        if !NO_PHYSICS.contains(&layer(&src.module)) {
            continue;
        }
        for (n, line) in src.code.iter().enumerate() {
            if ["rapier3d", "parry3d"].iter().any(|e| line.contains(e)) {
                broken.push(format!("{} line {}: {}", src.module, n + 1, line.trim()));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "physics imported:\n{}",
        broken.join("\n")
    );
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let sources = sources();
    let modules: BTreeSet<String> = sources.iter().map(|s| s.module.clone()).collect();
    // The item names each folder's mod.rs re-exports from its files (`pub use file::{A, B}`),
    // so that `super::A` can be traced to the file that defines it.
    let mut reexports: BTreeMap<(String, String), String> = BTreeMap::new();
    for src in &sources {
        for line in &src.code {
            let Some(rest) = line.trim().strip_prefix("pub use ") else {
                continue;
            };
            let Some((file, items)) = rest.split_once("::") else {
                continue;
            };
            let items = items
                .trim_end_matches(';')
                .trim_matches(|c| c == '{' || c == '}');
            for item in items.split(',') {
                let item = item.trim().rsplit("::").next().unwrap_or("").trim();
                if !item.is_empty() {
                    reexports.insert(
                        (src.module.clone(), item.to_string()),
                        format!("{}::{}", src.module, file),
                    );
                }
            }
        }
    }
    let resolve = |from: &str, path: &[String]| -> Option<String> {
        // The longest prefix of the path that is a module; an item of a folder resolves to the
        // file that defines it.
        for n in (1..=path.len()).rev() {
            let candidate = path[..n].join("::");
            if modules.contains(&candidate) {
                if let Some(item) = path.get(n)
                    && let Some(file) = reexports.get(&(candidate.clone(), item.clone()))
                {
                    return Some(file.clone());
                }
                return (candidate != from).then_some(candidate);
            }
        }
        None
    };
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for src in &sources {
        let parent: Vec<String> = src
            .module
            .rsplit_once("::")
            .map(|(p, _)| p.split("::").map(String::from).collect())
            .unwrap_or_default();
        let mut paths = crate_paths(&src.code);
        for line in &src.code {
            // `super::{A, B}` and `super::a::B` name siblings through the folder.
            for part in line.split("super::").skip(1) {
                let head: String = part
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                let names: Vec<String> = if head.is_empty() && part.starts_with('{') {
                    let inner = part[1..].split('}').next().unwrap_or("");
                    inner.split(',').map(|s| s.trim().to_string()).collect()
                } else {
                    vec![head.trim_end_matches(':').to_string()]
                };
                for name in names.into_iter().filter(|n| !n.is_empty()) {
                    let mut path = parent.clone();
                    path.extend(name.split("::").map(String::from));
                    paths.push(path);
                }
            }
        }
        for path in paths {
            if let Some(target) = resolve(&src.module, &path) {
                edges.entry(src.module.clone()).or_default().insert(target);
            }
        }
    }
    // Depth-first search for a cycle.
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|n| n == node) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        stack.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for module in &modules {
        if let Some(cycle) = visit(module, &edges, &mut Vec::new(), &mut done) {
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
    // The check can see: every layer imports something or is imported.
    assert!(
        edges.values().map(BTreeSet::len).sum::<usize>() > 20,
        "{edges:?}"
    );
}
