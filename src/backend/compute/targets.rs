//! The compute path's targets: the buffers and image its passes hand each other, and the
//! target descriptor set (`bindings::TARGETS`) that points at them.
//!
//! They live across frames. Each group is reallocated only when it no longer fits:
//! - per extent, outputs and samples a pixel: the visibility and coverage buffers (one
//!   entry per sample), the color image, the eye depth and normals and the output planes
//!   (`gpu/planes.rs`) when frames ask for them or SSAA needs them (the linear color
//!   plane, which the resolve filters; else placeholders of one word), the SSAA
//!   resolve's image-sized buffers (placeholders without SSAA) (the readback buffers are
//!   a frame's own: `backend::upload::Readbacks`);
//! - per scene size: the transformed vertices and the large setup's list of triangles,
//!   grown to the largest scene so far;
//! - per tile-path load: the primitives and jobs of the tile path, grown when a frame
//!   queues more than they hold (the frame is then rendered again).
//!
//! Any reallocation rewrites the target set; in the steady state nothing is created.

use std::sync::Arc;

use ash::vk;

use crate::backend::upload::Readback;
use crate::error::{Error, Result};
use crate::gpu::bindings;
use crate::gpu::constants as sc;
use crate::gpu::frame::FrameOutputs;
use crate::gpu::planes::{self, PlaneId};
use crate::gpu::structs::{Job, Prim, Queue};
use crate::vulkan::commands::{self, Recorder};
use crate::vulkan::{write_set, Buffer, BufferView, Context, Image, Memory, Resource};

const STORAGE: vk::BufferUsageFlags = vk::BufferUsageFlags::STORAGE_BUFFER;
const TRANSFER: vk::BufferUsageFlags = vk::BufferUsageFlags::from_raw(
    vk::BufferUsageFlags::TRANSFER_DST.as_raw() | vk::BufferUsageFlags::TRANSFER_SRC.as_raw(),
);
/// Bytes of the queue buffer (one [`Queue`]: `QueueBlock` in `common.glsl`).
const QUEUE_BYTES: u64 = std::mem::size_of::<Queue>() as u64;
/// Where the tile path's indirect dispatch lies in the queue buffer.
pub const DISPATCH_OFFSET: u64 = std::mem::offset_of!(Queue, dispatch) as u64;
/// Where the shading and background passes' indirect dispatches lie in it.
pub const SHADE_DISPATCH_OFFSET: u64 = std::mem::offset_of!(Queue, shade_dispatch) as u64;
pub const BACKGROUND_DISPATCH_OFFSET: u64 = std::mem::offset_of!(Queue, background_dispatch) as u64;
/// Where the large setup's indirect dispatch lies in it.
pub const LARGE_DISPATCH_OFFSET: u64 = std::mem::offset_of!(Queue, large_dispatch) as u64;
const PRIM_BYTES: u64 = std::mem::size_of::<Prim>() as u64;
const JOB_BYTES: u64 = std::mem::size_of::<Job>() as u64;

/// Buffers and images whose size follows the image extent.
struct ExtentTargets {
    /// Samples along x and y (the image's size times `ssaa`).
    extent: [u32; 2],
    outputs: FrameOutputs,
    ssaa: u32,
    /// Whether the tiles' light lists are sized for the extent (else placeholders).
    culled: bool,
    resolved: Resolved,
    visibility: Buffer,
    coverage: Buffer,
    surface: Buffer,
    /// One per plane, in `PLANES` order.
    planes: Vec<Buffer>,
    tile_light_count: Buffer,
    tile_lights: Buffer,
    /// Per shading segment of the extent, whether the raster hit it; and the segments
    /// pass's lists of them (one word a segment each).
    segment_hits: Buffer,
    segments: Buffer,
    color: Image,
    /// The color image is still `UNDEFINED`: the next frame moves it to `GENERAL`.
    fresh: bool,
}

