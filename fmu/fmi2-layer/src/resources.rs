//! The FMU's `resources/` directory as a model sees it at `fmi2Instantiate` (and as the
//! `describe` generator sees it): the place a model reads its own description from, so that one
//! binary serves every configuration packaged with it (the Reference FMUs' pattern of sizes known
//! at run time).

use std::path::{Path, PathBuf};

/// Where a model's resource files are: the directory of the importer's `fmuResourceLocation`,
/// or none (the importer passed NULL, or the generator was given no `--resources`), in which case
/// a model uses its compiled defaults.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Resources {
    dir: Option<PathBuf>,
}

impl Resources {
    /// No resource directory: the model's compiled defaults apply.
    pub fn none() -> Self {
        Resources { dir: None }
    }

    /// The resource directory `dir`.
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Resources {
            dir: Some(dir.into()),
        }
    }

    /// The directory, if there is one.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The text of the required resource `name`: `Ok(None)` when there is no resource directory
    /// (the model falls back to its compiled default), an error naming the file when the
    /// directory exists but the file is missing, unreadable or not UTF-8.
    pub fn read_required(&self, name: &str) -> Result<Option<String>, String> {
        let Some(dir) = &self.dir else {
            return Ok(None);
        };
        let file = dir.join(name);
        if !file.is_file() {
            return Err(format!(
                "resources/{name} is missing (looked for {}); the FMU must be packaged with it (faultpid fmu build)",
                file.display()
            ));
        }
        std::fs::read_to_string(&file)
            .map(Some)
            .map_err(|e| format!("cannot read {}: {e}", file.display()))
    }

    /// The text of the optional resource `name`: `Ok(None)` when there is no directory or no
    /// such file, an error when the file exists but cannot be read.
    pub fn read_optional(&self, name: &str) -> Result<Option<String>, String> {
        let Some(dir) = &self.dir else {
            return Ok(None);
        };
        let file = dir.join(name);
        if !file.is_file() {
            return Ok(None);
        }
        std::fs::read_to_string(&file)
            .map(Some)
            .map_err(|e| format!("cannot read {}: {e}", file.display()))
    }

    /// The required JSON resource `name` parsed as `T`: `Ok(None)` without a resource directory;
    /// an error naming the file (and, for corrupt JSON, line and column) otherwise.
    pub fn read_json<T: serde::de::DeserializeOwned>(
        &self,
        name: &str,
    ) -> Result<Option<T>, String> {
        let Some(text) = self.read_required(name)? else {
            return Ok(None);
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("resources/{name} is not a valid description: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn required_files_fail_only_when_a_directory_is_given() {
        let dir = std::env::temp_dir().join(format!("fmi2-layer-res-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.txt"), "hello").unwrap();
        let r = Resources::at(&dir);
        assert_eq!(r.read_required("a.txt").unwrap().as_deref(), Some("hello"));
        let e = r.read_required("robot.json").unwrap_err();
        assert!(e.contains("resources/robot.json is missing"), "{e}");
        assert_eq!(r.read_optional("robot.json").unwrap(), None);
        std::fs::write(dir.join("bad.txt"), [0xff, 0xfe]).unwrap();
        assert!(
            r.read_required("bad.txt")
                .unwrap_err()
                .contains("cannot read")
        );
        assert_eq!(Resources::none().read_required("robot.json").unwrap(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
