//! Triangle-surface export: binary glTF 2.0 (`.glb`, gltf-json for the document, meshopt
//! for vertex-cache and vertex-fetch order; Y up as glTF specifies, through a parent node
//! that turns icada's Z-up world) and VTK XML unstructured grids (`.vtu`). No
//! physics: the caller tessellates.

use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One named triangle surface (single precision, as glTF stores it).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SurfaceMesh {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
    /// Per triangle: the id of the element it belongs to (VTU cell data).
    pub triangle_elements: Vec<u32>,
    /// Per-vertex fields (VTU point data; glTF leaves them out).
    pub fields: Vec<PointField>,
}

/// A named per-vertex field with `components` values per vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointField {
    pub name: String,
    pub components: usize,
    pub values: Vec<f32>,
}

/// Mesh export failures.
#[derive(Debug, thiserror::Error)]
pub enum MeshExportError {
    #[error("{path}: {detail}")]
    Write { path: PathBuf, detail: String },
    #[error("mesh `{name}`: {detail}")]
    Mesh { name: String, detail: String },
}

#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
struct Vertex {
    p: [f32; 3],
    n: [f32; 3],
}

/// What a glb export wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlbStats {
    pub meshes: usize,
    pub vertices: usize,
    pub triangles: usize,
    pub bytes: usize,
}

fn check(mesh: &SurfaceMesh) -> Result<(), MeshExportError> {
    let bad = |detail: String| MeshExportError::Mesh {
        name: mesh.name.clone(),
        detail,
    };
    if mesh.normals.len() != mesh.positions.len() {
        return Err(bad("normals and positions differ in count".into()));
    }
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(bad("index count is not a multiple of 3".into()));
    }
    if let Some(f) = mesh
        .fields
        .iter()
        .find(|f| f.values.len() != f.components * mesh.positions.len())
    {
        return Err(bad(format!(
            "field `{}` has {} values for {} vertices of {} components",
            f.name,
            f.values.len(),
            mesh.positions.len(),
            f.components
        )));
    }
    if let Some(i) = mesh
        .indices
        .iter()
        .find(|&&i| i as usize >= mesh.positions.len())
    {
        return Err(bad(format!("index {i} out of range")));
    }
    Ok(())
}

