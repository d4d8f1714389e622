//! Finding aerie's `assets/` folder (corpora, maps, models) at run time, so an installed or
//! copied binary works: `$AERIE_ASSETS` if set, else an `assets/` folder beside the
//! executable or in one of the folders above it (which finds the repository's own from
//! `target/debug/`), else one in the working folder or above it (a build whose target folder
//! lives outside the repository, run from inside it). Nothing depends on where the crate was
//! built.

use std::path::{Path, PathBuf};

/// The environment variable that names the assets folder.
pub const ASSETS_ENV: &str = "AERIE_ASSETS";

/// How many folders above the executable's are searched.
const LEVELS_UP: usize = 4;

#[derive(Debug, thiserror::Error)]
pub enum AssetsError {
    #[error("{ASSETS_ENV} is {path}, which is not a folder with aerie's assets (corpora/, maps/, models/)")]
    BadEnv { path: PathBuf },
    #[error("cannot find aerie's assets folder (looked beside {exe}, in {cwd} and up to {LEVELS_UP} folders above each): set {ASSETS_ENV} to the repository's assets/ folder")]
    NotFound { exe: PathBuf, cwd: PathBuf },
    #[error("asset {path} is missing (the assets folder is {dir}; set {ASSETS_ENV} to another)")]
    Missing { path: PathBuf, dir: PathBuf },
}

/// A folder counts as the assets folder when it holds the corpora the models train on.
fn is_assets_dir(dir: &Path) -> bool {
    dir.join("corpora").is_dir()
}

/// The assets folder, found as the module docs say.
pub fn assets_dir() -> Result<PathBuf, AssetsError> {
    if let Some(path) = std::env::var_os(ASSETS_ENV) {
        let path = PathBuf::from(path);
        return if is_assets_dir(&path) {
            Ok(path)
        } else {
            Err(AssetsError::BadEnv { path })
        };
    }
    let exe = std::env::current_exe()
        .and_then(|p| p.canonicalize())
        .unwrap_or_default();
    let cwd = std::env::current_dir().unwrap_or_default();
    let beside_exe = exe.ancestors().skip(1).take(LEVELS_UP + 1);
    let around_cwd = cwd.ancestors().take(LEVELS_UP + 1);
    beside_exe
        .chain(around_cwd)
        .map(|d| d.join("assets"))
        .find(|d| is_assets_dir(d))
        .ok_or_else(|| AssetsError::NotFound {
            exe: exe.clone(),
            cwd: cwd.clone(),
        })
}

/// A file or folder inside the assets folder, which must exist.
pub fn asset(relative: impl AsRef<Path>) -> Result<PathBuf, AssetsError> {
    let dir = assets_dir()?;
    let path = dir.join(relative);
    if path.exists() {
        Ok(path)
    } else {
        Err(AssetsError::Missing { path, dir })
    }
}
