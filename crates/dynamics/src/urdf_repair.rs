//! What ROS's URDF parser (urdfdom, on TinyXML) accepts and urdf-rs refuses, repaired in the
//! text before it is parsed, so that a URDF that loads in ROS loads here:
//!
//! - a `<texture/>` without a `filename` (iCub's and Romeo's materials in example-robot-data):
//!   urdfdom ignores it, urdf-rs says "missing field `filename`"; it only colours a visual, so
//!   it is blanked out, silently;
//! - a second (third, ...) `<material>` in one `<visual>`: urdfdom reads the first, urdf-rs says
//!   "duplicate field `material`"; the later ones are blanked out, with a warning;
//! - an element or attribute with a namespace prefix that no `xmlns:` declares (`sensor:`,
//!   `gazebo:`, `xacro:` left by hand-edited or exported files): TinyXML does not know namespaces,
//!   the XML parsers here refuse the prefix; each such prefix is declared on the root element, with
//!   a warning (the elements themselves are then ignored as any unknown element is).
//!
//! Blanking turns every byte of an element into a space (newlines kept), so that the parser's
//! lines and columns are the file's; a declaration is inserted into the root's start tag, which
//! moves columns on that line only.

use std::borrow::Cow;

use crate::xml_scan::{Lines, TagKind, tags};

/// One repair: the 1-based line of the file it concerns and what was done.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Repair {
    pub(crate) line: usize,
    pub(crate) what: String,
}

/// The prefix of a qualified name (`sensor` of `sensor:camera`), if it has one.
fn prefix(name: &[u8]) -> Option<&[u8]> {
    let colon = name.iter().position(|&b| b == b':')?;
    Some(&name[..colon])
}

