//! The Vulkan context: loader, instance, the chosen device, one compute queue, and the
//! memory allocator.
//!
//! Headless: no surface extension is asked for. Devices are ranked discrete, integrated,
//! virtual, then CPU (lavapipe); `DeviceSelector` overrides the choice by index or name.
//!
//! Teardown order, in `Drop`: wait for the device to go idle, drop the allocator (every
//! buffer and image holds an `Arc<Context>`, so all of them are gone by then), destroy
//! the device, the debug messenger, and last the instance.

use std::ffi::{c_char, CStr};
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use super::debug::{self, MessageLog, Namer};
use crate::error::{Error, Result, Setting, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Which device to use, when the automatic choice is not wanted.
#[derive(Clone, Debug, PartialEq)]
pub enum DeviceSelector {
    /// Position in the list `tilelight info` prints.
    Index(usize),
    /// A case-insensitive substring of the device name.
    Name(String),
}

impl std::str::FromStr for DeviceSelector {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(match s.parse::<usize>() {
            Ok(i) => DeviceSelector::Index(i),
            Err(_) => DeviceSelector::Name(s.to_string()),
        })
    }
}

/// llvmpipe's loop limiter (`LP_MAX_TGSI_LOOP_ITERATIONS`): one counter per invocation,
/// decremented at every loop back edge; at zero every loop exits.
pub const LLVMPIPE_LOOP_LIMIT: u32 = 65_535;

#[derive(Clone, Debug, Default)]
pub struct ContextDesc {
    /// Enable VK_LAYER_KHRONOS_validation and record its messages.
    pub validation: bool,
    pub device: Option<DeviceSelector>,
}

/// What `tilelight info` shows of a device, and why it can or cannot be used.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub index: usize,
    pub name: String,
    pub kind: vk::PhysicalDeviceType,
    pub api_version: u32,
    pub driver: String,
    /// The PCI vendor id (`vendorID`: 0x10DE NVIDIA, 0x1002 AMD, 0x8086 Intel, or a
    /// Khronos id such as 0x10005 for Mesa's software devices).
    pub vendor_id: u32,
    /// The vendor's id of the device (`deviceID`).
    pub device_id: u32,
    /// The driver's version as the driver packs it (`driverVersion`): each vendor packs
    /// it its own way.
    pub driver_version: u32,
    /// Which driver this is (`VkPhysicalDeviceDriverProperties::driverID`).
    pub driver_id: vk::DriverId,
    /// The driver's name (`driverName`, e.g. `llvmpipe`, `radv`, `NVIDIA`).
    pub driver_name: String,
    /// The driver's own description of its version (`driverInfo`, e.g. `Mesa 22.3.6 (LLVM
    /// 15.0.6)`).
    pub driver_info: String,
    /// Why the device cannot run tilelight, if it cannot.
    pub unusable: Option<String>,
    pub compute_queue_family: Option<u32>,
    /// Whether that queue family also does graphics (needed by the pipeline backend).
    pub graphics: bool,
    pub timestamp_period_ns: f32,
    pub timestamps: bool,
    /// Bits of a timestamp that count, on the chosen queue family.
    pub timestamp_bits: u32,
    pub max_workgroup_count: [u32; 3],
    pub max_storage_buffer_range: u32,
    /// Invocations per subgroup, and whether compute shaders may shuffle within one.
    pub subgroup_size: u32,
    pub subgroup_shuffle: bool,
    /// Whether a compute pipeline may require full subgroups (`computeFullSubgroups` of
    /// `VK_EXT_subgroup_size_control`, core in Vulkan 1.3): then every subgroup of a
    /// workgroup whose size is a multiple of the subgroup size has all its invocations.
    /// The context enables it where the device has it.
    pub full_subgroups: bool,
    /// Texels a texel-buffer view may address (the shading pass reads through such views).
    pub max_texel_buffer_elements: u32,
    pub max_image_dimension_2d: u32,
    /// The largest framebuffer (and viewport) the graphics pipeline can render.
    pub max_framebuffer: [u32; 2],
    /// Loop iterations one shader invocation may run in all, where the driver silently
    /// stops loops beyond a count: llvmpipe (lavapipe) ends every loop of an invocation
    /// once 65 535 back edges have been taken, nested or not. `None`: no such limit.
    pub loop_iteration_limit: Option<u32>,
    /// The largest single memory allocation (`maxMemoryAllocationSize`).
    pub max_allocation_size: u64,
    /// The size of the device's largest memory heap.
    pub largest_heap: u64,
}

