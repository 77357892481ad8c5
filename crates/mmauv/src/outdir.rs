//! Output folders that mmauv owns, safely: one process at a time, its own files only.
//!
//! An [`OutputDir`] is a folder mmauv writes a run, a campaign, a shard or a merge into:
//! - **A lock** (`.mmauv.lock`, an OS file lock held for the whole write, with the holder's
//!   PID and command inside): a second mmauv on the same folder is refused with the holder's
//!   PID. The OS releases the lock of a killed process, so a stale lock file is simply taken
//!   over (its PID is then overwritten).
//! - **A manifest** (`.mmauv-files`): every file and folder mmauv wrote there, and what the
//!   folder holds (a run or a campaign). mmauv removes or replaces only what the manifest
//!   lists; a folder holding anything else is refused unless the caller forces it, and even then
//!   mmauv writes beside those files, never over them.
//! - **Leftovers**: temporary files of a killed mmauv (`.NAME.tmp-PID`) are removed when the
//!   folder is opened: the lock guarantees no other mmauv is writing them.
//!
//! File locks are advisory and, on network file systems, only as good as the server's locking.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::output::{AtomicFile, write_atomic};

/// The lock file.
pub const LOCK: &str = ".mmauv.lock";
/// The manifest.
pub const MANIFEST: &str = ".mmauv-files";

/// What an output folder holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holds {
    /// One run (`mmauv run`).
    Run,
    /// A campaign, a shard of one, or a merge.
    Campaign,
    /// A comparison of controllers (`mmauv compare`).
    Comparison,
    /// A tuning (`mmauv tune`).
    Tuning,
}

impl Holds {
    const ALL: [Holds; 4] = [
        Holds::Run,
        Holds::Campaign,
        Holds::Comparison,
        Holds::Tuning,
    ];

    fn word(self) -> &'static str {
        match self {
            Holds::Run => "run",
            Holds::Campaign => "campaign",
            Holds::Comparison => "comparison",
            Holds::Tuning => "tuning",
        }
    }
}

/// Why a folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DirError {
    /// Another mmauv is writing it.
    #[error(
        "{} is in use by another mmauv ({holder}): wait for it to finish, or choose another --out",
        path.display()
    )]
    Locked {
        /// The folder.
        path: PathBuf,
        /// What the lock file says of its holder (`pid N: command`).
        holder: String,
    },
    /// It holds files mmauv did not write.
    #[error(
        "{} holds files mmauv did not write ({}); choose another --out, or add --force to write beside them (mmauv never deletes or replaces files it did not write)",
        path.display(),
        list(names)
    )]
    Foreign {
        /// The folder.
        path: PathBuf,
        /// The files.
        names: Vec<String>,
    },
    /// Even with `--force`, a file mmauv must write has the name of one it did not write.
    #[error(
        "{}: {name} was not written by mmauv, and mmauv would have to replace it; move it away or choose another --out",
        path.display()
    )]
    Collision {
        /// The folder.
        path: PathBuf,
        /// The file.
        name: String,
    },
    /// It holds the other kind of output.
    #[error(
        "{} holds a {} written by mmauv, not a {}: choose another --out",
        path.display(),
        found.word(),
        wanted.word()
    )]
    Holds {
        /// The folder.
        path: PathBuf,
        /// What it holds.
        found: Holds,
        /// What was to be written.
        wanted: Holds,
    },
    /// An I/O error.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
}

