//! Thread pools and progress: a bar on a terminal, plain lines elsewhere
//! (Slurm, CI, nohup).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use super::error::{CliError, usage};
use affmetrics::evaluate::MAX_JOBS;

/// Builds the rayon pool for `--jobs` (0 = one thread per core).
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, CliError> {
    if jobs > MAX_JOBS {
        return Err(usage(format!(
            "--jobs {jobs} is more threads than makes sense (at most {MAX_JOBS}; 0 = one per core)"
        )));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Data(anyhow::anyhow!("cannot start {jobs} threads: {e}")))
}

/// A progress bar on stderr when it is a terminal and not `--quiet`.
pub fn progress_bar(len: u64, quiet: bool, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    if !std::io::stderr().is_terminal() {
        // Slurm, CI, nohup: plain lines instead of a bar nobody sees.
        let bar = ProgressBar::hidden();
        bar.set_length(len);
        plain_progress(&bar, what);
        return bar;
    }
    let bar = ProgressBar::new(len);
    let style = ProgressStyle::with_template(&format!(
        "{{spinner}} {what} [{{bar:30}}] {{pos}}/{{len}} ({{per_sec}}, eta {{eta}})"
    ))
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// The seconds between two plain progress lines (`AFFMETRICS_PROGRESS_SECS`
/// overrides the 10 s, e.g. for tests).
fn plain_interval() -> std::time::Duration {
    let secs = std::env::var("AFFMETRICS_PROGRESS_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(10.0);
    std::time::Duration::from_secs_f64(secs.min(3600.0))
}

/// Progress on a stderr that is not a terminal: a line when the work starts,
/// then one every ~10 s or at each tenth of the work, whichever comes first
/// (`scoring: 1200/13824 (8 %), 410/s, eta 30s`). A thread watches the bar
/// and ends with it.
fn plain_progress(bar: &ProgressBar, what: &str) {
    let len = bar.length().unwrap_or(0);
    if len == 0 {
        return;
    }
    eprintln!("{what}: 0/{len}");
    let (weak, what, every) = (bar.downgrade(), what.to_string(), plain_interval());
    let start = std::time::Instant::now();
    std::thread::spawn(move || {
        let (mut last, mut tenth) = (start, 0u64);
        loop {
            std::thread::sleep(every.clamp(
                std::time::Duration::from_millis(5),
                std::time::Duration::from_millis(500),
            ));
            let Some(bar) = weak.upgrade() else { return };
            let pos = bar.position();
            if bar.is_finished() || pos >= len {
                return;
            }
            let now = std::time::Instant::now();
            let decile = pos * 10 / len;
            if now - last < every && decile <= tenth {
                continue;
            }
            (last, tenth) = (now, decile);
            let elapsed = (now - start).as_secs_f64();
            let rate = pos as f64 / elapsed.max(1e-9);
            let eta = if rate > 0.0 {
                format_duration((len - pos) as f64 / rate)
            } else {
                "?".into()
            };
            eprintln!(
                "{what}: {pos}/{len} ({} %), {rate:.0}/s, eta {eta}",
                pos * 100 / len
            );
        }
    });
}

/// `4m41s`, `1h02m`, `12s`.
fn format_duration(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::format_duration;

    #[test]
    fn durations_read_like_a_clock() {
        assert_eq!(format_duration(0.4), "0s");
        assert_eq!(format_duration(59.0), "59s");
        assert_eq!(format_duration(281.0), "4m41s");
        assert_eq!(format_duration(3720.0), "1h02m");
    }
}
