//! Outputs: atomic file writes, CSV tables and line plots (SVG and PNG).
//!
//! Every result file is written to a temporary file in the destination directory and renamed over
//! the destination, so a crash leaves either the previous file or the complete new one, never a
//! half-written result.

pub mod plot;
pub mod raster;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(contents))
}

/// [`write_atomic`] for contents that `write` streams into the temporary file.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp: PathBuf = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = fs::File::create(&tmp)?;
        if let Err(e) = write(&mut f) {
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
        f.sync_all()?;
    }
    fs::rename(&tmp, path).inspect_err(|_| {
        let _ = fs::remove_file(&tmp);
    })
}

/// One cell of a CSV table: a real number (written `{:.12e}`; a value that is not finite, a
/// number the run could not give, is an empty cell), an integer, or a word.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Real(f64),
    Int(i64),
    Word(&'static str),
}

impl Cell {
    fn text(&self) -> String {
        match self {
            Cell::Real(v) if !v.is_finite() => String::new(),
            Cell::Real(v) => format!("{v:.12e}"),
            Cell::Int(i) => i.to_string(),
            Cell::Word(w) => w.to_string(),
        }
    }

    /// The cell as a number (a word is NaN).
    pub fn value(&self) -> f64 {
        match self {
            Cell::Real(v) => *v,
            Cell::Int(i) => *i as f64,
            Cell::Word(_) => f64::NAN,
        }
    }
}

/// A CSV table built in memory and written atomically.
pub struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<Cell>>,
}

impl Csv {
    pub fn new(header: &[&str]) -> Csv {
        Csv {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row of real numbers; its length must match the header.
    pub fn push(&mut self, row: Vec<f64>) {
        self.push_cells(row.into_iter().map(Cell::Real).collect());
    }

    /// Appends a row of cells; its length must match the header.
    pub fn push_cells(&mut self, row: Vec<Cell>) {
        assert_eq!(
            row.len(),
            self.header.len(),
            "CSV row length differs from the header"
        );
        self.rows.push(row);
    }

    pub fn rows(&self) -> &[Vec<Cell>] {
        &self.rows
    }

    /// The column named `name`, as numbers.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[j].value()).collect())
    }

    pub fn to_text(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(Cell::text).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, self.to_text().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("rubberfric-out-{}", std::process::id()));
        let path = dir.join("result.json");
        write_atomic(&path, b"{\"a\": 1}").unwrap();
        write_atomic(&path, b"{\"a\": 2}").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "{\"a\": 2}");
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_columns_round_trip() {
        let mut c = Csv::new(&["t", "mu"]);
        c.push(vec![0.0, 0.1]);
        c.push(vec![1.0, 0.2]);
        assert_eq!(c.column("mu").unwrap(), vec![0.1, 0.2]);
        assert!(c.to_text().starts_with("t,mu\n"));
    }

    #[test]
    fn integers_and_words_are_written_as_such() {
        let mut c = Csv::new(&["t", "newton_iterations", "phase"]);
        c.push_cells(vec![
            Cell::Real(0.5),
            Cell::Int(3673),
            Cell::Word("sliding"),
        ]);
        assert_eq!(
            c.to_text(),
            "t,newton_iterations,phase\n5.000000000000e-1,3673,sliding\n"
        );
        assert_eq!(c.column("newton_iterations").unwrap(), vec![3673.0]);
    }
}

/// Creates `dir` if needed and checks that files can be written into it (a probe file is created
/// and removed), so that a run fails before its first step rather than after its last.
pub fn check_writable_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| {
        format!(
            "--out {}: cannot create the output directory: {e}",
            dir.display()
        )
    })?;
    let probe = dir.join(format!(".rubberfric-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| {
        format!(
            "--out {}: the output directory is not writable: {e}",
            dir.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The lock file of an output folder.
pub const LOCK_FILE: &str = ".rubberfric.lock";

/// An output folder held by this process: the lock file `.rubberfric.lock` with an exclusive
/// `flock` on it and this process's PID and host inside. The kernel releases the lock when the
/// process ends, however it ends, so the lock file of a killed run is taken over by the next one;
/// a folder locked by a live run is refused. The file is removed when the lock is dropped.
pub struct OutputLock {
    path: PathBuf,
    /// The open lock file, which holds the `flock` until it is closed.
    _file: fs::File,
}

impl OutputLock {
    /// Locks `dir` (which must exist) for this process.
    pub fn acquire(dir: &Path) -> Result<OutputLock, String> {
        use std::os::unix::fs::MetadataExt;
        use std::os::unix::io::AsRawFd;
        let path = dir.join(LOCK_FILE);
        let fail = |e: std::io::Error| {
            format!(
                "--out {}: cannot lock the output folder ({}): {e}",
                dir.display(),
                path.display()
            )
        };
        for _ in 0..10 {
            let mut file = fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(fail)?;
            if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
                let holder = fs::read_to_string(&path).unwrap_or_default();
                let field = |key: &str| {
                    holder
                        .lines()
                        .find_map(|l| l.strip_prefix(key))
                        .map(str::trim)
                        .map(crate::scene::echo)
                        .unwrap_or_else(|| "?".into())
                };
                return Err(format!(
                    "--out {}: the output folder is in use by another run (process {} on {}, lock file {}); \
                     wait for it to end or choose another --out",
                    dir.display(),
                    field("pid="),
                    field("host="),
                    path.display()
                ));
            }
            // The previous holder may have removed the file between our open and our lock.
            let same = match (file.metadata(), fs::metadata(&path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            file.set_len(0).map_err(fail)?;
            let host = fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
            write!(file, "pid={}\nhost={}\n", std::process::id(), host.trim()).map_err(fail)?;
            file.sync_all().map_err(fail)?;
            return Ok(OutputLock { path, _file: file });
        }
        Err(format!(
            "--out {}: cannot lock the output folder: its lock file {} keeps being replaced",
            dir.display(),
            path.display()
        ))
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still held, so that a run that opened the old file retries on a new one.
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod lock_tests {
    use super::*;

    #[test]
    fn a_locked_folder_is_refused_until_the_lock_is_dropped() {
        let dir = std::env::temp_dir().join(format!("rubberfric-lock-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        // A lock file left by a dead run (no flock held) is taken over.
        fs::write(dir.join(LOCK_FILE), "pid=999999999\nhost=elsewhere\n").unwrap();
        let lock = OutputLock::acquire(&dir).unwrap();
        let text = fs::read_to_string(dir.join(LOCK_FILE)).unwrap();
        assert!(
            text.starts_with(&format!("pid={}\n", std::process::id())),
            "{text}"
        );
        // flock locks belong to the open file: a second open in this process is refused too.
        let e = OutputLock::acquire(&dir)
            .err()
            .expect("a second lock is refused");
        assert!(
            e.contains("in use by another run")
                && e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(lock);
        assert!(!dir.join(LOCK_FILE).exists());
        let again = OutputLock::acquire(&dir).unwrap();
        drop(again);
        fs::remove_dir_all(&dir).unwrap();
    }
}
