//! Output files, planned before the work and written atomically.
//!
//! Every command that writes checks its output paths before it starts ([`check_file`],
//! [`check_dir`]): not one of its inputs, not a folder where a file is wanted (or the other way
//! round), in a folder that exists and takes a new file. It then writes each file in full to a
//! temporary file beside it and renames that into place ([`write_atomic`]), so an error or an
//! interruption never leaves a half-written file, and an existing file is either replaced whole
//! or left as it was.

use std::fmt;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why an output cannot be written where it was asked for.
#[derive(Debug)]
pub struct OutputError {
    /// The output path as the user gave it.
    pub path: PathBuf,
    /// What is wrong with it.
    pub message: String,
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for OutputError {}

fn error(path: &Path, message: impl Into<String>) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Whether two paths name the same existing file (through links, `.` and `..` too).
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if ma.dev() == mb.dev() && ma.ino() == mb.ino() {
            return true;
        }
    }
    let _ = (ma, mb);
    matches!((fs::canonicalize(a), fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// The folder a file path lands in (`.` for a bare file name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Checks that a new file can be created in `dir`, by creating and removing one.
fn probe_writable(dir: &Path, shown: &Path) -> Result<(), OutputError> {
    let probe = dir.join(format!(".gaitgen-probe-{}", std::process::id()));
    match File::create(&probe) {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(error(
            shown,
            format!("cannot write into {}: {e}", dir.display()),
        )),
    }
}

/// Checks, before any work, that `path` can receive an output file: it is none of `inputs`,
/// not a folder, and its folder exists and takes a new file.
pub fn check_file(path: &Path, inputs: &[&Path]) -> Result<(), OutputError> {
    if path.as_os_str().is_empty() {
        return Err(error(path, "the output path is empty"));
    }
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
        return Err(error(
            path,
            format!(
                "this is the input {}; writing the results there would replace it (give another output path)",
                input.display()
            ),
        ));
    }
    if path.is_dir() {
        return Err(error(path, "is a folder; give the path of a file to write"));
    }
    check_not_special(path)?;
    let dir = parent_of(path);
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is not a folder"
        } else {
            "does not exist"
        };
        return Err(error(path, format!("its folder {} {what}", dir.display())));
    }
    probe_writable(dir, path)
}

/// Checks, before any work, that `dir` can receive output files: it is none of `inputs`, and
/// it is a folder that takes a new file, or it does not exist yet and its nearest existing
/// ancestor is such a folder (it is created when the first file is written, so a command that
/// fails on its inputs leaves no empty folder behind).
pub fn check_dir(dir: &Path, inputs: &[&Path]) -> Result<(), OutputError> {
    if dir.as_os_str().is_empty() {
        return Err(error(dir, "the output folder is empty"));
    }
    if let Some(input) = inputs.iter().find(|input| same_file(dir, input)) {
        return Err(error(dir, format!("this is the input {}", input.display())));
    }
    let mut existing = dir;
    while !existing.exists() {
        existing = parent_of(existing);
    }
    if !existing.is_dir() {
        let message = if existing == dir {
            "is a file; the results go into a folder (give the path of a folder)".to_string()
        } else {
            format!("{} is a file, not a folder", existing.display())
        };
        return Err(error(dir, message));
    }
    probe_writable(existing, dir)
}

/// An error if `path` exists and is not a regular file (or a link to one): a FIFO, a device
/// or a socket would be replaced by the renamed file instead of being written to.
fn check_not_special(path: &Path) -> Result<(), OutputError> {
    match fs::metadata(path) {
        Ok(m) if !m.is_file() && !m.is_dir() => Err(error(
            path,
            "is not a regular file (a pipe, device or socket); give the path of a file to write",
        )),
        _ => Ok(()),
    }
}

/// Checks, before any work, that none of the files `names` a command writes into `dir` would
/// replace one of its `inputs` (a reference `states.sto` in the folder the new `states.sto`
/// goes to), or replace something that is not a regular file.
pub fn check_outputs(dir: &Path, names: &[&str], inputs: &[&Path]) -> Result<(), OutputError> {
    for name in names {
        let path = dir.join(name);
        if let Some(input) = inputs.iter().find(|input| same_file(&path, input)) {
            return Err(error(
                &path,
                format!(
                    "the output would replace the input {} (choose another folder with -o)",
                    input.display()
                ),
            ));
        }
        check_not_special(&path)?;
    }
    Ok(())
}

/// Writes the files `(name, contents)` into `dir` (created if needed), each whole or not at
/// all, after checking them all ([`check_outputs`]): none is written if one would replace an
/// input. Returns the paths written.
pub fn write_files<N: AsRef<str>, C: AsRef<[u8]>>(
    dir: &Path,
    files: &[(N, C)],
    inputs: &[&Path],
) -> Result<Vec<PathBuf>, OutputError> {
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_ref()).collect();
    check_outputs(dir, &names, inputs)?;
    create_dir(dir)?;
    let mut written = Vec::new();
    for (name, contents) in files {
        let path = dir.join(name.as_ref());
        write_atomic(&path, contents.as_ref())?;
        written.push(path);
    }
    Ok(written)
}

