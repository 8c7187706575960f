//! `[[ffr_body]]` input: flexible bodies in the floating frame of reference (§5.1.1), beam
//! frames of members or tables reduced to modes under reference conditions, and the ways
//! a frame node is named.

use super::AxisAngleInput;
use serde::{Deserialize, Serialize};

/// A node of an FFR body's frame: its index, or `{ at = [x, y, z] }`, the node at that
/// point of the body frame (the members' coordinates; within 1 mm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FrameNodeRef {
    Index(usize),
    At { at: [f64; 3] },
}

/// A beam section of an FFR frame member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SectionInput {
    /// Solid rectangle: `width` along the member's local y, `height` along local z (m).
    Rectangle { width: f64, height: f64 },
    /// Circular tube (m).
    Tube { outer_diameter: f64, wall: f64 },
}

/// One member of an FFR frame: a polyline and its section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FfrMemberInput {
    pub name: String,
    /// Polyline points in the body frame (m).
    pub points: Vec<[f64; 3]>,
    pub section: SectionInput,
    /// Beam elements per polyline segment.
    #[serde(default = "default_ffr_elements")]
    pub elements: usize,
    /// A vector in the plane of the section's local y axis.
    #[serde(default)]
    pub up: Option<[f64; 3]>,
}

fn default_ffr_elements() -> usize {
    4
}

/// A nodal reference condition: `components` of frame node `node` fixed in the body frame,
/// from "x", "y", "z" (translations) and "rx", "ry", "rz" (rotations), or "all".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConditionInput {
    pub node: FrameNodeRef,
    pub components: Vec<String>,
}

/// A flexible body: a beam frame (members, or node/element/section tables in a directory)
/// reduced to `modes` modes under nodal reference conditions; the body frame is the frame's
/// coordinate system, placed at `position` with `orientation`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FfrBodyInput {
    pub name: String,
    /// Directory with `nodes.csv`, `elements.csv` and `sections*.csv` (relative to this file).
    #[serde(default)]
    pub tables: Option<String>,
    /// Beam elements per table element.
    #[serde(default = "default_per_table_element")]
    pub elements_per_member: usize,
    #[serde(default, rename = "member")]
    pub members: Vec<FfrMemberInput>,
    /// The members' material (a `[[material]]` name).
    #[serde(default)]
    pub material: Option<String>,
    /// Number of deformation modes kept.
    pub modes: usize,
    /// Craig–Bampton: interface nodes (where joints attach) whose static constraint modes
    /// join the `modes` fixed-interface normal modes.
    #[serde(default)]
    pub interface: Vec<usize>,
    /// Reference frame: "nodal" (the `[[ffr_body.reference]]` conditions, default) or
    /// "mean-axis" (Tisserand: the free–free elastic modes).
    #[serde(default)]
    pub reference_frame: Option<String>,
    #[serde(default, rename = "reference")]
    pub references: Vec<ReferenceConditionInput>,
    /// Take more than six reference conditions as given: the extra ones restrain the
    /// deformation at their nodes (the thesis's chassis NDRC at eight mounts, §5.4.2.2).
    #[serde(default)]
    pub restraining_references: bool,
    /// Modal damping ratio per mode of the reduced body (modes plus static modes); default
    /// 1 % for the first five, 5 % after (§5.4.2.2).
    #[serde(default)]
    pub damping: Option<Vec<f64>>,
    /// Frame origin in the world (m).
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default)]
    pub orientation: Option<AxisAngleInput>,
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity in the body frame (rad/s).
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Probes at frame nodes: deformation and the axial stress of the elements there.
    #[serde(default, rename = "probe")]
    pub probes: Vec<FfrProbeInput>,
}

/// An FFR probe at frame node `node`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FfrProbeInput {
    pub name: String,
    pub node: FrameNodeRef,
}

fn default_per_table_element() -> usize {
    2
}
