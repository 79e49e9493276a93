//! Validation messages and object names.
//!
//! The messenger callback never panics: it maps severities onto `log` levels and records
//! every warning and error into a [`MessageLog`], which tests turn into failures.

use std::ffi::{c_void, CStr, CString};
use std::sync::{Arc, Mutex};

use ash::vk;

/// Warnings and errors the validation layers (or the driver) reported.
#[derive(Clone, Default)]
pub struct MessageLog(Arc<Mutex<Vec<String>>>);

impl MessageLog {
    pub fn push(&self, message: String) {
        if let Ok(mut messages) = self.0.lock() {
            messages.push(message);
        }
    }

    /// Every message recorded so far.
    pub fn messages(&self) -> Vec<String> {
        self.0.lock().map(|m| m.clone()).unwrap_or_default()
    }

    pub fn take(&self) -> Vec<String> {
        self.0.lock().map(|mut m| std::mem::take(&mut *m)).unwrap_or_default()
    }
}

/// # Safety
/// Called by the Vulkan loader; `data` is null or a valid callback-data struct for the
/// duration of the call, and `user_data` is null or the `MessageLog` the messenger was
/// created with, which outlives the messenger. It never unwinds: a panic inside (a
/// logger's, say) is caught, and the callback returns `VK_FALSE` as always.
pub unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    let record = || {
        let message = if data.is_null() || unsafe { (*data).p_message.is_null() } {
            String::from("(no message)")
        } else {
            unsafe { CStr::from_ptr((*data).p_message) }.to_string_lossy().into_owned()
        };
        let text = format!("[{kind:?}] {message}");
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            log::error!("{text}");
        } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
            log::warn!("{text}");
        } else {
            log::debug!("{text}");
            return;
        }
        if !user_data.is_null() {
            let log = unsafe { &*(user_data as *const MessageLog) };
            log.push(text);
        }
    };
    // A message that could not be recorded is lost, but the driver is never unwound into.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(record));
    vk::FALSE
}

/// Severities the messenger listens to; info and verbose only reach `log::debug!`.
pub fn messenger_info(log: &MessageLog) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(callback))
        .user_data(log as *const MessageLog as *mut c_void)
}

/// Names Vulkan objects so validation messages read like sentences.
pub struct Namer {
    device: Option<ash::ext::debug_utils::Device>,
}

impl Namer {
    pub fn new(device: Option<ash::ext::debug_utils::Device>) -> Self {
        Namer { device }
    }

    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(device) = &self.device else { return };
        let Ok(name) = CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // A failed name only costs readability; never fail a render for it.
        let _ = unsafe { device.set_debug_utils_object_name(&info) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A logger that panics on the messages of this test, as a broken logger might.
    struct PanickingLogger;

    impl log::Log for PanickingLogger {
        fn enabled(&self, _: &log::Metadata) -> bool {
            true
        }
        fn log(&self, record: &log::Record) {
            if record.args().to_string().contains("callback-panic-test") {
                panic!("the logger failed");
            }
        }
        fn flush(&self) {}
    }

    #[test]
    fn the_callback_does_not_unwind_when_the_logger_panics() {
        // No other library test installs a logger; if one ever does, this fails loudly.
        log::set_boxed_logger(Box::new(PanickingLogger)).expect("no other logger in the library's tests");
        log::set_max_level(log::LevelFilter::Trace);
        let text = CString::new("callback-panic-test").unwrap();
        let data = vk::DebugUtilsMessengerCallbackDataEXT::default().message(&text);
        let messages = MessageLog::default();
        let result = std::panic::catch_unwind(|| unsafe {
            callback(
                vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION,
                &data,
                &messages as *const MessageLog as *mut c_void,
            )
        });
        assert_eq!(result.ok(), Some(vk::FALSE), "the callback unwound or returned VK_TRUE");
        // The logger panicked before the message was recorded: it is lost, not half-written.
        assert!(messages.messages().is_empty());
    }
}