/// The SSAA resolve pass's outputs, one entry per image pixel (one-word placeholders
/// without SSAA): `rgba8` color in a word, visibility, coverage, surface, the planes.
struct Resolved {
    color: Buffer,
    visibility: Buffer,
    coverage: Buffer,
    surface: Buffer,
    planes: Vec<Buffer>,
}

/// The transform pass's output: clip positions, world positions and normals (16 bytes a
/// vertex each), the last two also as texel buffers for the shading pass.
struct Transformed {
    vertices: u32,
    // The views first: fields drop in order, and a view must not outlive its buffer.
    world_texels: BufferView,
    normal_texels: BufferView,
    clip_texels: BufferView,
    clip: Buffer,
    world: Buffer,
    normal: Buffer,
}

/// The triangles setup leaves to the large setup: an entry (`r32ui`) for every triangle
/// of the scene, so that no frame overflows it.
struct LargeList {
    triangles: u32,
    // The view first: fields drop in order, and the view must not outlive its buffer.
    texels: BufferView,
    _buffer: Buffer,
}

/// What a frame queued for the tile path, read back after it completed.
#[derive(Clone, Copy, Debug)]
pub struct QueueStatus {
    pub prims: u64,
    pub jobs: u64,
    pub wrapped: bool,
    /// Triangles setup listed for the large setup.
    pub large: u64,
    /// Segments the segments pass listed as hit (0 for a shadow map's view).
    pub shaded_segments: u64,
}

pub struct Targets {
    ctx: Arc<Context>,
    /// Targets of shadow-map views: only the visibility (and the raster's own buffers) are
    /// sized for the extent; the color image, light lists and outputs are
    /// placeholders, since nothing of them is read.
    visibility_only: bool,
    extent: Option<ExtentTargets>,
    /// Transformed vertices, and how many they hold.
    xformed: Option<Transformed>,
    large: Option<LargeList>,
    prims: Buffer,
    jobs: Buffer,
    queue: Buffer,
    queue_readback: Buffer,
    /// Whether the set points at the current buffers.
    set_current: bool,
}

impl Targets {
    /// Room for `prims` tile-path primitives and `jobs` jobs to begin with; extent and
    /// scene targets come with the first frame.
    pub fn new(ctx: &Arc<Context>, prims: u64, jobs: u64) -> Result<Self> {
        let queue_usage = STORAGE | TRANSFER | vk::BufferUsageFlags::INDIRECT_BUFFER;
        Ok(Targets {
            ctx: ctx.clone(),
            visibility_only: false,
            extent: None,
            xformed: None,
            large: None,
            prims: prim_buffer(ctx, prims)?,
            jobs: job_buffer(ctx, jobs)?,
            queue: Buffer::new(ctx, "raster queue", QUEUE_BYTES, queue_usage, Memory::GpuOnly)?,
            queue_readback: Buffer::new(
                ctx,
                "raster queue readback",
                QUEUE_BYTES,
                vk::BufferUsageFlags::TRANSFER_DST,
                Memory::Readback,
            )?,
            set_current: false,
        })
    }

    /// Targets for shadow-map views ([`Targets::new`], but see `visibility_only`).
    pub fn for_shadow_maps(ctx: &Arc<Context>, prims: u64, jobs: u64) -> Result<Self> {
        Ok(Targets { visibility_only: true, ..Targets::new(ctx, prims, jobs)? })
    }

    /// The target set must be written again before the next submission (another set of
    /// targets was bound through it meanwhile).
    pub fn invalidate_set(&mut self) {
        self.set_current = false;
    }

