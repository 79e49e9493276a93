//! The documentation's links lead somewhere: every image and relative file that
//! README.md, ARCHITECTURE.md and docs/*.md link exists in the repository, and every
//! `#section` they link is a heading of its page.
//!
//! "Exists in the repository": with git, the file is tracked, or it is on disk and not
//! ignored (so it can be committed); without git (a source package), it is on disk. An
//! image on disk that `.gitignore` keeps out would be missing from every clone, so it
//! fails here too.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The pages whose links are checked, relative to the root.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![PathBuf::from("README.md"), PathBuf::from("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .map(|p| p.strip_prefix(ROOT).unwrap().to_path_buf())
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// The targets of the Markdown links and images of `text` (`[text](target)`,
/// `![alt](target "title")`), outside fenced code blocks and inline code.
fn links(text: &str) -> Vec<String> {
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
        // Inline code spans out: every other piece between backticks.
        let prose: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            let raw = &after[..end];
            let target = match raw.strip_prefix('<') {
                Some(inner) => inner.split('>').next().unwrap_or(""),
                None => raw.split_whitespace().next().unwrap_or(""),
            };
            if !target.is_empty() {
                out.push(target.to_string());
            }
            rest = &after[end..];
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, spaces to `-`, punctuation other than `-`
/// and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a page's headings.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.insert(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// The repository's tracked files, relative to the root, when git can list them.
fn tracked() -> Option<BTreeSet<PathBuf>> {
    let out = Command::new("git").args(["ls-files", "-z"]).current_dir(ROOT).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    Some(text.split('\0').filter(|s| !s.is_empty()).map(PathBuf::from).collect())
}

/// Whether git would ignore `path` (relative to the root).
fn ignored(path: &Path) -> bool {
    Command::new("git").arg("check-ignore").arg("-q").arg(path).current_dir(ROOT).status().is_ok_and(|s| s.success())
}

/// `a/b/../c` as `a/c`, without touching the file system.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

#[test]
fn every_linked_file_image_and_section_exists() {
    let tracked = tracked();
    let mut problems = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(Path::new(ROOT).join(&page)).unwrap();
        for target in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (file, anchor) = match target.split_once('#') {
                Some((file, anchor)) => (file, Some(anchor)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() { page.clone() } else { normalize(&page.parent().unwrap().join(file)) };
            let on_disk = Path::new(ROOT).join(&path).exists();
            let present = match &tracked {
                Some(files) => {
                    let in_git = files.contains(&path) || files.iter().any(|f| f.starts_with(&path));
                    in_git || (on_disk && !ignored(&path))
                }
                None => on_disk,
            };
            if !present {
                let why = if on_disk { "on disk, but .gitignore keeps it out of the repository" } else { "missing" };
                problems.push(format!("{}: links {target}: {} is {why}", page.display(), path.display()));
                continue;
            }
            if let (Some(anchor), true) = (anchor, path.extension().is_some_and(|e| e == "md")) {
                let linked = std::fs::read_to_string(Path::new(ROOT).join(&path)).unwrap();
                if !anchors(&linked).contains(anchor) {
                    problems.push(format!(
                        "{}: links {target}: {} has no heading `#{anchor}`",
                        page.display(),
                        path.display()
                    ));
                }
            }
        }
    }
    assert!(checked > 30, "only {checked} links found: the parser lost them");
    let plots = problems.iter().any(|p| p.contains("docs/bench/time-vs-"));
    let hint = if plots {
        "\n(the plots docs/bench/time-vs-*.png are written by `tilelight bench --suite standard --plot docs/bench`)"
    } else {
        ""
    };
    assert!(problems.is_empty(), "{} broken link(s):\n  {}{hint}", problems.len(), problems.join("\n  "));
}

#[test]
fn the_link_parser_reads_links_and_images_but_not_code() {
    let text = "See [a](docs/a.md#part) and ![img](b.png \"title\").\n`[not](code.md)` but [c](<c d.md>)\n\
                ```\n[fenced](no.md)\n```\n[e](#local)";
    assert_eq!(links(text), ["docs/a.md#part", "b.png", "c d.md", "#local"]);
    assert_eq!(slug("Today's numbers"), "todays-numbers");
    assert_eq!(slug(" Limits and errors"), "limits-and-errors");
    assert_eq!(normalize(Path::new("docs/../README.md")), PathBuf::from("README.md"));
    assert!(anchors("# Top\n```\n# not a heading\n```\n## Two words").contains("two-words"));
    assert!(!anchors("```\n# not a heading\n```").contains("not-a-heading"));
}
