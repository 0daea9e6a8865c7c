//! Helpers of the fault matrix: the binary, fixture copies, small files.

use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The `affmetrics` binary (`AFFMETRICS_BIN` overrides it, e.g. to show
/// which rows an older build fails).
pub fn bin() -> PathBuf {
    std::env::var_os("AFFMETRICS_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_affmetrics")))
}

/// Runs the binary in `dir` with `args`; returns (exit code, stdout, stderr).
pub fn run_in(dir: &Path, args: &[String]) -> (i32, String, String) {
    let out = std::process::Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Like [`run_in`], asserting success; returns stdout.
pub fn ok_in(dir: &Path, args: &[&str]) -> String {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (code, out, err) = run_in(dir, &args);
    assert_eq!(code, 0, "affmetrics {args:?} failed: {err}");
    out
}

/// Copies a directory tree.
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// `dir/pred` and `dir/gt`: copies of the UMD fixture (20 pairs, 8 classes).
pub fn umd(dir: &Path) {
    copy_tree(&root().join("fixtures/umd-mini/pred"), &dir.join("pred"));
    copy_tree(&root().join("fixtures/umd-mini/gt"), &dir.join("gt"));
}

/// One annotation file of the UMD copy.
pub const GT_FILE: &str = "gt/hammer_01/hammer_01_00000001.png";

/// Writes an 8-bit grayscale PNG of `rows`.
pub fn gray_png(path: &Path, rows: &[Vec<u8>]) {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).unwrap();
    }
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(f, rows[0].len() as u32, rows.len() as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().unwrap();
    w.write_image_data(&rows.concat()).unwrap();
}

/// A minimal NPY file: `descr`, `shape` and raw data.
pub fn npy(path: &Path, descr: &str, shape: &str, data: &[u8]) {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend(data);
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
}

/// A PNG chunk with its CRC.
pub fn png_chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut c = (data.len() as u32).to_be_bytes().to_vec();
    c.extend(kind);
    c.extend(data);
    let mut crc_input = kind.to_vec();
    crc_input.extend(data);
    c.extend(crc32(&crc_input).to_be_bytes());
    c
}

/// CRC-32 (the PNG polynomial), bit by bit: tests only.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A PNG whose header claims `w × h` 8-bit gray pixels and that has no
/// pixel data at all (a lying header: 69 bytes or so).
pub fn lying_png(path: &Path, w: u32, h: u32) {
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 0, 0, 0, 0]);
    let mut bytes = b"\x89PNG\r\n\x1a\n".to_vec();
    bytes.extend(png_chunk(b"IHDR", &ihdr));
    // A tiny zlib stream (of nothing) and the end.
    bytes.extend(png_chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    bytes.extend(png_chunk(b"IEND", &[]));
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
}

/// Makes `link` a symbolic link to `target` (creating its folder).
pub fn symlink(target: &str, link: &Path) {
    if let Some(d) = link.parent() {
        std::fs::create_dir_all(d).unwrap();
    }
    std::os::unix::fs::symlink(target, link).unwrap();
}

/// Strings for a command line.
pub fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// Every file under `dir` (relative paths, sorted), hidden ones included.
pub fn list_all(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    fn walk(base: &Path, d: &Path, out: &mut Vec<String>) {
        let Ok(rd) = std::fs::read_dir(d) else { return };
        for e in rd.flatten() {
            let p = e.path();
            if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                walk(base, &p, out);
            } else {
                out.push(p.strip_prefix(base).unwrap().display().to_string());
            }
        }
    }
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Hashes of every file under `dir`, to check nothing changed.
pub fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    list_all(dir)
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(dir.join(&f)).unwrap_or_default();
            (f, bytes)
        })
        .collect()
}

/// A state file of shard `k/n` of the UMD copy (made by the tool).
pub fn shard_state(dir: &Path, k: usize, n: usize, name: &str) {
    ok_in(
        dir,
        &[
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--shard",
            &format!("{k}/{n}"),
            "--save-state",
            name,
            "-q",
        ],
    );
}
