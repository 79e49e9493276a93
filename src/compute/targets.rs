//! The compute path's targets: the images and intermediate buffers its passes hand each
//! other, and the target descriptor set (`bindings::TARGETS`) that points at them.
//!
//! They live across frames. Each group is reallocated only when it no longer fits:
//! - per extent: the tile-list bookkeeping (one word per tile, three arrays), the
//!   visibility and color images and their readback buffers;
//! - per scene size: transformed vertices and primitives, grown to the largest scene
//!   rendered so far;
//! - per binning load: the tile-list entries, grown when a frame bins more
//!   (triangle, tile) pairs than they hold (the frame is then rendered again).
//!
//! Any reallocation rewrites the target set; in the steady state nothing is created.

use std::sync::Arc;

use ash::vk;

use crate::bindings;
use crate::error::{Error, Result};
use crate::gpu_scene::Readback;
use crate::layout::{Prim, XformedVertex};
use crate::shader_constants as sc;
use crate::vulkan::commands::{self, Recorder};
use crate::vulkan::{write_set, Buffer, Context, Image, Memory, Resource};

const STORAGE: vk::BufferUsageFlags = vk::BufferUsageFlags::STORAGE_BUFFER;

/// Images and buffers whose size follows the image extent.
struct ExtentTargets {
    extent: [u32; 2],
    list_len: Buffer,
    list_start: Buffer,
    list_cursor: Buffer,
    visibility: Image,
    color: Image,
    readback: Readback,
    /// The images are still `UNDEFINED`: the next frame moves them to `GENERAL`.
    fresh: bool,
}

/// Buffers whose size follows the scene: transformed vertices and primitives.
struct SceneTargets {
    vertices: u32,
    triangles: u32,
    xformed: Buffer,
    prims: Buffer,
}

pub struct Targets {
    ctx: Arc<Context>,
    extent: Option<ExtentTargets>,
    scene: Option<SceneTargets>,
    list_entries: Buffer,
    list_capacity: u64,
    binning: Buffer,
    binning_readback: Buffer,
    /// Whether the set points at the current buffers.
    set_current: bool,
}

impl Targets {
    /// Room for `list_capacity` tile-list entries to begin with; extent and scene targets
    /// come with the first frame.
    pub fn new(ctx: &Arc<Context>, list_capacity: u64) -> Result<Self> {
        let transfer = vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC;
        let list_entries = list_buffer(ctx, list_capacity)?;
        Ok(Targets {
            ctx: ctx.clone(),
            extent: None,
            scene: None,
            list_capacity: list_entries.size / 4,
            list_entries,
            binning: Buffer::new(ctx, "binning status", 8, STORAGE | transfer, Memory::GpuOnly)?,
            binning_readback: Buffer::new(
                ctx,
                "binning readback",
                8,
                vk::BufferUsageFlags::TRANSFER_DST,
                Memory::Readback,
            )?,
            set_current: false,
        })
    }

    /// Makes sure the targets fit a frame of `extent` for a scene of this size; reallocates
    /// only what does not.
    pub fn prepare(&mut self, extent: [u32; 2], vertices: u32, triangles: u32) -> Result<()> {
        let ctx = &self.ctx;
        if self.extent.as_ref().is_none_or(|t| t.extent != extent) {
            self.extent = None; // free the old ones first
            let tiles = (extent[0].div_ceil(sc::TILE_SIZE) as u64) * (extent[1].div_ceil(sc::TILE_SIZE) as u64);
            let gpu = |name: &str, usage| Buffer::new(ctx, name, tiles * 4, usage, Memory::GpuOnly);
            let vk_extent = vk::Extent2D { width: extent[0], height: extent[1] };
            let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
            self.extent = Some(ExtentTargets {
                extent,
                list_len: gpu("tile list lengths", STORAGE | vk::BufferUsageFlags::TRANSFER_DST)?,
                list_start: gpu("tile list starts", STORAGE)?,
                list_cursor: gpu("tile list cursors", STORAGE)?,
                visibility: Image::new(ctx, "visibility", vk_extent, vk::Format::R32G32B32A32_UINT, usage)?,
                color: Image::new(ctx, "color", vk_extent, vk::Format::R8G8B8A8_UINT, usage)?,
                readback: Readback::new(ctx, extent[0], extent[1])?,
                fresh: true,
            });
            self.set_current = false;
        }
        if self.scene.as_ref().is_none_or(|t| t.vertices < vertices || t.triangles < triangles) {
            let (v, t) = self.scene.as_ref().map_or((0, 0), |s| (s.vertices, s.triangles));
            let (vertices, triangles) = (vertices.max(v), triangles.max(t));
            self.scene = None;
            let size = |n: u32, each: usize| n as u64 * each as u64;
            self.scene = Some(SceneTargets {
                vertices,
                triangles,
                xformed: Buffer::new(
                    ctx,
                    "transformed vertices",
                    size(vertices, std::mem::size_of::<XformedVertex>()),
                    STORAGE,
                    Memory::GpuOnly,
                )?,
                prims: Buffer::new(
                    ctx,
                    "primitives",
                    size(triangles, std::mem::size_of::<Prim>()),
                    STORAGE,
                    Memory::GpuOnly,
                )?,
            });
            self.set_current = false;
        }
        Ok(())
    }

