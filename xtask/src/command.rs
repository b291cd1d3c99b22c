//! Running a check's command: announced by name, failing with it.

use std::process::Command;

/// Runs `cmd` in the workspace root, failing with `what` unless it succeeds.
pub fn run(what: &str, cmd: &mut Command) -> Result<(), String> {
    println!("==> {what}");
    let status = cmd
        .current_dir(crate::sil::workspace_root())
        .status()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}
