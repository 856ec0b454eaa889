//! The layout of `src/`: no module imports, directly or through others, a module that
//! imports it back, and the library exposes no command line.
//!
//! Each file is a module. An edge A -> B is any path in A's code (a `use` or a path
//! written inline) that resolves into module B: `crate::`, `super::`, `self::` and a
//! child module's name; a path through a re-export (`pub use`) resolves to the module
//! that defines the item. Re-exports and `mod` declarations themselves are structure,
//! not dependencies, and comments are not code. The library (`src/lib.rs`) and the
//! binary (`src/main.rs`, `src/cli/`) are separate crates, checked separately.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

type ModPath = Vec<String>;

struct Module {
    file: PathBuf,
    /// Code with comments and string literals blanked.
    code: String,
    children: BTreeSet<String>,
}

/// Blanks `//` comments, `/* */` comments, and the contents of string and char
/// literals, keeping line structure.
fn strip(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c == 'r'
            && (next == Some('"') || (next == Some('#') && b.get(i + 2).is_some_and(|&x| x == '"' || x == '#')))
            && !b
                .get(i.wrapping_sub(1))
                .is_some_and(|x| x.is_alphanumeric() || *x == '_')
        {
            // Raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            j += 1; // the opening quote
            out.push_str("\"\"");
            while j < b.len() {
                if b[j] == '"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                if b[j] == '\n' {
                    out.push('\n');
                }
                j += 1;
            }
            i = j;
        } else if c == '"' {
            out.push_str("\"\"");
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if b.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' && next.is_some() && (b.get(i + 2) == Some(&'\'') || (next == Some('\\'))) {
            // A char literal ('x' or '\n'); lifetimes ('a) pass through.
            let mut j = i + 1;
            if b[j] == '\\' {
                j += 1;
                while j < b.len() && b[j] != '\'' {
                    j += 1;
                }
            } else {
                j += 1;
            }
            out.push_str("' '");
            i = j + 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The modules of a crate rooted at `root` (lib.rs or main.rs), following `mod`.
fn crate_modules(root: &Path) -> BTreeMap<ModPath, Module> {
    let mut out = BTreeMap::new();
    let mut todo = vec![(Vec::<String>::new(), root.to_path_buf())];
    while let Some((path, file)) = todo.pop() {
        let code = strip(&std::fs::read_to_string(&file).unwrap());
        let mut children = BTreeSet::new();
        for line in code.lines() {
            let t = line.trim();
            let t = t
                .strip_prefix("pub(crate) ")
                .or_else(|| t.strip_prefix("pub "))
                .unwrap_or(t);
            if let Some(rest) = t.strip_prefix("mod ")
                && let Some(name) = rest.strip_suffix(';')
            {
                let name = name.trim().to_string();
                let dir = if file.file_name().unwrap() == "mod.rs" || path.is_empty() {
                    file.parent().unwrap().to_path_buf()
                } else {
                    file.with_extension("")
                };
                let child = if dir.join(format!("{name}.rs")).is_file() {
                    dir.join(format!("{name}.rs"))
                } else {
                    dir.join(&name).join("mod.rs")
                };
                assert!(child.is_file(), "{}: mod {name} has no file", file.display());
                let mut p = path.clone();
                p.push(name.clone());
                todo.push((p, child));
                children.insert(name);
            }
        }
        out.insert(path, Module { file, code, children });
    }
    out
}

/// Every `use` statement of a piece of code, expanded into full paths, with whether it
/// is a re-export (`pub use`) and, for a leaf, the name it is bound to.
fn use_statements(code: &str) -> Vec<(bool, Vec<String>, String)> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(at) = find_word(rest, "use") {
        let before = rest[..at].trim_end();
        let public = before.ends_with("pub") || before.ends_with("pub(crate)") || before.ends_with(')');
        let after = &rest[at + 3..];
        let Some(end) = after.find(';') else { break };
        let tree: String = after[..end].chars().filter(|c| !c.is_whitespace()).collect();
        expand(&tree, &mut Vec::new(), &mut |path, bound| {
            out.push((public, path, bound))
        });
        rest = &after[end..];
    }
    out
}

