//! decode_floor PRED_DIR GT_DIR CLASSES JOBS
//!
//! The floor of a mask evaluator's cost: every `*.png` pair (same file name in both
//! directories) is decoded with the `png` crate into a buffer reused per thread, the two
//! sizes are compared, and each sample is checked to be a class id below CLASSES (the
//! validation any scorer must do). Nothing else: no counting, no output beyond one line.
//! Only 8-bit grayscale or palette PNGs (what scripts/make_dataset.py writes).

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn decode(path: &Path, buf: &mut Vec<u8>) -> Result<(u32, u32, u8), String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut dec = png::Decoder::new(BufReader::new(file));
    dec.set_transformations(png::Transformations::IDENTITY);
    dec.set_ignore_text_chunk(true);
    let mut reader = dec.read_info().map_err(|e| format!("{}: {e}", path.display()))?;
    let info = reader.info();
    let (w, h) = (info.width, info.height);
    if info.bit_depth != png::BitDepth::Eight
        || !matches!(info.color_type, png::ColorType::Grayscale | png::ColorType::Indexed)
    {
        return Err(format!("{}: not an 8-bit single-channel PNG", path.display()));
    }
    let size = reader.output_buffer_size().ok_or("image too large")?;
    buf.resize(size, 0);
    let frame = reader
        .next_frame(buf)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let max = buf[..frame.buffer_size()].iter().copied().max().unwrap_or(0);
    Ok((w, h, max))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: decode_floor PRED_DIR GT_DIR CLASSES JOBS");
        std::process::exit(2);
    }
    let (pred_dir, gt_dir) = (PathBuf::from(&args[1]), PathBuf::from(&args[2]));
    let classes: usize = args[3].parse().expect("CLASSES");
    let jobs: usize = args[4].parse::<usize>().expect("JOBS").max(1);
    let mut names: Vec<_> = std::fs::read_dir(&gt_dir)
        .expect("GT_DIR")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().ends_with(".png"))
        .collect();
    names.sort();
    let next = AtomicUsize::new(0);
    let pixels = AtomicUsize::new(0);
    let result: Result<(), String> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..jobs)
            .map(|_| {
                s.spawn(|| -> Result<(), String> {
                    let (mut a, mut b) = (Vec::new(), Vec::new());
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(name) = names.get(i) else { return Ok(()) };
                        let g = decode(&gt_dir.join(name), &mut a)?;
                        let p = decode(&pred_dir.join(name), &mut b)?;
                        if (g.0, g.1) != (p.0, p.1) {
                            return Err(format!("{name:?}: sizes differ"));
                        }
                        if usize::from(g.2.max(p.2)) >= classes {
                            return Err(format!("{name:?}: class id >= {classes}"));
                        }
                        pixels.fetch_add((g.0 as usize) * (g.1 as usize), Ordering::Relaxed);
                    }
                })
            })
            .collect();
        handles.into_iter().try_for_each(|h| h.join().expect("worker panicked"))
    });
    if let Err(e) = result {
        eprintln!("decode_floor: {e}");
        std::process::exit(1);
    }
    println!("{} pairs, {} pixels per side", names.len(), pixels.load(Ordering::Relaxed));
}