fn list(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(5).map(String::as_str).collect();
    let more = names.len().saturating_sub(shown.len());
    if more > 0 {
        format!("{} and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

fn at(path: &Path) -> impl FnOnce(io::Error) -> DirError + '_ {
    move |source| DirError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// True for the name of a temporary file of mmauv's: `.NAME.tmp-PID` or
/// `.mmauv-write-test-PID`.
pub fn is_leftover(name: &str) -> bool {
    let pid_suffix = |rest: &str| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit());
    name.starts_with('.')
        && (name
            .rsplit_once(".tmp-")
            .is_some_and(|(head, pid)| head.len() > 1 && pid_suffix(pid))
            || name
                .strip_prefix(".mmauv-write-test-")
                .is_some_and(pid_suffix))
}

/// An output folder held by this process.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    holds: Holds,
    /// mmauv's files being removed on a thread of their own ([`OutputDir::remove_meanwhile`]).
    removing: Option<Removing>,
    /// Held for the lifetime of the value: dropping it releases the lock (after the thread
    /// removing files has ended).
    _lock: File,
    /// What mmauv wrote here (file and folder names relative to the folder).
    own: BTreeSet<String>,
    /// What was there and is not mmauv's (with `force`).
    foreign: BTreeSet<String>,
    /// Leftover temporary files removed on opening.
    removed: Vec<String>,
}

/// The thread of [`OutputDir::remove_meanwhile`] and what it removes.
#[derive(Debug)]
struct Removing {
    names: BTreeSet<String>,
    thread: std::thread::JoinHandle<Result<(), DirError>>,
}

impl Drop for OutputDir {
    /// Waits for the files being removed, so that nothing is removed once the folder is
    /// released (an error then leaves their names in the manifest; the next opening forgets
    /// those that are gone).
    fn drop(&mut self) {
        if let Some(r) = self.removing.take() {
            let _ = r.thread.join();
        }
    }
}

impl OutputDir {
    /// Creates `path` if needed and takes it for `holds`: locks it, removes leftovers of a killed
    /// mmauv, and checks that it holds only mmauv's files of the same kind (or, with `force`,
    /// that mmauv's own files are of the same kind; foreign files are then kept and never
    /// written over) and that none of the files mmauv is about to write, `will_write`, is
    /// taken by a foreign one. Refused, it leaves the folder as it was.
    pub fn open(
        path: &Path,
        holds: Holds,
        force: bool,
        will_write: &[&str],
    ) -> Result<Self, DirError> {
        let existed = path.exists();
        let had = |name: &str| path.join(name).exists();
        let (had_lock, had_manifest) = (had(LOCK), had(MANIFEST));
        let opened = Self::open_inner(path, holds, force, will_write);
        if opened.is_err() && !matches!(opened, Err(DirError::Locked { .. })) {
            // Refused: leave the folder as it was (no lock file, no folder if it was made here).
            if !had_manifest {
                let _ = fs::remove_file(path.join(MANIFEST));
            }
            if !had_lock {
                let _ = fs::remove_file(path.join(LOCK));
            }
            if !existed {
                let _ = fs::remove_dir(path);
            }
        }
        opened
    }

    fn open_inner(
        path: &Path,
        holds: Holds,
        force: bool,
        will_write: &[&str],
    ) -> Result<Self, DirError> {
        fs::create_dir_all(path).map_err(at(path))?;
        let lock_path = path.join(LOCK);
        let mut lock = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(at(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = lock.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(DirError::Locked {
                    path: path.to_path_buf(),
                    holder: if holder.is_empty() {
                        "its PID is not written yet".into()
                    } else {
                        holder.to_string()
                    },
                });
            }
            Err(TryLockError::Error(e)) => return Err(at(&lock_path)(e)),
        }
        let me = format!(
            "pid {}: {}\n",
            std::process::id(),
            std::env::args().collect::<Vec<_>>().join(" ")
        );
        lock.set_len(0)
            .and_then(|_| lock.rewind())
            .and_then(|_| lock.write_all(me.as_bytes()))
            .and_then(|_| lock.flush())
            .map_err(at(&lock_path))?;

        let (found, own) = read_manifest(path)?;
        if let Some(found) = found
            && found != holds
        {
            return Err(DirError::Holds {
                path: path.to_path_buf(),
                found,
                wanted: holds,
            });
        }
        let mut removed = Vec::new();
        let mut foreign = BTreeSet::new();
        for entry in fs::read_dir(path).map_err(at(path))? {
            let entry = entry.map_err(at(path))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name == LOCK || name == MANIFEST {
                continue;
            }
            if is_leftover(&name) {
                if fs::remove_file(entry.path()).is_ok() {
                    removed.push(name);
                }
                continue;
            }
            if !own.contains(&name) {
                foreign.insert(name);
            }
        }
        // Inside mmauv's own folders too (a run kept in a campaign's `worst/`): a file put
        // there by someone else would stop the folder from being replaced whole.
        let mut inside = Vec::new();
        for name in &own {
            let sub = path.join(name);
            if fs::symlink_metadata(&sub).is_ok_and(|m| m.is_dir()) {
                mmauv_tree(&sub, name, false, &mut inside).map_err(at(&sub))?;
            }
        }
        if (!foreign.is_empty() || !inside.is_empty()) && !force {
            return Err(DirError::Foreign {
                path: path.to_path_buf(),
                names: foreign.into_iter().chain(inside).collect(),
            });
        }
        let mut dir = OutputDir {
            path: path.to_path_buf(),
            holds,
            removing: None,
            _lock: lock,
            own,
            foreign,
            removed,
        };
        dir.check_free(will_write)?;
        // Entries of the manifest that are gone are forgotten.
        dir.own.retain(|name| path.join(name).exists());
        dir.save_manifest()?;
        Ok(dir)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Leftover temporary files of a killed mmauv that opening removed.
    pub fn removed(&self) -> &[String] {
        &self.removed
    }

    /// True when mmauv wrote `name` here (an earlier run, or this one).
    pub fn owns(&self, name: &str) -> bool {
        self.own.contains(name)
    }

    /// What mmauv wrote here, by name.
    pub fn own(&self) -> impl Iterator<Item = &str> {
        self.own.iter().map(String::as_str)
    }

    fn save_manifest(&self) -> Result<(), DirError> {
        let mut text = format!(
            "# files mmauv wrote in this folder, which holds a {}\nholds {}\n",
            self.holds.word(),
            self.holds.word()
        );
        for name in &self.own {
            text.push_str(name);
            text.push('\n');
        }
        let path = self.path.join(MANIFEST);
        write_atomic(&path, |f| f.write_all(text.as_bytes())).map_err(at(&path))
    }

    /// Fails when any of `names` is taken by a file mmauv did not write (with `force`), so that
    /// nothing is started that could not be finished.
    pub fn check_free(&self, names: &[&str]) -> Result<(), DirError> {
        match names.iter().find(|n| self.foreign.contains(**n)) {
            Some(name) => Err(DirError::Collision {
                path: self.path.clone(),
                name: name.to_string(),
            }),
            None => Ok(()),
        }
    }

    /// Claims `name` for mmauv: recorded in the manifest before it is written, so that the
    /// folder never holds a file of mmauv's the manifest does not list. Fails on a foreign file
    /// of that name.
    pub fn claim(&mut self, name: &str) -> Result<PathBuf, DirError> {
        self.wait_for(name)?;
        if self.foreign.contains(name) {
            return Err(DirError::Collision {
                path: self.path.clone(),
                name: name.to_string(),
            });
        }
        if self.own.insert(name.to_string()) {
            self.save_manifest()?;
        }
        Ok(self.path.join(name))
    }

    /// Starts writing `name` atomically (claimed first).
    pub fn create(&mut self, name: &str) -> Result<AtomicFile, DirError> {
        let path = self.claim(name)?;
        AtomicFile::create(&path).map_err(at(&path))
    }

    /// Writes `name` atomically (claimed first).
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut File) -> io::Result<()>,
    ) -> Result<PathBuf, DirError> {
        let path = self.claim(name)?;
        write_atomic(&path, write).map_err(at(&path))?;
        Ok(path)
    }

    /// Removes `name` if mmauv wrote it (a file or a folder); does nothing for anything else.
    pub fn remove(&mut self, name: &str) -> Result<(), DirError> {
        self.wait_for(name)?;
        if self.remove_unsaved(name)? {
            self.save_manifest()?;
        }
        Ok(())
    }

    /// [`OutputDir::remove`] without saving the manifest: true when `name` was mmauv's and is
    /// gone. (An entry left in the manifest for a file that is gone is forgotten when the
    /// folder is next opened.)
    fn remove_unsaved(&mut self, name: &str) -> Result<bool, DirError> {
        if !self.own.contains(name) {
            return Ok(false);
        }
        let path = self.path.join(name);
        remove_own(&path)?;
        self.own.remove(name);
        Ok(true)
    }

    /// Removes every file and folder mmauv wrote here except `keep`, saving the manifest once.
    pub fn remove_all_but(&mut self, keep: &[&str]) -> Result<(), DirError> {
        self.settle()?;
        let names: Vec<String> = self.own_but(keep).collect();
        let mut removed = false;
        for name in names {
            match self.remove_unsaved(&name) {
                Ok(gone) => removed |= gone,
                Err(e) => {
                    // What is gone so far leaves the manifest all the same.
                    let _ = self.save_manifest();
                    return Err(e);
                }
            }
        }
        if removed {
            self.save_manifest()?;
        }
        Ok(())
    }

    /// [`OutputDir::remove_all_but`] on a thread of its own, while the caller goes on: for
    /// files that are written again only later, if at all (a campaign's old outputs go while
    /// its runs compute). The manifest lists them until [`OutputDir::settle`]. Claiming,
    /// writing or removing one of them first waits for the thread, and so does dropping the
    /// folder: nothing is removed once the folder is released.
    pub fn remove_meanwhile(&mut self, keep: &[&str]) -> Result<(), DirError> {
        self.settle()?;
        let names: BTreeSet<String> = self.own_but(keep).collect();
        if names.is_empty() {
            return Ok(());
        }
        let paths: Vec<PathBuf> = names.iter().map(|n| self.path.join(n)).collect();
        let thread = std::thread::Builder::new()
            .name("mmauv-remove".into())
            .spawn(move || paths.iter().try_for_each(|p| remove_own(p)))
            .map_err(at(&self.path))?;
        self.removing = Some(Removing { names, thread });
        Ok(())
    }

    /// Waits for [`OutputDir::remove_meanwhile`]'s files to be gone, and saves the manifest
    /// without them (without those that are gone, after an error).
    pub fn settle(&mut self) -> Result<(), DirError> {
        let Some(r) = self.removing.take() else {
            return Ok(());
        };
        let result = r.thread.join().unwrap_or_else(|_| {
            Err(at(&self.path)(io::Error::other(
                "the thread removing mmauv's files panicked",
            )))
        });
        let path = &self.path;
        self.own.retain(|n| {
            !r.names.contains(n) || (result.is_err() && fs::symlink_metadata(path.join(n)).is_ok())
        });
        self.save_manifest()?;
        result
    }

    /// The names of what mmauv wrote here, but `keep`.
    fn own_but<'a>(&'a self, keep: &'a [&str]) -> impl Iterator<Item = String> + 'a {
        self.own
            .iter()
            .filter(|n| !keep.contains(&n.as_str()))
            .cloned()
    }

    /// Waits for [`OutputDir::remove_meanwhile`] when it is removing `name`.
    fn wait_for(&mut self, name: &str) -> Result<(), DirError> {
        if self
            .removing
            .as_ref()
            .is_some_and(|r| r.names.contains(name))
        {
            self.settle()?;
        }
        Ok(())
    }
}

