//! What a benchmark ran on and with: the device and its driver (the version decoded as
//! its vendor packs it), the Vulkan version, the host CPU, tilelight's version and
//! commit, and when the run started. Every output carries it: the text header, the JSON's
//! top-level fields, the CSV's last columns.

use ash::vk;
use serde::{Deserialize, Serialize};

use crate::vulkan::DeviceInfo;

/// The version of the JSON layout `bench --json` writes (docs/bench-schema.md): 2 since
/// the statistics, per-frame times, metadata, skips and checks.
pub const SCHEMA_VERSION: u32 = 2;

/// The version of a report without a `schema_version` field: the layout before it, 1.
pub fn unversioned() -> u32 {
    1
}

/// The commit the binary was built from (`build.rs`: `git rev-parse --short HEAD`), or
/// `unknown`.
pub const GIT_COMMIT: &str = env!("TILELIGHT_GIT_COMMIT");

/// Where and when a run happened. In the JSON these are top-level fields of the report.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunInfo {
    /// tilelight's version (`CARGO_PKG_VERSION`).
    pub tilelight_version: String,
    /// The commit it was built from, or `unknown`.
    pub git_commit: String,
    /// When the run started, UTC, as `YYYY-MM-DDTHH:MM:SSZ`.
    pub started_utc: String,
    /// The device's type: `discrete GPU`, `integrated GPU`, `virtual GPU`, `CPU`, `other`,
    /// or `none` when only the cpu backend ran (no Vulkan device).
    pub device_type: String,
    /// PCI vendor id and the vendor's device id; `None` without a Vulkan device.
    pub vendor_id: Option<u32>,
    pub device_id: Option<u32>,
    /// The vendor's name, where its id is a known one (`NVIDIA`, `AMD`, `Intel`, `Mesa`, ...).
    pub vendor: Option<String>,
    /// `driverName` and `driverInfo` as the driver reports them.
    pub driver_name: String,
    pub driver_info: String,
    /// The driver version, decoded as [`decode_driver_version`] says, and how.
    pub driver_version: Option<String>,
    /// `mesa`, `nvidia`, `intel-windows` or `vulkan`: see [`decode_driver_version`].
    pub driver_version_scheme: Option<String>,
    /// `driverVersion` as the driver packed it.
    pub driver_version_raw: Option<u32>,
    /// The Vulkan version the device supports (`apiVersion`), `major.minor.patch`.
    pub vulkan_version: Option<String>,
    /// The host CPU's model (`/proc/cpuinfo`'s first `model name`), where the Vulkan
    /// device is a CPU (lavapipe) or the cpu backend was measured: both run on it.
    pub cpu_model: Option<String>,
    /// Logical CPUs this process may run on, with `cpu_model`.
    pub cpu_threads: Option<u32>,
}

impl RunInfo {
    /// The run starting now, on `device` (`None`: the cpu backend alone); `cpu_backend`:
    /// whether the cpu backend is measured.
    pub fn now(device: Option<&DeviceInfo>, cpu_backend: bool) -> RunInfo {
        let cpu_device = device.is_some_and(|d| d.kind == vk::PhysicalDeviceType::CPU);
        let on_cpu = cpu_device || cpu_backend;
        let mut info = RunInfo {
            tilelight_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: GIT_COMMIT.to_string(),
            started_utc: jiff::Timestamp::now().strftime("%Y-%m-%dT%H:%M:%SZ").to_string(),
            device_type: "none".into(),
            cpu_model: on_cpu.then(cpu_model).flatten(),
            cpu_threads: on_cpu.then(|| std::thread::available_parallelism().ok().map(|n| n.get() as u32)).flatten(),
            ..RunInfo::default()
        };
        if let Some(d) = device {
            let version = decode_driver_version(d.vendor_id, d.driver_id, &d.driver_info, d.driver_version);
            info.device_type = d.kind_name().into();
            info.vendor_id = Some(d.vendor_id);
            info.device_id = Some(d.device_id);
            info.vendor = vendor_name(d.vendor_id).map(String::from);
            info.driver_name = d.driver_name.clone();
            info.driver_info = d.driver_info.clone();
            info.driver_version = Some(version.text);
            info.driver_version_scheme = Some(version.scheme.into());
            info.driver_version_raw = Some(d.driver_version);
            info.vulkan_version = Some(d.api_version_string());
        }
        info
    }

