//! The scene on a Vulkan device, shared in shape by the compute and pipeline backends:
//! its arrays uploaded once through staging buffers into GPU-only memory, and the scene
//! descriptor set (`bindings::SCENE`) that points at them. Also [`ViewBuffer`], the view
//! constants, and [`Readback`], the host-visible copies of a GPU backend's color image,
//! visibility and the outputs its frames were asked for.

use std::sync::Arc;

use ash::vk;
use bytemuck::Pod;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::gpu::bindings;
use crate::gpu::constants::{self as sc, LOOP_LIMITED_MAX_LIGHTS};
use crate::gpu::frame::{unpack_normal, Frame, FrameOutputs};
use crate::gpu::planes::PlaneId;
use crate::gpu::structs::SceneConstants;
use crate::scene::Scene;
use crate::vulkan::commands::{self, Recorder};
use crate::vulkan::{write_set, Buffer, BufferView, Commands, Context, DescriptorPool, Memory, Resource, SetLayout};

/// A scene uploaded to one renderer's device.
pub struct VulkanScene {
    /// For the wait at drop: a frame of the scene may still be rendering.
    ctx: Arc<Context>,
    pub constants: SceneConstants,
    // Before the buffers: fields drop in order, and a view must not outlive its buffer.
    index_texels: BufferView,
    tri_material_texels: BufferView,
    material_texels: BufferView,
    vertex_texels: BufferView,
    vertex_normal_texels: BufferView,
    object_texels: BufferView,
    scene_constants: Buffer,
    vertices: Buffer,
    normals: Buffer,
    indices: Buffer,
    tri_material: Buffer,
    materials: Buffer,
    objects: Buffer,
    lights: Buffer,
    light_block: Buffer,
    /// The shadow maps: the lights' own, which the compute renderer's shadow-store pass
    /// fills right after the upload, and the detail slots, fitted to each view.
    pub shadows: crate::gpu::shadow::ShadowPlan,
    /// The maps' views as the GPU holds them now (a placeholder without shadows): host
    /// visible, since a frame rewrites the detail slots it fits to its view.
    pub shadow_views: std::sync::Mutex<ShadowViews>,
    // Before its buffer: a view must not outlive it.
    shadow_texels: BufferView,
    shadow_maps: Buffer,
    surfaces: SurfaceBuffers,
    _pool: DescriptorPool,
    /// The scene set (set 0), written once.
    pub set: vk::DescriptorSet,
}

/// What textures a surface: the vertices' texture coordinates and colours, the texture
/// table and the textures' texels (`B_VERTEX_UV_TEXELS`, `B_VERTEX_COLOR_TEXELS`,
/// `B_TEXTURE_TABLE`, `B_TEXTURE_TEXELS`), each at least one texel long.
struct SurfaceBuffers {
    // Before the buffers: a view must not outlive its buffer.
    views: [BufferView; 4],
    _buffers: [Buffer; 4],
}

impl SurfaceBuffers {
    fn upload(
        ctx: &Arc<Context>,
        rec: &commands::Recorder,
        staging: &mut Vec<Buffer>,
        flat: &crate::gpu::pack::FlatScene,
    ) -> Result<Self> {
        let t = &flat.textures;
        // The texels are read only as a texel buffer, which `maxTexelBufferElements` bounds,
        // not the storage-buffer range (on lavapipe 2^27 texels, 512 MiB, against 128 MiB).
        let limit = (ctx.info().max_texel_buffer_elements as u64).min(ctx.info().max_allocation_size / 8);
        if t.texel_count() as u64 > limit {
            return Err(Error::TooLarge(format!(
                "the scene's textures have {} texels with their mipmaps, more than this device addresses through \
                 one texel buffer ({limit}); use fewer or smaller textures",
                t.texel_count()
            )));
        }
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
        let uvs = upload(ctx, rec, staging, "vertex texture coordinates", &at_least_one(&flat.uvs), usage)?;
        let colors = upload(ctx, rec, staging, "vertex colours", &at_least_one(&flat.colors), usage)?;
        let table = upload(ctx, rec, staging, "texture table", &at_least_one(&t.table), usage)?;
        let texels = upload(
            ctx,
            rec,
            staging,
            "texture texels",
            &at_least_one(&t.linear_texels()),
            vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER,
        )?;
        Ok(SurfaceBuffers {
            views: [
                uvs.texel_view(vk::Format::R32G32_SFLOAT, 8, "vertex texture coordinates as texels")?,
                colors.texel_view(vk::Format::R32G32_UINT, 8, "vertex colours as texels")?,
                table.texel_view(vk::Format::R32G32B32A32_UINT, 16, "texture table as texels")?,
                texels.texel_view(vk::Format::R32G32_UINT, 8, "texture texels as texels")?,
            ],
            _buffers: [uvs, colors, table, texels],
        })
    }
}

