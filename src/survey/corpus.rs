//! The descriptions under the given paths, in a stable order (each path's
//! files sorted by their path relative to it, the paths in the order given),
//! and the shard `K/N` of that order: every `N`-th description from the
//! `K`-th, so that `N` shards cover the corpus once and get descriptions
//! from all over it (neighbours in the order are often one robot's variants).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::SurveyError;

/// One description of the corpus.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Description {
    /// The file as found (the given path joined with `file`).
    pub path: PathBuf,
    /// Its path relative to the path it was found under, `/`-separated (a
    /// file given itself: its name).
    pub file: String,
    /// Its place in the corpus's order, from 0.
    pub index: usize,
    /// Descriptions in the corpus.
    pub total: usize,
}

/// Whether a file is a description the survey reads: a `.urdf`.
fn is_description(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// The `.urdf` files under `dir`, keyed by their `/`-separated path
/// relative to `root`; symbolic links to folders are not followed (no loops).
fn walk(root: &Path, dir: &Path, found: &mut BTreeMap<String, PathBuf>) -> Result<(), SurveyError> {
    let read = |e: std::io::Error| SurveyError::Read {
        path: dir.to_path_buf(),
        message: e.to_string(),
    };
    for entry in std::fs::read_dir(dir).map_err(read)? {
        let entry = entry.map_err(read)?;
        let path = entry.path();
        let kind = entry.file_type().map_err(read)?;
        if kind.is_dir() {
            walk(root, &path, found)?;
        } else if (!kind.is_symlink() || path.is_file()) && is_description(&path) {
            let relative = path.strip_prefix(root).unwrap_or(&path);
            let key = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect::<Vec<_>>()
                .join("/");
            found.insert(key, path);
        }
    }
    Ok(())
}

/// The descriptions under `paths` (files, or folders searched recursively),
/// in the survey's order. Two paths giving the same relative name are refused.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<Description>, SurveyError> {
    let mut all: Vec<(String, PathBuf)> = Vec::new();
    let mut seen: BTreeMap<String, PathBuf> = BTreeMap::new();
    for given in paths {
        let mut found = BTreeMap::new();
        if given.is_dir() {
            walk(given, given, &mut found)?;
        } else if given.is_file() {
            let name = given.file_name().map_or_else(
                || given.display().to_string(),
                |n| n.to_string_lossy().into(),
            );
            found.insert(name, given.clone());
        } else {
            return Err(SurveyError::Read {
                path: given.clone(),
                message: "no such file or folder".to_string(),
            });
        }
        for (file, path) in found {
            if let Some(first) = seen.get(&file) {
                if first == &path {
                    continue;
                }
                return Err(SurveyError::SameName {
                    file,
                    first: first.clone(),
                    second: path,
                });
            }
            seen.insert(file.clone(), path.clone());
            all.push((file, path));
        }
    }
    let total = all.len();
    Ok(all
        .into_iter()
        .enumerate()
        .map(|(index, (file, path))| Description {
            path,
            file,
            index,
            total,
        })
        .collect())
}

/// A shard `K/N` of the corpus: 1 ≤ K ≤ N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub k: usize,
    /// How many.
    pub n: usize,
}

impl Shard {
    /// The whole corpus, one shard.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Whether the description at `index` is this shard's.
    pub fn holds(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = SurveyError;

    /// `K/N`, e.g. `2/8`.
    fn from_str(s: &str) -> Result<Self, SurveyError> {
        let bad = || SurveyError::Shard(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_index_once() {
        for n in 1..6 {
            for index in 0..20 {
                let holders = (1..=n).filter(|&k| Shard { k, n }.holds(index)).count();
                assert_eq!(holders, 1, "index {index} of {n} shards");
            }
        }
    }

    #[test]
    fn shard_parses_and_refuses() {
        assert_eq!("2/8".parse::<Shard>().ok(), Some(Shard { k: 2, n: 8 }));
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