    /// The header lines of the text table.
    pub fn header_lines(&self, device: &str) -> Vec<String> {
        let mut lines = vec![format!(
            "tilelight {} (commit {}), started {}",
            self.tilelight_version, self.git_commit, self.started_utc
        )];
        match (self.vendor_id, self.device_id) {
            (Some(v), Some(d)) => lines.push(format!(
                "device: {device} ({}, vendor 0x{v:04x}{}, device 0x{d:04x}), Vulkan {}",
                self.device_type,
                self.vendor.as_deref().map(|n| format!(" {n}")).unwrap_or_default(),
                self.vulkan_version.as_deref().unwrap_or("?")
            )),
            _ => lines.push(format!("device: {device}")),
        }
        if let Some(version) = &self.driver_version {
            lines.push(format!(
                "driver: {} {} (version {version}, decoded as {})",
                self.driver_name,
                self.driver_info,
                self.driver_version_scheme.as_deref().unwrap_or("?")
            ));
        }
        if let Some(cpu) = &self.cpu_model {
            let threads = self.cpu_threads.map(|n| format!(", {n} threads")).unwrap_or_default();
            lines.push(format!("cpu: {cpu}{threads}"));
        }
        lines
    }
}

/// The vendor of a PCI (or Khronos) vendor id, for the ones tilelight knows.
pub fn vendor_name(id: u32) -> Option<&'static str> {
    Some(match id {
        0x1002 => "AMD",
        0x10DE => "NVIDIA",
        0x8086 => "Intel",
        0x13B5 => "ARM",
        0x5143 => "Qualcomm",
        0x1010 => "Imagination",
        0x106B => "Apple",
        0x14E4 => "Broadcom",
        0x1AE0 => "Google",
        0x10005 => "Mesa",
        _ => return None,
    })
}

/// A driver version in its vendor's own form, and which rule read it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DriverVersion {
    pub text: String,
    /// `mesa`, `nvidia`, `intel-windows` or `vulkan`.
    pub scheme: &'static str,
}

/// Decodes `driverVersion` the way its vendor packs it:
///
/// - **Mesa** (lavapipe/llvmpipe, RADV, ANV, NVK, Turnip, ...: `driverInfo` begins
///   `Mesa X.Y.Z`): Mesa's version from `driverInfo`, e.g. `22.3.6` or `24.1.0-devel`;
///   for a Mesa driver whose `driverInfo` lacks it, the Vulkan decoding (Mesa packs its
///   own version that way).
/// - **NVIDIA**'s proprietary driver (vendor 0x10DE): 10 bits major, 8 minor, 8 and 6
///   below, written as NVIDIA does, `535.104.05` (a non-zero last field appended).
/// - **Intel on Windows** (`INTEL_PROPRIETARY_WINDOWS`): 18 bits and 14 bits,
///   `101.1404`.
/// - **Every other driver**: Vulkan's `VK_MAKE_VERSION` layout, 10 bits major, 10 minor,
///   12 patch: `major.minor.patch`.
pub fn decode_driver_version(vendor_id: u32, driver_id: vk::DriverId, driver_info: &str, raw: u32) -> DriverVersion {
    if let Some(version) = mesa_version(driver_info) {
        return DriverVersion { text: version, scheme: "mesa" };
    }
    let mesa_driver = [
        vk::DriverId::MESA_RADV,
        vk::DriverId::INTEL_OPEN_SOURCE_MESA,
        vk::DriverId::MESA_LLVMPIPE,
        vk::DriverId::MESA_TURNIP,
        vk::DriverId::MESA_V3DV,
        vk::DriverId::MESA_PANVK,
        vk::DriverId::MESA_VENUS,
        vk::DriverId::MESA_DOZEN,
        vk::DriverId::MESA_NVK,
        vk::DriverId::IMAGINATION_OPEN_SOURCE_MESA,
        vk::DriverId::MESA_AGXV,
    ]
    .contains(&driver_id);
    if !mesa_driver && (vendor_id == 0x10DE || driver_id == vk::DriverId::NVIDIA_PROPRIETARY) {
        let (major, minor, sub, patch) = (raw >> 22, (raw >> 14) & 0xFF, (raw >> 6) & 0xFF, raw & 0x3F);
        let mut text = format!("{major}.{minor}.{sub:02}");
        if patch != 0 {
            text += &format!(".{patch}");
        }
        return DriverVersion { text, scheme: "nvidia" };
    }
    if driver_id == vk::DriverId::INTEL_PROPRIETARY_WINDOWS {
        return DriverVersion { text: format!("{}.{}", raw >> 14, raw & 0x3FFF), scheme: "intel-windows" };
    }
    DriverVersion { text: format!("{}.{}.{}", raw >> 22, (raw >> 12) & 0x3FF, raw & 0xFFF), scheme: "vulkan" }
}

