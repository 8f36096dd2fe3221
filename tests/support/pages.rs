//! How the docs' drift tests read a page: its text, a section of it, a table row's cells.
//! Shared by the tests that compare the README's and docs/' figures with the code (included
//! by path, beside `quoted.rs`).
#![allow(dead_code, unreachable_pub)]

/// The path of `file`, given from the repository's root (`docs/results.md`).
pub fn repo(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file)
}

/// The text of `file`, a path from the repository's root (`docs/results.md`).
pub fn page(file: &str) -> String {
    let path = repo(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The part of `page` after `heading`, up to the next heading of its level or above.
pub fn section<'t>(page: &'t str, heading: &str) -> &'t str {
    let level = heading.split(' ').next().unwrap_or("#");
    let rest = page
        .split_once(heading)
        .unwrap_or_else(|| panic!("no `{heading}` on the page"))
        .1;
    rest.match_indices("\n#")
        .find(|(at, _)| {
            let hashes = rest[at + 1..].chars().take_while(|c| *c == '#').count();
            hashes <= level.len()
        })
        .map_or(rest, |(at, _)| &rest[..at])
}

/// A table line's cells, trimmed.
pub fn cells_of(line: &str) -> Vec<&str> {
    line.trim_matches('|').split('|').map(str::trim).collect()
}

/// The table of `text` whose header line starts with `header` (`| law |`): its header's
/// cells and each body row's cells, the separator line skipped.
pub fn table<'t>(text: &'t str, header: &str) -> (Vec<&'t str>, Vec<Vec<&'t str>>) {
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with(header))
        .take_while(|l| l.starts_with('|'));
    let head = lines
        .next()
        .map(cells_of)
        .unwrap_or_else(|| panic!("no table starting `{header}`"));
    (head, lines.skip(1).map(cells_of).collect())
}

/// The whole table line of `text` that starts with `| label |`, unsplit (its cells may hold
/// escaped pipes, `max \|e\|`); `file` names the page in the failure.
pub fn line<'t>(text: &'t str, file: &str, label: &str) -> &'t str {
    let start = format!("| {label} |");
    text.lines()
        .find(|l| l.starts_with(&start))
        .unwrap_or_else(|| panic!("{file}: no table row `{label}`"))
}

/// The cells after the label of the table row of `text` that starts with `| label |` (the
/// label may hold escaped pipes); `file` names the page in the failure.
pub fn row<'t>(text: &'t str, file: &str, label: &str) -> Vec<&'t str> {
    let line = line(text, file, label);
    line[label.len() + 4..]
        .trim_end_matches('|')
        .split('|')
        .map(str::trim)
        .collect()
}