    /// Makes sure the targets fit a frame of `extent` for a scene of `vertices` and
    /// `triangles`; reallocates only what does not.
    /// `extent` counts samples: the image's size times `ssaa`.
    /// `culled`: the frame's scene has more lights than the light block holds, so the
    /// culling pass lists each tile's lights (else the lists are placeholders).
    pub fn prepare(
        &mut self,
        extent: [u32; 2],
        vertices: u32,
        triangles: u32,
        outputs: FrameOutputs,
        ssaa: u32,
        culled: bool,
    ) -> Result<()> {
        let ctx = &self.ctx;
        // A shadow map's targets keep their buffers for any map they hold (detail maps
        // change size from view to view): only the visibility grows with the extent.
        if let Some(t) = self
            .extent
            .as_mut()
            .filter(|t| self.visibility_only && t.outputs == outputs && t.ssaa == ssaa && t.culled == culled)
        {
            if t.visibility.size >= extent[0] as u64 * extent[1] as u64 * 8 {
                t.extent = extent;
            }
        }
        if self
            .extent
            .as_ref()
            .is_none_or(|t| t.extent != extent || t.outputs != outputs || t.ssaa != ssaa || t.culled != culled)
        {
            self.extent = None; // free the old ones first
            self.set_current = false;
            let pixels = extent[0] as u64 * extent[1] as u64;
            let slim = self.visibility_only;
            let tiles = if slim || !culled {
                1
            } else {
                extent[0].div_ceil(sc::TILE_SIZE) as u64 * extent[1].div_ceil(sc::TILE_SIZE) as u64
            };
            // Each tile's list: TILE_LIGHTS slots, or as many as one storage buffer holds
            // for every tile (the shaders take the list's length from the buffer's).
            let range = ctx.info().max_storage_buffer_range as u64;
            let slots = (sc::TILE_LIGHTS as u64).min(range / 4 / tiles).max(1);
            let vk_extent = match slim {
                true => vk::Extent2D { width: 1, height: 1 },
                false => vk::Extent2D { width: extent[0], height: extent[1] },
            };
            let usage =
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
            // A shadow map's view is never shaded: its segments are placeholders.
            let segment_words = if slim { 4 } else { 4 * super::passes::segments::total(extent) };
            let per_pixel = |asked: bool, bytes: u64| if asked { pixels * bytes } else { 4 };
            let image = if slim { [1, 1] } else { [extent[0] / ssaa, extent[1] / ssaa] };
            let image_pixels = image[0] as u64 * image[1] as u64;
            let resolved = |asked: bool, bytes: u64| if ssaa > 1 && asked { image_pixels * bytes } else { 8 };
            let buffer = |name: &str, size: u64| Buffer::new(ctx, name, size, STORAGE | TRANSFER, Memory::GpuOnly);
            self.extent = Some(ExtentTargets {
                extent,
                outputs,
                ssaa,
                culled,
                resolved: Resolved {
                    color: buffer("resolved color", resolved(true, 4))?,
                    visibility: buffer("resolved visibility", resolved(true, 8))?,
                    coverage: buffer("resolved coverage counts", resolved(true, 4))?,
                    surface: buffer("resolved eye depth and normals", resolved(outputs.surface, 8))?,
                    planes: PlaneId::all()
                        .map(|id| {
                            let p = id.plane();
                            let bytes = 4 * p.channels as u64;
                            buffer(&format!("resolved {}", p.what), resolved(outputs.planes.contains(id), bytes))
                        })
                        .collect::<Result<_>>()?,
                },
                visibility: Buffer::new(ctx, "visibility", pixels * 8, STORAGE | TRANSFER, Memory::GpuOnly)?,
                coverage: Buffer::new(
                    ctx,
                    "coverage counts",
                    if slim { 4 } else { pixels * 4 },
                    STORAGE | TRANSFER,
                    Memory::GpuOnly,
                )?,
                surface: Buffer::new(
                    ctx,
                    "eye depth and normals",
                    per_pixel(outputs.surface, 8),
                    STORAGE | TRANSFER,
                    Memory::GpuOnly,
                )?,
                planes: PlaneId::all()
                    .map(|id| {
                        let p = id.plane();
                        let asked = outputs.planes.contains(id) || (id == planes::HDR && ssaa > 1);
                        buffer(p.what, per_pixel(asked, 4 * p.channels as u64))
                    })
                    .collect::<Result<_>>()?,
                tile_light_count: Buffer::new(ctx, "tile light counts", tiles * 4, STORAGE, Memory::GpuOnly)?,
                tile_lights: Buffer::new(ctx, "tile light lists", tiles * slots * 4, STORAGE, Memory::GpuOnly)?,
                segment_hits: Buffer::new(ctx, "segments hit", segment_words, STORAGE | TRANSFER, Memory::GpuOnly)?,
                segments: Buffer::new(ctx, "shading segments", segment_words, STORAGE, Memory::GpuOnly)?,
                color: Image::new(ctx, "color", vk_extent, vk::Format::R8G8B8A8_UINT, usage)?,
                fresh: true,
            });
        }
        if self.xformed.as_ref().is_none_or(|t| t.vertices < vertices) {
            self.xformed = None;
            self.set_current = false;
            let size = vertices.max(1) as u64 * 16; // at least one texel for the views
            let texels = STORAGE | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
            let rgba32f = vk::Format::R32G32B32A32_SFLOAT;
            let world = Buffer::new(ctx, "world positions", size, texels, Memory::GpuOnly)?;
            let normal = Buffer::new(ctx, "world normals", size, texels, Memory::GpuOnly)?;
            let clip = Buffer::new(ctx, "clip positions", size, texels, Memory::GpuOnly)?;
            self.xformed = Some(Transformed {
                vertices,
                clip_texels: clip.texel_view(rgba32f, 16, "clip positions as texels")?,
                clip,
                world_texels: world.texel_view(rgba32f, 16, "world positions as texels")?,
                normal_texels: normal.texel_view(rgba32f, 16, "world normals as texels")?,
                world,
                normal,
            });
        }
        if self.large.as_ref().is_none_or(|l| l.triangles < triangles) {
            self.large = None;
            self.set_current = false;
            let usage = vk::BufferUsageFlags::STORAGE_TEXEL_BUFFER;
            let buffer =
                Buffer::new(ctx, "triangles for the large setup", triangles.max(1) as u64 * 4, usage, Memory::GpuOnly)?;
            let texels = buffer.texel_view(vk::Format::R32_UINT, 4, "triangles for the large setup as texels")?;
            self.large = Some(LargeList { triangles, texels, _buffer: buffer });
        }
        Ok(())
    }

