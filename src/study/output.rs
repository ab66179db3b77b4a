//! Output files, written so that nothing partial is ever left behind.
//!
//! Every file goes through [`write_files`] (or [`write_atomic`] for one): each is written to a
//! uniquely named temporary file in its target folder ([`tempfile`]), synced (`sync_all`), and
//! renamed into place only once *every* file of the call has been written; on any error the
//! temporary files are removed and no target is touched. A command checks its outputs before it
//! computes anything ([`check_outputs`]: a folder where a file should go, an unwritable folder)
//! and holds an [`OutputLock`] on its folder while it writes there. Every failure names its path
//! and what was being done ([`crate::Error::File`]).

use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The lock file a command holds in its output folder while it writes there ([`OutputLock`]).
/// It stays in the folder (empty) after the command: removing it would let two writers lock two
/// different files of the same name.
pub const LOCK_FILE: &str = ".railvib.lock";

/// A closure mapping an I/O error to [`Error::File`] naming `path` and `action`.
pub(crate) fn file_err(path: &Path, action: &'static str) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.to_path_buf();
    move |source| Error::File {
        path,
        action,
        source,
    }
}

fn make_dir(dir: &Path) -> Result<()> {
    if dir.as_os_str().is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(file_err(dir, "create the folder"))
}

/// Refuses `path` as an output file when something other than a regular file is there (a
/// folder, a socket, …); a missing file is fine.
fn check_target(path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(Error::File {
            path: path.to_path_buf(),
            action: "write",
            source: std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "a folder is there, where the file should go",
            ),
        }),
        Ok(m) if !m.is_file() => Err(Error::File {
            path: path.to_path_buf(),
            action: "write",
            source: std::io::Error::other("something other than a regular file is there"),
        }),
        _ => Ok(()),
    }
}

/// Checks, before anything is computed, that the files `names` can be written into `dir`: the
/// folder is made if missing, nothing but a regular file is at any of the paths, and a file can
/// be created in the folder (a temporary probe, removed at once).
///
/// # Errors
/// [`Error::File`] naming the folder or the first path that cannot be written.
pub fn check_outputs(dir: &Path, names: &[&str]) -> Result<()> {
    make_dir(dir)?;
    for name in names {
        check_target(&dir.join(name))?;
    }
    let probe_dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    tempfile::Builder::new()
        .prefix(".railvib-probe-")
        .tempfile_in(probe_dir)
        .map_err(file_err(dir, "write into the folder"))?;
    Ok(())
}

/// One output file being written: a temporary file beside its target, renamed into place by
/// [`Staged::persist_all`]; removed when dropped unpersisted (any error path).
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    file: std::io::BufWriter<tempfile::NamedTempFile>,
}

impl Staged {
    /// Starts the file `target` (its folder is made if missing): a temporary file
    /// `.NAME.XXXXXX.tmp` in the same folder.
    ///
    /// # Errors
    /// [`Error::File`] naming the target when it is a folder or the temporary file cannot be
    /// made.
    pub fn new(target: &Path) -> Result<Self> {
        let dir = target.parent().unwrap_or(Path::new(""));
        make_dir(dir)?;
        check_target(target)?;
        let name = target
            .file_name()
            .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // the permissions of `File::create` (0o666 less the umask), not tempfile's private 0o600
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let tmp = builder
            .tempfile_in(if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            })
            .map_err(file_err(target, "write"))?;
        Ok(Self {
            target: target.to_path_buf(),
            file: std::io::BufWriter::new(tmp),
        })
    }

    /// Appends `bytes`.
    ///
    /// # Errors
    /// [`Error::File`] naming the target.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .map_err(file_err(&self.target, "write"))
    }

    /// The file's target path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    fn synced(self) -> Result<(PathBuf, tempfile::NamedTempFile)> {
        let target = self.target;
        let tmp = self.file.into_inner().map_err(|e| Error::File {
            path: target.clone(),
            action: "write",
            source: e.into_error(),
        })?;
        tmp.as_file()
            .sync_all()
            .map_err(file_err(&target, "sync"))?;
        Ok((target, tmp))
    }

    /// Flushes and syncs every file, and only then renames each into place (in order). A
    /// failure before the renames leaves no file and no temporary file; the renames within one
    /// folder are the commit, and a failure among them (not expected once every file is written
    /// and synced: the targets were checked) is reported naming its path.
    ///
    /// # Errors
    /// [`Error::File`] naming the file that could not be written, synced or renamed.
    pub fn persist_all(files: Vec<Staged>) -> Result<()> {
        let synced = files
            .into_iter()
            .map(Staged::synced)
            .collect::<Result<Vec<_>>>()?;
        let mut dirs: Vec<PathBuf> = Vec::new();
        for (target, tmp) in synced {
            check_target(&target)?;
            tmp.persist(&target).map_err(|e| Error::File {
                path: target.clone(),
                action: "rename into place",
                source: e.error,
            })?;
            let dir = target.parent().unwrap_or(Path::new("")).to_path_buf();
            if !dirs.contains(&dir) {
                dirs.push(dir);
            }
        }
        for dir in dirs {
            sync_dir(&dir)?;
        }
        Ok(())
    }
}

