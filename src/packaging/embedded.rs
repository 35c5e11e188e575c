//! The FMU binaries built into this `faultpid` (by `build.rs`): each FMU crate's cdylib and its
//! describe binary, so that an installed binary packages and tunes FMUs with no source tree and
//! no cargo. [`Toolkit`] unpacks the describe binaries to run them.

use super::describe::FmuCrate;
use anyhow::{Context, Result, anyhow};
use std::path::{Path, PathBuf};

/// One FMU crate's binaries as built with this `faultpid`.
#[derive(Debug, Clone, Copy)]
pub struct Embedded {
    /// The FMU's `modelIdentifier`.
    pub id: &'static str,
    /// Its cdylib, shipped as `binaries/linux64/<id>.so`.
    pub cdylib: &'static [u8],
    /// Its describe binary (renders the FMU's XML, defaults and documentation).
    pub describe: &'static [u8],
}

include!(concat!(env!("OUT_DIR"), "/embedded_fmus.rs"));

/// The embedded binaries of `fmu`.
pub fn embedded(fmu: FmuCrate) -> Result<Embedded> {
    EMBEDDED
        .ok_or_else(|| anyhow!("this build of the faultpid library carries no FMU binaries (the FMU crates' own copy)"))?
        .into_iter()
        .find(|e| e.id == fmu.id)
        .ok_or_else(|| anyhow!("no embedded binaries for the {} FMU", fmu.label))
}

/// The describe binaries, unpacked into a private temporary directory for as long as this
/// value lives.
#[derive(Debug)]
pub struct Toolkit {
    dir: tempfile::TempDir,
}

impl Toolkit {
    /// Unpack every describe binary (executable, owner only).
    pub fn unpack() -> Result<Toolkit> {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::Builder::new()
            .prefix("faultpid-describe-")
            .tempdir()
            .context("cannot create a temporary directory for the describe binaries")?;
        for fmu in super::describe::FMUS {
            let path = dir.path().join(fmu.describe);
            std::fs::write(&path, embedded(fmu)?.describe)
                .with_context(|| format!("cannot write {}", path.display()))?;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o700))
                .with_context(|| format!("cannot make {} executable", path.display()))?;
        }
        Ok(Toolkit { dir })
    }

    /// The describe binary of `fmu`.
    pub fn describe(&self, fmu: FmuCrate) -> PathBuf {
        self.dir.path().join(fmu.describe)
    }

    /// The directory holding the describe binaries.
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packaging::describe::FMUS;

    #[test]
    fn every_fmu_crate_has_both_binaries_built_in() {
        for fmu in FMUS {
            let e = embedded(fmu).expect("built in");
            for (what, bytes) in [("cdylib", e.cdylib), ("describe", e.describe)] {
                assert!(
                    bytes.starts_with(b"\x7fELF"),
                    "{} {what}: not an ELF file",
                    fmu.id
                );
            }
        }
    }

    #[test]
    fn the_unpacked_describe_binaries_render_the_committed_descriptions() {
        let toolkit = Toolkit::unpack().unwrap();
        let out = tempfile::tempdir().unwrap();
        for fmu in FMUS {
            let guid = super::super::describe::run_describe(
                &toolkit.describe(fmu),
                &out.path().join(fmu.id),
                None,
                &[],
            )
            .unwrap();
            assert!(guid.starts_with('{') && guid.ends_with('}'), "{guid}");
            let xml = std::fs::read_to_string(out.path().join(fmu.id).join("modelDescription.xml"))
                .unwrap();
            // The committed description is what the crate's current source renders (its own
            // test checks that): a stale embedded binary would differ.
            let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("modelDescription/{}.xml", fmu.id));
            assert_eq!(
                xml,
                std::fs::read_to_string(committed).unwrap(),
                "{}",
                fmu.id
            );
        }
        let dir = toolkit.dir().to_path_buf();
        drop(toolkit);
        assert!(
            !dir.exists(),
            "the describe binaries are removed with the toolkit"
        );
    }
}
