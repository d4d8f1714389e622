//! Writing outputs safely: an output may never be one of the command's inputs (the same path,
//! a symlink to it, or a hard link to the same file), and it is written atomically — a
//! temporary file in the same directory, renamed over the target only once complete — so a
//! failed or interrupted write leaves whatever was there before.
//!
//! Every verb that writes a file goes through [`Outputs`]: it names the inputs once, then
//! each write is checked against them.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("refusing to write {output}: it is the input {input} (choose another output path)")]
    IsInput { output: PathBuf, input: PathBuf },
    #[error("{output} is named as two outputs (give each its own path)")]
    Twice { output: PathBuf },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// The inputs of one command; outputs are checked against them before anything is written.
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    inputs: Vec<PathBuf>,
}

impl Outputs {
    /// `inputs` are every file (or directory) the command reads.
    pub fn new<P: AsRef<Path>>(inputs: impl IntoIterator<Item = P>) -> Self {
        Self {
            inputs: inputs
                .into_iter()
                .map(|p| p.as_ref().to_path_buf())
                .collect(),
        }
    }

    /// Adds an input read after the command started (a file found in a directory).
    pub fn also_reads(&mut self, input: impl AsRef<Path>) {
        self.inputs.push(input.as_ref().to_path_buf());
    }

    /// Errors if `output` is any input: equal canonical paths, or the same file on disk.
    pub fn check(&self, output: &Path) -> Result<(), OutputError> {
        for input in &self.inputs {
            if same_file(output, input) {
                return Err(OutputError::IsInput {
                    output: output.to_path_buf(),
                    input: input.clone(),
                });
            }
        }
        Ok(())
    }

    /// Checks every output of a command before any work is done: none is an input, and no two
    /// are the same file (the second would silently replace the first).
    pub fn check_all(&self, outputs: &[&Path]) -> Result<(), OutputError> {
        for (i, out) in outputs.iter().enumerate() {
            self.check(out)?;
            if outputs[..i].iter().any(|earlier| same_file(earlier, out)) {
                return Err(OutputError::Twice {
                    output: out.to_path_buf(),
                });
            }
        }
        Ok(())
    }

    /// Checks `output`, then writes `bytes` to it atomically.
    pub fn write(&self, output: &Path, bytes: &[u8]) -> Result<(), OutputError> {
        self.write_with(output, |w| w.write_all(bytes))
    }

    /// Checks `output`, then lets `fill` write it through a buffered temporary file that is
    /// renamed into place only when `fill` succeeds.
    pub fn write_with(
        &self,
        output: &Path,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        self.check(output)?;
        write_atomic(output, fill)
    }

    /// Checks `output`, then lets `fill` write a whole file at a temporary path (for writers
    /// that only take a path), which is renamed into place only when `fill` succeeds.
    pub fn write_via_path(
        &self,
        output: &Path,
        fill: impl FnOnce(&Path) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        self.check(output)?;
        let temp = unique_temp_path(output);
        let result = fill(&temp).and_then(|()| std::fs::rename(&temp, output));
        if result.is_err() {
            let _ = std::fs::remove_file(&temp);
        }
        result.map_err(|source| OutputError::Io {
            path: output.to_path_buf(),
            source,
        })
    }

    /// Checks `dir` and creates it (and its parents) if missing.
    pub fn create_dir(&self, dir: &Path) -> Result<(), OutputError> {
        self.check(dir)?;
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })
    }
}

/// Whether two paths name the same file: the same canonical path (symlinks resolved, `..`
/// folded), or — when both exist — the same device and inode (hard links).
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            if ma.dev() == mb.dev() && ma.ino() == mb.ino() {
                return true;
            }
        }
        #[cfg(not(unix))]
        let _ = (ma, mb);
    }
    match (canonical(a), canonical(b)) {
        (Some(ca), Some(cb)) => ca == cb,
        _ => false,
    }
}

/// The canonical form of a path that may not exist yet: its parent canonicalised, plus its
/// file name.
fn canonical(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let name = p.file_name()?;
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some(canonical(&parent)?.join(name))
}

