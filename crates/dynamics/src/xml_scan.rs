//! The tags of an XML text, found by a scan that keeps no stack: what the loader checks and
//! repairs in a URDF's text before it goes to the recursive XML parser. Comments, CDATA
//! sections, processing instructions and declarations are skipped, and a `>` inside a quoted
//! attribute value does not end a tag; malformed XML is left to the parser to report.

/// What a tag is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TagKind {
    /// A start tag, `<name ...>`, or an empty-element tag, `<name .../>` (`self_closing`).
    Start { self_closing: bool },
    /// An end tag, `</name>`.
    End,
}

/// One tag: its bytes are `text[start..end]`, from `<` to `>` inclusive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Tag {
    pub(crate) kind: TagKind,
    pub(crate) start: usize,
    pub(crate) end: usize,
}

impl Tag {
    /// The element's name as written (with any prefix): the bytes after `<` or `</` up to the
    /// first whitespace, `/` or `>`.
    pub(crate) fn name<'t>(&self, text: &'t str) -> &'t [u8] {
        let skip = if self.kind == TagKind::End { 2 } else { 1 };
        let bytes = &text.as_bytes()[(self.start + skip).min(self.end)..self.end];
        let len = bytes
            .iter()
            .position(|&b| b.is_ascii_whitespace() || b == b'/' || b == b'>')
            .unwrap_or(bytes.len());
        &bytes[..len]
    }

    /// The names of the start tag's attributes (each followed by `=`), outside quoted values,
    /// in order.
    pub(crate) fn attribute_names<'t>(&self, text: &'t str) -> Vec<&'t [u8]> {
        let bytes = &text.as_bytes()[self.start..self.end];
        let mut names = Vec::new();
        let mut k = 1 + self.name(text).len();
        while k < bytes.len() {
            let b = bytes[k];
            if b == b'"' || b == b'\'' {
                // The quoted value, to its closing quote.
                k += 2 + bytes[k + 1..]
                    .iter()
                    .position(|&c| c == b)
                    .unwrap_or(bytes.len());
                continue;
            }
            if b.is_ascii_whitespace() || matches!(b, b'/' | b'>' | b'=') {
                k += 1;
                continue;
            }
            let start = k;
            while k < bytes.len()
                && !bytes[k].is_ascii_whitespace()
                && !matches!(bytes[k], b'=' | b'>' | b'/' | b'"' | b'\'')
            {
                k += 1;
            }
            let valued = bytes[k..].iter().find(|c| !c.is_ascii_whitespace()) == Some(&b'=');
            if valued {
                names.push(&bytes[start..k]);
            }
        }
        names
    }

    /// Whether the start tag has an attribute `attribute` (outside quoted values).
    pub(crate) fn has_attribute(&self, text: &str, attribute: &[u8]) -> bool {
        self.attribute_names(text).contains(&attribute)
    }
}

/// The 1-based line of byte `offset` of `text`.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Line numbers of offsets into one text, asked in increasing order: each call counts only
/// the line breaks since the previous one, so that numbering every tag of a text costs its
/// length once, not once per tag ([`line_at`] per tag was quadratic: a fuzzed URDF of 20 000
/// repaired tags took 24 s).
pub(crate) struct Lines<'t> {
    text: &'t [u8],
    offset: usize,
    line: usize,
}

impl<'t> Lines<'t> {
    pub(crate) fn new(text: &'t str) -> Self {
        Self {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    /// The 1-based line of `offset`; an offset before the previous one counts from the start.
    pub(crate) fn at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        if offset < self.offset {
            (self.offset, self.line) = (0, 1);
        }
        self.line += self.text[self.offset..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.offset = offset;
        self.line
    }
}

/// The tags of `text`, in order.
pub(crate) fn tags(text: &str) -> Tags<'_> {
    Tags {
        bytes: text.as_bytes(),
        i: 0,
    }
}

/// The iterator of [`tags`].
pub(crate) struct Tags<'t> {
    bytes: &'t [u8],
    i: usize,
}

impl Iterator for Tags<'_> {
    type Item = Tag;

    fn next(&mut self) -> Option<Tag> {
        let bytes = self.bytes;
        loop {
            let start = self.i + bytes.get(self.i..)?.iter().position(|&b| b == b'<')?;
            let rest = &bytes[start..];
            let skip_to =
                |end: &[u8]| find(rest, end).map_or(bytes.len(), |k| start + k + end.len());
            if rest.starts_with(b"<!--") {
                self.i = skip_to(b"-->");
            } else if rest.starts_with(b"<![CDATA[") {
                self.i = skip_to(b"]]>");
            } else if rest.starts_with(b"<?") {
                self.i = skip_to(b"?>");
            } else if rest.starts_with(b"<!") {
                self.i = skip_to(b">");
            } else if rest.starts_with(b"</") {
                self.i = skip_to(b">");
                return Some(Tag {
                    kind: TagKind::End,
                    start,
                    end: self.i,
                });
            } else {
                // A start tag: find its end outside quoted attribute values. A quote opens a
                // value only after `=` (a stray quote elsewhere would otherwise hide the rest
                // of the text from the scan).
                let mut quote = None;
                let mut after_equals = false;
                let mut end = bytes.len();
                for (k, &b) in rest.iter().enumerate().skip(1) {
                    match (quote, b) {
                        (Some(q), _) if b == q => quote = None,
                        (Some(_), _) => {}
                        (None, b'"' | b'\'') if after_equals => quote = Some(b),
                        (None, b'>') => {
                            end = start + k;
                            break;
                        }
                        (None, b'=') => after_equals = true,
                        (None, c) if c.is_ascii_whitespace() => {}
                        (None, _) => after_equals = false,
                    }
                }
                let self_closing = end < bytes.len() && bytes[end - 1] == b'/';
                self.i = (end + 1).min(bytes.len());
                return Some(Tag {
                    kind: TagKind::Start { self_closing },
                    start,
                    end: self.i,
                });
            }
        }
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_tags_names_and_attributes_outside_comments_and_quotes() {
        let text = "<?xml version=\"1.0\"?>\n<!-- <a> -->\n<robot name=\"a>b\">\n<texture filename='x'/><texture file=\"filename=\"/></robot>";
        let found: Vec<Tag> = tags(text).collect();
        let names: Vec<&[u8]> = found.iter().map(|t| t.name(text)).collect();
        assert_eq!(names, [&b"robot"[..], b"texture", b"texture", b"robot"]);
        assert_eq!(
            found[0].kind,
            TagKind::Start {
                self_closing: false
            }
        );
        assert_eq!(found[1].kind, TagKind::Start { self_closing: true });
        assert_eq!(found[3].kind, TagKind::End);
        assert_eq!(&text[found[0].start..found[0].end], "<robot name=\"a>b\">");
        assert_eq!(line_at(text, found[0].start), 3);
        assert!(found[1].has_attribute(text, b"filename"));
        // `filename=` inside another attribute's value is not the attribute.
        assert!(!found[2].has_attribute(text, b"filename"));
        assert!(found[2].has_attribute(text, b"file"));
    }

    /// Lines counted incrementally are the lines counted from the start, for offsets in
    /// increasing order and after a step back.
    #[test]
    fn incremental_lines_equal_lines_from_the_start() {
        let text = "a\nbb\n\nccc\nd";
        let mut lines = Lines::new(text);
        for offset in (0..=text.len() + 2).chain([3, 0, 9, 4]) {
            assert_eq!(lines.at(offset), line_at(text, offset), "offset {offset}");
        }
    }
}
