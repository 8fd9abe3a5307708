//! Progress bars on stderr for long runs, when stderr is a terminal.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use armcheck::scenario::ProgressHook;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// Runs shorter than this many samples finish too soon to need a bar.
const LONG_RUN: usize = 200_000;

/// A hook that draws one bar per long run, or `None` when stderr is not a
/// terminal (or `quiet`), so that pipes and logs stay clean.
pub fn bars(quiet: bool) -> Option<ProgressHook> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let all = MultiProgress::new();
    let bars: Mutex<HashMap<String, ProgressBar>> = Mutex::new(HashMap::new());
    let style = ProgressStyle::with_template("{prefix:>16} [{bar:40}] {percent:>3}% eta {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    Some(ProgressHook(Arc::new(move |label: &str, done, total| {
        if total < LONG_RUN {
            return;
        }
        let Ok(mut bars) = bars.lock() else { return };
        let bar = bars.entry(label.to_string()).or_insert_with(|| {
            let bar = all.add(ProgressBar::new(total as u64));
            bar.set_style(style.clone());
            bar.set_prefix(label.to_string());
            bar
        });
        bar.set_position(done as u64);
        if done >= total {
            bar.finish_and_clear();
            bars.remove(label);
        }
    })))
}

/// Runs shorter than this draw no bar.
const SLOW: Duration = Duration::from_secs(2);

/// A `(done, total)` counter for a run of many steps that draws a bar
/// labelled `label` once the run has taken [`SLOW`], when stderr is a terminal.
pub fn counter(label: &str) -> impl Fn(usize, usize) + Sync + use<> {
    let terminal = std::io::stderr().is_terminal();
    let started = Instant::now();
    let bar: OnceLock<ProgressBar> = OnceLock::new();
    let label = label.to_string();
    move |done, total| {
        if !terminal || (bar.get().is_none() && started.elapsed() < SLOW) {
            return;
        }
        let bar = bar.get_or_init(|| {
            let style =
                ProgressStyle::with_template("{prefix:>16} [{bar:40}] {pos}/{len} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> ");
            ProgressBar::new(total as u64)
                .with_style(style)
                .with_prefix(label.clone())
        });
        bar.set_position(done as u64);
        if done >= total {
            bar.finish_and_clear();
        }
    }
}