/// Removes `path`, a file or folder mmauv wrote (of a folder, only what is mmauv's:
/// [`mmauv_tree`]); nothing when it is gone already.
fn remove_own(path: &Path) -> Result<(), DirError> {
    let gone = match fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => remove_mmauv_tree(path),
        Ok(_) => fs::remove_file(path),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    };
    gone.map_err(at(path))
}

/// Walks a folder mmauv wrote (a run's folder inside a campaign, a comparison's
/// per-controller folders), adding to `foreign` the paths (from `prefix`) of what is not
/// mmauv's and, with `remove`, removing what is, and the folder when nothing else is left in it.
/// In a folder with a manifest, mmauv's are the files and folders it lists (and its lock,
/// manifest and leftover temporary files); in a folder without one (a campaign's `worst/`),
/// only its sub-folders that have a manifest. Anything else (a file a user put there) stays,
/// and so does its folder.
fn mmauv_tree(dir: &Path, prefix: &str, remove: bool, foreign: &mut Vec<String>) -> io::Result<()> {
    let has_manifest = dir.join(MANIFEST).exists();
    let own = match read_manifest(dir) {
        Ok((_, own)) => own,
        Err(_) => BTreeSet::new(),
    };
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        let listed = has_manifest && own.contains(&name);
        let shown = format!("{prefix}/{name}");
        if entry.file_type()?.is_dir() {
            if listed || path.join(MANIFEST).exists() {
                mmauv_tree(&path, &shown, remove, foreign)?;
            } else {
                foreign.push(shown + "/");
            }
        } else if listed
            || (has_manifest && (name == LOCK || name == MANIFEST || is_leftover(&name)))
        {
            // The manifest goes last, once nothing it lists is left.
            if remove && name != MANIFEST {
                fs::remove_file(&path)?;
            }
        } else {
            foreign.push(shown);
        }
    }
    if remove {
        if has_manifest {
            fs::remove_file(dir.join(MANIFEST))?;
        }
        if let Err(e) = fs::remove_dir(dir) {
            // Something of someone else's is left: the folder stays with it.
            if fs::read_dir(dir)?.next().is_none() {
                return Err(e);
            }
        }
    }
    Ok(())
}