    /// Grows the tile lists to hold at least `entries`, with a quarter more for the
    /// views that follow.
    pub fn grow_lists(&mut self, entries: u64) -> Result<()> {
        let limit = self.ctx.info().max_storage_buffer_range as u64 / 4;
        if entries > limit {
            return Err(Error::TooLarge(format!(
                "the tile lists need {entries} entries, more than this device binds as one storage buffer \
                 ({limit} entries); render a smaller image or fewer large triangles"
            )));
        }
        let capacity = (entries + entries / 4).clamp(entries, limit);
        // Free the old lists before allocating the new ones. From here on the set must be
        // rewritten, whether or not the allocation succeeds.
        self.set_current = false;
        self.list_entries = list_buffer(&self.ctx, 0)?;
        self.list_capacity = self.list_entries.size / 4;
        self.list_entries = list_buffer(&self.ctx, capacity)?;
        self.list_capacity = self.list_entries.size / 4;
        Ok(())
    }

    /// Entries the tile lists hold (the shaders see the same number as the buffer's length).
    pub fn list_capacity(&self) -> u64 {
        self.list_capacity
    }

    /// Points the target set at the current buffers, if any were reallocated.
    pub fn write_set(&mut self, set: vk::DescriptorSet) -> Result<()> {
        if self.set_current {
            return Ok(());
        }
        let (Some(e), Some(s)) = (&self.extent, &self.scene) else {
            return Err(Error::Internal("targets written before they were prepared".into()));
        };
        let buffer = Resource::Buffer;
        write_set(
            &self.ctx,
            set,
            &bindings::TARGETS,
            &[
                (sc::B_XFORMED, buffer(&s.xformed)),
                (sc::B_PRIMS, buffer(&s.prims)),
                (sc::B_LIST_LEN, buffer(&e.list_len)),
                (sc::B_LIST_START, buffer(&e.list_start)),
                (sc::B_LIST_CURSOR, buffer(&e.list_cursor)),
                (sc::B_LIST_ENTRIES, buffer(&self.list_entries)),
                (sc::B_BINNING, buffer(&self.binning)),
                (sc::B_VISIBILITY, Resource::Image(&e.visibility)),
                (sc::B_COLOR, Resource::Image(&e.color)),
            ],
        )?;
        self.set_current = true;
        Ok(())
    }

    /// Records what comes before the first pass: new images into `GENERAL`, the tile-list
    /// lengths and the binning status cleared.
    pub fn record_clear(&self, rec: &Recorder) -> Result<()> {
        let e = self.extent.as_ref().ok_or_else(|| Error::Internal("targets not prepared".into()))?;
        if e.fresh {
            for image in [&e.visibility, &e.color] {
                let layouts = (vk::ImageLayout::UNDEFINED, vk::ImageLayout::GENERAL);
                rec.transition(image, layouts, commands::NOTHING, commands::COMPUTE_READ_WRITE);
            }
        }
        rec.fill(&e.list_len, 0);
        rec.fill(&self.binning, 0);
        rec.barrier(commands::TRANSFER_WRITE, commands::COMPUTE_ANY);
        Ok(())
    }

    /// The frame's submission has completed: new images are in `GENERAL` now.
    pub fn submitted(&mut self) {
        if let Some(e) = self.extent.as_mut() {
            e.fresh = false;
        }
    }

    /// Records the copies of both images and the binning status into host memory.
    pub fn record_readback(&self, rec: &Recorder) -> Result<()> {
        let e = self.extent.as_ref().ok_or_else(|| Error::Internal("targets not prepared".into()))?;
        let (general, transfer) = (vk::ImageLayout::GENERAL, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        for image in [&e.visibility, &e.color] {
            rec.transition(image, (general, transfer), commands::COMPUTE_WRITE, commands::TRANSFER_READ);
        }
        rec.barrier(commands::COMPUTE_WRITE, commands::TRANSFER_READ);
        rec.copy_image_to_buffer(&e.visibility, transfer, &e.readback.visibility);
        rec.copy_image_to_buffer(&e.color, transfer, &e.readback.color);
        rec.copy_buffer(&self.binning, &self.binning_readback, 8);
        // Back to GENERAL for the next frame's passes.
        for image in [&e.visibility, &e.color] {
            rec.transition(image, (transfer, general), commands::TRANSFER_READ, commands::COMPUTE_READ_WRITE);
        }
        rec.barrier(commands::TRANSFER_WRITE, commands::HOST_READ);
        Ok(())
    }

    /// (entries binned, whether that count wrapped), once the frame has completed.
    pub fn binning(&self) -> Result<(u64, bool)> {
        let [entries, wrapped] = self.binning_readback.read::<u32>(2)?[..] else {
            return Err(Error::Internal("binning status is two words".into()));
        };
        Ok((entries as u64, wrapped != 0))
    }

    pub fn readback(&self) -> Result<&Readback> {
        self.extent.as_ref().map(|e| &e.readback).ok_or_else(|| Error::Internal("targets not prepared".into()))
    }
}

fn list_buffer(ctx: &Arc<Context>, entries: u64) -> Result<Buffer> {
    Buffer::new(ctx, "tile list entries", entries * 4, STORAGE, Memory::GpuOnly)
}
