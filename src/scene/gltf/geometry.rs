//! The scene's node hierarchy and the triangles of its meshes, in the model's space.

use std::collections::HashMap;

use ::gltf::mesh::Mode;
use ::gltf::scene::Transform;
use ::gltf::{Document, Node};
use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};

use super::accessor::{self, Attributes};
use super::container::Loaded;
use super::material::Materials;
use super::Ctx;
use crate::error::SceneError;
use crate::scene::model::Part;
use crate::scene::{Mesh, Scene};

/// A node of the scene drawn, with its world matrix (its ancestors' and its own).
pub struct Placed<'a> {
    pub node: Node<'a>,
    pub world: Mat4,
}

/// Every node of the default scene (or the first, where none is named default), in
/// depth-first order, parents before children. A node reached twice (a cycle, or a
/// node with two parents, both invalid in glTF) is an error, as is a world matrix that
/// is not finite.
pub fn place_nodes<'a>(ctx: &Ctx, document: &'a Document) -> Result<Vec<Placed<'a>>, SceneError> {
    let scene = document.default_scene().or_else(|| document.scenes().next()).ok_or_else(|| {
        ctx.err("defines no scene (`scenes` is empty); tilelight draws the nodes of the default scene".into())
    })?;
    let mut seen = vec![false; document.nodes().len()];
    let mut placed = Vec::new();
    // An explicit stack, so that a deep hierarchy cannot overflow the call stack.
    let mut stack: Vec<(Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let i = node.index();
        if std::mem::replace(&mut seen[i], true) {
            return Err(ctx.err(format!(
                "nodes[{i}] is reached twice from scenes[{}]; in glTF each node has at most one parent and the \
                 hierarchy has no cycles",
                scene.index()
            )));
        }
        let world = parent * local_matrix(&node);
        if !world.is_finite() {
            return Err(ctx.err(format!(
                "nodes[{i}]: its world matrix is not finite (a transform overflows, or its rotation is not a unit \
                 quaternion)"
            )));
        }
        let children: Vec<Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
        placed.push(Placed { node, world });
    }
    Ok(placed)
}

/// A node's own matrix: its `matrix`, or `T · R · S` from its translation, rotation
/// (normalized) and scale.
pub fn local_matrix(node: &Node) -> Mat4 {
    match node.transform() {
        Transform::Matrix { matrix } => Mat4::from_cols_array_2d(&matrix),
        Transform::Decomposed { translation, rotation, scale } => Mat4::from_scale_rotation_translation(
            Vec3::from_array(scale),
            Quat::from_array(rotation).normalize(),
            Vec3::from_array(translation),
        ),
    }
}

/// One primitive's triangles in the model's space, ready to join a part.
struct Piece {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
    colors: Option<Vec<Vec4>>,
    triangles: Vec<[u32; 3]>,
    material: u32,
    cull_back_faces: bool,
}

/// The meshes of every placed node as at most two parts: triangles whose material
/// culls back faces (`doubleSided: false`) and those whose material does not; empty
/// ones are left out. No triangle at all is an error.
pub fn build_parts(
    ctx: &mut Ctx,
    scene: &mut Scene,
    loaded: &Loaded,
    placed: &[Placed],
    materials: &mut Materials,
) -> Result<Vec<Part>, SceneError> {
    let mut culled = PartBuilder::default();
    let mut two_sided = PartBuilder::default();
    for p in placed {
        let Some(mesh) = p.node.mesh() else { continue };
        for piece in mesh_pieces(ctx, scene, loaded, &mesh, p, materials)? {
            let builder = if piece.cull_back_faces { &mut culled } else { &mut two_sided };
            builder.append(piece).map_err(|m| ctx.err(m))?;
        }
    }
    let parts: Vec<Part> = [(culled, true), (two_sided, false)]
        .into_iter()
        .filter(|(b, _)| !b.mesh.indices.is_empty())
        .map(|(b, cull_back_faces)| Part { mesh: b.mesh, cull_back_faces })
        .collect();
    if parts.is_empty() {
        return Err(ctx.err(
            "has no triangles in its scene (no node there has a mesh with a triangle primitive); a model needs at \
             least one triangle"
                .into(),
        ));
    }
    Ok(parts)
}