/// Removes what mmauv wrote in a folder mmauv wrote, and the folder when nothing else is left
/// ([`mmauv_tree`]).
fn remove_mmauv_tree(dir: &Path) -> io::Result<()> {
    mmauv_tree(dir, "", true, &mut Vec::new())
}

/// What the manifest of `dir` says: what the folder holds and the names mmauv wrote.
fn read_manifest(dir: &Path) -> Result<(Option<Holds>, BTreeSet<String>), DirError> {
    let path = dir.join(MANIFEST);
    let text = match fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok((None, BTreeSet::new())),
        Err(e) => return Err(at(&path)(e)),
    };
    let mut holds = None;
    let mut own = BTreeSet::new();
    for line in text.lines() {
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        match line.strip_prefix("holds ") {
            Some(word) if Holds::ALL.iter().any(|h| h.word() == word) => {
                holds = Holds::ALL.into_iter().find(|h| h.word() == word);
            }
            // A name is one path component: anything else is not mmauv's manifest entry.
            _ if !line.contains('/') && line != "." && line != ".." => {
                own.insert(line.to_string());
            }
            _ => {}
        }
    }
    Ok((holds, own))
}

/// What `dir` holds according to its manifest, if it has one.
pub fn holds(dir: &Path) -> Option<Holds> {
    read_manifest(dir).ok().and_then(|(h, _)| h)
}

