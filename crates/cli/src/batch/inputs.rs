//! Which models a batch meshes, and where each one's output and report go.

use std::collections::{HashMap, HashSet};
use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};

use crate::error::CliError;

/// One model of a batch.
#[derive(Debug, Clone)]
pub struct Model {
    /// The input mesh, as found in the folder or the list.
    pub input: PathBuf,
    /// Where the remeshed model goes.
    pub output: PathBuf,
    /// Where its JSON report goes (written once the model is meshed).
    pub report: PathBuf,
    /// The input relative to the folder (or the list's common folder), for messages.
    pub name: String,
}

/// The models of INPUT (a folder or a list file), with their outputs in `out_dir`
/// (which exists) in format `ext`, sorted by input path.
///
/// # Errors
/// Exit code 2: INPUT is missing, a mesh file, an unreadable folder or list, or holds no mesh.
pub fn collect(input: &Path, out_dir: &Path, ext: &str) -> Result<Vec<Model>, CliError> {
    let meta = std::fs::metadata(input).map_err(|e| {
        CliError::input_msg(format!("{}: {e}", input.display()))
            .hint("INPUT is a folder of meshes or a text file listing one mesh path per line")
    })?;
    let (paths, base) = if meta.is_dir() {
        let skip = std::fs::canonicalize(out_dir).ok();
        let mut paths = Vec::new();
        scan(input, skip.as_deref(), &mut paths, true)?;
        (paths, input.to_path_buf())
    } else {
        read_list(input)?
    };
    if paths.is_empty() {
        return Err(CliError::input_msg(format!(
            "{}: no mesh files ({}) found",
            input.display(),
            meshio::SUPPORTED_EXTENSIONS
        )));
    }
    Ok(name_outputs(paths, &base, out_dir, ext))
}

/// Appends the mesh files under `dir` to `out`, depth first in name order. Hidden
/// entries (`.name`), the folder `skip` (OUT_DIR when it lies inside INPUT_DIR: its
/// outputs are meshes too) and symbolic links to folders (which can form cycles) are
/// left out. A sub-folder that cannot be read is skipped with a warning; the top one
/// is an error.
fn scan(
    dir: &Path,
    skip: Option<&Path>,
    out: &mut Vec<PathBuf>,
    top: bool,
) -> Result<(), CliError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if top => {
            return Err(CliError::input_msg(format!("{}: {e}", dir.display())));
        }
        Err(e) => {
            eprintln!("warning: {}: {e}; skipped", dir.display());
            return Ok(());
        }
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let path = entry.path();
        let Ok(file_type) = entry.file_type() else {
            continue;
        };
        if file_type.is_dir() {
            let is_skip =
                skip.is_some_and(|s| std::fs::canonicalize(&path).ok().as_deref() == Some(s));
            if !is_skip {
                scan(&path, skip, out, false)?;
            }
        } else if meshio::Format::from_path(&path).is_ok() {
            // A regular file, or a symbolic link to one (a dangling link fails in its
            // own process, as a missing listed file does).
            if file_type.is_file() || !path.is_dir() {
                out.push(path);
            }
        }
    }
    Ok(())
}

/// The paths of a list file (one per line; blank lines and `#` comments skipped;
/// relative paths relative to the list's folder), without duplicates, and the
/// deepest folder that holds them all (outputs are named relative to it).
fn read_list(list: &Path) -> Result<(Vec<PathBuf>, PathBuf), CliError> {
    if meshio::Format::from_path(list).is_ok() {
        return Err(CliError::input_msg(format!(
            "{}: INPUT is a mesh, not a folder or a list file",
            list.display()
        ))
        .hint("remesh one model with `surfmesh remesh`, or list it in a text file"));
    }
    let text =
        std::fs::read(list).map_err(|e| CliError::input_msg(format!("{}: {e}", list.display())))?;
    let text = String::from_utf8(text).map_err(|_| {
        CliError::input_msg(format!(
            "{}: the list file is not UTF-8 text",
            list.display()
        ))
        .hint("a list file holds one mesh path per line")
    })?;
    let cwd = std::env::current_dir().map_err(CliError::failure)?;
    let dir = normalize(&cwd.join(list.parent().unwrap_or(Path::new(""))));
    let mut seen = HashSet::new();
    let mut paths = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let path = normalize(&dir.join(line));
        if seen.insert(path.clone()) {
            paths.push(path);
        }
    }
    let base = paths
        .iter()
        .map(|p| p.parent().unwrap_or(Path::new("/")).to_path_buf())
        .reduce(|a, b| common_ancestor(&a, &b))
        .unwrap_or(dir);
    Ok((paths, base))
}