/// The shadow maps' views in the scene set's buffer, and what it holds now.
pub struct ShadowViews {
    // Before its buffer: a view must not outlive it.
    texels: BufferView,
    buffer: Buffer,
    pub layers: Vec<crate::gpu::structs::ShadowLayer>,
}

impl ShadowViews {
    fn new(ctx: &Arc<Context>, layers: &[crate::gpu::structs::ShadowLayer]) -> Result<Self> {
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
        let size = std::mem::size_of::<crate::gpu::structs::ShadowLayer>() as u64;
        let buffer = match layers.is_empty() {
            true => Buffer::new(ctx, "shadow map views", size, usage, Memory::GpuOnly)?,
            false => Buffer::with_data(ctx, "shadow map views", layers, usage)?,
        };
        let texels = buffer.texel_view(vk::Format::R32G32B32A32_UINT, 16, "shadow map views as texels")?;
        Ok(ShadowViews { texels, buffer, layers: layers.to_vec() })
    }

    /// Writes `layers` over the views; returns the indices of the maps in use whose view
    /// changed (the maps to render again). Only what places the map counts: a light's first
    /// map also names its detail maps for the view, which changes nothing it holds.
    pub fn update(&mut self, layers: &[crate::gpu::structs::ShadowLayer]) -> Result<Vec<usize>> {
        let placed =
            |l: &crate::gpu::structs::ShadowLayer| (l.view_proj, l.near, l.far, l.size, l.first_texel, l.orthographic);
        let changed: Vec<usize> = (0..layers.len())
            .filter(|&i| placed(&layers[i]) != placed(&self.layers[i]) && layers[i].size > 0)
            .collect();
        if layers != self.layers.as_slice() {
            self.buffer.write(layers)?;
            self.layers.copy_from_slice(layers);
        }
        Ok(changed)
    }

    /// Maps `which` were not rendered (the frame failed): the next frame renders them again.
    pub fn forget(&mut self, which: &[usize]) {
        for &i in which {
            self.layers[i].size = 0;
        }
    }
}

/// `data`, or one zeroed element where it is empty.
fn at_least_one<T: Pod>(data: &[T]) -> std::borrow::Cow<'_, [T]> {
    match data.is_empty() {
        true => std::borrow::Cow::Owned(vec![T::zeroed()]),
        false => std::borrow::Cow::Borrowed(data),
    }
}

/// A GPU-only buffer filled from a staging copy recorded into `rec`.
fn upload<T: Pod>(
    ctx: &Arc<Context>,
    rec: &Recorder,
    staging: &mut Vec<Buffer>,
    name: &str,
    data: &[T],
    usage: vk::BufferUsageFlags,
) -> Result<Buffer> {
    let src = Buffer::with_data(ctx, &format!("{name} staging"), data, vk::BufferUsageFlags::TRANSFER_SRC)?;
    let dst = Buffer::new(ctx, name, src.size, usage | vk::BufferUsageFlags::TRANSFER_DST, Memory::GpuOnly)?;
    rec.copy_buffer(&src, &dst, src.size);
    staging.push(src);
    Ok(dst)
}

