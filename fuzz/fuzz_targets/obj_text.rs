//! OBJ and MTL files: the input is split at the first NUL into an OBJ and the MTL it may
//! name (`m.mtl`); loading either gives a mesh (with warnings) or an error naming a file
//! and, where it can, a line; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let dir = std::env::temp_dir().join(format!("tilelight-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    std::fs::write(dir.join("m.mtl"), mtl).unwrap();
    let scene = "[[object]]\nmesh = \"m.obj\"\n";
    let _ = tilelight::scene::parse(scene, &dir.join("s.toml"));
});