    /// Grows the tile path's buffers to hold what `status` queued, with a quarter more for
    /// the views that follow.
    pub fn grow(&mut self, status: &QueueStatus) -> Result<()> {
        let limit = self.ctx.info().max_storage_buffer_range as u64;
        let room = |needed: u64, each: u64, what: &str| -> Result<u64> {
            if needed * each > limit {
                return Err(Error::TooLarge(format!(
                    "the tile path needs {needed} {what} ({} bytes), more than this device binds as one storage \
                     buffer ({limit} bytes); render fewer large triangles or a smaller image",
                    needed * each
                )));
            }
            Ok((needed + needed / 4).min(limit / each))
        };
        // From here on the set must be rewritten, whether or not the allocations succeed.
        self.set_current = false;
        if status.prims > self.prim_capacity() {
            let n = room(status.prims, PRIM_BYTES, "primitives")?;
            self.prims = prim_buffer(&self.ctx, 0)?;
            self.prims = prim_buffer(&self.ctx, n)?;
        }
        if status.jobs > self.job_capacity() {
            let n = room(status.jobs, JOB_BYTES, "jobs")?;
            self.jobs = job_buffer(&self.ctx, 0)?;
            self.jobs = job_buffer(&self.ctx, n)?;
        }
        Ok(())
    }

    /// Entries the buffers hold (the shaders see the same numbers as the buffers' lengths).
    pub fn prim_capacity(&self) -> u64 {
        self.prims.size / PRIM_BYTES
    }

    pub fn job_capacity(&self) -> u64 {
        self.jobs.size / JOB_BYTES
    }

    pub fn fits(&self, status: &QueueStatus) -> bool {
        !status.wrapped && status.prims <= self.prim_capacity() && status.jobs <= self.job_capacity()
    }

