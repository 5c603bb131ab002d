//! Atomic file output: write to a temporary file in the destination's
//! directory, then rename it over the destination, so a reader never sees a
//! half-written file. Dropped without commit (an error, a panic), the
//! temporary file is removed; only a killed process leaves one
//! (`.<name>.tmp-<pid>`).
//!
//! Every failure is a [`SimError::File`] naming the destination and the
//! operation.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use sim::SimError;

/// `SimError::File` for `op` on `path`.
pub fn file_error<'a>(op: &'static str, path: &'a Path) -> impl FnOnce(io::Error) -> SimError + 'a {
    move |source| SimError::File {
        op,
        path: path.to_path_buf(),
        source,
    }
}

/// Create the folder `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), SimError> {
    fs::create_dir_all(dir).map_err(file_error("create the folder", dir))
}

/// A file being written; it appears at its path only on [`commit`](Self::commit).
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<BufWriter<File>>,
}

fn tmp_path(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dest.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

impl AtomicFile {
    /// Start writing `dest` (its directory must exist).
    pub fn create(dest: &Path) -> Result<Self, SimError> {
        let tmp = tmp_path(dest);
        let file = File::create(&tmp).map_err(file_error("create", dest))?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The file's final path.
    pub fn path(&self) -> &Path {
        &self.dest
    }

    /// Append `bytes` (buffered).
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let Some(w) = self.writer.as_mut() else {
            // Unreachable: commit consumes self.
            return Ok(());
        };
        w.write_all(bytes).map_err(file_error("write", &self.dest))
    }

    /// Flush and rename onto the destination.
    pub fn commit(mut self) -> Result<PathBuf, SimError> {
        let flushed = match self.writer.take() {
            Some(w) => w.into_inner().map(drop).map_err(|e| e.into_error()),
            None => Ok(()),
        };
        let done = flushed
            .map_err(file_error("write", &self.dest))
            .and_then(|()| {
                fs::rename(&self.tmp, &self.dest).map_err(file_error("move into place", &self.dest))
            });
        if done.is_err() {
            let _ = fs::remove_file(&self.tmp);
        }
        done.map(|()| self.dest.clone())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Not committed: the file never appears.
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `dest` atomically.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<PathBuf, SimError> {
    let mut f = AtomicFile::create(dest)?;
    f.write_all(bytes)?;
    f.commit()
}
