//! Scene files: any bytes given as a scene file either load or end in an error naming
//! a file and saying what is wrong; never a panic. (Mesh paths in them resolve beside a scratch file name that
//! does not exist, so only the scene text itself is exercised here; see `obj_text`.)
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = tilelight::scene::parse(text, std::path::Path::new("/nonexistent/fuzz.toml")) {
            // Every error names a file (the scene, or a mesh it names) and says something.
            assert!(!e.file.as_os_str().is_empty() && !e.message.is_empty(), "{e}");
        }
    }
});