/// A temporary name in `output`'s directory that no other writer uses: the process id and a
/// counter, so two processes (or threads) writing one file each write their own temporary and
/// the last rename wins whole.
pub fn unique_temp_path(output: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = output
        .file_name()
        .map_or_else(|| "output".into(), |s| s.to_string_lossy().into_owned());
    output.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

fn write_atomic(
    output: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: output.to_path_buf(),
        source,
    };
    let temp = unique_temp_path(output);
    let result = (|| {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&temp, output)
    })();
    if result.is_err() {
        // Best effort: the temporary file is ours and holds nothing anyone asked for.
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> tempfile::TempDir {
        tempfile::tempdir().unwrap()
    }

    #[test]
    fn an_output_equal_to_an_input_is_refused_and_the_input_kept() {
        let d = dir();
        let input = d.path().join("city.osm.pbf");
        std::fs::write(&input, b"pbf bytes").unwrap();
        let outputs = Outputs::new([&input]);
        let err = outputs.write(&input, b"geojson").unwrap_err();
        assert!(matches!(err, OutputError::IsInput { .. }), "{err}");
        assert!(err.to_string().contains("city.osm.pbf"), "{err}");
        assert_eq!(std::fs::read(&input).unwrap(), b"pbf bytes");
    }

    #[test]
    fn a_different_spelling_of_the_input_path_is_refused() {
        let d = dir();
        std::fs::create_dir(d.path().join("sub")).unwrap();
        let input = d.path().join("a.json");
        std::fs::write(&input, b"in").unwrap();
        let outputs = Outputs::new([&input]);
        let other = d.path().join("sub/../a.json");
        assert!(matches!(
            outputs.check(&other),
            Err(OutputError::IsInput { .. })
        ));
    }

    #[cfg(unix)]
    #[test]
    fn a_hard_link_or_symlink_to_the_input_is_refused() {
        let d = dir();
        let input = d.path().join("a.osm");
        std::fs::write(&input, b"in").unwrap();
        let hard = d.path().join("hard.osm");
        std::fs::hard_link(&input, &hard).unwrap();
        let soft = d.path().join("soft.osm");
        std::os::unix::fs::symlink(&input, &soft).unwrap();
        let outputs = Outputs::new([&input]);
        assert!(outputs.check(&hard).is_err());
        assert!(outputs.check(&soft).is_err());
        assert_eq!(std::fs::read(&input).unwrap(), b"in");
    }

    #[test]
    fn a_new_output_is_written_whole_and_leaves_no_temporary_file() {
        let d = dir();
        let input = d.path().join("in.csv");
        std::fs::write(&input, b"in").unwrap();
        let out = d.path().join("out.json");
        Outputs::new([&input]).write(&out, b"{}\n").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"{}\n");
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn a_failed_write_keeps_the_old_output() {
        let d = dir();
        let out = d.path().join("out.json");
        std::fs::write(&out, b"old").unwrap();
        let err = Outputs::default()
            .write_with(&out, |w| {
                w.write_all(b"half")?;
                Err(std::io::Error::other("encoder failed"))
            })
            .unwrap_err();
        assert!(err.to_string().contains("encoder failed"), "{err}");
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn two_outputs_on_one_path_are_refused() {
        let d = dir();
        let (a, b) = (d.path().join("a.json"), d.path().join("b.json"));
        let outputs = Outputs::default();
        assert!(outputs.check_all(&[&a, &b]).is_ok());
        let err = outputs.check_all(&[&a, &b, &a]).unwrap_err();
        assert!(matches!(err, OutputError::Twice { .. }), "{err}");
    }

    #[test]
    fn an_output_directory_that_is_an_input_is_refused() {
        let d = dir();
        let outputs = Outputs::new([d.path()]);
        assert!(outputs.create_dir(d.path()).is_err());
        assert!(outputs.create_dir(&d.path().join("new")).is_ok());
    }
}

/// Where embedding caches live: `$AERIE_CACHE_DIR`, else `~/.cache/aerie`.
pub fn cache_root() -> PathBuf {
    if let Some(dir) = std::env::var_os("AERIE_CACHE_DIR") {
        return PathBuf::from(dir);
    }
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_default();
    home.join(".cache/aerie")
}