/// Writes the surfaces as one binary glTF file, each a mesh and a node of one scene,
/// reordered by meshopt for the vertex cache and vertex fetch.
pub fn write_glb(path: &Path, meshes: &[SurfaceMesh]) -> Result<GlbStats, MeshExportError> {
    let mut root = json::Root {
        asset: json::Asset {
            copyright: None,
            extensions: None,
            extras: Default::default(),
            generator: Some(format!("icada {}", env!("CARGO_PKG_VERSION"))),
            min_version: None,
            version: "2.0".into(),
        },
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let mut nodes = Vec::new();
    let (mut vertices, mut triangles) = (0, 0);
    for mesh in meshes {
        check(mesh)?;
        let verts: Vec<Vertex> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(&p, &n)| Vertex { p, n })
            .collect();
        let mut indices = meshopt::optimize_vertex_cache(&mesh.indices, verts.len());
        let verts = meshopt::optimize_vertex_fetch(&mut indices, &verts);
        let used = indices.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
        let verts = &verts[..used];
        vertices += verts.len();
        triangles += indices.len() / 3;
        let mut accessor = |bin: &mut Vec<u8>,
                            data: Vec<u8>,
                            count: usize,
                            kind: json::accessor::Type,
                            component: json::accessor::ComponentType,
                            target: json::buffer::Target,
                            bounds: Option<(Vec<f32>, Vec<f32>)>| {
            while !bin.len().is_multiple_of(4) {
                bin.push(0);
            }
            let offset = bin.len();
            bin.extend_from_slice(&data);
            let view = root.push(json::buffer::View {
                buffer: json::Index::new(0),
                byte_length: USize64(data.len() as u64),
                byte_offset: Some(USize64(offset as u64)),
                byte_stride: None,
                extensions: None,
                extras: Default::default(),
                name: None,
                target: Some(Valid(target)),
            });
            root.push(json::Accessor {
                buffer_view: Some(view),
                byte_offset: None,
                count: USize64(count as u64),
                component_type: Valid(json::accessor::GenericComponentType(component)),
                extensions: None,
                extras: Default::default(),
                type_: Valid(kind),
                min: bounds.as_ref().map(|b| json::Value::from(b.0.clone())),
                max: bounds.map(|b| json::Value::from(b.1)),
                name: None,
                normalized: false,
                sparse: None,
            })
        };
        let floats = |f: &dyn Fn(&Vertex) -> [f32; 3]| -> Vec<u8> {
            verts
                .iter()
                .flat_map(|v| f(v).into_iter().flat_map(f32::to_le_bytes))
                .collect()
        };
        let mut lo = [f32::MAX; 3];
        let mut hi = [f32::MIN; 3];
        for v in verts {
            for k in 0..3 {
                lo[k] = lo[k].min(v.p[k]);
                hi[k] = hi[k].max(v.p[k]);
            }
        }
        use json::accessor::{ComponentType as C, Type as T};
        use json::buffer::Target as G;
        let pos = accessor(
            &mut bin,
            floats(&|v| v.p),
            verts.len(),
            T::Vec3,
            C::F32,
            G::ArrayBuffer,
            Some((lo.to_vec(), hi.to_vec())),
        );
        let nor = accessor(
            &mut bin,
            floats(&|v| v.n),
            verts.len(),
            T::Vec3,
            C::F32,
            G::ArrayBuffer,
            None,
        );
        let idx = accessor(
            &mut bin,
            indices.iter().flat_map(|i| i.to_le_bytes()).collect(),
            indices.len(),
            T::Scalar,
            C::U32,
            G::ElementArrayBuffer,
            None,
        );
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), pos);
        attributes.insert(Valid(json::mesh::Semantic::Normals), nor);
        let m = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(mesh.name.clone()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(idx),
                material: None,
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        nodes.push(root.push(json::Node {
            mesh: Some(m),
            name: Some(mesh.name.clone()),
            ..Default::default()
        }));
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    root.push(json::Buffer {
        byte_length: USize64(bin.len() as u64),
        extensions: None,
        extras: Default::default(),
        name: None,
        uri: None,
    });
    // glTF is Y-up; icada's world is Z-up: one parent node turns it by −90° about x
    // ((x, y, z) → (x, z, −y)), so the meshes keep their world coordinates.
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let z_up = root.push(json::Node {
        children: Some(nodes),
        name: Some("z-up world".into()),
        rotation: Some(json::scene::UnitQuaternion([-half, 0.0, 0.0, half])),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: vec![z_up],
    });
    root.scene = Some(scene);
    let werr = |detail: String| MeshExportError::Write {
        path: path.to_path_buf(),
        detail,
    };
    let mut text = root.to_vec().map_err(|e| werr(e.to_string()))?;
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    std::fs::write(path, &out).map_err(|e| werr(e.to_string()))?;
    Ok(GlbStats {
        meshes: meshes.len(),
        vertices,
        triangles,
        bytes: out.len(),
    })
}