    /// Points the target set at the current buffers, if any were reallocated.
    pub fn write_set(&mut self, set: vk::DescriptorSet) -> Result<()> {
        if self.set_current {
            return Ok(());
        }
        let (Some(e), Some(x), Some(large)) = (&self.extent, &self.xformed, &self.large) else {
            return Err(Error::Internal("targets written before they were prepared".into()));
        };
        let buffer = Resource::Buffer;
        let mut resources = vec![
            (sc::B_CLIP, buffer(&x.clip)),
            (sc::B_WORLD, buffer(&x.world)),
            (sc::B_NORMAL, buffer(&x.normal)),
            (sc::B_WORLD_TEXELS, Resource::Texels(&x.world_texels)),
            (sc::B_NORMAL_TEXELS, Resource::Texels(&x.normal_texels)),
            (sc::B_CLIP_TEXELS, Resource::Texels(&x.clip_texels)),
            (sc::B_LARGE_TRIANGLES, Resource::Texels(&large.texels)),
            (sc::B_TILE_LIGHT_COUNT, buffer(&e.tile_light_count)),
            (sc::B_TILE_LIGHTS, buffer(&e.tile_lights)),
            (sc::B_SEGMENT_HITS, buffer(&e.segment_hits)),
            (sc::B_SEGMENTS, buffer(&e.segments)),
            (sc::B_PRIMS, buffer(&self.prims)),
            (sc::B_JOBS, buffer(&self.jobs)),
            (sc::B_QUEUE, buffer(&self.queue)),
            (sc::B_VISIBILITY, buffer(&e.visibility)),
            (sc::B_COVERAGE, buffer(&e.coverage)),
            (sc::B_COLOR, Resource::Image(&e.color)),
            (sc::B_SURFACE, buffer(&e.surface)),
            (sc::B_RESOLVED_COLOR, buffer(&e.resolved.color)),
            (sc::B_RESOLVED_VISIBILITY, buffer(&e.resolved.visibility)),
            (sc::B_RESOLVED_COVERAGE, buffer(&e.resolved.coverage)),
            (sc::B_RESOLVED_SURFACE, buffer(&e.resolved.surface)),
        ];
        for (id, (samples, resolved)) in PlaneId::all().zip(e.planes.iter().zip(&e.resolved.planes)) {
            resources.push((id.binding(), buffer(samples)));
            resources.push((id.resolved_binding(), buffer(resolved)));
        }
        write_set(&self.ctx, set, &bindings::TARGETS, &resources)?;
        self.set_current = true;
        Ok(())
    }

    fn extent_targets(&self) -> Result<&ExtentTargets> {
        self.extent.as_ref().ok_or_else(|| Error::Internal("targets not prepared".into()))
    }

    /// Records what comes before the first pass: a new color image into `GENERAL`, the
    /// visibility cleared to "nothing hit", coverage (when counted) and the queue to zero;
    /// for a frame (`background`: the color of a pixel where nothing is hit), the color
    /// image cleared to it and no segment hit.
    pub fn record_clear(&self, rec: &Recorder, count_coverage: bool, background: Option<[u32; 4]>) -> Result<()> {
        let e = self.extent_targets()?;
        if e.fresh {
            let layouts = (vk::ImageLayout::UNDEFINED, vk::ImageLayout::GENERAL);
            rec.transition(&e.color, layouts, commands::NOTHING, commands::CLEAR_AND_COMPUTE);
        }
        if let Some(background) = background {
            rec.clear_image(&e.color, vk::ImageLayout::GENERAL, background);
            rec.fill(&e.segment_hits, 0);
        }
        rec.fill(&e.visibility, u32::MAX);
        if count_coverage {
            rec.fill(&e.coverage, 0);
        }
        rec.fill(&self.queue, 0);
        rec.barrier(commands::TRANSFER_WRITE, commands::COMPUTE_AND_INDIRECT);
        Ok(())
    }