impl DeviceInfo {
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
            vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
            vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
            vk::PhysicalDeviceType::CPU => "CPU",
            _ => "other",
        }
    }

    pub fn api_version_string(&self) -> String {
        let v = self.api_version;
        format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
    }

    fn rank(&self) -> u32 {
        match self.kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 3,
            _ => 4,
        }
    }
}

/// The device, behind methods. Its raw handles are visible only inside `vulkan/`, so
/// every object the rest of tilelight gets is made (and counted, and named) here.
pub struct Context {
    #[allow(dead_code)] // keeps the loader library loaded for as long as the instance lives
    entry: ash::Entry,
    pub(super) instance: ash::Instance,
    debug_utils: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Boxed so the messenger's user-data pointer stays valid.
    messages: Box<MessageLog>,
    pub(super) physical_device: vk::PhysicalDevice,
    info: DeviceInfo,
    pub(super) device: ash::Device,
    queue: vk::Queue,
    pub(super) queue_family: u32,
    namer: Namer,
    /// Held around every queue submission: Vulkan requires queue access to be
    /// externally synchronized, and renderers may be shared between threads.
    queue_lock: Mutex<()>,
    /// Vulkan objects created through this context, and memory allocations made.
    objects_created: AtomicU64,
    allocations_made: AtomicU64,
    /// Bytes of device memory held by live allocations made through this context.
    bytes_in_use: AtomicU64,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// How long a frame's fence is waited for, in nanoseconds.
    frame_timeout_ns: AtomicU64,
    /// The fence of a submission whose wait timed out: its work may still run, so
    /// nothing may be reused or destroyed before it signals ([`Context::settle`]).
    pending: Mutex<Option<vk::Fence>>,
    /// Set when the device was lost, or a pending submission never finished: the device
    /// may still use everything, so nothing is destroyed from then on (it is leaked).
    lost: AtomicBool,
    /// Set by [`Context::inject_device_lost`]: the next frame's fence wait reports
    /// `VK_ERROR_DEVICE_LOST`.
    inject_lost: AtomicBool,
}

/// How long a frame may take before it is an error, unless set otherwise
/// ([`Context::set_frame_timeout`]): ten minutes, well above any frame the benchmark
/// suite takes on lavapipe (the slowest, 1 024 lights on the pipeline backend, ~2 min).
pub const DEFAULT_FRAME_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(600);

fn load_entry() -> Result<ash::Entry> {
    // SAFETY: loading the system's Vulkan loader; nothing else is loaded under that name.
    unsafe { ash::Entry::load() }.map_err(|e| Error::NoLoader(e.to_string()))
}

fn has_layer(entry: &ash::Entry, layer: &CStr) -> bool {
    unsafe { entry.enumerate_instance_layer_properties() }
        .unwrap_or_default()
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(layer))
}

fn has_instance_extension(entry: &ash::Entry, layer: Option<&CStr>, ext: &CStr) -> bool {
    unsafe { entry.enumerate_instance_extension_properties(layer) }
        .unwrap_or_default()
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(ext))
}