/// The triangle primitives of `mesh` placed by `p`, in the model's space. Primitives
/// without normals get smooth ones, welded by position across the mesh.
fn mesh_pieces(
    ctx: &mut Ctx,
    scene: &mut Scene,
    loaded: &Loaded,
    mesh: &::gltf::Mesh,
    p: &Placed,
    materials: &mut Materials,
) -> Result<Vec<Piece>, SceneError> {
    let normal_matrix = Mat3::from_mat4(p.world).inverse().transpose();
    let flip = p.world.determinant() < 0.0;
    let mut pieces = Vec::new();
    for primitive in mesh.primitives() {
        let at = format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index());
        let mode = primitive.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            ctx.tally("points and lines are not drawn; primitives skipped", at);
            continue;
        }
        let a: Attributes = accessor::read(&primitive, &loaded.buffers).map_err(|m| ctx.err(format!("{at}.{m}")))?;
        let mut triangles = accessor::assemble(mode, &a.indices).map_err(|m| ctx.err(format!("{at}: {m}")))?;
        if flip {
            triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        let positions: Vec<Vec3> = a.positions.iter().map(|&v| p.world.transform_point3(v)).collect();
        if let Some(v) = positions.iter().position(|v| !v.is_finite()) {
            return Err(ctx.err(format!(
                "{at}.attributes.POSITION: vertex {v} is not finite in the model's space (under nodes[{}])",
                p.node.index()
            )));
        }
        let normals = a.normals.map(|ns| ns.iter().map(|&n| (normal_matrix * n).normalize_or_zero()).collect());
        let (material, cull_back_faces) = materials.get(ctx, scene, loaded, &primitive.material())?;
        pieces.push(Piece { positions, normals, uvs: a.uvs, colors: a.colors, triangles, material, cull_back_faces });
    }
    weld_smooth_normals(&mut pieces);
    Ok(pieces)
}

/// Gives every piece without normals smooth ones: at each vertex the area-weighted sum
/// of the faces around its position, over all such pieces (texture seams and primitive
/// boundaries do not split them).
fn weld_smooth_normals(pieces: &mut [Piece]) {
    // +0.0 turns −0.0 into +0.0, so that the two zeros weld.
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits);
    let mut sums: HashMap<[u32; 3], Vec3> = HashMap::new();
    for piece in pieces.iter().filter(|p| p.normals.is_none()) {
        for t in &piece.triangles {
            let [a, b, c] = t.map(|i| piece.positions[i as usize]);
            let weighted = (b - a).cross(c - a); // twice the area times the unit normal
            for v in [a, b, c] {
                *sums.entry(key(v)).or_insert(Vec3::ZERO) += weighted;
            }
        }
    }
    for piece in pieces.iter_mut().filter(|p| p.normals.is_none()) {
        let normals = piece.positions.iter().map(|&v| sums.get(&key(v)).map_or(Vec3::ZERO, |n| n.normalize_or_zero()));
        piece.normals = Some(normals.collect());
    }
}

/// One part's mesh, grown a piece at a time.
#[derive(Default)]
struct PartBuilder {
    mesh: Mesh,
}

impl PartBuilder {
    /// Appends a piece's vertices and triangles. Texture coordinates and colours stay one
    /// per position or none: where some pieces have them and others not, the others get
    /// (0, 0) and opaque white (which leaves the material as it is).
    fn append(&mut self, piece: Piece) -> Result<(), String> {
        let base = self.mesh.positions.len();
        let count = piece.positions.len();
        if base + count > u32::MAX as usize {
            return Err(format!(
                "has more than {} vertices in one part; tilelight indexes them with 32 bits",
                u32::MAX
            ));
        }
        self.mesh.positions.extend(piece.positions);
        let normals = piece.normals.unwrap_or_default();
        self.mesh.normals.extend(normals.iter().copied().chain(std::iter::repeat(Vec3::ZERO)).take(count));
        extend_optional(&mut self.mesh.uvs, base, count, piece.uvs, Vec2::ZERO);
        extend_optional(&mut self.mesh.colors, base, count, piece.colors, Vec4::ONE);
        let offset = base as u32;
        self.mesh.indices.extend(piece.triangles.iter().map(|t| t.map(|i| i + offset)));
        self.mesh.tri_material.extend(std::iter::repeat_n(piece.material, piece.triangles.len()));
        Ok(())
    }
}

/// Extends an optional per-vertex array (`all`, for `base` vertices so far) by `count`
/// vertices: with `new` where given, with `fill` where `all` is in use and `new` is not.
/// `all` stays empty while no piece has the attribute.
fn extend_optional<T: Copy>(all: &mut Vec<T>, base: usize, count: usize, new: Option<Vec<T>>, fill: T) {
    match new {
        Some(values) => {
            all.resize(base, fill);
            all.extend(values);
        }
        None if !all.is_empty() => all.resize(base + count, fill),
        None => {}
    }
}