impl Drop for VulkanScene {
    /// A frame begun and not finished may still read the scene: the device finishes its
    /// work before the scene's buffers go.
    fn drop(&mut self) {
        // After a timeout, waited for at most the frame timeout again: a hung device leaks
        // the scene rather than hang here.
        if self.ctx.ready_to_destroy() {
            self.ctx.wait_idle();
        }
    }
}

impl VulkanScene {
    /// Flattens `scene`, uploads its arrays with one submission of `commands` (waiting for
    /// it), and writes the scene set, allocated with `layout`.
    /// `reads_texels`: the renderer's shaders read the indices as texels (the compute path),
    /// so they must all be addressable; otherwise the view only has to be valid.
    pub fn upload(
        ctx: &Arc<Context>,
        commands: &mut Commands,
        layout: &SetLayout,
        scene: &Scene,
        reads_texels: bool,
    ) -> Result<Self> {
        check_light_count(ctx, scene.lights.len())?;
        check_scene_size(ctx, scene.vertex_count() as u64, scene.triangle_count() as u64, reads_texels)?;
        let flat = crate::gpu::pack::flatten(scene);
        let constants = SceneConstants::new(scene, &flat);
        let shadows = crate::gpu::shadow::ShadowPlan::new(scene);
        let shadow_layers = shadows.layers();
        let atlas_bytes = shadows.atlas_texels() * 4;
        let range = ctx.info().max_storage_buffer_range as u64;
        let texel_limit = ctx.info().max_texel_buffer_elements as u64;
        if atlas_bytes / 4 > texel_limit {
            return Err(crate::error::Error::TooLarge(format!(
                "the shadow maps have {} texels ({} maps), more than this device addresses through one texel \
                 buffer ({texel_limit}); give the lights a smaller `shadow_map` or fewer lights `shadows = true`",
                atlas_bytes / 4,
                shadow_layers.len()
            )));
        }
        if atlas_bytes > range {
            return Err(crate::error::Error::TooLarge(format!(
                "the shadow maps need {atlas_bytes} bytes ({} maps), more than this device binds as one storage \
                 buffer ({range} bytes); give the lights a smaller `shadow_map` or fewer lights `shadows = true`",
                shadow_layers.len()
            )));
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let uniform = vk::BufferUsageFlags::UNIFORM_BUFFER;
        let mut staging = Vec::new();
        let rec = commands.begin()?;
        let s = &mut staging;
        let pool = DescriptorPool::new(ctx, "scene descriptors", &[(&bindings::SCENE, 1)])?;
        let set = pool.allocate(layout, "scene set")?;
        // Positions and normals apart: 16 bytes a vertex each, so ten million triangles keep
        // every buffer under the 128 MiB a device may bind as one.
        let positions: Vec<crate::gpu::structs::VertexPosition> = flat
            .vertices
            .iter()
            .map(|v| crate::gpu::structs::VertexPosition { position: v.position, object: v.object })
            .collect();
        let normals: Vec<[f32; 4]> =
            flat.vertices.iter().map(|v| [v.normal[0], v.normal[1], v.normal[2], 0.0]).collect();
        let indices =
            upload(ctx, &rec, s, "indices", &flat.indices, storage | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER)?;
        let texels = vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
        let view = |buffer: &Buffer, format, bytes, name: &str| match reads_texels {
            true => buffer.texel_view(format, bytes, name),
            false => buffer.texel_view_prefix(format, bytes, name),
        };
        let index_texels = view(&indices, vk::Format::R32_UINT, 4, "indices as texels")?;
        let tri_material = upload(ctx, &rec, s, "triangle materials", &flat.tri_material, storage | texels)?;
        // At least one material, vertex and object, so that their texel views have a texel
        // (a scene may have no objects).
        let materials = upload(ctx, &rec, s, "materials", &at_least_one(&flat.materials), storage | texels)?;
        let tri_material_texels = view(&tri_material, vk::Format::R32_UINT, 4, "triangle materials as texels")?;
        let rgba32f = vk::Format::R32G32B32A32_SFLOAT;
        let material_texels = view(&materials, rgba32f, 16, "materials as texels")?;
        let vertices = upload(ctx, &rec, s, "vertex positions", &at_least_one(&positions), storage | texels)?;
        let normals = upload(ctx, &rec, s, "vertex normals", &at_least_one(&normals), storage | texels)?;
        let objects = upload(ctx, &rec, s, "objects", &at_least_one(&flat.objects), storage | texels)?;
        let vertex_texels = view(&vertices, vk::Format::R32G32B32A32_UINT, 16, "vertex positions as texels")?;
        let vertex_normal_texels = view(&normals, rgba32f, 16, "vertex normals as texels")?;
        let object_texels = view(&objects, rgba32f, 16, "objects as texels")?;
        let shadow_usage = storage | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
        let shadow_maps = Buffer::new(ctx, "shadow maps", atlas_bytes.max(4), shadow_usage, Memory::GpuOnly)?;
        let uploaded = VulkanScene {
            ctx: ctx.clone(),
            constants,
            scene_constants: upload(ctx, &rec, s, "scene constants", std::slice::from_ref(&constants), uniform)?,
            vertices,
            normals,
            indices,
            index_texels,
            tri_material_texels,
            material_texels,
            vertex_texels,
            vertex_normal_texels,
            object_texels,
            tri_material,
            materials,
            objects,
            lights: upload(ctx, &rec, s, "lights", &flat.lights, storage)?,
            light_block: upload(ctx, &rec, s, "light block", &light_block(&flat.lights), uniform)?,
            shadow_views: std::sync::Mutex::new(ShadowViews::new(ctx, shadow_layers)?),
            shadow_texels: shadow_maps.texel_view(vk::Format::R32_SFLOAT, 4, "shadow maps as texels")?,
            shadow_maps,
            shadows,
            surfaces: SurfaceBuffers::upload(ctx, &rec, s, &flat)?,
            _pool: pool,
            set,
        };
        // Every later shader stage may read what was uploaded.
        let readers =
            (vk::PipelineStageFlags::ALL_COMMANDS, vk::AccessFlags::SHADER_READ | vk::AccessFlags::UNIFORM_READ);
        rec.barrier(commands::TRANSFER_WRITE, readers);
        commands.submit_and_wait()?;
        drop(staging);
        uploaded.write_set(ctx)?;
        Ok(uploaded)
    }

    /// Replaces object `index`'s entry of the objects array (its transform) with one
    /// submission of `commands`, waiting for it. The frames before it have ended (the
    /// renderer waits for the one on the device first), so none reads the entry while it
    /// changes.
    pub fn write_object(
        &self,
        ctx: &Arc<Context>,
        commands: &mut Commands,
        index: usize,
        object: &crate::gpu::structs::Object,
    ) -> Result<()> {
        let bytes = std::mem::size_of::<crate::gpu::structs::Object>() as u64;
        let src =
            Buffer::with_data(ctx, "object staging", std::slice::from_ref(object), vk::BufferUsageFlags::TRANSFER_SRC)?;
        let rec = commands.begin()?;
        rec.copy_buffer_to(&src, &self.objects, index as u64 * bytes, bytes);
        let readers = (vk::PipelineStageFlags::ALL_COMMANDS, vk::AccessFlags::SHADER_READ);
        rec.barrier(commands::TRANSFER_WRITE, readers);
        commands.submit_and_wait()?;
        drop(src);
        Ok(())
    }

    fn write_set(&self, ctx: &Context) -> Result<()> {
        let buffer = Resource::Buffer;
        let views = self.shadow_views.lock().map_err(|_| Error::Internal("the shadow views' lock".into()))?;
        write_set(
            ctx,
            self.set,
            &bindings::SCENE,
            &[
                (sc::B_SCENE_CONSTANTS, buffer(&self.scene_constants)),
                (sc::B_VERTICES, buffer(&self.vertices)),
                (sc::B_NORMALS, buffer(&self.normals)),
                (sc::B_INDICES, buffer(&self.indices)),
                (sc::B_TRI_MATERIAL, buffer(&self.tri_material)),
                (sc::B_MATERIALS, buffer(&self.materials)),
                (sc::B_OBJECTS, buffer(&self.objects)),
                (sc::B_LIGHTS, buffer(&self.lights)),
                (sc::B_LIGHT_BLOCK, buffer(&self.light_block)),
                (sc::B_INDEX_TEXELS, Resource::Texels(&self.index_texels)),
                (sc::B_SHADOW_LAYERS, buffer(&views.buffer)),
                (sc::B_SHADOW_MAPS, buffer(&self.shadow_maps)),
                (sc::B_SHADOW_TEXELS, Resource::Texels(&self.shadow_texels)),
                (sc::B_SHADOW_LAYER_TEXELS, Resource::Texels(&views.texels)),
                (sc::B_TRI_MATERIAL_TEXELS, Resource::Texels(&self.tri_material_texels)),
                (sc::B_MATERIAL_TEXELS, Resource::Texels(&self.material_texels)),
                (sc::B_VERTEX_TEXELS, Resource::Texels(&self.vertex_texels)),
                (sc::B_VERTEX_NORMAL_TEXELS, Resource::Texels(&self.vertex_normal_texels)),
                (sc::B_OBJECT_TEXELS, Resource::Texels(&self.object_texels)),
                (sc::B_VERTEX_UV_TEXELS, Resource::Texels(&self.surfaces.views[0])),
                (sc::B_VERTEX_COLOR_TEXELS, Resource::Texels(&self.surfaces.views[1])),
                (sc::B_TEXTURE_TABLE, Resource::Texels(&self.surfaces.views[2])),
                (sc::B_TEXTURE_TEXELS, Resource::Texels(&self.surfaces.views[3])),
            ],
        )
    }

    pub fn vertex_count(&self) -> u32 {
        self.constants.vertex_count
    }

    pub fn triangle_count(&self) -> u32 {
        self.constants.triangle_count
    }

    /// The background as the shaders quantize it: one rounding of the f32 product, ties to even.
    pub fn background_rgba8(&self, srgb: bool) -> [u32; 4] {
        // Linear: the f32 product, as the compute path's shader rounds it.
        let [r, g, b, _] = self.constants.background.map(|c| match srgb {
            true => crate::gpu::frame::quantize_channel(c as f64, true) as u32,
            false => (c.clamp(0.0, 1.0) * 255.0).round_ties_even() as u32,
        });
        [r, g, b, 255]
    }
}

/// The first `UBO_LIGHTS` lights, padded with zeros to the block's declared size.
fn light_block(lights: &[crate::gpu::structs::Light]) -> Vec<crate::gpu::structs::Light> {
    let mut block = vec![bytemuck::Zeroable::zeroed(); sc::UBO_LIGHTS as usize];
    let n = lights.len().min(block.len());
    block[..n].copy_from_slice(&lights[..n]);
    block
}

/// The view constants of a renderer: one host-visible uniform buffer, written before
/// every frame's submission (the previous frame has completed by then), and its set.
pub struct ViewBuffer {
    buffer: Buffer,
    _pool: DescriptorPool,
    pub set: vk::DescriptorSet,
}

impl ViewBuffer {
    pub fn new(ctx: &Arc<Context>, layout: &SetLayout) -> Result<Self> {
        let size = std::mem::size_of::<crate::gpu::structs::ViewConstants>() as u64;
        let buffer = Buffer::new(ctx, "view constants", size, vk::BufferUsageFlags::UNIFORM_BUFFER, Memory::Upload)?;
        let pool = DescriptorPool::new(ctx, "view descriptors", &[(&bindings::VIEW, 1)])?;
        let set = pool.allocate(layout, "view set")?;
        write_set(ctx, set, &bindings::VIEW, &[(sc::B_VIEW_CONSTANTS, Resource::Buffer(&buffer))])?;
        Ok(ViewBuffer { buffer, _pool: pool, set })
    }

