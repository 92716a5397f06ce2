//! Messages, warnings and progress of a command.
//!
//! - [`say`]: an informational line, on standard output, or on standard
//!   error when an output of the command is standard output
//!   ([`set_stdout_is_output`]); silent under `--quiet`.
//! - [`warn`]: `warning: ...` on standard error (silent under `--quiet`):
//!   for input that is legal but almost surely wrong.
//! - [`progress`] and [`spinner`]: an indicatif bar on standard error, drawn
//!   only when it is a terminal and not `--quiet`; otherwise a hidden bar
//!   whose methods do nothing, so callers need no branches.
//!
//! Errors are the caller's to print: they are never silenced.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

static QUIET: AtomicBool = AtomicBool::new(false);
static STDOUT_IS_OUTPUT: AtomicBool = AtomicBool::new(false);

/// Silences [`say`], [`warn`] and progress (the global `--quiet` flag).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether `--quiet` is in force.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Marks standard output as one of the command's outputs: from now on
/// [`say`] writes to standard error.
pub fn set_stdout_is_output() {
    STDOUT_IS_OUTPUT.store(true, Ordering::Relaxed);
}

/// Whether an output of the command is standard output.
pub fn stdout_is_output() -> bool {
    STDOUT_IS_OUTPUT.load(Ordering::Relaxed)
}

/// An informational message (see the module doc for where it goes).
pub fn say(message: impl AsRef<str>) {
    if quiet() {
        return;
    }
    if stdout_is_output() {
        eprintln!("{}", message.as_ref());
    } else {
        println!("{}", message.as_ref());
    }
}

/// Like [`say`] without a line end (for a block that ends with its own).
pub fn say_raw(text: impl AsRef<str>) {
    if quiet() {
        return;
    }
    if stdout_is_output() {
        eprint!("{}", text.as_ref());
    } else {
        print!("{}", text.as_ref());
    }
}

/// `warning: <message>` on standard error, one prefix per line.
pub fn warn(message: impl AsRef<str>) {
    if quiet() {
        return;
    }
    for line in message.as_ref().lines() {
        eprintln!("warning: {line}");
    }
}

fn visible() -> bool {
    !quiet() && std::io::stderr().is_terminal()
}

/// A progress bar over `len` units (`{msg} [bar] pos/len unit (elapsed)`).
pub fn progress(len: u64, unit: &str, message: impl Into<String>) -> ProgressBar {
    if !visible() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, eta {{eta}})");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(message.into());
    pb
}

/// A spinner for work of unknown length (a Verilator build, Yosys).
pub fn spinner(message: impl Into<String>) -> ProgressBar {
    if !visible() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        pb.set_style(style);
    }
    pb.set_message(message.into());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}
