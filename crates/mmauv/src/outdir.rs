//! Output folders that mmauv owns, safely: one process at a time, its own files only.
//!
//! An [`OutputDir`] is a folder mmauv writes a run, a campaign, a shard or a merge into:
//! - **A lock**: an OS file lock on the folder itself, held for the whole write, so that deleting
//!   a file cannot lift it. A second mmauv on the same folder is refused with the holder's PID
//!   and command, which the holder writes into `.mmauv.lock` once it has the folder. The OS
//!   releases the lock of a killed process, so a stale lock file is simply overwritten.
//! - **A manifest** (`.mmauv-files`): every file and folder mmauv wrote there, and what the
//!   folder holds (a run or a campaign). mmauv removes or replaces only what the manifest
//!   lists; a folder holding anything else is refused unless the caller forces it, and even then
//!   mmauv writes beside those files, never over them. Inside mmauv's own sub-folders (a kept
//!   run), a user's files are kept and written beside.
//! - **Leftovers**: temporary files of a killed mmauv (`.NAME.tmp-PID`, where the manifest lists
//!   `NAME`: a name is claimed before its temporary file exists) are removed once the folder is
//!   taken; the lock guarantees no other mmauv is writing them.
//! - **Nesting**: a folder inside another output folder of mmauv's is written only by the process
//!   that holds that one (a campaign writing its kept runs), never by a command of its own.
//! - **Links and other users**: mmauv never opens its lock file through a symbolic link or a
//!   second hard link, and trusts a lock file or manifest only when the user running it owns it.
//!
//! What this promises and what it does not, with a shared machine in mind, is written in
//! ARCHITECTURE.md ("What mmauv promises about files"). File locks are advisory and, on network
//! file systems, only as good as the server's locking.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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
    /// It lies inside another output folder of mmauv's, which only the process holding that
    /// one writes into.
    #[error(
        "{} is inside {}, which holds a {} written by mmauv: what is in it is replaced or removed when that {} is written again; choose a folder outside it",
        path.display(),
        outer.display(),
        outer_holds.word(),
        outer_holds.word()
    )]
    Inside {
        /// The folder.
        path: PathBuf,
        /// The output folder it lies in.
        outer: PathBuf,
        /// What that one holds.
        outer_holds: Holds,
    },
    /// mmauv's lock file or manifest there is a link, or not a plain file.
    #[error(
        "{} is {what}: mmauv never writes through a link in an output folder; remove it, or choose another --out",
        path.display()
    )]
    Link {
        /// The file.
        path: PathBuf,
        /// What it is.
        what: &'static str,
    },
    /// mmauv's lock file or manifest there belongs to another user.
    #[error(
        "{} belongs to another user (uid {uid}): mmauv trusts only its own user's lock file and manifest; choose another --out",
        path.display()
    )]
    NotYours {
        /// The file.
        path: PathBuf,
        /// Its owner.
        uid: u32,
    },
    /// A single file to write exists outside an output folder of mmauv's.
    #[error(
        "{} exists, and mmauv replaces a file only in an output folder of its own (one with a {MANIFEST} manifest): choose another name, or move it away",
        path.display()
    )]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// A single file to write would replace one of an output's own files.
    #[error(
        "{} is a file of the {} mmauv wrote in that folder, not one this command writes: choose another name",
        path.display(),
        holds.word()
    )]
    NotReplaceable {
        /// The file.
        path: PathBuf,
        /// What the folder holds.
        holds: Holds,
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

/// True for the name of a temporary file of mmauv's in a folder whose manifest lists `own`:
/// `.NAME.tmp-PID` ([`crate::output::temporary_name`]) where `NAME` is one of `own`, the
/// manifest or the lock file. mmauv claims a name (the manifest lists it) before it writes its
/// temporary file, so a file of this name is one it made; anything else is a user's.
pub fn is_leftover(name: &str, own: &BTreeSet<String>) -> bool {
    name.strip_prefix('.')
        .and_then(|rest| rest.rsplit_once(".tmp-"))
        .is_some_and(|(head, pid)| {
            !pid.is_empty()
                && pid.bytes().all(|b| b.is_ascii_digit())
                && (head == MANIFEST || head == LOCK || own.contains(head))
        })
}

/// The folders this process holds as [`OutputDir`]s (their canonical paths): a folder inside
/// one of them is that one's to write ([`OutputDir::open`]).
static HELD: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn held() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    HELD.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// An output folder held by this process.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    holds: Holds,
    /// mmauv's files being removed on a thread of their own ([`OutputDir::remove_meanwhile`]).
    removing: Option<Removing>,
    /// The folder's canonical path, as [`HELD`] lists it.
    canonical: PathBuf,
    /// The folder, opened and locked for the lifetime of the value: dropping it releases the
    /// lock (after the thread removing files has ended).
    _lock: File,
    /// What mmauv wrote here (file and folder names relative to the folder).
    own: BTreeSet<String>,
    /// What was there and is not mmauv's (with `force`).
    foreign: BTreeSet<String>,
    /// Leftover temporary files removed on opening.
    removed: Vec<String>,
    /// A user's files inside mmauv's own sub-folders (paths from the folder), kept.
    kept: Vec<String>,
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
        let mut held = held();
        if let Some(i) = held.iter().position(|p| *p == self.canonical) {
            held.swap_remove(i);
        }
    }
}