fn create_instance(entry: &ash::Entry, validation: bool, messages: &MessageLog) -> Result<(ash::Instance, bool)> {
    if validation && !has_layer(entry, VALIDATION_LAYER) {
        return Err(Error::NoValidationLayer);
    }
    let layer = validation.then_some(VALIDATION_LAYER);
    let debug_utils = has_instance_extension(entry, None, ash::ext::debug_utils::NAME)
        || layer.is_some_and(|l| has_instance_extension(entry, Some(l), ash::ext::debug_utils::NAME));
    let portability = has_instance_extension(entry, None, ash::khr::portability_enumeration::NAME);

    let mut extensions: Vec<*const c_char> = Vec::new();
    if debug_utils {
        extensions.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    // The layer's own extension, through which synchronization validation is turned on.
    let validation_features =
        layer.is_some_and(|l| has_instance_extension(entry, Some(l), ash::ext::validation_features::NAME));
    if validation_features {
        extensions.push(ash::ext::validation_features::NAME.as_ptr());
    }
    let mut flags = vk::InstanceCreateFlags::empty();
    if portability {
        extensions.push(ash::khr::portability_enumeration::NAME.as_ptr());
        flags |= vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR;
    }
    let layers: Vec<*const c_char> = layer.iter().map(|l| l.as_ptr()).collect();
    let app = vk::ApplicationInfo::default()
        .application_name(c"tilelight")
        .engine_name(c"tilelight")
        .api_version(vk::API_VERSION_1_2);
    let mut messenger = debug::messenger_info(messages);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&extensions)
        .flags(flags);
    if debug_utils {
        // Also catch what instance creation and destruction report.
        info = info.push_next(&mut messenger);
    }
    // With validation, also check synchronization: a missing barrier is a message too.
    let sync = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync);
    if validation_features {
        info = info.push_next(&mut features);
    }
    let instance = match unsafe { entry.create_instance(&info, None) } {
        Ok(instance) => instance,
        Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => return Err(no_device_error()),
        Err(result) => return Err(Error::Vulkan { call: "vkCreateInstance", result }),
    };
    Ok((instance, debug_utils))
}

/// `VK_EXT_subgroup_size_control`: compute pipelines that require full subgroups.
const SUBGROUP_SIZE_CONTROL: &std::ffi::CStr = c"VK_EXT_subgroup_size_control";

/// Whether device `pd` offers the device extension `name`.
fn has_extension(instance: &ash::Instance, pd: vk::PhysicalDevice, name: &std::ffi::CStr) -> bool {
    let extensions = unsafe { instance.enumerate_device_extension_properties(pd) }.unwrap_or_default();
    extensions.iter().any(|e| e.extension_name_as_c_str() == Ok(name))
}

fn describe(instance: &ash::Instance, index: usize, pd: vk::PhysicalDevice) -> DeviceInfo {
    let props = unsafe { instance.get_physical_device_properties(pd) };
    let mut driver_props = vk::PhysicalDeviceDriverProperties::default();
    let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
    let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default()
        .push_next(&mut driver_props)
        .push_next(&mut subgroup)
        .push_next(&mut maintenance3);
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let driver = driver_props.driver_info_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let driver_name = driver_props.driver_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let features = unsafe { instance.get_physical_device_features(pd) };
    let mut features12 = vk::PhysicalDeviceVulkan12Features::default();
    let size_control = has_extension(instance, pd, SUBGROUP_SIZE_CONTROL);
    let mut size_control_features = vk::PhysicalDeviceSubgroupSizeControlFeatures::default();
    if props.api_version >= vk::API_VERSION_1_2 {
        let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut features12);
        if size_control {
            features2 = features2.push_next(&mut size_control_features);
        }
        unsafe { instance.get_physical_device_features2(pd, &mut features2) };
    }
    let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    // Prefer a family that does graphics too (the pipeline backend needs it; every
    // device with graphics has one), else any compute family.
    let compute = |f: &vk::QueueFamilyProperties| f.queue_flags.contains(vk::QueueFlags::COMPUTE);
    let family = families
        .iter()
        .position(|f| compute(f) && f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .or_else(|| families.iter().position(compute));
    let mut unusable = None;
    if props.api_version < vk::API_VERSION_1_2 {
        unusable = Some("needs Vulkan 1.2".to_string());
    } else if family.is_none() {
        unusable = Some("has no compute queue".to_string());
    } else if features.shader_int64 == vk::FALSE {
        unusable = Some("lacks shaderInt64 (64-bit integer edge functions)".to_string());
    } else if features12.shader_buffer_int64_atomics == vk::FALSE {
        unusable = Some("lacks shaderBufferInt64Atomics (the raster's 64-bit atomic minimum)".to_string());
    }
    let timestamps =
        family.is_some_and(|f| families[f].timestamp_valid_bits > 0) && props.limits.timestamp_period > 0.0;
    DeviceInfo {
        index,
        name: props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        kind: props.device_type,
        api_version: props.api_version,
        driver: format!("{driver_name} {driver}").trim().to_string(),
        vendor_id: props.vendor_id,
        device_id: props.device_id,
        driver_version: props.driver_version,
        driver_id: driver_props.driver_id,
        driver_name: driver_name.clone(),
        driver_info: driver.clone(),
        unusable,
        compute_queue_family: family.map(|f| f as u32),
        graphics: family.is_some_and(|f| families[f].queue_flags.contains(vk::QueueFlags::GRAPHICS)),
        timestamp_period_ns: props.limits.timestamp_period,
        timestamps,
        timestamp_bits: family.map(|f| families[f].timestamp_valid_bits).unwrap_or(0),
        max_workgroup_count: props.limits.max_compute_work_group_count,
        max_storage_buffer_range: props.limits.max_storage_buffer_range,
        max_image_dimension_2d: props.limits.max_image_dimension2_d,
        max_allocation_size: maintenance3.max_memory_allocation_size,
        largest_heap: {
            let memory = unsafe { instance.get_physical_device_memory_properties(pd) };
            memory.memory_heaps[..memory.memory_heap_count as usize].iter().map(|h| h.size).max().unwrap_or(0)
        },
        loop_iteration_limit: (driver_props.driver_id == vk::DriverId::MESA_LLVMPIPE).then_some(LLVMPIPE_LOOP_LIMIT),
        max_texel_buffer_elements: props.limits.max_texel_buffer_elements,
        subgroup_size: subgroup.subgroup_size,
        subgroup_shuffle: subgroup.supported_stages.contains(vk::ShaderStageFlags::COMPUTE)
            && subgroup.supported_operations.contains(vk::SubgroupFeatureFlags::SHUFFLE),
        full_subgroups: size_control && size_control_features.compute_full_subgroups == vk::TRUE,
        max_framebuffer: [
            props.limits.max_framebuffer_width.min(props.limits.max_viewport_dimensions[0]),
            props.limits.max_framebuffer_height.min(props.limits.max_viewport_dimensions[1]),
        ],
    }
}