    /// Host writes become visible to the next submission without a barrier.
    pub fn write(&mut self, constants: &crate::gpu::structs::ViewConstants) -> Result<()> {
        self.buffer.write(std::slice::from_ref(constants))
    }
}

/// How a backend's visibility arrives in host memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum VisibilityLayout {
    /// The pipeline backend's `rgba32ui` attachment: depth bits, triangle id, eye depth
    /// bits, packed normal.
    Rgba32,
    /// The compute path's buffer, one `(depth bits << 32) | triangle id` per pixel, with
    /// the coverage counts, eye depth and normals in buffers of their own.
    Packed,
}

/// The host-visible copies of a GPU backend's color image (`rgba8ui`), its visibility, and
/// whatever else its frames were asked for.
pub struct Readback {
    pub color: Buffer,
    pub visibility: Buffer,
    pub coverage: Option<Buffer>,
    /// The compute path's eye depth and packed normal, two words a pixel (when asked for).
    pub surface: Option<Buffer>,
    /// The compute path's output planes, one per plane, where asked for.
    pub planes: Vec<Option<Buffer>>,
    outputs: FrameOutputs,
    layout: VisibilityLayout,
    width: u32,
    height: u32,
}

impl Readback {
    /// For the pipeline backend: color and an `rgba32ui` visibility image (which carries
    /// the eye depth and normals too).
    pub fn image(ctx: &Arc<Context>, width: u32, height: u32, outputs: FrameOutputs) -> Result<Self> {
        Readback::new(ctx, width, height, VisibilityLayout::Rgba32, outputs)
    }

