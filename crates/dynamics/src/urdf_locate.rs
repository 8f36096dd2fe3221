//! Where in a URDF's text the problem is that urdf-rs reports without a place ("missing field
//! `filename`", "invalid float literal", "Wrong vector element count"): a second pass over the
//! text, with an XML parser that keeps positions, looks for the element that urdf-rs cannot
//! read, by the rules urdf-rs reads by (which attributes and children it requires, which
//! values are numbers or vectors of three or four); where the text is not even well-formed
//! XML, that parser's error gives the place. It runs only after urdf-rs has refused a text, so
//! that it can never refuse a file urdf-rs accepts.

/// A defect found in the text, at a place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Defect {
    /// 1-based line.
    pub(crate) line: u32,
    /// 1-based column.
    pub(crate) column: u32,
    /// What is wrong, naming the element and the attribute or child.
    pub(crate) what: String,
}

/// The attributes or child elements urdf-rs requires of each element.
const REQUIRED: &[(&str, &[&str])] = &[
    ("link", &["name"]),
    ("joint", &["name", "type", "parent", "child"]),
    ("parent", &["link"]),
    ("child", &["link"]),
    ("inertial", &["mass", "inertia"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("visual", &["geometry"]),
    ("collision", &["geometry"]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("capsule", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("mesh", &["filename"]),
    ("material", &["name"]),
    ("color", &["rgba"]),
    ("texture", &["filename"]),
    ("limit", &["velocity"]),
    ("mimic", &["joint"]),
    ("safety_controller", &["k_velocity"]),
];

/// The attributes urdf-rs reads as one number, by element.
const NUMBERS: &[(&str, &[&str])] = &[
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("cylinder", &["radius", "length"]),
    ("capsule", &["radius", "length"]),
    ("sphere", &["radius"]),
    (
        "limit",
        &[
            "lower",
            "upper",
            "effort",
            "velocity",
            "acceleration",
            "deceleration",
            "jerk",
        ],
    ),
    ("dynamics", &["damping", "friction"]),
    ("mimic", &["multiplier", "offset"]),
    (
        "safety_controller",
        &[
            "soft_lower_limit",
            "soft_upper_limit",
            "k_position",
            "k_velocity",
        ],
    ),
    ("calibration", &["rising", "falling"]),
];

/// The attributes urdf-rs reads as a vector of numbers, by element, and their length.
const VECTORS: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("box", "size", 3),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
];

/// The first defect of `text` of the kind urdf-rs's `message` reports, in document order
/// (`None` when the message is of another kind, or nothing of that kind is found), or the XML
/// parser's error, with its position, when `text` is not well-formed XML.
pub(crate) fn locate(text: &str, message: &str) -> Result<Option<Defect>, roxmltree::Error> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let document = roxmltree::Document::parse_with_options(text, options)?;
    Ok(find(&document, message))
}

/// [`locate`] in a parsed document.
fn find(document: &roxmltree::Document<'_>, message: &str) -> Option<Defect> {
    let missing = message
        .split_once("missing field `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(field, _)| field);
    let bad_number = message.contains("invalid float literal");
    let bad_vector = message.contains("Wrong vector element count");
    if missing.is_none() && !bad_number && !bad_vector {
        return None;
    }
    let at = |pos: usize, what: String| {
        let p = document.text_pos_at(pos);
        Some(Defect {
            line: p.row,
            column: p.col,
            what,
        })
    };
    for node in document.descendants().filter(|n| n.is_element()) {
        let name = node.tag_name().name();
        if let Some(field) = missing {
            let required = REQUIRED
                .iter()
                .find(|(element, _)| *element == name)
                .is_some_and(|(_, fields)| fields.contains(&field));
            let present = node.has_attribute(field)
                || node
                    .children()
                    .any(|c| c.is_element() && c.tag_name().name() == field);
            if required && !present {
                return at(
                    node.range().start,
                    format!("<{name}> has no `{field}` (an attribute or a child element)"),
                );
            }
        }
        for attribute in node.attributes() {
            let (key, value) = (attribute.name(), attribute.value());
            if bad_number
                && NUMBERS
                    .iter()
                    .any(|(element, keys)| *element == name && keys.contains(&key))
                && value.trim().parse::<f64>().is_err()
            {
                return at(
                    attribute.range().start,
                    format!("<{name}> {key} = \"{value}\" is not a number"),
                );
            }
            if bad_vector
                && let Some(&(_, _, len)) = VECTORS
                    .iter()
                    .find(|(element, k, _)| *element == name && *k == key)
            {
                let count = value
                    .split_whitespace()
                    .filter(|s| s.parse::<f64>().is_ok())
                    .count();
                if count != len {
                    return at(
                        attribute.range().start,
                        format!("<{name}> {key} = \"{value}\" has {count} numbers, expected {len}"),
                    );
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
    fn finds_the_element_of_each_kind_of_message() {
        let text = "<robot name=\"r\">\n  <link name=\"a\">\n    <visual><geometry><mesh/></geometry></visual>\n  </link>\n  <link name=\"b\"><inertial><mass value=\"1,5\"/></inertial></link>\n  <joint name=\"j\" type=\"fixed\"><origin xyz=\"1 2\"/></joint>\n</robot>";
        let defect = locate(text, "missing field `filename`").unwrap().unwrap();
        assert_eq!((defect.line, defect.column), (3, 23));
        assert!(
            defect.what.contains("<mesh> has no `filename`"),
            "{defect:?}"
        );
        let defect = locate(text, "invalid float literal").unwrap().unwrap();
        assert_eq!(defect.line, 5);
        assert!(defect.what.contains("value = \"1,5\""), "{defect:?}");
        let defect = locate(
            text,
            "Wrong vector element count, expected 3 found 2 for [1 2]",
        )
        .unwrap()
        .unwrap();
        assert_eq!(defect.line, 6);
        assert!(
            defect.what.contains("has 2 numbers, expected 3"),
            "{defect:?}"
        );
        // The joint lacks its parent and child too, but a message of another kind finds none.
        assert!(matches!(locate(text, "unknown variant `hinge`"), Ok(None)));
        let defect = locate(text, "missing field `parent`").unwrap().unwrap();
        assert_eq!(defect.line, 6);
        // Not XML: the parser's error, with its position.
        assert!(locate("<robot", "missing field `name`").is_err());
    }
}
