//! Helpers shared by the integration tests: tiny datasets written to temp dirs.
#![allow(dead_code)]

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// The `affmetrics` binary.
pub fn affmetrics() -> Command {
    Command::cargo_bin("affmetrics").expect("binary built")
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Writes `rows` (equal-length rows of class ids) as an 8-bit grayscale PNG.
pub fn write_gray(path: &Path, rows: &[Vec<u8>]) {
    write_png(
        path,
        rows[0].len(),
        rows.len(),
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        &rows.concat(),
    );
}

/// Writes a PNG with the given colour type and raw sample bytes.
pub fn write_png(
    path: &Path,
    w: usize,
    h: usize,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    let f = BufWriter::new(File::create(path).unwrap());
    let mut enc = png::Encoder::new(f, w as u32, h as u32);
    enc.set_color(color);
    enc.set_depth(depth);
    if color == png::ColorType::Indexed {
        let palette: Vec<u8> = (0..=255u8).flat_map(|i| [i, 255 - i, i / 2]).collect();
        enc.set_palette(palette);
    }
    let mut w = enc.write_header().unwrap();
    w.write_image_data(data).unwrap();
}

/// A fresh temp dir with `pred/` and `gt/` holding one identical 2×2 pair `a`.
pub fn tiny_dataset() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let m = vec![vec![0u8, 1], vec![1, 2]];
    write_gray(&dir.path().join("pred/a.png"), &m);
    write_gray(&dir.path().join("gt/a.png"), &m);
    dir
}

/// Lists every file (recursively) below `dir`.
pub fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_below(&p));
        } else {
            out.push(p);
        }
    }
    out.sort();
    out
}