/// `text` with the repairs of the module's documentation made (borrowed when none is needed),
/// and the repairs that warrant a warning.
pub(crate) fn repaired(text: &str) -> (Cow<'_, str>, Vec<Repair>) {
    let bytes = text.as_bytes();
    let mut blank: Vec<(usize, usize)> = Vec::new();
    let mut repairs = Vec::new();
    // The open elements: name, start offset, and (for a visual) how many materials it has.
    let mut stack: Vec<(&[u8], usize, usize)> = Vec::new();
    // An element being blanked: the stack depth at which it opened and its start.
    let mut blanking: Option<(usize, usize)> = None;
    // Sets, and each prefix's first use only: a text of 20 000 prefixed names must not cost
    // 20 000^2 comparisons.
    let mut declared: std::collections::HashSet<Vec<u8>> = std::collections::HashSet::new();
    let mut used: Vec<(Vec<u8>, usize)> = Vec::new();
    let mut seen: std::collections::HashSet<Vec<u8>> = std::collections::HashSet::new();
    let mut lines = Lines::new(text);
    let mut root_name_end: Option<usize> = None;
    for tag in tags(text) {
        match tag.kind {
            TagKind::Start { self_closing } => {
                let name = tag.name(text);
                if root_name_end.is_none() {
                    root_name_end = Some(tag.start + 1 + name.len());
                }
                if let Some(p) = prefix(name)
                    && p != b"xml"
                    && seen.insert(p.to_vec())
                {
                    used.push((p.to_vec(), tag.start));
                }
                for attribute in tag.attribute_names(text) {
                    if let Some(p) = attribute.strip_prefix(b"xmlns:") {
                        declared.insert(p.to_vec());
                    } else if let Some(p) = prefix(attribute)
                        && p != b"xmlns"
                        && p != b"xml"
                        && seen.insert(p.to_vec())
                    {
                        used.push((p.to_vec(), tag.start));
                    }
                }
                let parent_is_visual = stack.last().is_some_and(|(n, _, _)| *n == b"visual");
                if blanking.is_none() {
                    if name == b"texture" && !tag.has_attribute(text, b"filename") {
                        if self_closing {
                            blank.push((tag.start, tag.end));
                        } else {
                            blanking = Some((stack.len(), tag.start));
                        }
                    } else if name == b"material" && parent_is_visual {
                        let count = stack.last_mut().map(|(_, _, c)| {
                            *c += 1;
                            *c
                        });
                        if count.unwrap_or(0) > 1 {
                            repairs.push(Repair {
                                line: lines.at(tag.start),
                                what: "a second <material> in one <visual> ignored (ROS's parser reads the first)".into(),
                            });
                            if self_closing {
                                blank.push((tag.start, tag.end));
                            } else {
                                blanking = Some((stack.len(), tag.start));
                            }
                        }
                    }
                }
                if !self_closing {
                    stack.push((name, tag.start, 0));
                }
            }
            TagKind::End => {
                stack.pop();
                if let Some((depth, start)) = blanking
                    && stack.len() == depth
                {
                    blank.push((start, tag.end));
                    blanking = None;
                }
            }
        }
    }
    // Each prefix once (its first use), in order of use.
    let undeclared: Vec<(Vec<u8>, usize)> = used
        .into_iter()
        .filter(|(p, _)| !declared.contains(p))
        .collect();
    if blank.is_empty() && undeclared.is_empty() {
        return (Cow::Borrowed(text), repairs);
    }
    let mut out = bytes.to_vec();
    for &(start, end) in &blank {
        for b in &mut out[start..end] {
            if *b != b'\n' && *b != b'\r' {
                *b = b' ';
            }
        }
    }
    if let Some(at) = root_name_end
        && !undeclared.is_empty()
    {
        let mut declaration = Vec::new();
        for (p, first) in &undeclared {
            let p_text = String::from_utf8_lossy(p).into_owned();
            declaration.extend_from_slice(
                format!(" xmlns:{p_text}=\"urn:smc-arm:undeclared:{p_text}\"").as_bytes(),
            );
            repairs.push(Repair {
                line: lines.at(*first),
                what: format!(
                    "the namespace prefix `{p_text}:` is used but never declared (ROS's parser does not check namespaces): declared, and its elements ignored as unknown ones are"
                ),
            });
        }
        out.splice(at..at, declaration);
    }
    repairs.sort_by_key(|r| r.line);
    // Only whole UTF-8 sequences were replaced (a range starts at `<` and ends after `>`, both
    // ASCII) and ASCII inserted, so the bytes stay UTF-8; the fallback cannot be taken.
    let text = String::from_utf8(out)
        .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
    (Cow::Owned(text), repairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blanks_textures_without_a_file_and_keeps_the_rest_in_place() {
        let text = "<material name=\"a\">\n<texture />\n</material>\n<material name=\"b\"><texture filename=\"b.png\"/></material>\n<material name=\"c\"><texture>\n</texture></material><!-- <texture/> -->";
        let (repaired, repairs) = repaired(text);
        assert!(repairs.is_empty());
        assert_eq!(repaired.len(), text.len());
        assert_eq!(
            repaired.lines().collect::<Vec<_>>(),
            [
                "<material name=\"a\">",
                "           ",
                "</material>",
                "<material name=\"b\"><texture filename=\"b.png\"/></material>",
                "<material name=\"c\">         ",
                "          </material><!-- <texture/> -->",
            ]
        );
        let (untouched, _) = super::repaired("<robot name=\"r\"><link name=\"l\"/></robot>");
        assert!(matches!(untouched, Cow::Borrowed(_)));
    }

    #[test]
    fn keeps_a_visuals_first_material_and_declares_unknown_prefixes() {
        let text = "<robot name=\"r\" xmlns:xacro=\"x\">\n<visual><material name=\"a\"><color rgba=\"1 0 0 1\"/></material>\n<material name=\"b\"/><material name=\"c\"><color/></material></visual>\n<gazebo><sensor:camera gz:x=\"1\"/><xacro:y/></gazebo></robot>";
        let (repaired, repairs) = repaired(text);
        let lines: Vec<&str> = repaired.lines().collect();
        assert_eq!(
            lines[0],
            "<robot xmlns:sensor=\"urn:smc-arm:undeclared:sensor\" xmlns:gz=\"urn:smc-arm:undeclared:gz\" name=\"r\" xmlns:xacro=\"x\">"
        );
        assert_eq!(lines[1], text.lines().nth(1).unwrap());
        assert_eq!(lines[2].trim(), "</visual>");
        assert_eq!(repairs.len(), 4, "{repairs:?}");
        assert_eq!(repairs.iter().filter(|r| r.line == 3).count(), 2);
        assert!(
            repairs
                .iter()
                .any(|r| r.line == 4 && r.what.contains("`gz:`"))
        );
        assert!(!repairs.iter().any(|r| r.what.contains("xacro")));
    }
}