/// Creates the output folder `dir` (and its parents) if it does not exist.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(dir).map_err(|e| error(dir, format!("cannot create the folder: {e}")))
}

/// Writes a file whole or not at all: `write` fills a temporary file in the same folder, which
/// is then renamed onto `path`. If `write` fails, the temporary file is removed and `path` is
/// left as it was.
pub fn write_atomic_with<E>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), E>
where
    E: From<OutputError>,
{
    check_not_special(path)?;
    // A link is written through: its target is replaced, the link left as it is.
    let resolved = match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => fs::canonicalize(path)
            .map_err(|e| error(path, format!("is a link that cannot be followed: {e}")))?,
        _ => path.to_path_buf(),
    };
    let name = resolved
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| error(path, "the output path has no file name"))?;
    let temp = parent_of(&resolved).join(format!(".{name}.gaitgen-{}.tmp", std::process::id()));
    let file = File::create(&temp).map_err(|e| error(path, format!("cannot create: {e}")))?;
    let mut sink = BufWriter::new(file);
    let written = write(&mut sink).and_then(|()| {
        let finish = |r: io::Result<File>| {
            r.and_then(|f| f.sync_all())
                .map_err(|e| error(path, format!("cannot write: {e}")))
        };
        finish(sink.into_inner().map_err(|e| e.into_error())).map_err(E::from)
    });
    if let Err(e) = written {
        let _ = fs::remove_file(&temp);
        return Err(e);
    }
    fs::rename(&temp, &resolved).map_err(|e| {
        let _ = fs::remove_file(&temp);
        E::from(error(path, format!("cannot replace: {e}")))
    })
}

/// Writes `contents` to `path` whole or not at all (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, |sink| {
        sink.write_all(contents)
            .map_err(|e| error(path, format!("cannot write: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gaitgen-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[cfg(unix)]
    #[test]
    fn a_pipe_is_not_replaced_and_a_link_is_written_through() {
        let dir = scratch("special");
        let fifo = dir.join("pipe.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = check_file(&fifo, &[]).unwrap_err();
            assert!(e.message.contains("not a regular file"), "{e}");
            let e = write_atomic(&fifo, b"x").unwrap_err();
            assert!(e.message.contains("not a regular file"), "{e}");
            use std::os::unix::fs::FileTypeExt;
            assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
        }
        let target = dir.join("target.csv");
        fs::write(&target, "old\n").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new\n").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(&target).unwrap(), "new\n");
    }

    #[test]
    fn an_output_in_the_folder_that_is_an_input_is_refused_before_anything_is_written() {
        let dir = scratch("outputs");
        let input = dir.join("states.sto");
        fs::write(&input, "reference\n").unwrap();
        let files = [("tracking.csv", "a\n"), ("states.sto", "b\n")];
        let e = write_files(&dir, &files, &[&input]).unwrap_err();
        assert!(e.message.contains("would replace the input"), "{e}");
        assert!(!dir.join("tracking.csv").exists());
        assert_eq!(fs::read_to_string(&input).unwrap(), "reference\n");
        let e = check_outputs(&dir, &["states.sto"], &[&input]).unwrap_err();
        assert!(
            e.to_string().contains("choose another folder with -o"),
            "{e}"
        );
        let written = write_files(&dir.join("new"), &files, &[&input]).unwrap();
        assert_eq!(written.len(), 2);
    }

    #[test]
    fn the_input_is_not_an_output() {
        let dir = scratch("input");
        let input = dir.join("mine.csv");
        fs::write(&input, "a\n1\n").unwrap();
        let e = check_file(&dir.join("./mine.csv"), &[&input]).unwrap_err();
        assert!(e.message.contains("would replace it"), "{e}");
        assert!(check_file(&dir.join("other.csv"), &[&input]).is_ok());
        assert_eq!(fs::read_to_string(&input).unwrap(), "a\n1\n");
    }

    #[test]
    fn folders_and_files_are_not_confused() {
        let dir = scratch("kinds");
        let file = dir.join("afile");
        fs::write(&file, "x").unwrap();
        assert!(
            check_dir(&file, &[])
                .unwrap_err()
                .message
                .contains("is a file")
        );
        assert!(
            check_file(&dir, &[])
                .unwrap_err()
                .message
                .contains("is a folder")
        );
        let e = check_file(&file.join("out.csv"), &[]).unwrap_err();
        assert!(e.message.contains("is not a folder"), "{e}");
        let e = check_file(&dir.join("missing").join("out.csv"), &[]).unwrap_err();
        assert!(e.message.contains("does not exist"), "{e}");
        assert!(check_dir(&dir.join("new").join("deeper"), &[]).is_ok());
        assert!(!dir.join("new").exists(), "checking created the folder");
        let e = check_dir(&file.join("deeper"), &[]).unwrap_err();
        assert!(e.message.contains("is a file, not a folder"), "{e}");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("atomic");
        let path = dir.join("out.txt");
        fs::write(&path, "old").unwrap();
        let failed = write_atomic_with(&path, |sink| {
            sink.write_all(b"half").unwrap();
            Err(error(&path, "stopped"))
        });
        assert!(failed.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            1,
            "a temporary file was left"
        );
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
    }
}
