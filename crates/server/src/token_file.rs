//! Writing the access token to `--token-file` safely. Another local user may have planted a
//! symbolic link at the path (writing through it would put the token into, and change the mode
//! of, whatever it points to), or may hold a descriptor open on an old token file (rewriting
//! that file in place would hand them the new token). So the token goes into a new file in the
//! same folder, created exclusively (`O_CREAT | O_EXCL`, which never follows a link) with mode
//! 0600, and that file is renamed over the target; a target that is a symbolic link or not a
//! regular file is refused, naming the path.

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why the token file was not written.
#[derive(Debug, Error)]
pub enum TokenFileError {
    /// The target is a symbolic link (perhaps planted by someone else).
    #[error("the token file {} is a symbolic link: refusing to write through it (remove it or give another path)", path.display())]
    Symlink {
        /// The target.
        path: PathBuf,
    },
    /// The target exists and is not a regular file.
    #[error("the token file {} exists and is not a regular file", path.display())]
    NotRegular {
        /// The target.
        path: PathBuf,
    },
    /// A file-system call failed.
    #[error("{action} the token file {}: {source}", path.display())]
    Io {
        /// What was being done.
        action: &'static str,
        /// The path it was done to.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Writes `token` and a newline to `path`, readable by its owner only: a new file in the same
/// folder, renamed over `path`.
pub fn write(path: &Path, token: &str) -> Result<(), TokenFileError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(TokenFileError::Symlink { path: path.into() })
        }
        Ok(m) if !m.is_file() => return Err(TokenFileError::NotRegular { path: path.into() }),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(source) => {
            return Err(TokenFileError::Io {
                action: "inspecting",
                path: path.into(),
                source,
            })
        }
    }
    let name = path
        .file_name()
        .ok_or_else(|| TokenFileError::NotRegular { path: path.into() })?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.{:016x}.tmp",
        name.to_string_lossy(),
        crate::random_u64()
    ));
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| TokenFileError::Io {
            action,
            path: p,
            source,
        }
    };
    let written = new_file(&tmp)
        .and_then(|mut f| {
            writeln!(f, "{token}")?;
            f.sync_all()
        })
        .map_err(io("creating a new", &tmp));
    let renamed = written.and_then(|()| std::fs::rename(&tmp, path).map_err(io("replacing", path)));
    if renamed.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    renamed
}

/// A new file, created exclusively with mode 0600 (never through a link).
fn new_file(p: &Path) -> std::io::Result<std::fs::File> {
    let mut o = std::fs::OpenOptions::new();
    o.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut o, 0o600);
    o.open(p)
}
