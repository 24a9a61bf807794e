//! Writing output files the way users expect.
//!
//! - A regular file (or a new one) is written atomically: a hidden temporary file in the same
//!   folder, synced to the disk and renamed over the target (the folder synced before and
//!   after the rename), so readers, and a machine that crashes, see the old file or the whole
//!   new one. The new
//!   file gets the permissions a plain create gives under the umask (an existing file keeps its
//!   own).
//! - A symbolic link is followed: the file it points to is replaced atomically and the link
//!   stays a link.
//! - A character device (`/dev/stdout`, `/dev/null`) or a FIFO is written straight into.
//! - `-` is standard output.
//!
//! Temporary files still in flight are registered, so an interrupted run can remove them
//! ([`remove_temporaries`], called by the command's signal handler).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files in flight (a few: one per writing thread), and whether
/// [`remove_temporaries`] has run (then no new ones are made).
struct Registry {
    files: Vec<PathBuf>,
    closed: bool,
}

static TEMPORARIES: Mutex<Registry> = Mutex::new(Registry {
    files: Vec::new(),
    closed: false,
});

fn registry() -> std::sync::MutexGuard<'static, Registry> {
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

fn unregister(p: &Path) {
    registry().files.retain(|f| f != p);
}

/// Whether [`remove_temporaries`] has run (the process is being interrupted).
pub fn interrupted() -> bool {
    registry().closed
}

/// Removes every temporary file still being written, and refuses new ones from then on (for a
/// signal handler: after this the process should exit).
pub fn remove_temporaries() {
    let mut g = registry();
    g.closed = true;
    for p in g.files.drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

/// Where and how a path is written.
#[derive(Debug)]
enum Target {
    /// Standard output.
    Stdout,
    /// A device, FIFO or socket (the path as given, so `/dev/stdout` reaches whatever the
    /// standard output is): written in place. `true` for a FIFO, which must not be opened
    /// before the bytes are ready (opening and closing it would end its reader's input).
    Stream(PathBuf, bool),
    /// A regular file (existing or not), replaced by renaming a temporary file over it.
    File(PathBuf),
}

fn resolve(path: &Path) -> std::io::Result<Target> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    // What the path finally names (links followed by the kernel, which also knows the
    // /proc/self/fd links that /dev/stdout goes through).
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "it is a directory",
            ))
        }
        Ok(m) if !m.is_file() => {
            #[cfg(unix)]
            let fifo = std::os::unix::fs::FileTypeExt::is_fifo(&m.file_type());
            #[cfg(not(unix))]
            let fifo = false;
            return Ok(Target::Stream(path.to_path_buf(), fifo));
        }
        _ => {}
    }
    // A regular file, or none yet: follow the links (a chain of them too, each relative to its
    // own folder) to the place where the file is renamed into.
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = if to.is_absolute() {
                    to
                } else {
                    p.parent().unwrap_or(Path::new(".")).join(to)
                };
            }
            _ => return Ok(Target::File(p)),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

fn folder(p: &Path) -> &Path {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Where an [`Output`]'s bytes go: a temporary file (synced before it is renamed) or a stream.
enum Sink {
    File(std::io::BufWriter<File>),
    Stream(Box<dyn Write + Send + Sync>),
}

/// A file being written: bytes go to a temporary sibling (or straight to a stream), and
/// [`Output::commit`] puts it in place. Dropped without a commit, the temporary file is removed.
pub struct Output {
    sink: Option<Sink>,
    temp: Option<PathBuf>,
    target: Option<PathBuf>,
}

impl Output {
    /// Opens `path` for writing (see the module documentation for what kind of file gets what).
    pub fn create(path: &Path) -> std::io::Result<Output> {
        match resolve(path)? {
            Target::Stdout => Ok(Output {
                sink: Some(Sink::Stream(Box::new(std::io::stdout()))),
                temp: None,
                target: None,
            }),
            Target::Stream(p, _) => Ok(Output {
                sink: Some(Sink::Stream(Box::new(
                    OpenOptions::new().write(true).open(p)?,
                ))),
                temp: None,
                target: None,
            }),
            Target::File(p) => {
                let (file, temp) = temporary(&p)?;
                Ok(Output {
                    sink: Some(Sink::File(std::io::BufWriter::new(file))),
                    temp: Some(temp),
                    target: Some(p),
                })
            }
        }
    }

    /// Puts the written file in place: its bytes synced to the disk, renamed over the target,
    /// the folder synced before and after the rename, so a crash leaves the old file or the
    /// whole new one.
    pub fn commit(mut self) -> std::io::Result<()> {
        match self.sink.take().expect("open until committed") {
            Sink::Stream(mut w) => w.flush()?,
            Sink::File(w) => {
                let file = w.into_inner().map_err(|e| e.into_error())?;
                file.sync_all()?;
            }
        }
        if let (Some(temp), Some(target)) = (self.temp.take(), self.target.take()) {
            let r = durable_rename(&temp, &target);
            unregister(&temp);
            if r.is_err() {
                let _ = std::fs::remove_file(&temp);
            }
            r?;
        }
        Ok(())
    }

    fn writer(&mut self) -> &mut dyn Write {
        match self.sink.as_mut().expect("open") {
            Sink::File(w) => w,
            Sink::Stream(w) => w,
        }
    }
}

/// Renames `temp` over `target` with the folder synced before (the temporary's entry) and
/// after (the rename itself).
fn durable_rename(temp: &Path, target: &Path) -> std::io::Result<()> {
    let dir = folder(target);
    sync_dir(dir)?;
    std::fs::rename(temp, target)?;
    sync_dir(dir)
}

/// Syncs a folder's entries to the disk where the system can (a file system that does not
/// sync folders answers EINVAL, which is not an error; a folder that cannot be opened for
/// reading is left as it is).
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    match File::open(dir) {
        Ok(d) => match d.sync_all() {
            Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Ok(()),
            r => r,
        },
        Err(_) => Ok(()),
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        self.sink.take();
        if let Some(t) = self.temp.take() {
            let _ = std::fs::remove_file(&t);
            unregister(&t);
        }
    }
}