/// Writes the surfaces as one VTK XML unstructured grid of triangles with point normals and
/// the element id and mesh index of every triangle.
pub fn write_surface_vtu(path: &Path, meshes: &[SurfaceMesh]) -> Result<(), MeshExportError> {
    let werr = |e: std::io::Error| MeshExportError::Write {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    let mut points = String::new();
    let mut normals = String::new();
    let mut conn = String::new();
    let mut offsets = String::new();
    let mut element = String::new();
    let mut mesh_id = String::new();
    let (mut base, mut cells) = (0usize, 0usize);
    // Point fields by name (every mesh must carry the same ones).
    let field_names: Vec<(String, usize)> = meshes
        .first()
        .map(|m| {
            m.fields
                .iter()
                .map(|f| (f.name.clone(), f.components))
                .collect()
        })
        .unwrap_or_default();
    let mut field_text = vec![String::new(); field_names.len()];
    for (k, m) in meshes.iter().enumerate() {
        check(m)?;
        for (text, (name, components)) in field_text.iter_mut().zip(&field_names) {
            let f = m
                .fields
                .iter()
                .find(|f| &f.name == name && f.components == *components)
                .ok_or_else(|| MeshExportError::Mesh {
                    name: m.name.clone(),
                    detail: format!("lacks the point field `{name}` the first mesh has"),
                })?;
            for v in &f.values {
                text.push_str(&format!("{v} "));
            }
        }
        for (p, n) in m.positions.iter().zip(&m.normals) {
            points.push_str(&format!("{} {} {} ", p[0], p[1], p[2]));
            normals.push_str(&format!("{} {} {} ", n[0], n[1], n[2]));
        }
        for (t, tri) in m.indices.chunks(3).enumerate() {
            for &i in tri {
                conn.push_str(&format!("{} ", base + i as usize));
            }
            cells += 1;
            offsets.push_str(&format!("{} ", 3 * cells));
            element.push_str(&format!(
                "{} ",
                m.triangle_elements.get(t).copied().unwrap_or(0)
            ));
            mesh_id.push_str(&format!("{k} "));
        }
        base += m.positions.len();
    }
    let types = "5 ".repeat(cells);
    let fields: String = field_names
        .iter()
        .zip(&field_text)
        .map(|((name, components), values)| {
            format!(r#"<DataArray type="Float32" Name="{name}" NumberOfComponents="{components}" format="ascii">{values}</DataArray>"#)
        })
        .collect();
    let mut f = std::fs::File::create(path).map_err(werr)?;
    write!(
        f,
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="{base}" NumberOfCells="{cells}">
<PointData Normals="normal"><DataArray type="Float32" Name="normal" NumberOfComponents="3" format="ascii">{normals}</DataArray>{fields}</PointData>
<CellData><DataArray type="Int32" Name="element" format="ascii">{element}</DataArray><DataArray type="Int32" Name="mesh" format="ascii">{mesh_id}</DataArray></CellData>
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">{points}</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">{conn}</DataArray><DataArray type="Int32" Name="offsets" format="ascii">{offsets}</DataArray><DataArray type="UInt8" Name="types" format="ascii">{types}</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
"#
    )
    .map_err(werr)?;
    Ok(())
}

/// A reference mesh for ParaView: node positions with a discontinuity flag, cells as VTK
/// connectivity, offsets and cell types, and the element kind of each cell.
#[derive(Debug, Clone, Copy)]
pub struct ReferenceMesh<'a> {
    pub name: &'a str,
    pub points: &'a [[f64; 3]],
    pub discontinuity: &'a [u8],
    pub connectivity: &'a [usize],
    pub offsets: &'a [usize],
    pub types: &'a [u8],
    pub kinds: &'a [&'a str],
}

/// Writes a reference mesh as a VTK XML unstructured grid with `node_id`, `discontinuity`,
/// `element_id` and `element_kind` (its codes listed in a comment).
pub fn write_reference_vtu(out: &Path, m: &ReferenceMesh) -> Result<(), MeshExportError> {
    let join = |v: &[String]| v.join(" ");
    let points: Vec<String> = m
        .points
        .iter()
        .map(|p| format!("{:e} {:e} {:e}", p[0], p[1], p[2]))
        .collect();
    let ints = |v: &[usize]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut kind_ids: Vec<&str> = m.kinds.to_vec();
    kind_ids.sort();
    kind_ids.dedup();
    let kind_index: Vec<usize> = m
        .kinds
        .iter()
        .map(|k| kind_ids.iter().position(|x| x == k).unwrap_or(0))
        .collect();
    let text = format!(
        r#"<?xml version="1.0"?>
<!-- icada reference mesh of `{name}`; element_kind codes: {codes} -->
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">
  <UnstructuredGrid>
    <Piece NumberOfPoints="{np}" NumberOfCells="{nc}">
      <PointData Scalars="node_id">
        <DataArray type="Int64" Name="node_id" format="ascii">{node_ids}</DataArray>
        <DataArray type="UInt8" Name="discontinuity" format="ascii">{disc}</DataArray>
      </PointData>
      <CellData Scalars="element_id">
        <DataArray type="Int64" Name="element_id" format="ascii">{element_ids}</DataArray>
        <DataArray type="Int32" Name="element_kind" format="ascii">{kind_index}</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">{points}</DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">{conn}</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">{offs}</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">{types}</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
"#,
        name = m.name,
        codes = kind_ids
            .iter()
            .enumerate()
            .map(|(i, k)| format!("{i} = {k}"))
            .collect::<Vec<_>>()
            .join(", "),
        np = m.points.len(),
        nc = m.offsets.len(),
        node_ids = join(&ints(&(0..m.points.len()).collect::<Vec<_>>())),
        disc = m
            .discontinuity
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" "),
        element_ids = join(&ints(&(0..m.offsets.len()).collect::<Vec<_>>())),
        kind_index = join(&ints(&kind_index)),
        points = points.join(" "),
        conn = join(&ints(m.connectivity)),
        offs = join(&ints(m.offsets)),
        types = m
            .types
            .iter()
            .map(|x: &u8| x.to_string())
            .collect::<Vec<_>>()
            .join(" "),
    );
    std::fs::write(out, text).map_err(|e| MeshExportError::Write {
        path: out.to_path_buf(),
        detail: e.to_string(),
    })
}

