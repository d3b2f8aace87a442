//! A results folder written whole or not at all. A run writes its files into a fresh hidden
//! sibling of the folder (`.NAME.partial-PID-N`); [`StagedFolder::commit`] then moves the old
//! folder aside (`.NAME.old-PID-N`), renames the new one into its place and removes the old
//! one. So the folder holds one run's complete files, or (killed between the two renames)
//! none: never the files of two runs, never a partial file. A process killed while writing
//! leaves only its hidden siblings, which the next [`StagedFolder::create`] of the same folder
//! removes once that process is gone.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A folder being written; see the module's documentation.
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    staging: PathBuf,
    done: bool,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The files a run writes into its folder.
pub const RESULT_FILES: [&str; 7] = [
    "activations.sto",
    "forces.sto",
    "joint_reactions.sto",
    "joint_reactions_BW.sto",
    "generalized_forces.sto",
    "internal_loads.sto",
    "summary.json",
];

/// Besides [`RESULT_FILES`], what a results folder may hold and a new run replaces: a study's
/// record of the run.
const RECORDS: [&str; 1] = ["run.json"];

/// Whether `name` may be in a results folder that a new run replaces whole: a result file, a
/// study's record, the IK files of `run --markers`, or a hidden file (an earlier version's
/// temporary file).
fn replaceable(name: &str) -> bool {
    RESULT_FILES.contains(&name)
        || RECORDS.contains(&name)
        || name.ends_with("_ik.mot")
        || name.ends_with("_ik_marker_errors.sto")
        || name.starts_with('.')
}

/// Checks, writing nothing, that `target` can become a results folder: it is a folder of an
/// earlier run (only result files), an empty folder or a new one in a place that can be
/// written. A folder holding other files is refused, since the run replaces it whole.
pub fn check(target: &Path) -> io::Result<()> {
    let refuse = |kind: io::ErrorKind, what: String| Err(io::Error::new(kind, what));
    if target.file_name().is_none() {
        return refuse(
            io::ErrorKind::InvalidInput,
            format!("{} names no folder: give a folder's name", target.display()),
        );
    }
    if target.exists() {
        if !target.is_dir() {
            return refuse(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} is a file, not a folder: give a folder (new or of an earlier run)",
                    target.display()
                ),
            );
        }
        let mut foreign: Vec<String> = std::fs::read_dir(target)?
            .flatten()
            .filter(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                !replaceable(&name) || e.path().is_dir()
            })
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        if !foreign.is_empty() {
            foreign.sort();
            let more = foreign.len().saturating_sub(3);
            foreign.truncate(3);
            return refuse(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} holds files that are not a run's results ({}{}); a run replaces its folder whole: give a new or empty folder, or one of an earlier run",
                    target.display(),
                    foreign.join(", "),
                    if more > 0 { format!(" and {more} more") } else { String::new() }
                ),
            );
        }
    }
    // the nearest existing folder above must take a new folder
    let mut above = folder_parent(target).unwrap_or_else(|| PathBuf::from("."));
    while !above.exists() {
        match folder_parent(&above) {
            Some(p) if p != above => above = p,
            _ => break,
        }
    }
    if above.exists() && !above.is_dir() {
        return refuse(
            io::ErrorKind::NotADirectory,
            format!("{} is a file, not a folder", above.display()),
        );
    }
    writable(&above).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!("{}: cannot create a folder there: {e}", above.display()),
        )
    })
}

/// Whether the process may create entries in folder `dir` (its permissions for this user, a
/// read-only file system), asked without writing anything.
fn writable(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(dir.as_os_str().as_bytes())
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        // SAFETY: access only reads the NUL-terminated path it is given.
        if unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) } != 0 {
            return Err(io::Error::last_os_error());
        }
        Ok(())
    }
    #[cfg(not(unix))]
    {
        if std::fs::metadata(dir)?.permissions().readonly() {
            return Err(io::Error::new(
                io::ErrorKind::PermissionDenied,
                "the folder is read-only",
            ));
        }
        Ok(())
    }
}

