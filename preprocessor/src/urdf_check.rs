//! The URDF's XML checked against the URDF specification before urdf-rs reads it: urdf-rs
//! reports what it rejects without a position, in its own internals' words, and accepts some
//! broken files (a malformed number, an element where another belongs, a namespaced
//! `<drake:joint>` read as a joint). Each finding here names the line and column.
//!
//! Checked: unexpanded xacro (`${…}`, `$(…)` in attribute values and text, `xacro:`
//! elements; comments do not count; outside links and joints only a warning), the required attributes (robot, link and joint names,
//! joint type, parent and child links, mesh filename, mimic joint), joint types (with the
//! Drake/SDF names mapped to URDF's), namespaced joint tags, exactly one shape in each
//! `<geometry>`, and every numeric attribute's count of finite numbers (`xyz`, `rpy`,
//! `size`, `scale`, `rgba`, mass, inertia, limits, dynamics, mimic, shape dimensions).
//! Revolute and prismatic position limits become joint stops ([`crate::urdf`]).

use roxmltree::{Document, Node};

/// A finding at a 1-based (line, column).
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub position: (usize, usize),
    pub message: String,
}

/// Joint types the importer knows (URDF's, and urdf-rs's `spherical`).
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Shapes a `<geometry>` holds exactly one of.
const SHAPES: [&str; 5] = ["box", "cylinder", "sphere", "mesh", "capsule"];

/// Numeric attributes by element: (element, attribute, count of numbers).
const NUMERIC: [(&str, &str, usize); 24] = [
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("box", "size", 3),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("sphere", "radius", 1),
];

/// Checks the document; returns the warnings (with their positions) or the first error.
pub fn check_urdf(doc: &Document) -> Result<Vec<Finding>, Finding> {
    let at = |offset: usize| {
        let p = doc.text_pos_at(offset);
        (p.row as usize, p.col as usize)
    };
    let fail = |offset: usize, message: String| Finding {
        position: at(offset),
        message,
    };
    let warnings = check_xacro(doc, &fail)?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(fail(
            robot.range().start,
            format!(
                "the root element is `<{}>`, not `<robot>`",
                robot.tag_name().name()
            ),
        ));
    }
    required(robot, "name", &fail)?;
    for node in robot.children().filter(|n| n.is_element()) {
        let tag = node.tag_name();
        if matches!(tag.name(), "link" | "joint") && tag.namespace().is_none() {
            for element in node.descendants().filter(|n| n.is_element()) {
                check_numbers(element, &fail)?;
            }
        }
        match (tag.name(), tag.namespace()) {
            ("link", None) => check_link(node, &fail)?,
            ("joint", None) => check_joint(node, &fail)?,
            ("joint", Some(_)) => {
                let prefix = node
                    .lookup_prefix(tag.namespace().unwrap_or(""))
                    .unwrap_or("");
                return Err(fail(
                    node.range().start,
                    format!(
                        "`<{prefix}:joint>` `{}` (type `{}`) is an extension, not URDF; only `<joint>` is read",
                        node.attribute("name").unwrap_or(""),
                        node.attribute("type").unwrap_or("")
                    ),
                ));
            }
            _ => {}
        }
    }
    Ok(warnings)
}

/// `${…}` and `$(…)` in attribute values and text, and `xacro:` elements: errors inside a
/// link or joint, warnings elsewhere (a `<gazebo>` block, a macro call at the top level),
/// where they change nothing this importer reads.
fn check_xacro(
    doc: &Document,
    fail: &impl Fn(usize, String) -> Finding,
) -> Result<Vec<Finding>, Finding> {
    const TOKENS: [&str; 2] = ["${", "$("];
    let mut warnings = Vec::new();
    let mut found = |node: Node, offset: usize, what: String| {
        let inside = node.ancestors().any(|a| {
            a.tag_name().namespace().is_none() && matches!(a.tag_name().name(), "link" | "joint")
        });
        if inside {
            Err(fail(
                offset,
                format!("{what}: expand the file with xacro first"),
            ))
        } else {
            warnings.push(fail(
                offset,
                format!("{what} outside every link and joint: ignored"),
            ));
            Ok(())
        }
    };
    for node in doc.descendants() {
        if node.is_element() {
            if matches!(
                node.tag_name().namespace(),
                Some("http://www.ros.org/wiki/xacro" | "http://ros.org/wiki/xacro")
            ) {
                found(
                    node,
                    node.range().start,
                    format!(
                        "unexpanded xacro element `<xacro:{}>`",
                        node.tag_name().name()
                    ),
                )?;
                continue;
            }
            for a in node.attributes() {
                if let Some((k, token)) = TOKENS
                    .iter()
                    .find_map(|t| a.value().find(t).map(|k| (k, t)))
                {
                    found(
                        node,
                        a.range_value().start + k,
                        format!("unexpanded xacro `{token}…`"),
                    )?;
                }
            }
        } else if node.is_text() {
            let text = node.text().unwrap_or("");
            if let Some((k, token)) = TOKENS.iter().find_map(|t| text.find(t).map(|k| (k, t))) {
                found(
                    node,
                    node.range().start + k,
                    format!("unexpanded xacro `{token}…`"),
                )?;
            }
        }
    }
    Ok(warnings)
}