    /// For the compute path: color, packed visibility, coverage counts, and the outputs asked for.
    pub fn packed(ctx: &Arc<Context>, width: u32, height: u32, outputs: FrameOutputs) -> Result<Self> {
        Readback::new(ctx, width, height, VisibilityLayout::Packed, outputs)
    }

    fn new(
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        layout: VisibilityLayout,
        outputs: FrameOutputs,
    ) -> Result<Self> {
        let pixels = width as u64 * height as u64;
        let dst = vk::BufferUsageFlags::TRANSFER_DST;
        let readback = |name: &str, bytes: u64| Buffer::new(ctx, name, pixels * bytes, dst, Memory::Readback);
        let packed = layout == VisibilityLayout::Packed;
        Ok(Readback {
            color: readback("color readback", 4)?,
            visibility: readback("visibility readback", if packed { 8 } else { 16 })?,
            coverage: if packed { Some(readback("coverage readback", 4)?) } else { None },
            surface: if packed && outputs.surface {
                Some(readback("eye depth and normals readback", 8)?)
            } else {
                None
            },
            planes: PlaneId::all()
                .map(|id| {
                    let p = id.plane();
                    let asked = packed && outputs.planes.contains(id);
                    asked.then(|| readback(&format!("{} readback", p.what), 4 * p.channels as u64)).transpose()
                })
                .collect::<Result<_>>()?,
            outputs,
            layout,
            width,
            height,
        })
    }

