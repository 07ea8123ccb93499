use super::*;
use std::path::Path;

fn configs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs"))
}

#[test]
fn shipped_configs_load() {
    for name in ["single_hole.toml", "presplit_3holes.toml", "tiny.toml"] {
        let c = Config::load(&configs().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!c.scene.regions.is_empty());
    }
}