fn required<'a>(
    node: Node<'a, '_>,
    attribute: &str,
    fail: &impl Fn(usize, String) -> Finding,
) -> Result<&'a str, Finding> {
    node.attribute(attribute).ok_or_else(|| {
        fail(
            node.range().start,
            format!(
                "`<{}>`{} lacks its `{attribute}` attribute",
                node.tag_name().name(),
                owner_name(node)
            ),
        )
    })
}

/// " of link `x`" / " of joint `y`": the named link or joint an element sits in.
fn owner_name(node: Node) -> String {
    node.ancestors()
        .skip(1)
        .find(|a| matches!(a.tag_name().name(), "link" | "joint") && a.has_attribute("name"))
        .map(|a| {
            format!(
                " of {} `{}`",
                a.tag_name().name(),
                a.attribute("name").unwrap_or("")
            )
        })
        .unwrap_or_default()
}

/// Every numeric attribute holds its count of finite numbers.
fn check_numbers(node: Node, fail: &impl Fn(usize, String) -> Finding) -> Result<(), Finding> {
    let name = node.tag_name().name();
    for (element, attribute, count) in NUMERIC {
        if element != name || node.tag_name().namespace().is_some() {
            continue;
        }
        let Some(a) = node.attributes().find(|a| a.name() == attribute) else {
            continue;
        };
        let words: Vec<&str> = a.value().split_whitespace().collect();
        let bad = words
            .iter()
            .find(|w| !w.parse::<f64>().is_ok_and(f64::is_finite));
        let message = if let Some(word) = bad {
            format!("`{word}` is not a finite number")
        } else if words.len() != count {
            format!("holds {} numbers, not {count}", words.len())
        } else {
            continue;
        };
        return Err(fail(
            a.range_value().start,
            format!(
                "`<{name} {attribute}=\"{}\">`{}: {message}",
                a.value(),
                owner_name(node)
            ),
        ));
    }
    Ok(())
}

