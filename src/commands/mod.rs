//! One module per command. Each takes its plain config (crate::config), prints its report and
//! returns `Err` for a non-zero exit: bad input (exit 2) or failed work (exit 1).

/// `println!` for the commands' reports, through [`print_out`].
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::commands::print_out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` for the commands' notes, through [`print_err`].
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::commands::print_err(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub mod compare;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod simulate;
pub mod sweep;

use std::path::PathBuf;

use crate::error::{Error, Result};

/// Bad `--out` before anything is run or written (exit 2, docs/outputs.md): a file, or a
/// symbolic link to nothing, where a folder of the `outputs` goes, or a folder where one of them
/// is written. `rpl plan`, `rpl simulate` and `rpl sweep` (with `--merge`) check their outputs
/// with it.
pub(crate) fn check_outputs(outputs: &[PathBuf]) -> Result<()> {
    for path in outputs {
        if path.is_dir() {
            return Err(Error::Argument(format!(
                "--out: {} is a folder, where rpl writes a file (remove it or choose another --out)",
                path.display()
            )));
        }
        for folder in path.ancestors().skip(1) {
            let found = std::fs::metadata(folder);
            if found.as_ref().is_ok_and(|m| !m.is_dir()) {
                return Err(Error::Argument(format!(
                    "--out: {} is a file, where rpl needs a folder (choose another --out)",
                    folder.display()
                )));
            }
            if found.is_err() && std::fs::symlink_metadata(folder).is_ok() {
                return Err(Error::Argument(format!(
                    "--out: {} is a symbolic link to nothing, where rpl needs a folder \
                     (choose another --out)",
                    folder.display()
                )));
            }
        }
    }
    Ok(())
}

/// Writes a report to stdout. One that cannot be written (its reader stopped reading:
/// `rpl plan … | head -1`) is dropped: the work goes on, its files are written and the exit code
/// is the work's (docs/scripting.md, "Exit codes"), where `print!` would panic.
pub fn print_out(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_fmt(args);
}

/// [`print_out`] for stderr: notes, warnings and the error line.
pub fn print_err(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_fmt(args);
}
