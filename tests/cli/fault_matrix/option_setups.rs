//! Setups of the option-input rows of the fault matrix
//! (`option_inputs.rs`): small files, FIFOs, lying PNG headers, and a runner
//! under an address-space limit.

use std::path::Path;

use super::helpers::*;

/// What a folder holds, without following links or opening FIFOs: each
/// entry's path with its bytes (files), its target (links) or its kind.
pub fn tree_state(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    fn walk(base: &Path, d: &Path, out: &mut Vec<(String, String)>) {
        let Ok(rd) = std::fs::read_dir(d) else { return };
        for e in rd.flatten() {
            let p = e.path();
            let name = p.strip_prefix(base).unwrap().display().to_string();
            let Ok(t) = e.file_type() else { continue };
            if t.is_symlink() {
                let target = std::fs::read_link(&p).unwrap_or_default();
                out.push((name, format!("link to {}", target.display())));
            } else if t.is_dir() {
                walk(base, &p, out);
            } else if t.is_file() {
                let bytes = std::fs::read(&p).unwrap_or_default();
                out.push((name, format!("{:?}", bytes)));
            } else {
                out.push((name, "special".to_string()));
            }
        }
    }
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Runs the binary in `dir` with its address space limited to `kib` KiB
/// (`ulimit -v`), so that an allocation the input does not justify ends in
/// an abort (exit 134) instead of in the machine's memory, and for at most
/// two minutes (`timeout`: a read that blocks is exit 124); returns (exit
/// code, stdout, stderr).
pub fn run_limited(dir: &Path, args: &[String], kib: u64) -> (i32, String, String) {
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kib} && exec timeout -k 5 120 \"$0\" \"$@\""
        ))
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("sh runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// 2 GiB: far more than any row needs, far less than a runaway read.
pub const LIMIT_KIB: u64 = 2 << 20;

pub fn score(extra: &[&str]) -> Vec<String> {
    let mut a = args(&["score", "pred", "gt", "--preset", "umd"]);
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// The UMD copy and a label map `m.csv` that changes nothing (0 → 0).
pub fn umd_with_map(d: &Path) {
    umd(d);
    std::fs::write(d.join("m.csv"), "from,to\n0,0\n").unwrap();
}

/// The UMD copy and its class names in `names.txt`.
pub fn umd_with_names(d: &Path) {
    umd(d);
    let names = affmetrics::ClassSet::preset(affmetrics::Preset::Umd)
        .names()
        .join("\n");
    std::fs::write(d.join("names.txt"), names).unwrap();
}

/// A FIFO at `path` (made with `mkfifo`).
pub fn fifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "mkfifo {}", path.display());
}

/// A sparse file of `len` zero bytes (nothing is written to disk).
pub fn sparse(path: &Path, len: u64) {
    std::fs::File::create(path).unwrap().set_len(len).unwrap();
}

/// A 16-bit grayscale PNG of one row.
pub fn gray16(path: &Path, row: &[u16]) {
    let bytes: Vec<u8> = row.iter().flat_map(|v| v.to_be_bytes()).collect();
    crate::common::write_png(
        path,
        row.len(),
        1,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    );
}

/// A PNG of `w` × `h` one-channel pixels at `depth` bits (`interlace`:
/// Adam7) whose data holds only the first `rows` rows: a header that lies
/// about the file's size. Made by encoding the rows, then raising the
/// header's height (and setting its interlace flag).
pub fn lying_png_of(path: &Path, w: u32, h: u32, depth: png::BitDepth, interlace: bool, rows: u32) {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, rows.max(1));
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(depth);
        let mut writer = enc.write_header().unwrap();
        let line = (w as usize * depth as usize).div_ceil(8);
        writer
            .write_image_data(&vec![1u8; line * rows.max(1) as usize])
            .unwrap();
    }
    // IHDR: bytes 8..33 (length, type, 13 bytes of data, CRC).
    let mut ihdr = bytes[16..29].to_vec();
    ihdr[4..8].copy_from_slice(&h.to_be_bytes());
    // The rows then read as the first lines of the Adam7 passes.
    ihdr[12] = u8::from(interlace);
    let mut out = bytes[..8].to_vec();
    out.extend(png_chunk(b"IHDR", &ihdr));
    out.extend(&bytes[33..]);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, out).unwrap();
}

/// `pred/a.png` a real 2 × 2 mask; `gt/a.png` made by `gt`; the command
/// scores them with the pixel limit raised to 10^10.
pub fn lying_gt(d: &Path, gt: impl FnOnce(&Path)) -> Vec<String> {
    gray_png(&d.join("pred/a.png"), &[vec![0, 1], vec![1, 0]]);
    gt(&d.join("gt/a.png"));
    args(&[
        "score",
        "pred",
        "gt",
        "--classes",
        "2",
        "--max-pixels",
        "10000000000",
    ])
}
