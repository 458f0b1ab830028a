//! The file formats scenarios and maps are read from, one module each, and
//! the bounded reading they share: no file is read past what its format
//! can need, and none that is not a regular file.

pub mod movingai;
pub mod ronfile;
pub mod rosmap;
pub mod tpcap;

use crate::error::LoadError;
use std::path::Path;

/// The most bytes a text file of each format is read to: a ROS map's YAML
/// is a few lines; a scenario or a TPCAP case lists obstacles; a Moving AI
/// map holds one character a cell, of at most 2¹⁵ × 2¹⁵ cells.
pub(crate) const YAML_LIMIT: u64 = 1 << 20;
pub(crate) const SCENARIO_LIMIT: u64 = 256 << 20;
pub(crate) const MOVINGAI_LIMIT: u64 = (1 << 30) + (1 << 20);

/// An I/O error on `path` of `kind` saying `message`.
fn io_error(path: &Path, kind: std::io::ErrorKind, message: String) -> LoadError {
    LoadError::Io { path: path.to_owned(), source: std::io::Error::new(kind, message) }
}

/// Opens `path` for reading if it is a regular file of at most `limit`
/// bytes, checked before it is opened: a FIFO would block the read, a
/// device (`/dev/zero`) never end it. Returns the file and its length.
pub(crate) fn open_bounded(path: &Path, limit: u64) -> Result<(std::fs::File, u64), LoadError> {
    let io = |source| LoadError::Io { path: path.to_owned(), source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(io_error(path, std::io::ErrorKind::InvalidInput, "not a regular file".into()));
    }
    if meta.len() > limit {
        return Err(io_error(
            path,
            std::io::ErrorKind::InvalidData,
            format!("{} bytes, more than the {limit} this format is read to", meta.len()),
        ));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    Ok((file, meta.len()))
}

/// Reads a regular file of at most `limit` bytes ([`open_bounded`]); a file
/// that grows while it is read is cut at the limit and refused.
pub(crate) fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, LoadError> {
    use std::io::Read;
    let (file, len) = open_bounded(path, limit)?;
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|source| LoadError::Io { path: path.to_owned(), source })?;
    if bytes.len() as u64 > limit {
        return Err(io_error(path, std::io::ErrorKind::InvalidData, format!("grew past {limit} bytes while read")));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String, LoadError> {
    let bytes = read_bounded(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        io_error(
            path,
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// The longest path a file may name (an image, a map), in characters: a
/// path longer than this cannot be opened, and an error would print it.
pub(crate) const PATH_CHARS: usize = 1024;