/// Syncs a folder's entries (the renames) to disk, where the platform can.
fn sync_dir(dir: &Path) -> Result<()> {
    #[cfg(unix)]
    {
        let d = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        std::fs::File::open(d)
            .and_then(|f| f.sync_all())
            .map_err(file_err(d, "sync the folder"))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Writes every `(name, contents)` of `files` into `dir`, all or nothing (see the module
/// docs): the folder is made if missing, every target checked, every file staged as a
/// temporary file, and the files renamed into place only when all were written.
///
/// # Errors
/// [`Error::File`] naming the path that could not be written; then no file was changed.
pub fn write_files(dir: &Path, files: &[(String, String)]) -> Result<()> {
    let targets: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    for t in &targets {
        check_target(t)?;
    }
    let mut staged = Vec::with_capacity(files.len());
    for (t, (_, body)) in targets.iter().zip(files) {
        let mut s = Staged::new(t)?;
        s.write(body.as_bytes())?;
        staged.push(s);
    }
    Staged::persist_all(staged)
}

/// Writes `bytes` to `path` atomically: to a temporary file in the same folder, synced, then
/// renamed into place; the temporary file is removed on any error. Creates the parent folder
/// if needed.
///
/// # Errors
/// [`Error::File`] naming the path when the folder cannot be made or the file cannot be
/// written (e.g. a folder is there).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut s = Staged::new(path)?;
    s.write(bytes)?;
    Staged::persist_all(vec![s])
}

/// Holds the lock of an output folder ([`LOCK_FILE`], `File::try_lock`) while a command writes
/// there; released when dropped (or when the process ends, however it ends).
///
/// A folder the lock made ([`acquire`](Self::acquire) of a missing folder) is removed again
/// when the lock is dropped without [`release`](Self::release) — a command that fails leaves
/// nothing, not even an empty folder — unless something else was written into it.
#[derive(Debug)]
pub struct OutputLock {
    dir: PathBuf,
    /// The folders `acquire` made, innermost first.
    made: Vec<PathBuf>,
    _file: std::fs::File,
}

impl OutputLock {
    /// Makes the folder `dir` if missing and takes its lock without waiting.
    ///
    /// # Errors
    /// [`Error::File`] naming the folder when another process (another `railvib` command)
    /// holds the lock, or naming the lock file when it cannot be made or locked.
    pub fn acquire(dir: &Path) -> Result<Self> {
        let made: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        make_dir(dir)?;
        let path = dir.join(LOCK_FILE);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(file_err(&path, "open the lock file"))?;
        match file.try_lock() {
            Ok(()) => Ok(Self {
                dir: dir.to_path_buf(),
                made,
                _file: file,
            }),
            Err(std::fs::TryLockError::WouldBlock) => Err(Error::File {
                path: dir.to_path_buf(),
                action: "lock the output folder",
                source: std::io::Error::new(
                    std::io::ErrorKind::WouldBlock,
                    format!(
                        "another railvib command is writing there (it holds {LOCK_FILE}); wait for it or choose another --out"
                    ),
                ),
            }),
            Err(std::fs::TryLockError::Error(e)) => Err(Error::File {
                path,
                action: "lock",
                source: e,
            }),
        }
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Releases the lock after a command that wrote its outputs: the folder stays, with the
    /// lock file in it.
    pub fn release(mut self) {
        self.made.clear();
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        if self.made.is_empty() {
            return;
        }
        // best effort: the folders go only if nothing but the lock file is in them
        let _ = std::fs::remove_file(self.dir.join(LOCK_FILE));
        for d in &self.made {
            if std::fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
}

/// Formats a CSV table: a header line and one line per row, numbers in Rust's shortest
/// round-trip form (exponent notation for very small or large values).
pub fn csv_string(header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for row in rows {
        push_csv_line(&mut s, row);
    }
    s
}

/// Appends one CSV line (numbers as in [`csv_string`], then a newline) to `s`.
pub fn push_csv_line(s: &mut String, row: &[f64]) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        let _ = write!(s, "{v:?}");
    }
    s.push('\n');
}

/// Formats a CSV table given by columns: `x` first, then each of `cols` (all of `x`'s length).
///
/// # Panics
/// If a column is shorter than `x`.
pub fn csv_columns(header: &[&str], x: &[f64], cols: &[Vec<f64>]) -> String {
    let rows: Vec<Vec<f64>> = (0..x.len())
        .map(|i| {
            std::iter::once(x[i])
                .chain(cols.iter().map(|c| c[i]))
                .collect()
        })
        .collect();
    csv_string(header, &rows)
}

/// Writes a CSV table atomically (see [`write_atomic`], [`csv_string`]).
///
/// # Errors
/// As [`write_atomic`].
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    write_atomic(path, csv_string(header, rows).as_bytes())
}

/// The most vertices of one line of a picture.
pub const MAX_VERTICES: usize = 2000;

/// At most `max` points of a curve for drawing: the curve itself when it is short enough,
/// otherwise the first and last point and, of each of `max / 2 − 1` runs of consecutive points,
/// the lowest and the highest (in their order), so that peaks and troughs stay visible.
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let buckets = (max / 2).saturating_sub(1).max(1);
    if points.len() <= max || points.len() < 3 {
        return points.to_vec();
    }
    let inner = &points[1..points.len() - 1];
    let mut out = Vec::with_capacity(max);
    out.push(points[0]);
    for b in 0..buckets {
        let run = &inner[b * inner.len() / buckets..(b + 1) * inner.len() / buckets];
        let lo = run
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        let hi = run
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        if let (Some((i, &p)), Some((j, &q))) = (lo, hi) {
            match i.cmp(&j) {
                std::cmp::Ordering::Less => out.extend([p, q]),
                std::cmp::Ordering::Greater => out.extend([q, p]),
                std::cmp::Ordering::Equal => out.push(p),
            }
        }
    }
    out.push(points[points.len() - 1]);
    out
}

/// Renders one PSD (per Hz, log–log) as an SVG document, or `None` without the `plot` feature.
///
/// # Errors
/// [`crate::Error::NoValues`] naming the response when the PSD has no finite positive value to
/// draw (a numerical failure upstream); [`crate::Error::Plot`] when drawing fails.
#[allow(unused_variables)]
pub fn render_psd_chart(title: &str, psd: &crate::stats::Psd) -> Result<Option<String>> {
    #[cfg(feature = "plot")]
    {
        let pts: Vec<(f64, f64)> = psd.f_hz().into_iter().zip(psd.per_hz()).collect();
        let pts = decimate(&pts, MAX_VERTICES);
        let unit = psd.psd_unit(crate::stats::PsdBasis::PerHz);
        let y = format!("PSD ({unit})");
        return crate::study::plot::render_svg(
            &crate::study::plot::Chart {
                title,
                x_label: "frequency (Hz)",
                y_label: &y,
                log_x: true,
                log_y: true,
            },
            &[crate::study::plot::Series {
                label: &psd.name,
                points: &pts,
            }],
        )
        .map(Some);
    }
    #[allow(unreachable_code)]
    Ok(None)
}

/// Renders a chart as an SVG document if the `plot` feature is on (`None` otherwise).
#[allow(unused_variables)]
pub(crate) fn chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    log: (bool, bool),
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<Option<String>> {
    #[cfg(feature = "plot")]
    {
        use crate::study::plot::{render_svg, Chart, Series};
        let short: Vec<(&str, Vec<(f64, f64)>)> = series
            .iter()
            .map(|(l, p)| (*l, decimate(p, MAX_VERTICES)))
            .collect::<Vec<_>>();
        let s: Vec<Series> = short
            .iter()
            .map(|(l, p)| Series {
                label: l,
                points: p,
            })
            .collect();
        return render_svg(
            &Chart {
                title,
                x_label,
                y_label,
                log_x: log.0,
                log_y: log.1,
            },
            &s,
        )
        .map(Some);
    }
    #[allow(unreachable_code)]
    Ok(None)
}

/// Pushes `(name, svg)` onto `files` when a chart was rendered ([`chart_svg`]).
pub(crate) fn push_chart(files: &mut Vec<(String, String)>, name: &str, svg: Option<String>) {
    if let Some(svg) = svg {
        files.push((name.to_string(), svg));
    }
}
