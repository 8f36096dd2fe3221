//! `<texture/>` elements without a `filename`, which ROS's URDF parser (urdfdom) accepts and
//! ignores and urdf-rs refuses ("missing field `filename`"): iCub's and Romeo's descriptions in
//! example-robot-data give every material one. A texture only colours a visual, so the loader
//! blanks such elements out of the text before parsing: every byte of the element becomes a
//! space (newlines stay), so the parser's offsets and lines are those of the file.

use std::borrow::Cow;

use crate::xml_scan::{TagKind, tags};

/// `text` with every `<texture>` element that has no `filename` attribute blanked out
/// (borrowed when there is none).
pub(crate) fn without_unnamed_textures(text: &str) -> Cow<'_, str> {
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    let mut open: Option<usize> = None;
    for tag in tags(text) {
        let is_texture = tag.name(text) == b"texture";
        match tag.kind {
            TagKind::Start { self_closing } if is_texture && open.is_none() => {
                if tag.has_attribute(text, b"filename") {
                    continue;
                }
                if self_closing {
                    ranges.push((tag.start, tag.end));
                } else {
                    open = Some(tag.start);
                }
            }
            TagKind::End if is_texture => {
                if let Some(start) = open.take() {
                    ranges.push((start, tag.end));
                }
            }
            _ => {}
        }
    }
    if ranges.is_empty() {
        return Cow::Borrowed(text);
    }
    let mut bytes = text.as_bytes().to_vec();
    for &(start, end) in &ranges {
        for b in &mut bytes[start..end] {
            if *b != b'\n' && *b != b'\r' {
                *b = b' ';
            }
        }
    }
    // Only whole UTF-8 sequences were replaced (a range starts at `<` and ends after `>`,
    // both ASCII), so the bytes stay UTF-8; the fallback cannot be taken.
    let repaired = String::from_utf8(bytes)
        .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
    Cow::Owned(repaired)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blanks_textures_without_a_file_and_keeps_the_rest_in_place() {
        let text = "<material name=\"a\">\n<texture />\n</material>\n<material name=\"b\"><texture filename=\"b.png\"/></material>\n<material name=\"c\"><texture>\n</texture></material><!-- <texture/> -->";
        let repaired = without_unnamed_textures(text);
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
        let untouched = without_unnamed_textures("<robot name=\"r\"><link name=\"l\"/></robot>");
        assert!(matches!(untouched, Cow::Borrowed(_)));
    }
}