/// A shared lock on a folder mmauv wrote, to read it while no mmauv writes it (a merge reads
/// its shards so). Released when dropped.
#[derive(Debug)]
pub struct ReadLock {
    _file: Option<File>,
}

/// Takes a shared lock on `dir`, refused while an mmauv holds it for writing. A folder without a
/// lock file (written by an older mmauv, or copied) is read without one.
pub fn read_lock(dir: &Path) -> Result<ReadLock, DirError> {
    let path = dir.join(LOCK);
    let mut file = match File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(ReadLock { _file: None }),
        Err(e) => return Err(at(&path)(e)),
    };
    match file.try_lock_shared() {
        Ok(()) => Ok(ReadLock { _file: Some(file) }),
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            Err(DirError::Locked {
                path: dir.to_path_buf(),
                holder: holder.trim().to_string(),
            })
        }
        Err(TryLockError::Error(e)) => Err(at(&path)(e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftovers_are_recognised_by_their_names_only() {
        assert!(is_leftover(".timeseries.csv.tmp-1234"));
        assert!(is_leftover(".mmauv-write-test-77"));
        assert!(!is_leftover("timeseries.csv"));
        assert!(!is_leftover(".tmp-12"));
        assert!(!is_leftover(".notes.tmp-draft"));
        assert!(!is_leftover("x.tmp-12"));
    }

    /// Replacing a folder mmauv wrote removes what mmauv wrote in it, down the tree, and
    /// nothing a user put there.
    #[test]
    fn removing_an_owned_folder_keeps_what_a_user_put_inside() {
        let tmp = tempfile::tempdir().unwrap();
        let mut top = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        let worst = top.claim("worst").unwrap();
        for (run, user_file) in [("01-run3", false), ("02-run9", true)] {
            let path = worst.join(run);
            let mut d = OutputDir::open(&path, Holds::Run, false, &[]).unwrap();
            d.write("summary.json", |f| f.write_all(b"{}")).unwrap();
            drop(d);
            if user_file {
                std::fs::write(path.join("my-notes.txt"), "mine").unwrap();
            }
        }
        std::fs::write(worst.join("README-mine.txt"), "mine").unwrap();
        top.remove("worst").unwrap();
        assert!(!worst.join("01-run3").exists(), "mmauv's own run is gone");
        assert!(!worst.join("02-run9/summary.json").exists());
        assert_eq!(
            std::fs::read_to_string(worst.join("02-run9/my-notes.txt")).unwrap(),
            "mine"
        );
        assert!(worst.join("README-mine.txt").exists());
        assert!(!top.owns("worst"));
        // With nothing of a user's inside, the folder goes whole.
        let again = tmp.path().join("again");
        let mut d = OutputDir::open(&again, Holds::Comparison, false, &[]).unwrap();
        let sub = d.claim("pid").unwrap();
        let mut r = OutputDir::open(&sub, Holds::Run, false, &[]).unwrap();
        r.write("summary.json", |f| f.write_all(b"{}")).unwrap();
        drop(r);
        d.remove("pid").unwrap();
        assert!(!sub.exists());
        assert_eq!(holds(&again), Some(Holds::Comparison));
    }

    /// Files removed meanwhile are gone once settled and no longer listed; claiming one of
    /// them waits for the removal (the new file is not removed); what is kept stays, a user's
    /// file inside an own folder too; dropping the folder waits as well.
    #[test]
    fn files_removed_meanwhile_are_gone_before_their_names_are_written_again() {
        let tmp = tempfile::tempdir().unwrap();
        let mut d = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        for name in ["a.csv", "b.csv", "keep.toml"] {
            d.write(name, |f| f.write_all(&vec![b'x'; 1 << 20]))
                .unwrap();
        }
        let sub = d.claim("worst").unwrap();
        let mut run = OutputDir::open(&sub.join("01-run1"), Holds::Run, false, &[]).unwrap();
        run.write("summary.json", |f| f.write_all(b"{}")).unwrap();
        drop(run);
        std::fs::write(sub.join("01-run1/mine.txt"), "mine").unwrap();

        d.remove_meanwhile(&["keep.toml"]).unwrap();
        d.write("a.csv", |f| f.write_all(b"new")).unwrap();
        d.settle().unwrap();
        assert_eq!(std::fs::read(tmp.path().join("a.csv")).unwrap(), b"new");
        assert!(!tmp.path().join("b.csv").exists());
        assert!(tmp.path().join("keep.toml").exists());
        assert_eq!(
            std::fs::read_to_string(sub.join("01-run1/mine.txt")).unwrap(),
            "mine"
        );
        assert!(!sub.join("01-run1/summary.json").exists());
        let listed: Vec<&str> = d.own().collect();
        assert_eq!(listed, ["a.csv", "keep.toml"]);
        drop(d);
        assert_eq!(read_manifest(tmp.path()).unwrap().1.len(), 2);

        // Dropped while removing: the files are gone when the folder is released. (The user's
        // file keeps `worst/` there, now a folder of the user's: `force` writes beside it.)
        let mut d = OutputDir::open(tmp.path(), Holds::Campaign, true, &[]).unwrap();
        d.remove_meanwhile(&[]).unwrap();
        drop(d);
        assert!(!tmp.path().join("a.csv").exists() && !tmp.path().join("keep.toml").exists());
    }

    #[test]
    fn a_folder_is_held_by_one_owner_and_released_on_drop() {
        let tmp = tempfile::tempdir().unwrap();
        let a = OutputDir::open(tmp.path(), Holds::Run, false, &[]).unwrap();
        // The lock is per open file description: a second open in the same process conflicts
        // like another process's would.
        match OutputDir::open(tmp.path(), Holds::Run, false, &[]) {
            Err(DirError::Locked { holder, .. }) => {
                assert!(
                    holder.contains(&format!("pid {}", std::process::id())),
                    "{holder}"
                )
            }
            other => panic!("expected Locked, got {other:?}"),
        }
        drop(a);
        OutputDir::open(tmp.path(), Holds::Run, false, &[]).unwrap();
    }

    #[test]
    fn foreign_files_are_refused_and_never_replaced() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("notes.txt"), "mine").unwrap();
        std::fs::write(tmp.path().join("summary.json"), "mine too").unwrap();
        std::fs::write(tmp.path().join(".x.csv.tmp-99"), "left over").unwrap();
        match OutputDir::open(tmp.path(), Holds::Run, false, &[]) {
            Err(e @ DirError::Foreign { .. }) => {
                let msg = e.to_string();
                assert!(
                    msg.contains("notes.txt") && msg.contains("--force"),
                    "{msg}"
                );
            }
            other => panic!("expected Foreign, got {other:?}"),
        }
        // The leftover went at the first opening already (the lock was held).
        assert!(!tmp.path().join(".x.csv.tmp-99").exists());
        std::fs::write(tmp.path().join(".y.csv.tmp-98"), "left over").unwrap();
        let mut d = OutputDir::open(tmp.path(), Holds::Run, true, &[]).unwrap();
        assert_eq!(d.removed(), [".y.csv.tmp-98"]);
        d.write("timeseries.csv", |f| f.write_all(b"t\n")).unwrap();
        assert!(matches!(
            d.write("summary.json", |f| f.write_all(b"{}")),
            Err(DirError::Collision { .. })
        ));
        d.remove("notes.txt").unwrap();
        d.remove_all_but(&[]).unwrap();
        assert_eq!(
            std::fs::read_to_string(tmp.path().join("notes.txt")).unwrap(),
            "mine"
        );
        assert!(!tmp.path().join("timeseries.csv").exists());
    }

    #[test]
    fn a_folder_of_one_kind_is_refused_for_the_other() {
        let tmp = tempfile::tempdir().unwrap();
        let mut d = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        d.write("runs.jsonl", |_| Ok(())).unwrap();
        drop(d);
        assert!(matches!(
            OutputDir::open(tmp.path(), Holds::Run, true, &[]),
            Err(DirError::Holds {
                found: Holds::Campaign,
                ..
            })
        ));
        let d = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        assert!(d.owns("runs.jsonl"));
    }
}