    /// What these buffers were made for: the outputs and the extent.
    pub fn fits(&self, width: u32, height: u32, outputs: FrameOutputs) -> bool {
        (self.width, self.height, self.outputs) == (width, height, outputs)
    }

    /// Fills `frame` from the buffers, once the copies into them have completed, reusing
    /// the frame's arrays.
    pub fn fill(&self, frame: &mut Frame) -> Result<()> {
        let pixels = (self.width * self.height) as usize;
        let rgba = &self.color.mapped_bytes()?[..pixels * 4];
        let stride = if self.layout == VisibilityLayout::Rgba32 { 16 } else { 8 };
        let vis = &self.visibility.mapped_bytes()?[..pixels * stride];
        let counts = mapped(&self.coverage, pixels * 4)?;
        let surface = mapped(&self.surface, pixels * 8)?;
        frame.width = self.width;
        frame.height = self.height;
        frame.srgb = self.outputs.srgb;
        resize(&mut frame.rgb, pixels * 3);
        resize(&mut frame.triangle, pixels);
        resize(&mut frame.depth, pixels);
        resize(&mut frame.coverage, pixels);
        let with_surface = self.outputs.surface;
        resize(&mut frame.eye_depth, if with_surface { pixels } else { 0 });
        resize(&mut frame.normals, if with_surface { 3 * pixels } else { 0 });
        const ROWS: usize = 64;
        let row = self.width as usize;
        let word = |bytes: &[u8], i: usize| u32::from_ne_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        let layout = self.layout;
        frame
            .rgb
            .par_chunks_mut(3 * row * ROWS)
            .zip(frame.triangle.par_chunks_mut(row * ROWS))
            .zip(frame.depth.par_chunks_mut(row * ROWS))
            .zip(frame.coverage.par_chunks_mut(row * ROWS))
            .enumerate()
            .for_each(|(chunk, (((rgb, triangle), depth), coverage))| {
                let first = chunk * row * ROWS;
                for i in 0..triangle.len() {
                    let p = first + i;
                    rgb[3 * i..3 * i + 3].copy_from_slice(&rgba[4 * p..4 * p + 3]);
                    let (depth_bits, id) = match layout {
                        VisibilityLayout::Rgba32 => (word(vis, 16 * p), word(vis, 16 * p + 4)),
                        VisibilityLayout::Packed => {
                            let bytes: [u8; 8] = vis[8 * p..8 * p + 8].try_into().expect("8 bytes");
                            let v = u64::from_ne_bytes(bytes);
                            ((v >> 32) as u32, v as u32)
                        }
                    };
                    triangle[i] = id;
                    depth[i] = if id == sc::NO_TRIANGLE { 1.0 } else { f32::from_bits(depth_bits) };
                    coverage[i] = counts.map_or(0, |c| word(c, 4 * p));
                }
            });
        if with_surface {
            // Eye depth bits and the packed normal: the visibility image's last two words
            // (pipeline), or the surface buffer (compute).
            let (words, stride, offset) = match (layout, surface) {
                (VisibilityLayout::Rgba32, _) => (vis, 16, 8),
                (VisibilityLayout::Packed, Some(s)) => (s, 8, 0),
                (VisibilityLayout::Packed, None) => return Err(crate::Error::Internal("no surface readback".into())),
            };
            let triangle = &frame.triangle;
            frame.eye_depth.par_iter_mut().zip(frame.normals.par_chunks_mut(3)).enumerate().for_each(
                |(p, (depth, normal))| {
                    let hit = triangle[p] != sc::NO_TRIANGLE;
                    *depth = if hit { f32::from_bits(word(words, stride * p + offset)) } else { 0.0 };
                    let unit = if hit { unpack_normal(word(words, stride * p + offset + 4)) } else { [0.0; 3] };
                    normal.copy_from_slice(&unit);
                },
            );
        }
        frame.size_planes(FrameOutputs::default(), 0);
        for ((id, plane), readback) in PlaneId::all().zip(frame.planes.iter_mut()).zip(&self.planes) {
            if let Some(buffer) = readback {
                let bytes = pixels * 4 * id.plane().channels as usize;
                plane.extend_from_slice(bytemuck::cast_slice(&buffer.mapped_bytes()?[..bytes]));
            }
        }
        Ok(())
    }
}

