//! A fixed-seed mutation test of the readers that fuzz/ fuzzes: the same
//! checks (affmetrics::fuzzing) over a deterministic stream of mutated
//! fixture files, so CI on the stable toolchain exercises them too.

use super::helpers::*;

/// SplitMix64: a small deterministic generator (tests only).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One mutation of `seed`: flipped bits, overwritten or repeated bytes,
/// interesting values, insertions, deletions, truncation, splices.
fn mutate(rng: &mut Rng, seed: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = v.len();
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                v[i] = [0u8, 1, 2, 0x7f, 0x80, 0xff, b'-', b'9'][rng.below(8)];
            }
            2 => {
                let i = rng.below(len + 1);
                let b = rng.next() as u8;
                v.insert(i, b);
            }
            3 if len > 0 => {
                let i = rng.below(len);
                let n = 1 + rng.below((len - i).min(16));
                v.drain(i..i + n);
            }
            4 if len > 0 => {
                v.truncate(rng.below(len));
            }
            5 if !other.is_empty() => {
                let i = rng.below(len + 1);
                let j = rng.below(other.len());
                let n = 1 + rng.below((other.len() - j).min(64));
                v.splice(i..i, other[j..j + n].iter().copied());
            }
            6 if len >= 4 => {
                // An interesting 32-bit value (sizes, lengths) at any offset.
                let i = rng.below(len - 3);
                let val: u32 = [0, 1, 0x7fff_ffff, 0xffff_ffff, 100_000, 65_536][rng.below(6)];
                v[i..i + 4].copy_from_slice(&val.to_be_bytes());
            }
            _ if len > 0 => {
                let i = rng.below(len);
                let n = 1 + rng.below((len - i).min(8));
                let chunk = v[i..i + n].to_vec();
                v.splice(i..i, chunk);
            }
            _ => v.push(b'0'),
        }
    }
    v
}

fn seeds(dir: &str, ext: &str) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    fn walk(d: &std::path::Path, ext: &str, out: &mut Vec<Vec<u8>>) {
        let mut entries: Vec<_> = std::fs::read_dir(d).unwrap().flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let p = e.path();
            if p.is_dir() {
                walk(&p, ext, out);
            } else if p.extension().is_some_and(|x| x == ext) {
                out.push(std::fs::read(&p).unwrap());
            }
        }
    }
    walk(&root().join(dir), ext, &mut out);
    assert!(!out.is_empty(), "no seeds in {dir}");
    out
}

fn run(name: &str, seeds: &[Vec<u8>], iterations: usize, check: impl Fn(&[u8])) {
    let mut rng = Rng(0xAFF_3E7C ^ name.len() as u64);
    for s in seeds {
        check(s);
    }
    for _ in 0..iterations {
        let a = &seeds[rng.below(seeds.len())];
        let b = &seeds[rng.below(seeds.len())];
        let m = mutate(&mut rng, a, b);
        check(&m);
    }
}

#[test]
fn png_mask_reader_survives_mutations() {
    let mut s = seeds("fixtures/png-depths", "png");
    s.extend(seeds("fixtures/umd-mini/gt/knife_01", "png"));
    run("png", &s, 400_000, |d| {
        affmetrics::fuzzing::check_mask_reader("x.png", d)
    });
}

#[test]
fn npy_mask_reader_survives_mutations() {
    let mut s = seeds("fixtures/umd-mini/pred", "npy");
    s.extend(seeds("fixtures/rescale/input", "npy"));
    run("npy", &s, 25_000, |d| {
        affmetrics::fuzzing::check_mask_reader("x.npy", d)
    });
}

#[test]
fn per_image_csv_reader_survives_mutations() {
    let mut s = seeds("fixtures/umd-mini/expected", "csv");
    s.extend(seeds("fixtures/stats", "csv"));
    run("csv", &s, 25_000, affmetrics::fuzzing::check_per_image_csv);
}

#[test]
fn state_reader_survives_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    for k in 1..=2 {
        shard_state(d, k, 2, &format!("s{k}.json"));
    }
    let s: Vec<Vec<u8>> = (1..=2)
        .map(|k| std::fs::read(d.join(format!("s{k}.json"))).unwrap())
        .collect();
    run("state", &s, 250_000, affmetrics::fuzzing::check_state);
}

#[test]
fn summary_json_reader_survives_mutations() {
    let s = seeds("fixtures/umd-mini/expected", "json");
    run(
        "summary",
        &s,
        600_000,
        affmetrics::fuzzing::check_summary_json,
    );
}
