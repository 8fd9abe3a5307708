//! The one reader of every file armcheck reads (URDF, MJCF, equations,
//! meshes, material files): regular files only, told apart from directories,
//! FIFOs and devices before a byte is read and without ever blocking, and at
//! most a stated number of bytes.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// What a path is when it is not a regular file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A directory.
    Directory,
    /// A FIFO (named pipe).
    Fifo,
    /// A character device (such as `/dev/zero`).
    CharDevice,
    /// A block device.
    BlockDevice,
    /// A Unix socket.
    Socket,
    /// Something else that is not a regular file.
    Other,
}

impl FileKind {
    /// What a file type is, when it is not a regular file.
    pub fn of(kind: std::fs::FileType) -> FileKind {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if kind.is_fifo() {
                return FileKind::Fifo;
            }
            if kind.is_char_device() {
                return FileKind::CharDevice;
            }
            if kind.is_block_device() {
                return FileKind::BlockDevice;
            }
            if kind.is_socket() {
                return FileKind::Socket;
            }
        }
        if kind.is_dir() {
            FileKind::Directory
        } else {
            FileKind::Other
        }
    }
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileKind::Directory => "a directory",
            FileKind::Fifo => "a FIFO (named pipe)",
            FileKind::CharDevice => "a character device",
            FileKind::BlockDevice => "a block device",
            FileKind::Socket => "a socket",
            FileKind::Other => "not a regular file",
        })
    }
}

/// Why a file was not read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The system refused (no such file, no permission, an I/O error).
    #[error("{}: cannot read the file: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The path is there but is not a regular file.
    #[error("{}: not a regular file ({kind})", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        kind: FileKind,
    },
    /// The file holds more bytes than the reader accepts.
    #[error("{}: the file has more than {limit} bytes ({size})", path.display())]
    TooLarge {
        /// The path.
        path: PathBuf,
        /// Its size in bytes (at least `limit + 1`).
        size: u64,
        /// The largest size read.
        limit: u64,
    },
    /// The file was to be text and is not UTF-8.
    #[error("{}: not UTF-8 text (byte {at})", path.display())]
    NotText {
        /// The path.
        path: PathBuf,
        /// The offset of the first byte that is not UTF-8.
        at: usize,
    },
}

impl ReadError {
    /// The path the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ReadError::Io { path, .. }
            | ReadError::NotAFile { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::NotText { path, .. } => path,
        }
    }
}

/// Opens `path` for reading without blocking: a FIFO opened with
/// `O_NONBLOCK` returns at once instead of waiting for a writer.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// Reads the regular file `path` if it has at most `limit` bytes.
///
/// The path is checked with `stat` before it is opened (a directory, FIFO or
/// device is refused by name, and never opened), opened without blocking,
/// checked again on the open handle (the path may have changed in between),
/// and read through a `limit + 1` byte window (the file may grow).
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let check = |meta: std::fs::Metadata| {
        if !meta.is_file() {
            return Err(ReadError::NotAFile {
                path: path.to_path_buf(),
                kind: FileKind::of(meta.file_type()),
            });
        }
        if meta.len() > limit {
            return Err(ReadError::TooLarge {
                path: path.to_path_buf(),
                size: meta.len(),
                limit,
            });
        }
        Ok(meta.len())
    };
    check(std::fs::metadata(path).map_err(io)?)?;
    let handle = open_nonblocking(path).map_err(io)?;
    let size = check(handle.metadata().map_err(io)?)?;
    let mut bytes = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    handle
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    let read = bytes.len() as u64;
    if read > limit {
        return Err(ReadError::TooLarge {
            path: path.to_path_buf(),
            size: read,
            limit,
        });
    }
    Ok(bytes)
}

/// Reads the regular file `path` as UTF-8 text if it has at most `limit` bytes (see [`read_bytes`]).
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|e| ReadError::NotText {
        path: path.to_path_buf(),
        at: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_directories_are_named_not_read() {
        let err = read_bytes(Path::new("/dev/zero"), 10).unwrap_err();
        assert!(
            matches!(
                err,
                ReadError::NotAFile {
                    kind: FileKind::CharDevice,
                    ..
                }
            ),
            "{err:?}"
        );
        assert_eq!(
            err.to_string(),
            "/dev/zero: not a regular file (a character device)"
        );
        let err = read_bytes(Path::new("/"), 10).unwrap_err();
        assert!(
            matches!(
                err,
                ReadError::NotAFile {
                    kind: FileKind::Directory,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn the_limit_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ten");
        std::fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_bytes(&path, 10).unwrap(), b"0123456789");
        let err = read_bytes(&path, 9).unwrap_err();
        assert!(
            matches!(
                err,
                ReadError::TooLarge {
                    size: 10,
                    limit: 9,
                    ..
                }
            ),
            "{err:?}"
        );
        std::fs::write(&path, [b'a', 0xff, b'b']).unwrap();
        let err = read_text(&path, 10).unwrap_err();
        assert!(matches!(err, ReadError::NotText { at: 1, .. }), "{err:?}");
    }
}