/// Removes a results folder whole: renamed aside first (so it never holds part of its files),
/// then deleted. A folder that is absent is no error.
pub fn remove(target: &Path) -> io::Result<()> {
    if !target.is_dir() {
        return Ok(());
    }
    let name = target.file_name().unwrap_or_default().to_string_lossy();
    let aside = target.with_file_name(format!(
        "{}{}-{}",
        sibling_prefixes(&name)[1],
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::rename(target, &aside)?;
    std::fs::remove_dir_all(&aside)
}

/// `.NAME.partial-` or `.NAME.old-`: the prefixes of a folder's hidden siblings.
fn sibling_prefixes(name: &str) -> [String; 2] {
    [format!(".{name}.partial-"), format!(".{name}.old-")]
}

/// Whether process `pid` is running (where `/proc` tells; elsewhere assumed so, and nothing
/// is removed).
pub(crate) fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}

/// Removes the hidden siblings of `target` that processes no longer running left.
pub fn remove_stale(target: &Path) -> io::Result<usize> {
    let (Some(parent), Some(name)) = (folder_parent(target), target.file_name()) else {
        return Ok(0);
    };
    let name = name.to_string_lossy();
    let Ok(entries) = std::fs::read_dir(&parent) else {
        return Ok(0);
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        for prefix in sibling_prefixes(&name) {
            let Some(rest) = file.strip_prefix(&prefix) else {
                continue;
            };
            let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
            if pid.is_some_and(|p| p != std::process::id() && !alive(p)) {
                std::fs::remove_dir_all(e.path())?;
                removed += 1;
            }
        }
    }
    Ok(removed)
}

fn folder_parent(target: &Path) -> Option<PathBuf> {
    let parent = target.parent()?;
    Some(if parent.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        parent.to_path_buf()
    })
}

impl StagedFolder {
    /// Starts writing `target`: removes stale hidden siblings, creates the parent folders and
    /// a fresh staging folder. An error (the target is a file or a folder holding other files
    /// than a run's, the place is not writable: see [`check`]) comes before anything else is
    /// done.
    pub fn create(target: &Path) -> io::Result<StagedFolder> {
        check(target)?;
        let name = target
            .file_name()
            .ok_or_else(|| {
                io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("{} names no folder", target.display()),
                )
            })?
            .to_string_lossy()
            .into_owned();
        let parent = folder_parent(target).unwrap_or_else(|| PathBuf::from("."));
        std::fs::create_dir_all(&parent)?;
        remove_stale(target)?;
        let staging = parent.join(format!(
            "{}{}-{}",
            sibling_prefixes(&name)[0],
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&staging)?;
        Ok(StagedFolder {
            target: target.to_path_buf(),
            staging,
            done: false,
        })
    }

    /// Where the files go until [`StagedFolder::commit`].
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the files end in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Puts the written folder in the target's place (see the module's documentation).
    pub fn commit(mut self) -> io::Result<()> {
        self.done = true;
        if !self.target.exists() {
            return std::fs::rename(&self.staging, &self.target);
        }
        let name = self
            .target
            .file_name()
            .unwrap_or_default()
            .to_string_lossy();
        let aside = self.staging.with_file_name(format!(
            "{}{}-{}",
            sibling_prefixes(&name)[1],
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::rename(&self.target, &aside)?;
        std::fs::rename(&self.staging, &self.target)?;
        std::fs::remove_dir_all(&aside)
    }
}

impl Drop for StagedFolder {
    /// A folder not committed (an error, a panic) is removed.
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("myoforce-staged-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A committed folder replaces the old one whole: the old run's files are gone.
    #[test]
    fn commit_replaces_the_old_folder_whole() {
        let d = dir("commit");
        let out = d.join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("summary.json"), "old").unwrap();
        std::fs::write(out.join("internal_loads.sto"), "old").unwrap();
        std::fs::write(out.join(".forces.sto.tmp123"), "half").unwrap();
        let s = StagedFolder::create(&out).unwrap();
        std::fs::write(s.path().join("forces.sto"), "new").unwrap();
        // until the commit the old folder is untouched
        assert_eq!(names(&out).len(), 3);
        s.commit().unwrap();
        assert_eq!(names(&out), vec!["forces.sto"]);
        assert_eq!(names(&d), vec!["out"]);
        let s = StagedFolder::create(&d.join("fresh")).unwrap();
        std::fs::write(s.path().join("a"), "1").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&d.join("fresh")), vec!["a"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A folder dropped without a commit leaves nothing; a dead process's staging folder is
    /// removed by the next run; a file as the target is an error before anything is written.
    #[test]
    fn uncommitted_and_stale_folders_are_removed() {
        let d = dir("stale");
        let out = d.join("out");
        {
            let s = StagedFolder::create(&out).unwrap();
            std::fs::write(s.path().join("x"), "1").unwrap();
        }
        assert!(names(&d).is_empty());
        // pid 0x7fffffff does not run
        let stale = d.join(".out.partial-2147483647-0");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("joint_reactions.sto"), "half").unwrap();
        let s = StagedFolder::create(&out).unwrap();
        assert!(!stale.exists());
        drop(s);
        std::fs::write(d.join("file"), "").unwrap();
        let e = StagedFolder::create(&d.join("file")).unwrap_err();
        assert!(e.to_string().contains("is a file"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