/// `path` without `.` components and with `..` applied, without touching the file
/// system (a listed file need not exist; its own process reports that).
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The deepest folder that contains both `a` and `b` (both absolute).
fn common_ancestor(a: &Path, b: &Path) -> PathBuf {
    a.components()
        .zip(b.components())
        .take_while(|(x, y)| x == y)
        .map(|(x, _)| x)
        .collect()
}

/// Names each model's output `OUT_DIR/<path relative to base without extension>.<ext>`.
/// Inputs that would share an output (`a.obj` and `a.ply`) keep their extension in the
/// name (`a.obj.obj`, `a.ply.obj`); a name still taken gets `-2`, `-3`, ... The names
/// depend on the whole set of inputs: adding `a.ply` next to `a.obj` renames the
/// latter's output, and a resumed batch meshes it again.
fn name_outputs(paths: Vec<PathBuf>, base: &Path, out_dir: &Path, ext: &str) -> Vec<Model> {
    let rels: Vec<PathBuf> = paths
        .iter()
        .map(|p| p.strip_prefix(base).unwrap_or(p).to_path_buf())
        .map(|r| match r.file_name() {
            // An input equal to `base` (impossible for files, but keep a name).
            None => PathBuf::from("model"),
            Some(_) => r,
        })
        .collect();
    let mut stem_count: HashMap<PathBuf, usize> = HashMap::new();
    for r in &rels {
        *stem_count.entry(r.with_extension("")).or_default() += 1;
    }
    let mut used = HashSet::new();
    let mut models = Vec::with_capacity(paths.len());
    for (input, rel) in paths.into_iter().zip(rels) {
        let stem = rel.with_extension("");
        let preferred = if stem_count[&stem] > 1 {
            rel.clone()
        } else {
            stem
        };
        let mut name = preferred.clone().into_os_string();
        let mut k = 1;
        while !used.insert(name.clone()) {
            k += 1;
            name = preferred.clone().into_os_string();
            name.push(format!("-{k}"));
        }
        let with_suffix = |suffix: &str| {
            let mut s: OsString = out_dir.join(&name).into_os_string();
            s.push(suffix);
            PathBuf::from(s)
        };
        models.push(Model {
            output: with_suffix(&format!(".{ext}")),
            report: with_suffix(".report.json"),
            name: rel.display().to_string(),
            input,
        });
    }
    models
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_keep_the_relative_path_and_colliding_stems_keep_their_extension() {
        let base = Path::new("/in");
        let paths = ["/in/a.obj", "/in/a.ply", "/in/sub/b.STL", "/in/c.off"]
            .map(PathBuf::from)
            .to_vec();
        let m = name_outputs(paths, base, Path::new("/out"), "obj");
        let outs: Vec<_> = m.iter().map(|m| m.output.display().to_string()).collect();
        assert_eq!(
            outs,
            [
                "/out/a.obj.obj",
                "/out/a.ply.obj",
                "/out/sub/b.obj",
                "/out/c.obj"
            ]
        );
        assert_eq!(m[2].report, Path::new("/out/sub/b.report.json"));
        assert_eq!(m[2].name, "sub/b.STL");
    }

    #[test]
    fn a_name_still_taken_gets_a_counter() {
        // `a.obj` + `a.ply` collide on `a`, so they become `a.obj` and `a.ply`; the
        // input `a.obj.stl` has the stem `a.obj` too.
        let paths = ["/in/a.obj", "/in/a.obj.stl", "/in/a.ply"]
            .map(PathBuf::from)
            .to_vec();
        let m = name_outputs(paths, Path::new("/in"), Path::new("/o"), "ply");
        let outs: HashSet<_> = m.iter().map(|m| m.output.clone()).collect();
        assert_eq!(outs.len(), 3, "{m:?}");
    }

    #[test]
    fn list_paths_are_normalized_and_share_their_deepest_folder() {
        assert_eq!(
            normalize(Path::new("/a/./b/../c.obj")),
            Path::new("/a/c.obj")
        );
        assert_eq!(
            common_ancestor(Path::new("/d/x/y"), Path::new("/d/x/z")),
            Path::new("/d/x")
        );
        assert_eq!(
            common_ancestor(Path::new("/d"), Path::new("/e")),
            Path::new("/")
        );
    }
}
