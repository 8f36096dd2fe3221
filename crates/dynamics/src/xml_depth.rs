//! How deeply the elements of an XML text nest, found by a scan that uses no stack, before the
//! text goes to the recursive XML parser (which overflows the thread's stack and aborts the
//! process on some tens of thousands of nested elements). A URDF nests five or six deep.

use crate::xml_scan::{TagKind, line_at, tags};

/// The deepest nesting a URDF may have; far beyond any real one.
pub(crate) const MAX_DEPTH: usize = 256;

/// The first place where the nesting of `text` exceeds `limit`: (depth, 1-based line).
/// Comments, CDATA sections, processing instructions, declarations and quoted attribute values
/// are skipped; malformed XML is left to the parser to report.
pub(crate) fn too_deep(text: &str, limit: usize) -> Option<(usize, usize)> {
    let mut depth = 0usize;
    for tag in tags(text) {
        match tag.kind {
            TagKind::End => depth = depth.saturating_sub(1),
            TagKind::Start { self_closing: true } => {}
            TagKind::Start {
                self_closing: false,
            } => {
                depth += 1;
                if depth > limit {
                    return Some((depth, line_at(text, tag.start)));
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_nesting_and_skips_what_is_not_an_element() {
        let text = "<?xml version=\"1.0\"?>\n<!-- <a><a><a> -->\n<robot name=\"a>b\">\n  <link name='x'><visual/><![CDATA[<a><a>]]></link>\n</robot>";
        assert_eq!(too_deep(text, 2), None);
        assert_eq!(too_deep(text, 1), Some((2, 4)));
        let deep = format!("<r>{}{}</r>", "<a>".repeat(300), "</a>".repeat(300));
        assert_eq!(too_deep(&deep, MAX_DEPTH), Some((257, 1)));
        let wide = format!("<r>{}</r>", "<a></a><b/>".repeat(10_000));
        assert_eq!(too_deep(&wide, 2), None);
        // A stray quote outside an attribute value hid everything after it (found by the fuzz
        // suite: 21 000 nested elements behind `<i'nal>` took the XML parser 9 s to refuse).
        let stray = format!("<r><i'nal>{}", "<a x=\"1\"/><b>".repeat(300));
        assert_eq!(too_deep(&stray, MAX_DEPTH), Some((257, 1)));
    }
}