/// The readback buffers of the frames a renderer has begun and not yet read back, one
/// set a frame, each kept for a later frame when its own has been read: a frame's
/// copies land in a set of its own, so the next frame renders while the host reads it.
#[derive(Default)]
pub struct Readbacks {
    /// Each set (none while one is made again), and whether a frame holds it.
    sets: Vec<(Option<Readback>, bool)>,
}

impl Readbacks {
    /// A free set for a frame of `width` × `height` with `outputs`, marked as held: one
    /// that fits, else a free one made again by `make`, else a new one; its slot.
    pub fn take(
        &mut self,
        width: u32,
        height: u32,
        outputs: FrameOutputs,
        make: impl FnOnce() -> Result<Readback>,
    ) -> Result<usize> {
        let fits = |r: &Option<Readback>| r.as_ref().is_some_and(|r| r.fits(width, height, outputs));
        let slot = match self.sets.iter().position(|(r, held)| !held && fits(r)) {
            Some(slot) => slot,
            None => {
                // Free sets that do not fit are freed (before the new one is made), so that
                // the pool holds no more than the frames begun at their largest.
                for (set, held) in &mut self.sets {
                    if !*held {
                        *set = None;
                    }
                }
                let slot = match self.sets.iter().position(|(_, held)| !held) {
                    Some(slot) => slot,
                    None => {
                        self.sets.push((None, false));
                        self.sets.len() - 1
                    }
                };
                self.sets[slot].0 = Some(make()?);
                slot
            }
        };
        self.sets[slot].1 = true;
        Ok(slot)
    }

