//! Progress bars for long stages (indicatif on stderr; hidden with `--quiet`
//! or when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// One bar for one stage.
pub struct StageBar {
    bar: ProgressBar,
    len: u64,
}

impl StageBar {
    /// A bar of `len` steps labelled `label`.
    pub fn new(quiet: bool, label: &str, len: u64) -> StageBar {
        let bar = ProgressBar::new(len);
        if quiet || !std::io::stderr().is_terminal() {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>14} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        StageBar { bar, len }
    }

    /// Set the position from a fraction in [0, 1].
    pub fn set_fraction(&self, f: f64, msg: &str) {
        self.bar
            .set_position((f.clamp(0.0, 1.0) * self.len as f64) as u64);
        self.bar.set_message(msg.to_string());
    }

    /// Change the message only (the item now under way).
    pub fn set_message(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
    }

    /// One item done.
    pub fn inc(&self, msg: &str) {
        self.bar.inc(1);
        self.bar.set_message(msg.to_string());
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
