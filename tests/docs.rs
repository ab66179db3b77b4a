//! The documentation's structure: every relative link of the README and of `docs/` resolves, the
//! README stays short, and the crate-level map names every public module.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files whose links are checked: the README, the CHANGELOG and every `.md` under
/// `docs/`.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md"), root().join("CHANGELOG.md")];
    let mut dirs = vec![root().join("docs")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The targets of the inline links `[text](target)` and images `![alt](target)` of a Markdown
/// text, outside code blocks and code spans.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // drop code spans: a link inside backticks is not a link
        let plain: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = plain.as_str();
        while let Some(i) = rest.find("](") {
            let tail = &rest[i + 2..];
            match tail.find(')') {
                Some(j) => {
                    out.push(tail[..j].to_string());
                    rest = &tail[j..];
                }
                None => break,
            }
        }
    }
    out
}

/// Every relative link resolves to a file or folder of the repository (anchors and external
/// links are not followed). Checked by a mutation of its own: a renamed page fails it.
#[test]
fn every_relative_link_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for target in link_targets(&text) {
            let target = target.split_whitespace().next().unwrap_or("");
            if target.is_empty()
                || target.starts_with('#')
                || target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            let path = target.split('#').next().unwrap();
            let resolved = file.parent().unwrap().join(path);
            checked += 1;
            if !resolved.exists() {
                broken.push(format!(
                    "{}: {target}",
                    file.strip_prefix(root()).unwrap().display()
                ));
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
    // the README and the guide link to each other: a scan that found nothing checked nothing
    assert!(checked >= 40, "only {checked} relative links found");
}

/// The link scanner finds links and skips code (so that the test above can fail).
#[test]
fn the_link_scanner_sees_links_and_not_code() {
    let text = "see [a](x.md) and ![b](img/y.svg)\n`[not](z.md)`\n```\n[no](w.md)\n```\n";
    assert_eq!(link_targets(text), vec!["x.md", "img/y.svg"]);
}

/// The README is the front page: at most 200 lines, and it links to every page of the guide.
#[test]
fn the_readme_is_short_and_links_the_whole_guide() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
    let links = link_targets(&readme);
    let mut pages = 0;
    for e in std::fs::read_dir(root().join("docs/guide")).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".md") && name != "README.md" {
            pages += 1;
            let target = format!("docs/guide/{name}");
            assert!(links.contains(&target), "the README does not link {target}");
        }
    }
    assert!(pages >= 9, "the guide has {pages} pages");
}

/// Every public module of the crate (a `pub mod` in `src/`, by its path) is named in the
/// crate-level map of `src/lib.rs`.
#[test]
fn the_crate_map_names_every_public_module() {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let map: String = lib
        .lines()
        .skip_while(|l| !l.starts_with("//! ## Map of the crate"))
        .take_while(|l| !l.starts_with("//! ## Conventions"))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(!map.is_empty(), "src/lib.rs has no map of the crate");
    let mut missing = Vec::new();
    let mut found = 0;
    for (module, parent) in public_modules(&root().join("src")) {
        found += 1;
        let path = if parent.is_empty() {
            module.clone()
        } else {
            format!("{parent}::{module}")
        };
        if !map.contains(&format!("`{path}`")) {
            missing.push(path);
        }
    }
    assert!(missing.is_empty(), "not in the crate map: {missing:?}");
    assert!(found >= 30, "only {found} public modules found");
}

/// `(name, parent path)` of every `pub mod name` (not `pub(crate)`) in the files under `dir`,
/// the parent path from the file's place (`src/a/b.rs` and `src/a/b/mod.rs` are `a::b`).
fn public_modules(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "bin") {
                    dirs.push(p);
                }
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(dir).unwrap().with_extension("");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
                parts.pop();
            }
            let parent = parts.join("::");
            let text = std::fs::read_to_string(&p).unwrap();
            for line in text.lines() {
                let t = line.trim_start();
                if let Some(rest) = t.strip_prefix("pub mod ") {
                    let name: String = rest
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    out.push((name, parent.clone()));
                }
            }
        }
    }
    out.sort();
    out
}
