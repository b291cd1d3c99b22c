//! Outputs written whole or not at all.
//!
//! A command writes into a staging directory next to `--out`, named
//! `.<name>.incomplete-<pid>`, and renames it to `--out` only when
//! everything succeeded: the previous output, if any, is first renamed to
//! `.<name>.old-<pid>`, the staging directory takes its place, and the old
//! one is removed. A failure drops the staging directory; an interrupt
//! (SIGINT kills the process, whose exit status is then non-zero) leaves it
//! under its `incomplete` name, which no reader takes for a result, and
//! the next run of a command with the same `--out` removes it. Between
//! the two renames (two system calls) `--out` is absent, never mixed.

use std::fs;
use std::path::{Path, PathBuf};

/// A staging directory for the output directory `out`.
pub struct Staging {
    dir: PathBuf,
    out: PathBuf,
    committed: bool,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

impl Staging {
    /// Creates an empty staging directory beside `out` (and `out`'s parent
    /// if missing), after removing those that interrupted runs left there.
    pub fn new(out: &Path) -> Result<Staging, String> {
        let name = match out.components().next_back() {
            Some(std::path::Component::Normal(n)) => n.to_string_lossy().into_owned(),
            _ => {
                return Err(format!(
                    "{}: give the output directory by its name (it is replaced as a whole)",
                    out.display()
                ))
            }
        };
        let parent = out.parent().unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io(parent))?;
        remove_stale(parent, &name);
        let dir = parent.join(format!(".{name}.incomplete-{}", std::process::id()));
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(io(&dir))?;
        }
        fs::create_dir(&dir).map_err(io(&dir))?;
        Ok(Staging {
            dir,
            out: out.to_path_buf(),
            committed: false,
        })
    }

    /// The directory to write into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Puts the staging directory in place of `out`.
    pub fn commit(mut self) -> Result<(), String> {
        let old = self.out.with_file_name(format!(
            ".{}.old-{}",
            self.out
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            std::process::id()
        ));
        let had_old = match fs::symlink_metadata(&self.out) {
            Ok(_) => {
                fs::rename(&self.out, &old).map_err(io(&self.out))?;
                true
            }
            Err(_) => false,
        };
        fs::rename(&self.dir, &self.out).map_err(io(&self.out))?;
        self.committed = true;
        if had_old {
            fs::remove_dir_all(&old)
                .or_else(|_| fs::remove_file(&old))
                .map_err(io(&old))?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.dir);
        }
    }
}

/// Removes `.<name>.incomplete-<pid>` and `.<name>.old-<pid>` entries of
/// `parent` whose process is gone (an interrupted run); those of a running
/// process are left alone.
fn remove_stale(parent: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let pid = [".incomplete-", ".old-"].iter().find_map(|tag| {
            file.strip_prefix(&format!(".{name}{tag}"))
                .and_then(|p| p.parse::<u32>().ok())
        });
        if let Some(pid) = pid {
            let alive = Path::new("/proc").join(pid.to_string()).exists();
            if !alive && pid != std::process::id() {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| {
                (
                    e.file_name().to_string_lossy().into_owned(),
                    fs::read(e.path()).unwrap_or_default(),
                )
            })
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_command_leaves_the_old_output_and_a_committed_one_replaces_it() {
        let root = std::env::temp_dir().join(format!("staging-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        let out = root.join("runs");
        fs::create_dir_all(&out).unwrap();
        fs::write(out.join("old.csv"), "old").unwrap();
        let before = tree(&out);

        // Dropped before commit: the old output is untouched, no staging left.
        {
            let s = Staging::new(&out).unwrap();
            fs::write(s.dir().join("new.csv"), "partial").unwrap();
        }
        assert_eq!(tree(&out), before);
        assert_eq!(fs::read_dir(&root).unwrap().count(), 1);

        // A stale staging directory of a dead process is removed.
        let stale = root.join(".runs.incomplete-4294967294");
        fs::create_dir_all(&stale).unwrap();
        let s = Staging::new(&out).unwrap();
        assert!(!stale.exists());
        fs::write(s.dir().join("new.csv"), "whole").unwrap();
        s.commit().unwrap();
        assert_eq!(tree(&out), vec![("new.csv".into(), b"whole".to_vec())]);
        assert_eq!(fs::read_dir(&root).unwrap().count(), 1);
        // A path that names no directory is refused.
        for bad in ["/", "..", "runs/.."] {
            assert!(Staging::new(Path::new(bad)).is_err(), "{bad}");
        }
        fs::remove_dir_all(&root).unwrap();
    }
}