fn check_link(link: Node, fail: &impl Fn(usize, String) -> Finding) -> Result<(), Finding> {
    let name = required(link, "name", fail)?;
    for geometry in link.descendants().filter(|n| n.has_tag_name("geometry")) {
        let children: Vec<Node> = geometry.children().filter(|n| n.is_element()).collect();
        if let Some(other) = children
            .iter()
            .find(|c| !SHAPES.contains(&c.tag_name().name()))
        {
            return Err(fail(
                other.range().start,
                format!(
                    "`<{}>` inside `<geometry>` of link `{name}`: a geometry holds one of {}",
                    other.tag_name().name(),
                    SHAPES.join(", ")
                ),
            ));
        }
        match children.as_slice() {
            [] => {
                return Err(fail(
                    geometry.range().start,
                    format!(
                        "`<geometry>` of link `{name}` is empty: it needs one of {}",
                        SHAPES.join(", ")
                    ),
                ))
            }
            [shape] => {
                let needs: &[&str] = match shape.tag_name().name() {
                    "box" => &["size"],
                    "cylinder" | "capsule" => &["radius", "length"],
                    "sphere" => &["radius"],
                    _ => &["filename"],
                };
                for attribute in needs {
                    let value = required(*shape, attribute, fail)?;
                    if *attribute == "filename" && value.trim().is_empty() {
                        return Err(fail(
                            shape.range().start,
                            format!("`<mesh>` of link `{name}` has an empty filename"),
                        ));
                    }
                }
            }
            [_, second, ..] => {
                return Err(fail(
                    second.range().start,
                    format!(
                        "`<geometry>` of link `{name}` holds {} shapes; it holds one",
                        children.len()
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// The joint's type, ends and mimic leader.
fn check_joint(joint: Node, fail: &impl Fn(usize, String) -> Finding) -> Result<(), Finding> {
    let name = required(joint, "name", fail)?;
    let kind = required(joint, "type", fail)?;
    if !JOINT_TYPES.contains(&kind) {
        let suggestion = match kind {
            "ball" => " use `spherical`".to_string(),
            "hinge" => " use `revolute`".to_string(),
            "slider" => " use `prismatic`".to_string(),
            _ => format!(" the types are {}", JOINT_TYPES.join(", ")),
        };
        let at = joint
            .attributes()
            .find(|a| a.name() == "type")
            .map_or(joint.range().start, |a| a.range_value().start);
        return Err(fail(
            at,
            format!("joint `{name}`: type `{kind}` is not URDF;{suggestion}"),
        ));
    }
    for end in ["parent", "child"] {
        let element = joint
            .children()
            .find(|n| n.has_tag_name(end))
            .ok_or_else(|| {
                fail(
                    joint.range().start,
                    format!("joint `{name}` has no `<{end} link=\"…\"/>`"),
                )
            })?;
        required(element, "link", fail)?;
    }
    if let Some(mimic) = joint.children().find(|n| n.has_tag_name("mimic")) {
        required(mimic, "joint", fail)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(xml: &str) -> Result<Vec<Finding>, Finding> {
        check_urdf(&Document::parse(xml).expect("well-formed"))
    }

    const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="TYPE">
    <parent link="a"/>
    <child link="b"/>
    <origin xyz="0 0 0" rpy="RPY"/>
  </joint>
</robot>"#;

    fn two_links(kind: &str, rpy: &str) -> String {
        TWO_LINKS.replace("TYPE", kind).replace("RPY", rpy)
    }

    #[test]
    fn a_valid_tree_passes() {
        assert_eq!(check(&two_links("revolute", "0 0 1")), Ok(vec![]));
    }

    #[test]
    fn tokens_inside_comments_do_not_count_as_xacro() {
        let xml = two_links("fixed", "0 0 0").replace(
            "<link name=\"a\"/>",
            "<!-- ${comment} $(find x) --><link name=\"a\"/>",
        );
        assert!(check(&xml).is_ok());
        let xml = two_links("fixed", "0 0 ${pi}");
        let err = check(&xml).unwrap_err();
        assert!(err.message.contains("unexpanded xacro `${…`"), "{err:?}");
        assert_eq!(err.position, (7, 34));
    }

    #[test]
    fn xacro_outside_links_and_joints_is_a_warning() {
        let xml = two_links("fixed", "0 0 0").replace(
            "</robot>",
            "<xacro:gz name=\"x\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"/><gazebo reference=\"${n}\"/></robot>",
        );
        let warnings = check(&xml).unwrap();
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0]
            .message
            .contains("`<xacro:gz>` outside every link and joint"));
        assert!(warnings[1]
            .message
            .contains("`${…` outside every link and joint"));
    }

    #[test]
    fn malformed_numbers_are_errors_with_their_position() {
        let err = check(&two_links("fixed", "0 0 1 }")).unwrap_err();
        assert!(
            err.message.contains("`}` is not a finite number"),
            "{err:?}"
        );
        assert!(err.message.contains("of joint `j`"), "{err:?}");
        assert_eq!(err.position.0, 7);
        let err = check(&two_links("fixed", "0 0")).unwrap_err();
        assert!(err.message.contains("holds 2 numbers, not 3"), "{err:?}");
        let err = check(&two_links("fixed", "0 NaN 0")).unwrap_err();
        assert!(
            err.message.contains("`NaN` is not a finite number"),
            "{err:?}"
        );
    }

    #[test]
    fn joint_types_outside_urdf_are_named_with_the_urdf_one() {
        let err = check(&two_links("ball", "0 0 0")).unwrap_err();
        assert_eq!(
            err.message,
            "joint `j`: type `ball` is not URDF; use `spherical`"
        );
        assert_eq!(err.position, (4, 25));
        let err = check(&two_links("screw", "0 0 0")).unwrap_err();
        assert!(
            err.message.contains("the types are revolute, continuous"),
            "{err:?}"
        );
    }

    #[test]
    fn a_geometry_holds_exactly_one_shape() {
        let link = |inner: &str| {
            format!(
                r#"<robot name="r"><link name="a"><visual><geometry>{inner}</geometry></visual></link></robot>"#
            )
        };
        assert!(check(&link(r#"<box size="1 1 1"/>"#)).is_ok());
        let err = check(&link(r#"<box size="1 1 1"/><material name="m"/>"#)).unwrap_err();
        assert!(
            err.message.contains("`<material>` inside `<geometry>`"),
            "{err:?}"
        );
        let err = check(&link(r#"<box size="1 1 1"/><sphere radius="1"/>"#)).unwrap_err();
        assert!(err.message.contains("holds 2 shapes"), "{err:?}");
        let err = check(&link(r#"<mesh scale="1 1 1"/>"#)).unwrap_err();
        assert!(
            err.message
                .contains("`<mesh>` of link `a` lacks its `filename` attribute"),
            "{err:?}"
        );
        let err = check(&link(r#"<mesh filename="m.stl" scale="1 1 1 1"/>"#)).unwrap_err();
        assert!(err.message.contains("holds 4 numbers, not 3"), "{err:?}");
    }

    #[test]
    fn namespaced_joints_are_refused_not_read_as_joints() {
        let xml = r#"<robot name="r" xmlns:drake="http://drake.mit.edu">
  <link name="a"/><link name="b"/>
  <drake:joint name="k" type="ball"><parent link="a"/><child link="b"/></drake:joint>
</robot>"#;
        let err = check(xml).unwrap_err();
        assert!(
            err.message
                .starts_with("`<drake:joint>` `k` (type `ball`) is an extension"),
            "{err:?}"
        );
        assert_eq!(err.position, (3, 3));
    }
}
