//! The progress bar of the long commands (render's frames, validate's samples): drawn on
//! stderr only when it is a terminal (indicatif hides it otherwise, so a pipe or a log
//! file gets no control characters), hidden with `--quiet`, and its rate in three
//! significant digits ("56.4/s", not "56.4317/s").

use indicatif::{ProgressBar, ProgressState, ProgressStyle};

/// A bar of `len` steps of `unit` (plural noun, e.g. "frames").
pub fn bar(len: u64, unit: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    let template = format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{rate}}  ETA {{eta}}");
    let style = ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()).with_key(
        "rate",
        |state: &ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{}/s", rate(state.per_sec()));
        },
    );
    bar.set_style(style);
    bar
}

/// `per_sec` in three significant digits (at least one decimal below 100).
pub fn rate(per_sec: f64) -> String {
    if !per_sec.is_finite() || per_sec <= 0.0 {
        "0".into()
    } else if per_sec >= 100.0 {
        format!("{per_sec:.0}")
    } else if per_sec >= 10.0 {
        format!("{per_sec:.1}")
    } else {
        format!("{per_sec:.2}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn rates_have_three_significant_digits() {
        assert_eq!(super::rate(56.4317), "56.4");
        assert_eq!(super::rate(1234.5), "1234");
        assert_eq!(super::rate(4.56789), "4.57");
        assert_eq!(super::rate(f64::INFINITY), "0");
    }
}