/// A hidden temporary file beside a target, for another program to write into (ffmpeg): its
/// path is registered like every temporary, [`Reserved::commit`] renames it over the target,
/// and dropped without a commit it is removed. Only regular files (new or existing) can be
/// reserved: another program's output cannot go to a stream this way.
#[derive(Debug)]
pub struct Reserved {
    temp: Option<PathBuf>,
    target: PathBuf,
}

impl Reserved {
    /// Reserves a temporary sibling of `path`.
    pub fn new(path: &Path) -> std::io::Result<Reserved> {
        match resolve(path)? {
            Target::File(p) => {
                let (f, temp) = temporary(&p)?;
                drop(f);
                Ok(Reserved {
                    temp: Some(temp),
                    target: p,
                })
            }
            _ => Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "it must be a regular file (not standard output or a device)",
            )),
        }
    }

    /// The temporary file's path.
    pub fn path(&self) -> &Path {
        self.temp.as_deref().expect("reserved until committed")
    }

    /// Puts the file in place.
    pub fn commit(mut self) -> std::io::Result<()> {
        let temp = self.temp.take().expect("reserved until committed");
        // The other program wrote and closed it: its bytes synced here, then the rename.
        let r = File::open(&temp)
            .and_then(|f| f.sync_all())
            .and_then(|_| durable_rename(&temp, &self.target));
        unregister(&temp);
        if r.is_err() {
            let _ = std::fs::remove_file(&temp);
        }
        r
    }
}

impl Drop for Reserved {
    fn drop(&mut self) {
        if let Some(t) = self.temp.take() {
            let _ = std::fs::remove_file(&t);
            unregister(&t);
        }
    }
}

/// A new hidden file beside `target`, created with the mode a plain create of `target` gives
/// (0666 under the umask, or the mode of the file it replaces).
fn temporary(target: &Path) -> std::io::Result<(File, PathBuf)> {
    let dir = folder(target);
    let base = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    #[cfg(unix)]
    let existing_mode = {
        use std::os::unix::fs::PermissionsExt;
        std::fs::metadata(target)
            .ok()
            .map(|m| m.permissions().mode() & 0o7777)
    };
    let mut attempt = 0u32;
    loop {
        let name = format!(
            ".warpmorph-{}-{}-{attempt}.tmp",
            std::process::id(),
            unique(&base)
        );
        let p = dir.join(name);
        let mut o = OpenOptions::new();
        o.write(true).create_new(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.mode(0o666);
        }
        // Created and registered under the lock, so an interrupt cannot slip between the two.
        let mut reg = registry();
        if reg.closed {
            return Err(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "interrupted",
            ));
        }
        let opened = o.open(&p);
        if opened.is_ok() {
            reg.files.push(p.clone());
        }
        drop(reg);
        match opened {
            Ok(f) => {
                #[cfg(unix)]
                if let Some(mode) = existing_mode {
                    use std::os::unix::fs::PermissionsExt;
                    let _ = f.set_permissions(std::fs::Permissions::from_mode(mode));
                }
                return Ok((f, p));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                attempt += 1
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && !dir.is_dir() => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("its folder {} does not exist", dir.display()),
                ))
            }
            Err(e) => return Err(e),
        }
    }
}

/// A number that differs between calls (and threads), for temporary names.
fn unique(seed: &str) -> u64 {
    use std::hash::{BuildHasher, Hasher};
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write(seed.as_bytes());
    h.write_u64(COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
    h.finish() & 0xffff_ffff
}

/// Writes `bytes` to `path` (see the module documentation).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut o = Output::create(path)?;
    o.write_all(bytes)?;
    o.commit()
}

/// Checks that `path` can be written, before any work: its folder exists and takes a new file
/// (nothing is left behind), or it is an existing stream, or `-`.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    match resolve(path)? {
        Target::Stdout => Ok(()),
        // A FIFO is checked by its permission bits only: opening it would wait for a reader,
        // and closing it again would end that reader's input.
        Target::Stream(p, true) => {
            let m = std::fs::metadata(p)?;
            if m.permissions().readonly() {
                Err(std::io::Error::from(std::io::ErrorKind::PermissionDenied))
            } else {
                Ok(())
            }
        }
        Target::Stream(p, false) => OpenOptions::new().write(true).open(p).map(drop),
        Target::File(p) => {
            let (f, t) = temporary(&p)?;
            drop(f);
            let _ = std::fs::remove_file(&t);
            unregister(&t);
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_are_replaced_whole_and_links_are_kept() {
        let d = tempfile::tempdir().unwrap();
        let t = d.path().join("target.txt");
        std::fs::write(&t, "old").unwrap();
        let link = d.path().join("link.txt");
        #[cfg(unix)]
        std::os::unix::fs::symlink("target.txt", &link).unwrap();
        #[cfg(unix)]
        {
            write_atomic(&link, b"new").unwrap();
            assert!(std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink());
            assert_eq!(std::fs::read_to_string(&t).unwrap(), "new");
        }
        // An output dropped without a commit leaves nothing behind.
        let o = Output::create(&d.path().join("never.txt")).unwrap();
        drop(o);
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(names.len(), if cfg!(unix) { 2 } else { 1 });
        assert!(write_atomic(d.path(), b"x").is_err());
    }
}