/// Line cells with one displacement vector per mode, named `mode N (F Hz)`.
pub fn write_line_modes_vtu(
    out: &Path,
    points: &[[f64; 3]],
    lines: &[[usize; 2]],
    shapes: &[(f64, Vec<[f64; 3]>)],
) -> Result<(), MeshExportError> {
    use std::fmt::Write as _;
    let mut pts = String::new();
    for p in points {
        let _ = write!(pts, "{} {} {} ", p[0], p[1], p[2]);
    }
    let mut conn = String::new();
    let mut offsets = String::new();
    for (k, e) in lines.iter().enumerate() {
        let _ = write!(conn, "{} {} ", e[0], e[1]);
        let _ = write!(offsets, "{} ", 2 * (k + 1));
    }
    let mut data = String::new();
    for (i, (f, d)) in shapes.iter().enumerate() {
        let _ = write!(
            data,
            r#"<DataArray type="Float64" Name="mode {} ({:.3} Hz)" NumberOfComponents="3" format="ascii">"#,
            i + 1,
            f
        );
        for v in d {
            let _ = write!(data, "{} {} {} ", v[0], v[1], v[2]);
        }
        data.push_str("</DataArray>");
    }
    let types = "3 ".repeat(lines.len());
    let text = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="{}" NumberOfCells="{}">
<PointData>{data}</PointData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">{pts}</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">{conn}</DataArray><DataArray type="Int32" Name="offsets" format="ascii">{offsets}</DataArray><DataArray type="UInt8" Name="types" format="ascii">{types}</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
"#,
        points.len(),
        lines.len()
    );
    std::fs::write(out, text).map_err(|e| MeshExportError::Write {
        path: out.to_path_buf(),
        detail: e.to_string(),
    })
}

/// A ParaView collection (`.pvd`) of `(time, file)` datasets, the files relative to it.
pub fn write_pvd(path: &Path, datasets: &[(f64, String)]) -> Result<(), MeshExportError> {
    let werr = |e: std::io::Error| MeshExportError::Write {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, file) in datasets {
        text.push_str(&format!(
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
        ));
    }
    text.push_str("</Collection>\n</VTKFile>\n");
    std::fs::write(path, text).map_err(werr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glb_has_a_valid_header_and_chunks() {
        let quad = SurfaceMesh {
            name: "quad".into(),
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            indices: vec![0, 1, 2, 0, 2, 3],
            triangle_elements: vec![7, 7],
            fields: vec![],
        };
        let path = std::env::temp_dir().join(format!("icada-{}.glb", std::process::id()));
        let stats = write_glb(&path, std::slice::from_ref(&quad)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
            bytes.len()
        );
        let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        assert_eq!(&bytes[16..20], b"JSON");
        let doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
        assert_eq!(doc["meshes"][0]["name"], "quad");
        // Y up: the scene's one root turns the Z-up world by −90° about x.
        let root = &doc["nodes"][doc["scenes"][0]["nodes"][0].as_u64().unwrap() as usize];
        let q: Vec<f64> = root["rotation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q[0] + h).abs() < 1e-6 && q[1] == 0.0 && q[2] == 0.0 && (q[3] - h).abs() < 1e-6);
        assert_eq!(root["children"][0], 0);
        assert_eq!(doc["accessors"][0]["count"], 4);
        assert_eq!(&bytes[20 + json_len + 4..20 + json_len + 8], b"BIN\0");
        assert_eq!((stats.vertices, stats.triangles), (4, 2));
        let bad = SurfaceMesh {
            indices: vec![0, 1, 9],
            ..quad
        };
        assert!(write_glb(&path, &[bad])
            .unwrap_err()
            .to_string()
            .contains("out of range"));
        std::fs::remove_file(&path).ok();
    }
}
