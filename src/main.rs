//! The `iisph` binary: parse the command line (src/cli, with `--scene` files merged in),
//! run the command, map its error to an exit code (2: bad input or no usable adapter,
//! found before any work; 1: a failed run; 130: interrupted after the frame in flight).

use std::process::ExitCode;

use clap::FromArgMatches;
use iisph::app::{self, console};
use iisph::cli::{self, Cli};
use iisph::scene::file as scene_file;

/// Mesa's EGL warns on stderr when XDG_RUNTIME_DIR is unset (headless machines): give it
/// a private folder before any GPU instance exists.
fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("iisph-runtime-{user}"));
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // Single-threaded here: nothing else reads the environment yet.
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

fn main() -> ExitCode {
    ensure_runtime_dir();
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .target(env_logger::Target::Pipe(Box::new(console::Stderr)))
        .init();
    let command = cli::command();
    let matches = match scene_file::matches_with_scene(&command, std::env::args_os().collect()) {
        Ok(m) => m,
        Err(e) => {
            console::error(&format!("error: {e}"));
            return ExitCode::from(2);
        }
    };
    let arguments = matches
        .subcommand()
        .and_then(|(name, m)| Some(scene_file::effective_arguments(command.find_subcommand(name)?, m)))
        .unwrap_or_default();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match cli.run(arguments) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ app::AppError::Interrupted(_)) => {
            console::error(&e.to_string());
            ExitCode::from(e.exit_code() as u8)
        }
        Err(e) => {
            console::error(&format!("error: {e}"));
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