    /// The set of `slot`, held by a frame.
    pub fn get(&self, slot: usize) -> Result<&Readback> {
        match self.sets.get(slot) {
            Some((Some(set), true)) => Ok(set),
            _ => Err(Error::Internal(format!("readback slot {slot} is not held by a frame"))),
        }
    }

    /// The set of `slot` is free for another frame.
    pub fn release(&mut self, slot: usize) {
        if let Some(set) = self.sets.get_mut(slot) {
            set.1 = false;
        }
    }
}

/// The first `len` bytes of a host-visible buffer, if there is one.
fn mapped(buffer: &Option<Buffer>, len: usize) -> Result<Option<&[u8]>> {
    Ok(match buffer {
        Some(b) => Some(&b.mapped_bytes()?[..len]),
        None => None,
    })
}

fn resize<T: Copy + Default>(v: &mut Vec<T>, len: usize) {
    v.clear();
    v.resize(len, T::default());
}

/// Shading runs one loop iteration per light it considers, and with more than
/// `CULL_MAX_LIGHTS` lights it considers them all: where the driver stops loops after
/// a count, a scene may have at most `LOOP_LIMITED_MAX_LIGHTS` lights, or the sum
/// would silently lose the rest.
fn check_light_count(ctx: &Context, lights: usize) -> Result<()> {
    let max = LOOP_LIMITED_MAX_LIGHTS;
    match ctx.info().loop_iteration_limit {
        Some(limit) if lights > max as usize => Err(Error::TooLarge(format!(
            "the scene has {lights} lights; on {} a shader invocation runs at most {limit} loop iterations in all \
             (the driver ends longer loops silently), and shading takes one per light, so at most {max} lights \
             render here; use fewer lights, or the cpu backend ({cpu})",
            ctx.info().name,
            cpu = crate::error::Setting::CpuBackend
        ))),
        _ => Ok(()),
    }
}

/// The scene's arrays fit the buffers this device binds: 16 bytes a vertex per array,
/// 12 bytes a triangle of indices, each in one storage buffer of at most
/// `maxStorageBufferRange` bytes, and (for the compute path, which reads indices and
/// vertices as texels) three texels a triangle and one a vertex within
/// `maxTexelBufferElements`.
fn check_scene_size(ctx: &Context, vertices: u64, triangles: u64, reads_texels: bool) -> Result<()> {
    let range = ctx.info().max_storage_buffer_range as u64;
    let texels = ctx.info().max_texel_buffer_elements as u64;
    let max_triangles = if reads_texels { (range / 12).min(texels / 3) } else { range / 12 };
    let max_vertices = if reads_texels { (range / 16).min(texels) } else { range / 16 };
    if triangles > max_triangles || vertices > max_vertices {
        return Err(Error::TooLarge(format!(
            "the scene has {triangles} triangles and {vertices} vertices; {} keeps them in buffers of at most \
             {range} bytes (12 bytes a triangle, 16 a vertex), so it renders at most {max_triangles} triangles \
             and {max_vertices} vertices; use fewer (a coarser mesh), or the cpu backend ({cpu})",
            ctx.info().name,
            cpu = crate::error::Setting::CpuBackend
        )));
    }
    Ok(())
}
