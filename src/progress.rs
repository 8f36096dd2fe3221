//! The programs' progress display: on a terminal a bar with rate and ETA; elsewhere (a log, a
//! cluster job) a plain line at most every 10 s and at the end, so that logs stay short.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

/// Progress of `done` out of `total` units of work.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    unit: &'static str,
    quiet: bool,
    started: Instant,
    last_line: Mutex<Option<Instant>>,
}

impl Progress {
    /// A display counting `unit` (plural: "runs", "evaluations"); `quiet` shows nothing.
    pub fn new(unit: &'static str, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(0);
            let template = format!(
                "{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {unit}, {{per_sec}}, ETA {{eta}} {{msg}}"
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Self {
            bar,
            unit,
            quiet,
            started: Instant::now(),
            last_line: Mutex::new(None),
        }
    }

    /// Shows `done` of `total`, with `message` (the best so far, say) after the counts.
    pub fn update(&self, done: usize, total: usize, message: &str) {
        if self.quiet {
            return;
        }
        if let Some(bar) = &self.bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.set_message(message.to_string());
            return;
        }
        let Ok(mut last) = self.last_line.lock() else {
            return;
        };
        if done < total && last.is_some_and(|t| t.elapsed().as_secs_f64() < 10.0) {
            return;
        }
        *last = Some(Instant::now());
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = done as f64 / elapsed.max(1e-9);
        let eta = total.saturating_sub(done) as f64 / rate.max(1e-9);
        eprintln!(
            "{done}/{total} {unit} ({:.0} %), {rate:.1} {unit}/s, {elapsed:.0} s elapsed, ETA {eta:.0} s{sep}{message}",
            100.0 * done as f64 / total.max(1) as f64,
            unit = self.unit,
            sep = if message.is_empty() { "" } else { ", " },
        );
    }

    /// Ends the bar (a terminal keeps its last state).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}
