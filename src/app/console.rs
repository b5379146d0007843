//! What the program prints for a person: progress notes, summaries and errors on stderr,
//! tables on stdout. A closed stream (`iisph render … 2>&1 | head -c 10`) is not a failure
//! of the run: writes that fail are dropped, so the run goes on and its files are written
//! as if the stream were open (where `println!` would panic on the broken pipe).

use std::io::Write;

/// One line on stderr.
pub fn error(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// One line on stdout.
pub fn out(line: &str) {
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// One line on stderr unless `quiet`.
pub fn say(quiet: bool, line: &str) {
    if !quiet {
        error(line);
    }
}

/// "1 frame", "2 frames": a count with its noun in the singular or the plural.
pub fn count(n: u64, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}

/// stderr for the logger: failed writes are dropped as in `error`.
pub struct Stderr;

impl Write for Stderr {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let _ = std::io::stderr().write_all(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let _ = std::io::stderr().flush();
        Ok(())
    }
}