fn find_word(s: &str, word: &str) -> Option<usize> {
    let bytes = s.as_bytes();
    let mut from = 0;
    while let Some(i) = s[from..].find(word) {
        let at = from + i;
        let ok_before = at == 0 || !(bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_');
        let ok_after = bytes.get(at + word.len()).is_some_and(|c| c.is_ascii_whitespace());
        if ok_before && ok_after {
            return Some(at);
        }
        from = at + word.len();
    }
    None
}

fn expand(tree: &str, prefix: &mut Vec<String>, emit: &mut impl FnMut(Vec<String>, String)) {
    // Split a top-level comma list.
    let mut depth = 0;
    let mut start = 0;
    let mut parts = Vec::new();
    for (i, c) in tree.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&tree[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&tree[start..]);
    for part in parts.into_iter().filter(|p| !p.is_empty()) {
        if let Some(open) = part.find('{') {
            let head = &part[..open];
            let inner = &part[open + 1..part.len() - 1];
            let n = prefix.len();
            prefix.extend(head.split("::").filter(|s| !s.is_empty()).map(String::from));
            expand(inner, prefix, emit);
            prefix.truncate(n);
        } else {
            let (path, alias) = match part.split_once("as") {
                Some((p, a)) if part.contains("::") || !a.is_empty() => (p, Some(a)),
                _ => (part, None),
            };
            let mut full = prefix.clone();
            full.extend(path.split("::").filter(|s| !s.is_empty()).map(String::from));
            let bound = alias
                .map(String::from)
                .unwrap_or_else(|| full.last().cloned().unwrap_or_default());
            emit(full, bound);
        }
    }
}

/// Inline paths `a::b::c` in code, as segment lists (the first segment as written).
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let chars: Vec<char> = code.chars().collect();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        if ident(chars[i]) && (i == 0 || !(ident(chars[i - 1]) || chars[i - 1] == ':')) {
            let mut segs = Vec::new();
            let mut j = i;
            loop {
                let s = j;
                while j < chars.len() && ident(chars[j]) {
                    j += 1;
                }
                segs.push(chars[s..j].iter().collect::<String>());
                if j + 2 < chars.len() && chars[j] == ':' && chars[j + 1] == ':' && ident(chars[j + 2]) {
                    j += 2;
                } else {
                    break;
                }
            }
            if segs.len() > 1 {
                out.push(segs);
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

struct Crate {
    modules: BTreeMap<ModPath, Module>,
    /// (module, name) -> the full path it re-exports.
    reexports: HashMap<(ModPath, String), ModPath>,
}

impl Crate {
    fn new(root: &Path) -> Crate {
        let modules = crate_modules(root);
        let mut reexports = HashMap::new();
        for (path, m) in &modules {
            for (public, full, bound) in use_statements(&m.code) {
                if public && let Some(abs) = absolute(&modules, path, &full) {
                    reexports.insert((path.clone(), bound), abs);
                }
            }
        }
        Crate { modules, reexports }
    }

    /// The module that defines what `abs` names (following re-exports).
    fn resolve(&self, abs: &[String]) -> ModPath {
        let mut abs = abs.to_vec();
        for _ in 0..16 {
            let mut k = abs.len();
            while k > 0 && !self.modules.contains_key(&abs[..k]) {
                k -= 1;
            }
            let module = abs[..k].to_vec();
            match abs
                .get(k)
                .and_then(|name| self.reexports.get(&(module.clone(), name.clone())))
            {
                Some(target) if target != &abs => {
                    let mut next = target.clone();
                    next.extend(abs[k + 1..].iter().cloned());
                    abs = next;
                }
                _ => return module,
            }
        }
        panic!("re-export loop at {abs:?}")
    }

    /// Module -> the modules it depends on.
    fn edges(&self) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
        let mut out = BTreeMap::new();
        for (path, m) in &self.modules {
            let mut deps = BTreeSet::new();
            let mut add = |full: &[String]| {
                if let Some(abs) = absolute(&self.modules, path, full) {
                    let target = self.resolve(&abs);
                    if &target != path {
                        deps.insert(target);
                    }
                }
            };
            // Local names bound by non-public `use`s are references too.
            let mut uses = Vec::new();
            for (public, full, _) in use_statements(&m.code) {
                if !public {
                    add(&full);
                }
                uses.push(full);
            }
            // Inline paths outside `use` statements (`use` paths are also caught here,
            // harmlessly: they resolve the same way, re-exports excepted).
            let without_pub_uses = remove_pub_uses(&m.code);
            for p in inline_paths(&without_pub_uses) {
                add(&p);
            }
            out.insert(path.clone(), deps);
        }
        out
    }
}

fn remove_pub_uses(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = find_word(rest, "use") {
        let before = rest[..at].trim_end();
        let public = before.ends_with("pub") || before.ends_with("pub(crate)") || before.ends_with(')');
        let Some(end) = rest[at..].find(';') else { break };
        out.push_str(&rest[..at]);
        if !public {
            out.push_str(&rest[at..at + end]);
        }
        rest = &rest[at + end..];
    }
    out.push_str(rest);
    out
}

/// Turns a path written in module `at` into an absolute module path, or `None` when it
/// leaves the crate (std, other crates, locals).
fn absolute(modules: &BTreeMap<ModPath, Module>, at: &[String], full: &[String]) -> Option<ModPath> {
    let first = full.first()?;
    let mut base: ModPath = match first.as_str() {
        "crate" => Vec::new(),
        "self" => at.to_vec(),
        "super" => {
            let mut b = at.to_vec();
            b.pop()?;
            b
        }
        name if modules[at].children.contains(name) => {
            let mut b = at.to_vec();
            b.push(name.to_string());
            return Some(b.into_iter().chain(full[1..].iter().cloned()).collect());
        }
        _ => return None,
    };
    let mut rest = &full[1..];
    while rest.first().is_some_and(|s| s == "super") {
        base.pop()?;
        rest = &rest[1..];
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// A cycle of the graph, if any: Tarjan's strongly connected components.
fn cycles(edges: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    let nodes: Vec<&ModPath> = edges.keys().collect();
    let index_of: HashMap<&ModPath, usize> = nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let n = nodes.len();
    let (mut index, mut low, mut on) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
    let (mut stack, mut next, mut out) = (Vec::new(), 0, Vec::new());
    fn visit(
        v: usize,
        nodes: &[&ModPath],
        edges: &BTreeMap<ModPath, BTreeSet<ModPath>>,
        index_of: &HashMap<&ModPath, usize>,
        st: &mut (Vec<usize>, Vec<usize>, Vec<bool>, Vec<usize>, usize, Vec<Vec<ModPath>>),
    ) {
        st.0[v] = st.4;
        st.1[v] = st.4;
        st.4 += 1;
        st.3.push(v);
        st.2[v] = true;
        for w in &edges[nodes[v]] {
            let Some(&w) = index_of.get(w) else { continue };
            if st.0[w] == usize::MAX {
                visit(w, nodes, edges, index_of, st);
                st.1[v] = st.1[v].min(st.1[w]);
            } else if st.2[w] {
                st.1[v] = st.1[v].min(st.0[w]);
            }
        }
        if st.1[v] == st.0[v] {
            let mut comp = Vec::new();
            loop {
                let w = st.3.pop().unwrap();
                st.2[w] = false;
                comp.push(nodes[w].clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                st.5.push(comp);
            }
        }
    }
    let mut st = (
        std::mem::take(&mut index),
        std::mem::take(&mut low),
        std::mem::take(&mut on),
        std::mem::take(&mut stack),
        std::mem::take(&mut next),
        std::mem::take(&mut out),
    );
    for v in 0..n {
        if st.0[v] == usize::MAX {
            visit(v, &nodes, edges, &index_of, &mut st);
        }
    }
    st.5
}

fn name(p: &ModPath) -> String {
    if p.is_empty() { "crate".into() } else { p.join("::") }
}

fn check_acyclic(root: &str) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let krate = Crate::new(&src.join(root));
    let edges = krate.edges();
    let found = cycles(&edges);
    let mut report = String::new();
    for comp in &found {
        let set: BTreeSet<&ModPath> = comp.iter().collect();
        report.push_str(&format!(
            "\n  cycle among: {}",
            comp.iter().map(name).collect::<Vec<_>>().join(", ")
        ));
        for a in comp {
            for b in &edges[a] {
                if set.contains(b) {
                    report.push_str(&format!(
                        "\n    {} -> {} ({})",
                        name(a),
                        name(b),
                        krate.modules[a].file.display()
                    ));
                }
            }
        }
    }
    assert!(found.is_empty(), "import cycles in {root}:{report}");
}

#[test]
fn the_library_has_no_import_cycles() {
    check_acyclic("lib.rs");
}

/// The top-level modules of the library, each taken as a whole, import one way too:
/// the pipeline's stages form a directed acyclic graph. Prints it.
#[test]
fn the_stages_import_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let krate = Crate::new(&src.join("lib.rs"));
    let mut stages: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    for (a, deps) in krate.edges() {
        let Some(top) = a.first() else { continue };
        let entry = stages.entry(vec![top.clone()]).or_default();
        for b in deps {
            if let Some(t) = b.first()
                && t != top
            {
                entry.insert(vec![t.clone()]);
            }
        }
    }
    for (a, deps) in &stages {
        println!(
            "{} -> {}",
            name(a),
            deps.iter().map(name).collect::<Vec<_>>().join(", ")
        );
    }
    // The README's layout table says what each stage imports: it must be the graph.
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let mut rows = 0;
    for line in readme.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let stage = cells[1].trim_matches('`');
        let Some(deps) = stages.get(&vec![stage.to_string()]) else {
            continue;
        };
        let said: BTreeSet<String> = cells[cells.len() - 2]
            .split(',')
            .map(|d| d.trim().to_string())
            .filter(|d| !d.is_empty() && d != "—")
            .collect();
        let actual: BTreeSet<String> = deps.iter().map(name).collect();
        assert_eq!(said, actual, "the README's layout table on {stage}");
        rows += 1;
    }
    assert_eq!(rows, stages.len(), "the README's layout table lists every stage");
    let found = cycles(&stages);
    assert!(
        found.is_empty(),
        "stages that import each other: {:?}",
        found
            .iter()
            .map(|c| c.iter().map(name).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    );
}

#[test]
fn the_binary_has_no_import_cycles() {
    check_acyclic("main.rs");
}

/// The checker itself finds a cycle, follows re-exports, and ignores comments and
/// strings.
#[test]
fn the_checker_sees_cycles_and_not_comments() {
    let dir = std::env::temp_dir().join(format!("graspforge-layout-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::write(dir.join("lib.rs"), "pub mod a;\npub mod b;\npub mod c;\n").unwrap();
    std::fs::write(dir.join("a/mod.rs"), "pub mod inner;\npub use inner::Thing;\n").unwrap();
    std::fs::write(dir.join("a/inner.rs"), "use crate::b::f;\npub struct Thing;\n").unwrap();
    std::fs::write(
        dir.join("b.rs"),
        "// crate::c::nothing\nconst S: &str = \"crate::c::x\";\npub fn f() { let _ = crate::a::Thing; }\n",
    )
    .unwrap();
    std::fs::write(dir.join("c.rs"), "pub fn g() {}\n").unwrap();
    let krate = Crate::new(&dir.join("lib.rs"));
    let edges = krate.edges();
    let a_inner = vec!["a".to_string(), "inner".to_string()];
    let b = vec!["b".to_string()];
    assert!(edges[&b].contains(&a_inner), "through the re-export: {:?}", edges[&b]);
    assert!(
        !edges[&b].contains(&vec!["c".to_string()]),
        "comments and strings are not code"
    );
    let found = cycles(&edges);
    assert_eq!(found.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The library exposes no command line or benchmark harness, and clap is only the
/// binary's.
#[test]
fn the_library_has_no_cli() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = Crate::new(&src.join("lib.rs"));
    for (path, m) in &lib.modules {
        assert!(
            !path.iter().any(|s| s == "cli" || s == "bench"),
            "the library has module {}",
            name(path)
        );
        assert!(!m.code.contains("clap"), "{} uses clap", m.file.display());
        assert!(
            !m.code.contains("env::args"),
            "{} reads the command line",
            m.file.display()
        );
    }
    let mut all = Vec::new();
    rust_files(&src, &mut all);
    let bin = Crate::new(&src.join("main.rs"));
    let owned: BTreeSet<PathBuf> = lib
        .modules
        .values()
        .chain(bin.modules.values())
        .map(|m| m.file.clone())
        .collect();
    for f in all {
        assert!(
            owned.contains(&f),
            "{} belongs to neither the library nor the binary",
            f.display()
        );
    }
}
