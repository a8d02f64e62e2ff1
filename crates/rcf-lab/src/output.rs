//! Reading inputs and writing outputs safely: inputs are read up to a size limit (a path such as
//! `/dev/zero` gives an error, not a hang), and outputs are never written through a symbolic
//! link.
//!
//! The policy for outputs: a command writes its files into its output directory (which may itself
//! be a symbolic link, e.g. to a scratch disk) and replaces files of the same names there, which is
//! how a run is repeated into the same folder; a file name in it that is a symbolic link is
//! refused (it could point anywhere, e.g. at a file of another run or outside the folder).

use anyhow::{bail, Context, Result};
use std::io::Read;
use std::path::Path;

/// An error unless `path` is absent or not a symbolic link.
pub fn refuse_symlink(path: &Path) -> Result<()> {
    if path.symlink_metadata().is_ok_and(|m| m.file_type().is_symlink()) {
        bail!(
            "{}: expected a regular file to write (or none), found a symbolic link (outputs are not written through links)",
            path.display()
        );
    }
    Ok(())
}

/// Creates the output directory `dir` (and its parents) if missing; an error naming it when it
/// is an existing file, not a directory.
pub fn create_dir(dir: &Path) -> Result<()> {
    if dir.metadata().is_ok_and(|m| !m.is_dir()) {
        bail!("{}: expected an output directory (or none), found a file", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

/// Creates (or truncates) the file `path` for writing, refusing a symbolic link.
pub fn create(path: &Path) -> Result<std::fs::File> {
    refuse_symlink(path)?;
    std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))
}

/// Writes `bytes` to `path` (replacing the file), refusing a symbolic link.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    refuse_symlink(path)?;
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// Reads the UTF-8 text of `path`, an error if it has more than `limit` bytes.
pub fn read_text(path: &Path, limit: u64) -> Result<String> {
    let file = std::fs::File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let mut text = String::new();
    file.take(limit + 1).read_to_string(&mut text).with_context(|| format!("reading {}", path.display()))?;
    if text.len() as u64 > limit {
        bail!("{}: expected a file of at most {limit} bytes, found a larger one", path.display());
    }
    Ok(text)
}