/// `X.Y.Z[-suffix]` after `Mesa ` in a driver's info string.
fn mesa_version(driver_info: &str) -> Option<String> {
    let at = driver_info.find("Mesa ")?;
    let version: String =
        driver_info[at + 5..].chars().take_while(|c| !c.is_whitespace() && *c != '(' && *c != ')').collect();
    version.starts_with(|c: char| c.is_ascii_digit()).then_some(version)
}

/// The first `model name` of `/proc/cpuinfo` (Linux on x86 and most others), if any.
pub fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    cpu_model_from(&text)
}

fn cpu_model_from(cpuinfo: &str) -> Option<String> {
    cpuinfo.lines().find_map(|line| {
        let (key, value) = line.split_once(':')?;
        (key.trim() == "model name" && !value.trim().is_empty()).then(|| value.trim().to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `VK_MAKE_VERSION(major, minor, patch)`, written out.
    fn vk_make_version(major: u32, minor: u32, patch: u32) -> u32 {
        (major << 22) | (minor << 12) | patch
    }

    #[test]
    fn mesa_drivers_give_mesa_s_version_from_their_info() {
        // lavapipe as Debian 12 ships it: its driverVersion is Mesa's, packed the Vulkan way.
        let lavapipe = decode_driver_version(
            0x10005,
            vk::DriverId::MESA_LLVMPIPE,
            "Mesa 22.3.6 (LLVM 15.0.6)",
            vk_make_version(22, 3, 6),
        );
        assert_eq!(lavapipe, DriverVersion { text: "22.3.6".into(), scheme: "mesa" });
        let radv = decode_driver_version(0x1002, vk::DriverId::MESA_RADV, "Mesa 24.1.0-devel (git-1234abcd)", 0);
        assert_eq!(radv.text, "24.1.0-devel");
        // A Mesa driver with no version in its info: Mesa packs its version the Vulkan way.
        let bare = decode_driver_version(0x8086, vk::DriverId::INTEL_OPEN_SOURCE_MESA, "", vk_make_version(23, 2, 1));
        assert_eq!(bare, DriverVersion { text: "23.2.1".into(), scheme: "vulkan" });
    }

    #[test]
    fn nvidia_packs_ten_eight_eight_and_six_bits() {
        let raw = (535 << 22) | (104 << 14) | (5 << 6);
        let v = decode_driver_version(0x10DE, vk::DriverId::NVIDIA_PROPRIETARY, "535.104.05", raw);
        assert_eq!(v, DriverVersion { text: "535.104.05".into(), scheme: "nvidia" });
        let raw = (470 << 22) | (57 << 14) | (2 << 6) | 3;
        assert_eq!(decode_driver_version(0x10DE, vk::DriverId::NVIDIA_PROPRIETARY, "", raw).text, "470.57.02.3");
        // NVK is Mesa's driver for NVIDIA hardware: Mesa's version, not NVIDIA's layout.
        let nvk = decode_driver_version(0x10DE, vk::DriverId::MESA_NVK, "Mesa 24.2.0", vk_make_version(24, 2, 0));
        assert_eq!(nvk.text, "24.2.0");
        assert_eq!(nvk.scheme, "mesa");
    }

    #[test]
    fn intel_on_windows_packs_eighteen_and_fourteen_bits() {
        let raw = (101 << 14) | 1404;
        let v = decode_driver_version(0x8086, vk::DriverId::INTEL_PROPRIETARY_WINDOWS, "", raw);
        assert_eq!(v, DriverVersion { text: "101.1404".into(), scheme: "intel-windows" });
    }

    #[test]
    fn other_drivers_use_the_vulkan_layout() {
        let v = decode_driver_version(0x1002, vk::DriverId::AMD_PROPRIETARY, "", vk_make_version(2, 0, 279));
        assert_eq!(v, DriverVersion { text: "2.0.279".into(), scheme: "vulkan" });
        let v = decode_driver_version(0x13B5, vk::DriverId::ARM_PROPRIETARY, "", vk_make_version(1023, 1023, 4095));
        assert_eq!(v.text, "1023.1023.4095");
    }

    #[test]
    fn the_cpu_model_is_the_first_model_name() {
        let text = "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\n\nprocessor\t: 1\nmodel name\t: other\n";
        assert_eq!(cpu_model_from(text).as_deref(), Some("AMD EPYC 7B13"));
        assert_eq!(cpu_model_from("processor : 0\nHardware : x\n"), None);
    }

    #[test]
    fn vendor_names_of_known_ids() {
        assert_eq!(vendor_name(0x10DE), Some("NVIDIA"));
        assert_eq!(vendor_name(0x10005), Some("Mesa"));
        assert_eq!(vendor_name(0x1234), None);
    }
}