    /// The buffer holding the tile path's indirect dispatch, at [`DISPATCH_OFFSET`].
    pub fn queue(&self) -> &Buffer {
        &self.queue
    }

    /// The frame's submission has completed: a new color image is in `GENERAL` now.
    pub fn submitted(&mut self) {
        if let Some(e) = self.extent.as_mut() {
            e.fresh = false;
        }
    }

    /// Records the copies of the color image, the visibility, the coverage counts (zeros
    /// when not counted), the surface and the planes when asked for into `readback`, and
    /// of the queue into host memory.
    /// With SSAA the image comes from the resolve pass's buffers, else from the passes' own.
    pub fn record_readback(&self, rec: &Recorder, count_coverage: bool, readback: &Readback) -> Result<()> {
        let e = self.extent_targets()?;
        let (general, transfer) = (vk::ImageLayout::GENERAL, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        rec.transition(&e.color, (general, transfer), commands::COMPUTE_WRITE, commands::TRANSFER_READ);
        rec.barrier(commands::COMPUTE_WRITE, commands::TRANSFER_READ);
        let r = &e.resolved;
        let ssaa = e.ssaa > 1;
        let copy = |from: &Buffer, to: &Buffer| rec.copy_buffer(from, to, to.size);
        if ssaa {
            copy(&r.color, &readback.color);
        } else {
            rec.copy_image_to_buffer(&e.color, transfer, &readback.color);
        }
        copy(if ssaa { &r.visibility } else { &e.visibility }, &readback.visibility);
        match (&readback.coverage, count_coverage) {
            (Some(coverage), true) => copy(if ssaa { &r.coverage } else { &e.coverage }, coverage),
            (Some(coverage), false) => rec.fill(coverage, 0),
            _ => {}
        }
        if let Some(surface) = &readback.surface {
            copy(if ssaa { &r.surface } else { &e.surface }, surface);
        }
        for ((samples, resolved), dst) in e.planes.iter().zip(&r.planes).zip(&readback.planes) {
            if let Some(dst) = dst {
                copy(if ssaa { resolved } else { samples }, dst);
            }
        }
        self.record_queue_copy(rec);
        // Back to GENERAL for the next frame's clear and shading.
        rec.transition(&e.color, (transfer, general), commands::TRANSFER_READ, commands::CLEAR_AND_COMPUTE);
        rec.barrier(commands::TRANSFER_WRITE, commands::HOST_READ);
        Ok(())
    }

    /// Records the copy of the queue into host memory (`status` reads its counters),
    /// between the caller's barriers: compute writes before it, the host read after.
    pub fn record_queue_copy(&self, rec: &Recorder) {
        rec.copy_buffer(&self.queue, &self.queue_readback, QUEUE_BYTES);
    }

    /// What the frame queued for the tile path, once it has completed.
    pub fn status(&self) -> Result<QueueStatus> {
        let [queue] = self.queue_readback.read::<Queue>(1)?[..] else {
            return Err(Error::Internal("the queue readback holds one queue".into()));
        };
        let listed = self.large.as_ref().map_or(0, |l| l.triangles);
        if queue.large_count > listed.max(1) {
            return Err(Error::Internal(format!(
                "setup listed {} triangles for the large setup, more than its list holds ({listed})",
                queue.large_count
            )));
        }
        Ok(QueueStatus {
            prims: queue.prim_count as u64,
            jobs: queue.job_count as u64,
            wrapped: queue.wrapped != 0,
            large: queue.large_count as u64,
            shaded_segments: queue.hit_segments as u64,
        })
    }
}

fn prim_buffer(ctx: &Arc<Context>, n: u64) -> Result<Buffer> {
    Buffer::new(ctx, "tile-path primitives", n * PRIM_BYTES, STORAGE, Memory::GpuOnly)
}

fn job_buffer(ctx: &Arc<Context>, n: u64) -> Result<Buffer> {
    Buffer::new(ctx, "tile-path jobs", n * JOB_BYTES, STORAGE, Memory::GpuOnly)
}