/// Every device the loader reports, in loader order, and the index of the one that
/// `selector` (or the automatic ranking) picks.
pub fn enumerate_devices(selector: Option<&DeviceSelector>) -> Result<(Vec<DeviceInfo>, Result<usize>)> {
    let entry = load_entry()?;
    let messages = MessageLog::default();
    let (instance, _) = create_instance(&entry, false, &messages)?;
    let devices = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices");
    let infos: Vec<DeviceInfo> =
        devices.map(|d| d.iter().enumerate().map(|(i, &pd)| describe(&instance, i, pd)).collect()).unwrap_or_default();
    unsafe { instance.destroy_instance(None) };
    let pick = pick(&infos, selector);
    Ok((infos, pick))
}

fn pick(infos: &[DeviceInfo], selector: Option<&DeviceSelector>) -> Result<usize> {
    if infos.is_empty() {
        return Err(no_device_error());
    }
    let list = || {
        infos.iter().map(|d| format!("  {}: {} ({})", d.index, d.name, d.kind_name())).collect::<Vec<_>>().join("\n")
    };
    let chosen = match selector {
        Some(DeviceSelector::Index(i)) => infos.get(*i).ok_or_else(|| {
            Error::NoDevice(format!("device {i} ({}): no such device; the devices are:\n{}", Setting::Device, list()))
        })?,
        Some(DeviceSelector::Name(name)) => {
            let lower = name.to_lowercase();
            infos.iter().find(|d| d.name.to_lowercase().contains(&lower)).ok_or_else(|| {
                Error::NoDevice(format!(
                    "device {name:?} ({}): no device name contains it; the devices are:\n{}",
                    Setting::Device,
                    list()
                ))
            })?
        }
        None => infos
            .iter()
            .filter(|d| d.unusable.is_none())
            .min_by_key(|d| (d.rank(), d.index))
            .ok_or_else(|| Error::NoDevice(format!("no usable Vulkan device:\n{}", unusable_list(infos))))?,
    };
    if let Some(why) = &chosen.unusable {
        return Err(Error::NoDevice(format!("device {} ({}) {why}", chosen.index, chosen.name)));
    }
    Ok(chosen.index)
}