impl OutputDir {
    /// Creates `path` if needed and takes it for `holds`: locks it, checks that it holds only
    /// mmauv's files of the same kind (or, with `force`, that mmauv's own files are of the same
    /// kind; foreign files are then kept and never written over) and that none of the files
    /// mmauv is about to write, `will_write`, is taken by a foreign one, then removes leftovers
    /// of a killed mmauv. Refused, it leaves the folder as it was: every check comes before the
    /// first write.
    ///
    /// A folder inside another output folder of mmauv's (an ancestor with a manifest) is
    /// refused unless this process holds that one: then it is part of that output (a kept run
    /// of a campaign, a controller of a comparison), which has already judged the files in it,
    /// and a user's files there are kept and written beside as with `force`.
    pub fn open(
        path: &Path,
        holds: Holds,
        force: bool,
        will_write: &[&str],
    ) -> Result<Self, DirError> {
        let existed = fs::symlink_metadata(path).is_ok();
        let had_manifest = fs::symlink_metadata(path.join(MANIFEST)).is_ok();
        let opened = Self::open_inner(path, holds, force, will_write, true);
        if opened.is_err() && !matches!(opened, Err(DirError::Locked { .. })) {
            // Refused before anything was written, or failed writing the manifest or the lock
            // file: leave no manifest the folder did not have, and no folder made here.
            if !had_manifest {
                let _ = fs::remove_file(path.join(MANIFEST));
            }
            if !existed {
                let _ = fs::remove_file(path.join(LOCK));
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
        check_enclosing: bool,
    ) -> Result<Self, DirError> {
        let nested = match enclosing(path).filter(|_| check_enclosing) {
            None => false,
            Some(outer) => {
                let canonical = fs::canonicalize(&outer).unwrap_or_else(|_| outer.clone());
                if !held().contains(&canonical) {
                    let outer_holds = self::holds(&outer).unwrap_or(Holds::Run);
                    return Err(DirError::Inside {
                        path: path.to_path_buf(),
                        outer,
                        outer_holds,
                    });
                }
                true
            }
        };
        let force = force || nested;
        fs::create_dir_all(path).map_err(at(path))?;
        let lock = lock_folder(path)?;
        let canonical = fs::canonicalize(path).map_err(at(path))?;
        trusted(&path.join(LOCK))?;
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
        let mut leftovers = Vec::new();
        let mut foreign = BTreeSet::new();
        for entry in fs::read_dir(path).map_err(at(path))? {
            let entry = entry.map_err(at(path))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name == LOCK || name == MANIFEST {
                continue;
            }
            if is_leftover(&name, &own) && !entry.file_type().map_err(at(path))?.is_dir() {
                leftovers.push(name);
            } else if !own.contains(&name) {
                foreign.insert(name);
            }
        }
        if !foreign.is_empty() && !force {
            return Err(DirError::Foreign {
                path: path.to_path_buf(),
                names: foreign.into_iter().collect(),
            });
        }
        if let Some(name) = will_write.iter().find(|n| foreign.contains(**n)) {
            return Err(DirError::Collision {
                path: path.to_path_buf(),
                name: name.to_string(),
            });
        }
        // Inside mmauv's own folders (a run kept in a campaign's `worst/`), a user's files are
        // kept: mmauv removes only its own files there, and writes beside them.
        let mut kept = Vec::new();
        for name in &own {
            let sub = path.join(name);
            if fs::symlink_metadata(&sub).is_ok_and(|m| m.is_dir()) {
                mmauv_tree(&sub, name, false, &mut kept).map_err(at(&sub))?;
            }
        }

        // Taken: from here on mmauv writes.
        let mut removed = Vec::new();
        for name in leftovers {
            if fs::remove_file(path.join(&name)).is_ok() {
                removed.push(name);
            }
        }
        let mut dir = OutputDir {
            path: path.to_path_buf(),
            holds,
            removing: None,
            canonical,
            _lock: lock,
            own,
            foreign,
            removed,
            kept,
        };
        // Entries of the manifest that are gone are forgotten.
        dir.own
            .retain(|name| fs::symlink_metadata(path.join(name)).is_ok());
        dir.save_manifest()?;
        write_holder(path)?;
        held().push(dir.canonical.clone());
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

    /// A user's files inside mmauv's own sub-folders (paths from the folder, a folder's with a
    /// trailing `/`): kept, and written beside.
    pub fn kept(&self) -> &[String] {
        &self.kept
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
/// only its sub-folders that are mmauv's ([`made_by_mmauv`]). Anything else (a file a user put
/// there) stays, and so does its folder. Links are never followed.
fn mmauv_tree(dir: &Path, prefix: &str, remove: bool, foreign: &mut Vec<String>) -> io::Result<()> {
    let has_manifest = fs::symlink_metadata(dir.join(MANIFEST)).is_ok();
    // An untrusted manifest (a link, another user's) lists nothing: everything is foreign.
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
            if listed || made_by_mmauv(&path)? {
                mmauv_tree(&path, &shown, remove, foreign)?;
            } else {
                foreign.push(shown + "/");
            }
        } else if listed
            || name == LOCK
            || is_leftover(&name, &own)
            || (has_manifest && name == MANIFEST)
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

/// True for a folder of mmauv's found where mmauv keeps folders (a campaign's `worst/`): it has
/// a manifest, or it holds nothing but mmauv's lock file and a temporary manifest, or nothing
/// (a process killed between making the folder and writing its manifest).
fn made_by_mmauv(dir: &Path) -> io::Result<bool> {
    if fs::symlink_metadata(dir.join(MANIFEST)).is_ok() {
        return Ok(true);
    }
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.file_type()?.is_dir() || !(name == LOCK || is_leftover(&name, &BTreeSet::new())) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Removes what mmauv wrote in a folder mmauv wrote, and the folder when nothing else is left
/// ([`mmauv_tree`]).
fn remove_mmauv_tree(dir: &Path) -> io::Result<()> {
    mmauv_tree(dir, "", true, &mut Vec::new())
}

/// What the manifest of `dir` says: what the folder holds and the names mmauv wrote.
fn read_manifest(dir: &Path) -> Result<(Option<Holds>, BTreeSet<String>), DirError> {
    let path = dir.join(MANIFEST);
    trusted(&path)?;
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

/// A single file that a command writes beside outputs, not as an output folder of its own (the
/// GIF of `mmauv animate`), taken before any work: in an output folder of mmauv's (one with a
/// manifest), the folder is locked and the name claimed, and a file of that name is replaced
/// only if mmauv wrote it and `replaceable` says it is of this kind; anywhere else, the file
/// must not exist, and it is written only as a new file.
#[derive(Debug)]
pub struct FileTarget {
    path: PathBuf,
    name: String,
    dir: Option<OutputDir>,
}

impl FileTarget {
    /// Takes `path` (see [`FileTarget`]).
    pub fn take(path: &Path, replaceable: impl Fn(&Path) -> bool) -> Result<Self, DirError> {
        let bad = |what: &str| {
            at(path)(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("expected the path of a file, {what}"),
            ))
        };
        let name = path
            .file_name()
            .ok_or_else(|| bad("not of a folder"))?
            .to_str()
            .ok_or_else(|| bad("with a name in UTF-8"))?
            .to_string();
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let exists = fs::symlink_metadata(path).is_ok();
        let dir = match holds(folder) {
            Some(found) => {
                let mut dir = OutputDir::open_inner(folder, found, true, &[&name], false)?;
                if dir.owns(&name) && exists && !replaceable(path) {
                    return Err(DirError::NotReplaceable {
                        path: path.to_path_buf(),
                        holds: found,
                    });
                }
                dir.claim(&name)?;
                Some(dir)
            }
            None if exists => {
                return Err(DirError::Exists {
                    path: path.to_path_buf(),
                });
            }
            None => None,
        };
        Ok(FileTarget {
            path: path.to_path_buf(),
            name,
            dir,
        })
    }

    /// The folder this target holds locked (its canonical path), if it is an output folder of
    /// mmauv's.
    pub fn holds_folder(&self) -> Option<&Path> {
        self.dir.as_ref().map(|d| d.canonical.as_path())
    }

    /// Writes the file atomically; outside an output folder of mmauv's, only as a new file (a
    /// file made there meanwhile is never replaced).
    pub fn write(
        mut self,
        write: impl FnOnce(&mut File) -> io::Result<()>,
    ) -> Result<PathBuf, DirError> {
        match &mut self.dir {
            Some(dir) => dir.write(&self.name, write),
            None => {
                let mut file = AtomicFile::create(&self.path).map_err(at(&self.path))?;
                write(file.file()).map_err(at(&self.path))?;
                match file.commit_new() {
                    Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Err(DirError::Exists {
                        path: self.path.clone(),
                    }),
                    other => other.map_err(at(&self.path)),
                }?;
                Ok(self.path)
            }
        }
    }
}

/// A shared lock on a folder mmauv wrote, to read it while no mmauv writes it (a merge reads
/// its shards so). Released when dropped.
#[derive(Debug)]
pub struct ReadLock {
    _folder: File,
}

/// Takes a shared lock on `dir`, refused while an mmauv holds it for writing.
pub fn read_lock(dir: &Path) -> Result<ReadLock, DirError> {
    let folder = open_folder(dir).map_err(at(dir))?;
    match folder.try_lock_shared() {
        Ok(()) => Ok(ReadLock { _folder: folder }),
        Err(TryLockError::WouldBlock) => Err(DirError::Locked {
            path: dir.to_path_buf(),
            holder: holder(dir),
        }),
        Err(TryLockError::Error(e)) => Err(at(dir)(e)),
    }
}

/// The folder `path` opened to be locked: on Unix the folder itself, so that removing a file
/// cannot lift the lock; elsewhere, where a folder cannot be opened as a file, its lock file.
fn open_folder(path: &Path) -> io::Result<File> {
    if cfg!(unix) {
        File::open(path)
    } else {
        OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path.join(LOCK))
    }
}

/// Locks `path` (an existing folder) for this process, or says who holds it.
fn lock_folder(path: &Path) -> Result<File, DirError> {
    let folder = open_folder(path).map_err(at(path))?;
    match folder.try_lock() {
        Ok(()) => Ok(folder),
        Err(TryLockError::WouldBlock) => Err(DirError::Locked {
            path: path.to_path_buf(),
            holder: holder(path),
        }),
        Err(TryLockError::Error(e)) => Err(at(path)(e)),
    }
}

/// Who holds `path`'s lock: a merge reading it (a shared lock, which writes nothing), or the
/// writer its lock file names, while that process runs.
fn holder(path: &Path) -> String {
    if open_folder(path).is_ok_and(|f| f.try_lock_shared().is_ok()) {
        return "a merge is reading it".into();
    }
    let mut text = String::new();
    let read = trusted(&path.join(LOCK)).is_ok()
        && open_no_follow(&path.join(LOCK), false)
            .and_then(|mut f| f.read_to_string(&mut text))
            .is_ok();
    let text = text.trim();
    let pid = text
        .strip_prefix("pid ")
        .and_then(|rest| rest.split(':').next())
        .and_then(|pid| pid.parse::<u32>().ok());
    match pid {
        Some(pid) if read && is_running(pid) => text.to_string(),
        _ => "its PID is not written yet".into(),
    }
}

/// False only when the process `pid` is known not to run (Linux's `/proc`).
fn is_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}

/// Opens `path` for reading, or for writing (created if needed, never truncated), without
/// following a symbolic link.
fn open_no_follow(path: &Path, write: bool) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options
        .read(!write)
        .write(write)
        .create(write)
        .truncate(false);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(
        &mut options,
        rustix::fs::OFlags::NOFOLLOW.bits() as i32,
    );
    options.open(path)
}

/// Checks that mmauv may trust `path`, its lock file or manifest in a folder, if it exists: a
/// plain file with no other name, owned by the user running mmauv.
fn trusted(path: &Path) -> Result<(), DirError> {
    match fs::symlink_metadata(path) {
        Ok(m) => trusted_metadata(path, &m),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(at(path)(e)),
    }
}

fn trusted_metadata(path: &Path, m: &fs::Metadata) -> Result<(), DirError> {
    let link = |what| {
        Err(DirError::Link {
            path: path.to_path_buf(),
            what,
        })
    };
    if m.file_type().is_symlink() {
        return link("a symbolic link");
    }
    if !m.is_file() {
        return link("not a plain file");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if m.nlink() > 1 {
            return link("a hard link (a file with another name)");
        }
        let me = rustix::process::geteuid().as_raw();
        if m.uid() != me {
            return Err(DirError::NotYours {
                path: path.to_path_buf(),
                uid: m.uid(),
            });
        }
    }
    Ok(())
}

/// Writes this process's PID and command into `path`'s lock file, for a refused mmauv to name
/// the holder: opened without following a link, checked to be a plain file of this user's.
fn write_holder(path: &Path) -> Result<(), DirError> {
    let lock_path = path.join(LOCK);
    let me = format!(
        "pid {}: {}\n",
        std::process::id(),
        std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ")
    );
    let mut file = open_no_follow(&lock_path, true).map_err(|e| {
        if fs::symlink_metadata(&lock_path).is_ok_and(|m| m.file_type().is_symlink()) {
            DirError::Link {
                path: lock_path.clone(),
                what: "a symbolic link",
            }
        } else {
            at(&lock_path)(e)
        }
    })?;
    trusted_metadata(&lock_path, &file.metadata().map_err(at(&lock_path))?)?;
    file.set_len(0)
        .and_then(|_| file.write_all(me.as_bytes()))
        .and_then(|_| file.flush())
        .map_err(at(&lock_path))
}

/// The nearest folder above `path` that is an output folder of mmauv's (it has a manifest),
/// through the real paths of the parts that exist.
pub(crate) fn enclosing(path: &Path) -> Option<PathBuf> {
    let path = absolute(path);
    path.ancestors()
        .skip(1)
        .find(|a| fs::symlink_metadata(a.join(MANIFEST)).is_ok())
        .map(Path::to_path_buf)
}

/// `path` made absolute and cleaned of `.` and `..` (through the real paths of the parts that
/// exist), to compare folders given in different ways.
pub(crate) fn absolute(path: &Path) -> PathBuf {
    if let Ok(p) = fs::canonicalize(path) {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            absolute(parent).join(name)
        }
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftovers_are_recognised_by_their_names_only() {
        let own: BTreeSet<String> = ["timeseries.csv".to_string()].into();
        assert!(is_leftover(".timeseries.csv.tmp-1234", &own));
        assert!(is_leftover("..mmauv-files.tmp-77", &own));
        assert!(!is_leftover("timeseries.csv", &own));
        assert!(!is_leftover(".tmp-12", &own));
        assert!(!is_leftover(".timeseries.csv.tmp-draft", &own));
        assert!(!is_leftover("x.tmp-12", &own));
        // A name mmauv never claimed here is a user's, whatever it looks like.
        assert!(!is_leftover(".summary.json.tmp-1234", &own));
        assert!(!is_leftover(".draft.tmp-7", &own));
        assert!(!is_leftover(".mmauv-write-test-1", &own));
    }

    /// A refused folder is left exactly as it was, files that look like mmauv's temporary
    /// files included; taken with `force`, those stay too: they are not names mmauv claimed.
    #[test]
    fn a_refused_folder_is_left_as_it_was_and_look_alike_files_are_kept() {
        let tmp = tempfile::tempdir().unwrap();
        let names = [
            "notes.txt",
            ".draft.tmp-7",
            ".mmauv-write-test-1",
            ".summary.json.tmp-3",
        ];
        for name in names {
            std::fs::write(tmp.path().join(name), "mine").unwrap();
        }
        let listing = || {
            let mut v: Vec<String> = std::fs::read_dir(tmp.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        };
        let before = listing();
        assert!(matches!(
            OutputDir::open(tmp.path(), Holds::Run, false, &[]),
            Err(DirError::Foreign { .. })
        ));
        assert_eq!(listing(), before, "nothing written, nothing removed");
        let d = OutputDir::open(tmp.path(), Holds::Run, true, &[]).unwrap();
        assert!(d.removed().is_empty());
        drop(d);
        for name in names {
            assert_eq!(
                std::fs::read_to_string(tmp.path().join(name)).unwrap(),
                "mine"
            );
        }
    }

    /// A lock file that is a link to someone's file: refused before anything is written, and
    /// the file it points to is untouched (a symbolic link, and a hard link).
    #[cfg(unix)]
    #[test]
    fn a_lock_file_that_is_a_link_is_never_written_through() {
        let tmp = tempfile::tempdir().unwrap();
        let victim = tmp.path().join("thesis.txt");
        std::fs::write(&victim, "years of work").unwrap();
        for (i, hard) in [false, true].into_iter().enumerate() {
            let out = tmp.path().join(format!("out{i}"));
            std::fs::create_dir(&out).unwrap();
            if hard {
                std::fs::hard_link(&victim, out.join(LOCK)).unwrap();
            } else {
                std::os::unix::fs::symlink(&victim, out.join(LOCK)).unwrap();
            }
            for force in [false, true] {
                match OutputDir::open(&out, Holds::Run, force, &[]) {
                    Err(e @ DirError::Link { .. }) => {
                        assert!(e.to_string().contains(".mmauv.lock"), "{e}")
                    }
                    other => panic!("expected Link, got {other:?}"),
                }
            }
            assert_eq!(std::fs::read_to_string(&victim).unwrap(), "years of work");
            assert!(!out.join(MANIFEST).exists());
            // A link as the manifest is refused likewise.
            std::fs::remove_file(out.join(LOCK)).unwrap();
            std::os::unix::fs::symlink(&victim, out.join(MANIFEST)).unwrap();
            assert!(matches!(
                OutputDir::open(&out, Holds::Run, true, &[]),
                Err(DirError::Link { .. })
            ));
            assert_eq!(std::fs::read_to_string(&victim).unwrap(), "years of work");
        }
    }

    /// The lock is on the folder: removing the lock file by hand does not let a second writer
    /// in.
    #[test]
    fn a_deleted_lock_file_does_not_lift_the_lock() {
        let tmp = tempfile::tempdir().unwrap();
        let a = OutputDir::open(tmp.path(), Holds::Run, false, &[]).unwrap();
        std::fs::remove_file(tmp.path().join(LOCK)).unwrap();
        match OutputDir::open(tmp.path(), Holds::Run, false, &[]) {
            Err(DirError::Locked { holder, .. }) => {
                assert_eq!(holder, "its PID is not written yet")
            }
            other => panic!("expected Locked, got {other:?}"),
        }
        assert!(read_lock(tmp.path()).is_err());
        drop(a);
        OutputDir::open(tmp.path(), Holds::Run, false, &[]).unwrap();
    }

    /// A folder read by a merge is said to be so, not held by whoever wrote the lock file last.
    #[test]
    fn a_folder_being_read_names_its_reader_not_a_dead_writer() {
        let tmp = tempfile::tempdir().unwrap();
        drop(OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap());
        std::fs::write(
            tmp.path().join(LOCK),
            "pid 999999999: mmauv campaign long gone\n",
        )
        .unwrap();
        let reading = read_lock(tmp.path()).unwrap();
        let second = read_lock(tmp.path()).unwrap();
        match OutputDir::open(tmp.path(), Holds::Campaign, false, &[]) {
            Err(e @ DirError::Locked { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains("a merge is reading it"), "{msg}");
                assert!(!msg.contains("long gone"), "{msg}");
            }
            other => panic!("expected Locked, got {other:?}"),
        }
        drop((reading, second));
        // Held for writing by a process that has not written its PID yet: the dead one's is
        // not named either.
        let holding = lock_folder(tmp.path()).unwrap();
        match OutputDir::open(tmp.path(), Holds::Campaign, false, &[]) {
            Err(DirError::Locked { holder, .. }) => {
                assert_eq!(holder, "its PID is not written yet")
            }
            other => panic!("expected Locked, got {other:?}"),
        }
        drop(holding);
    }

    /// A folder inside another output folder is that one's: refused to a command of its own,
    /// taken by the process holding the outer one.
    #[test]
    fn a_folder_inside_an_output_folder_is_written_only_by_its_holder() {
        let tmp = tempfile::tempdir().unwrap();
        let campaign = tmp.path().join("c");
        let mut top = OutputDir::open(&campaign, Holds::Campaign, false, &[]).unwrap();
        let worst = top.claim("worst").unwrap();
        let kept = worst.join("01-run3");
        let mut run = OutputDir::open(&kept, Holds::Run, false, &[]).unwrap();
        run.write("summary.json", |f| f.write_all(b"{}")).unwrap();
        drop(run);
        drop(top);
        for inner in [
            kept.clone(),
            worst.join("new"),
            campaign.join("mine/deeper"),
        ] {
            match OutputDir::open(&inner, Holds::Run, true, &[]) {
                Err(e @ DirError::Inside { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains("holds a campaign written by mmauv"), "{msg}");
                }
                other => panic!("expected Inside for {}, got {other:?}", inner.display()),
            }
        }
        assert!(!worst.join("new").exists() && !campaign.join("mine").exists());
        assert_eq!(std::fs::read(kept.join("summary.json")).unwrap(), b"{}");
    }

    /// A process killed between making a kept run's folder and writing its manifest leaves a
    /// folder that is empty or holds only a lock file: mmauv's, not a user's.
    #[test]
    fn a_kept_runs_folder_without_its_manifest_yet_is_mmauvs() {
        let tmp = tempfile::tempdir().unwrap();
        let mut top = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        let worst = top.claim("worst").unwrap();
        std::fs::create_dir_all(worst.join("01-run1")).unwrap();
        std::fs::create_dir_all(worst.join("02-run2")).unwrap();
        std::fs::write(worst.join("02-run2").join(LOCK), "pid 1: mmauv\n").unwrap();
        drop(top);
        let mut top = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        assert!(top.kept().is_empty(), "{:?}", top.kept());
        top.remove("worst").unwrap();
        assert!(!worst.exists());
    }

    /// A user's file inside a kept run does not refuse the folder: it is kept, listed, and the
    /// run written there again is written beside it.
    #[test]
    fn a_users_file_inside_a_kept_run_is_kept_and_written_beside() {
        let tmp = tempfile::tempdir().unwrap();
        let mut top = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        let kept = top.claim("worst").unwrap().join("01-run98");
        let mut run = OutputDir::open(&kept, Holds::Run, false, &[]).unwrap();
        run.write("summary.json", |f| f.write_all(b"{}")).unwrap();
        drop(run);
        drop(top);
        std::fs::write(kept.join("notes.txt"), "mine").unwrap();
        let mut top = OutputDir::open(tmp.path(), Holds::Campaign, false, &[]).unwrap();
        assert_eq!(top.kept(), ["worst/01-run98/notes.txt"]);
        top.remove_all_but(&[]).unwrap();
        top.claim("worst").unwrap();
        let mut run = OutputDir::open(&kept, Holds::Run, false, &["summary.json"]).unwrap();
        run.write("summary.json", |f| f.write_all(b"{\"new\": 1}"))
            .unwrap();
        drop(run);
        assert_eq!(
            std::fs::read_to_string(kept.join("notes.txt")).unwrap(),
            "mine"
        );
    }

    /// A manifest or lock file of another user's is not trusted (as root, the test makes one).
    #[cfg(unix)]
    #[test]
    fn another_users_manifest_is_not_trusted() {
        if rustix::process::geteuid().as_raw() != 0 {
            // Not root: no file can be given to another user here, but root's are another's.
            match trusted(Path::new("/etc/passwd")) {
                Err(DirError::NotYours { uid: 0, .. }) => {}
                other => panic!("expected NotYours, got {other:?}"),
            }
            return;
        }
        let tmp = tempfile::tempdir().unwrap();
        let mut d = OutputDir::open(tmp.path(), Holds::Run, false, &[]).unwrap();
        d.write("summary.json", |f| f.write_all(b"{}")).unwrap();
        drop(d);
        std::os::unix::fs::chown(tmp.path().join(MANIFEST), Some(4242), None).unwrap();
        match OutputDir::open(tmp.path(), Holds::Run, true, &[]) {
            Err(DirError::NotYours { uid: 4242, .. }) => {}
            other => panic!("expected NotYours, got {other:?}"),
        }
        assert!(tmp.path().join("summary.json").exists());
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
        // A refused opening removes nothing, and `x.csv` is no name mmauv claimed here: its
        // look-alike temporary file is a user's.
        assert!(tmp.path().join(".x.csv.tmp-99").exists());
        let mut d = OutputDir::open(tmp.path(), Holds::Run, true, &[]).unwrap();
        assert!(d.removed().is_empty());
        d.write("timeseries.csv", |f| f.write_all(b"t\n")).unwrap();
        drop(d);
        // A killed mmauv's temporary file of a name it claimed goes once the folder is taken.
        std::fs::write(tmp.path().join(".timeseries.csv.tmp-98"), "left over").unwrap();
        let mut d = OutputDir::open(tmp.path(), Holds::Run, true, &[]).unwrap();
        assert_eq!(d.removed(), [".timeseries.csv.tmp-98"]);
        assert!(tmp.path().join(".x.csv.tmp-99").exists());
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