fn no_device_error() -> Error {
    Error::NoDevice(
        "no Vulkan driver or device found: install one, e.g. `apt-get install mesa-vulkan-drivers` \
         for lavapipe (Vulkan on the CPU), or run scripts/setup.sh"
            .to_string(),
    )
}

fn unusable_list(infos: &[DeviceInfo]) -> String {
    infos
        .iter()
        .map(|d| format!("  {}: {}: {}", d.index, d.name, d.unusable.as_deref().unwrap_or("usable")))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Context {
    pub fn new(desc: &ContextDesc) -> Result<Self> {
        let entry = load_entry()?;
        let messages = Box::new(MessageLog::default());
        let (instance, debug_utils) = create_instance(&entry, desc.validation, &messages)?;
        // From here on, a failure must destroy what was made: `partial` does that.
        let mut partial = Partial { instance: Some(instance.clone()), messenger: None };
        let debug_utils = if debug_utils {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let messenger = unsafe { loader.create_debug_utils_messenger(&debug::messenger_info(&messages), None) }
                .vk("vkCreateDebugUtilsMessengerEXT")?;
            partial.messenger = Some((loader.clone(), messenger));
            Some((loader, messenger))
        } else {
            None
        };

        let physical = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
        let infos: Vec<DeviceInfo> = physical.iter().enumerate().map(|(i, &pd)| describe(&instance, i, pd)).collect();
        let index = pick(&infos, desc.device.as_ref())?;
        let info = infos[index].clone();
        let physical_device = physical[index];
        let queue_family = info.compute_queue_family.expect("pick() only returns devices with a compute queue");

        let priorities = [1.0];
        let queue_info =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let features = vk::PhysicalDeviceFeatures::default().shader_int64(true);
        let mut features12 = vk::PhysicalDeviceVulkan12Features::default().shader_buffer_int64_atomics(true);
        let mut full_subgroups = vk::PhysicalDeviceSubgroupSizeControlFeatures::default().compute_full_subgroups(true);
        let device_extensions = [SUBGROUP_SIZE_CONTROL.as_ptr()];
        let mut device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_features(&features)
            .push_next(&mut features12);
        if info.full_subgroups {
            device_info = device_info.enabled_extension_names(&device_extensions).push_next(&mut full_subgroups);
        }
        let device = unsafe { instance.create_device(physical_device, &device_info, None) }.vk("vkCreateDevice")?;
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|source| {
            unsafe { device.destroy_device(None) };
            Error::Allocation { what: "allocator".into(), size: 0, heap: 0, source }
        })?;
        let namer = Namer::new(debug_utils.as_ref().map(|_| ash::ext::debug_utils::Device::new(&instance, &device)));
        namer.name(device.handle(), &format!("tilelight device ({})", info.name));
        namer.name(queue, "compute queue");
        std::mem::forget(partial);
        log::info!("using device {}: {} ({}, {})", info.index, info.name, info.kind_name(), info.driver);

        Ok(Context {
            entry,
            instance,
            debug_utils,
            messages,
            physical_device,
            info,
            device,
            queue,
            queue_family,
            namer,
            queue_lock: Mutex::new(()),
            objects_created: AtomicU64::new(0),
            allocations_made: AtomicU64::new(0),
            bytes_in_use: AtomicU64::new(0),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            frame_timeout_ns: AtomicU64::new(DEFAULT_FRAME_TIMEOUT.as_nanos() as u64),
            pending: Mutex::new(None),
            lost: AtomicBool::new(false),
            inject_lost: AtomicBool::new(false),
        })
    }

    /// How long a frame's submission is waited for before it gives up with
    /// [`Error::Timeout`].
    pub fn set_frame_timeout(&self, timeout: std::time::Duration) {
        self.frame_timeout_ns.store(timeout.as_nanos().min(u64::MAX as u128) as u64, Ordering::Relaxed);
    }

    pub fn frame_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_nanos(self.frame_timeout_ns.load(Ordering::Relaxed))
    }

    /// The device was lost, or work on it never finished: from now on every object is
    /// leaked rather than destroyed under work that may still run, and every frame fails.
    pub(super) fn mark_lost(&self) {
        self.lost.store(true, Ordering::Relaxed);
    }

    /// A submission's wait timed out: its fence signals when its work is done.
    pub(super) fn set_pending(&self, fence: vk::Fence) {
        *self.pending.lock().unwrap_or_else(|p| p.into_inner()) = Some(fence);
    }

    /// Waits, up to the frame timeout, for a submission whose wait timed out earlier:
    /// afterwards its resources may be reused. A device still busy after that is
    /// [`Error::Timeout`] again; a lost one [`Error::DeviceLost`].
    pub fn settle(&self) -> Result<()> {
        if self.is_lost() {
            return Err(Error::DeviceLost(format!("{}: lost, or hung, at an earlier frame", self.info.name)));
        }
        let mut pending = self.pending.lock().unwrap_or_else(|p| p.into_inner());
        let Some(fence) = *pending else {
            return Ok(());
        };
        let timeout = self.frame_timeout();
        match unsafe { self.device.wait_for_fences(&[fence], true, timeout.as_nanos().min(u64::MAX as u128) as u64) } {
            Ok(()) => {
                *pending = None;
                Ok(())
            }
            Err(vk::Result::TIMEOUT) => Err(Error::Timeout { work: "an earlier frame", limit: timeout }),
            Err(vk::Result::ERROR_DEVICE_LOST) => {
                self.mark_lost();
                Err(Error::DeviceLost("vkWaitForFences".into()))
            }
            Err(result) => Err(Error::Vulkan { call: "vkWaitForFences", result }),
        }
    }

    /// Whether objects may be destroyed now: no submission is pending (after waiting for
    /// one up to the frame timeout). If one never finishes, the device is marked lost.
    pub fn ready_to_destroy(&self) -> bool {
        match self.settle() {
            Ok(()) => true,
            Err(_) => {
                self.mark_lost();
                false
            }
        }
    }

    /// For tests of what follows a lost device, which lavapipe never loses: the next
    /// frame's fence wait, once its work is done, reports `VK_ERROR_DEVICE_LOST` as a
    /// failing driver or GPU would, and the renderer handles it as it would a real loss.
    #[doc(hidden)]
    pub fn inject_device_lost(&self) {
        self.inject_lost.store(true, Ordering::Relaxed);
    }

    /// Whether a loss was injected for the wait that is about to happen (and clears it).
    pub(super) fn take_injected_loss(&self) -> bool {
        self.inject_lost.swap(false, Ordering::Relaxed)
    }

    /// Whether the device was lost, or work on it never finished.
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::Relaxed)
    }

    /// The chosen device: name, driver, limits.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// How many Vulkan objects (buffers, images, views, pipelines, layouts, pools,
    /// descriptor sets, command buffers, fences, query pools, framebuffers, render
    /// passes) have been created through this context so far. A renderer in its steady
    /// state leaves this unchanged from frame to frame.
    pub fn objects_created(&self) -> u64 {
        self.objects_created.load(Ordering::Relaxed)
    }

    /// How many device-memory allocations have been made through this context so far.
    pub fn memory_allocations(&self) -> u64 {
        self.allocations_made.load(Ordering::Relaxed)
    }

    /// Counts a newly created object and gives it a debug name.
    pub(super) fn track<H: vk::Handle>(&self, handle: H, name: &str) {
        self.objects_created.fetch_add(1, Ordering::Relaxed);
        self.namer.name(handle, name);
    }

    pub(super) fn count_allocation(&self) {
        self.allocations_made.fetch_add(1, Ordering::Relaxed);
    }

    /// Takes `size` bytes of the device's largest heap for an allocation, or says what is
    /// in use when they do not fit. Drivers that back device memory with host memory
    /// (lavapipe) overcommit beyond the heap they report; this keeps every device to it.
    pub(super) fn reserve_bytes(&self, name: &str, size: u64) -> Result<()> {
        let heap = self.info.largest_heap;
        let before = self.bytes_in_use.fetch_add(size, Ordering::Relaxed);
        if before + size > heap {
            self.bytes_in_use.fetch_sub(size, Ordering::Relaxed);
            return Err(Error::TooLarge(format!(
                "out of device memory: `{name}` needs {size} bytes, {before} are in use, and the device's largest \
                 memory heap has {heap} bytes: render a smaller image or fewer triangles"
            )));
        }
        Ok(())
    }

    pub(super) fn release_bytes(&self, size: u64) {
        self.bytes_in_use.fetch_sub(size, Ordering::Relaxed);
    }

    /// Bytes of device memory this context's live allocations hold.
    pub fn bytes_in_use(&self) -> u64 {
        self.bytes_in_use.load(Ordering::Relaxed)
    }

    /// Submits one command buffer, signalling `fence` when it completes.
    pub(super) fn submit(&self, cmd: vk::CommandBuffer, fence: vk::Fence) -> Result<()> {
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        let _queue = self.queue_lock.lock().unwrap_or_else(|p| p.into_inner());
        unsafe { self.device.queue_submit(self.queue, &submit, fence) }.vk("vkQueueSubmit")
    }

    /// Waits until the device has finished everything submitted to it.
    pub fn wait_idle(&self) {
        let _queue = self.queue_lock.lock().unwrap_or_else(|p| p.into_inner());
        let _ = unsafe { self.device.device_wait_idle() };
    }

    pub(super) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        // A poisoned lock only means another thread panicked mid-allocation; the allocator
        // itself is still consistent enough to free memory.
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A handle on the message log that outlives the context: what the validation layers
    /// report while the device and instance are destroyed (objects left alive) lands
    /// there too.
    pub fn message_log(&self) -> MessageLog {
        (*self.messages).clone()
    }

    /// Warnings and errors reported by the validation layers since the last call.
    pub fn take_messages(&self) -> Vec<String> {
        self.messages.take()
    }

    /// Every warning and error the validation layers reported and no call took yet.
    pub fn messages(&self) -> Vec<String> {
        self.messages.messages()
    }

    /// Fails with a clear message when the device cannot hold an image this large.
    pub fn check_extent(&self, width: u32, height: u32) -> Result<()> {
        let max = self.info.max_image_dimension_2d;
        if width > max || height > max {
            return Err(Error::TooLarge(format!(
                "{width}x{height} pixels: device {} supports images up to {max}x{max}",
                self.info.name
            )));
        }
        Ok(())
    }

    /// An image of `extent` in `format` for `usage` is within what the device creates:
    /// its format's largest extent and resource size (checked before `vkCreateImage`).
    pub fn check_image(
        &self,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> Result<()> {
        let props = unsafe {
            self.instance.get_physical_device_image_format_properties(
                self.physical_device,
                format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                usage,
                vk::ImageCreateFlags::empty(),
            )
        }
        .vk("vkGetPhysicalDeviceImageFormatProperties")?;
        let texel = match format {
            vk::Format::R32G32B32A32_UINT | vk::Format::R32G32B32A32_SFLOAT => 16,
            vk::Format::R32G32_UINT | vk::Format::R32G32_SFLOAT => 8,
            _ => 4,
        };
        let bytes = extent.width as u64 * extent.height as u64 * texel;
        let max = props.max_extent;
        if extent.width > max.width || extent.height > max.height || bytes > props.max_resource_size {
            return Err(Error::TooLarge(format!(
                "`{name}` is a {}x{} image of {bytes} bytes; this device makes images of this format up to {}x{} and \
                 {} bytes: render a smaller image",
                extent.width, extent.height, max.width, max.height, props.max_resource_size
            )));
        }
        Ok(())
    }

    /// Whether a format supports `features` with optimal tiling on this device.
    pub fn supports_optimal(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        let props = unsafe { self.instance.get_physical_device_format_properties(self.physical_device, format) };
        props.optimal_tiling_features.contains(features)
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        if self.is_lost() {
            return; // see mark_lost: the device, its memory and the instance are leaked
        }
        unsafe {
            let _ = self.device.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.debug_utils.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// Destroys the instance (and messenger) if `Context::new` fails after creating them.
struct Partial {
    instance: Option<ash::Instance>,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

impl Drop for Partial {
    fn drop(&mut self) {
        unsafe {
            if let Some((loader, messenger)) = self.messenger.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            if let Some(instance) = self.instance.take() {
                instance.destroy_instance(None);
            }
        }
    }
}
