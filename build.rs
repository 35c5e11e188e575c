//! Embeds the FMU binaries into `faultpid`, so that an installed binary — alone in a directory,
//! with no source tree and no cargo — packages and tunes FMUs (`src/packaging/embedded.rs`).
//!
//! The FMU crates depend on this package's library, so they cannot be its dependencies: this
//! script builds them with a nested `cargo build --release` into a target directory of its own
//! (`<target>/fmu-embed`, shared by every profile of the outer build) and writes
//! `$OUT_DIR/embedded_fmus.rs`, which `include_bytes!` each FMU's cdylib and describe binary.
//! The nested build compiles this library again with `FAULTPID_NESTED_FMU_BUILD` set, under
//! which this script embeds nothing (the FMUs' own copy of the library never packages FMUs):
//! that is what ends the recursion.
//!
//! No crate does this job (Cargo's artifact dependencies are unstable), hence the script.
//!
//! It also writes `$OUT_DIR/mimalloc_options.rs`: the index of mimalloc's `mi_option_purge_delay`
//! in the `mi_option_t` enum of the bundled sources' `mimalloc.h` (the Rust bindings name no
//! constant for it), so that `src/main.rs` sets the option it means whatever version the lock
//! file pins.

use std::env;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `modelIdentifier` of every FMU crate, in packaging order (`src/packaging/describe.rs`
/// lists the same); its cargo package is the name with `-` for `_`.
const FMUS: [&str; 3] = ["faultpid_plant", "faultpid_pid", "faultpid_faults"];

/// Set in the nested build's environment.
const NESTED: &str = "FAULTPID_NESTED_FMU_BUILD";

fn main() {
    println!("cargo:rerun-if-env-changed={NESTED}");
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    write_mimalloc_options(&out_dir.join("mimalloc_options.rs"));
    let generated = out_dir.join("embedded_fmus.rs");
    if env::var_os(NESTED).is_some() {
        write(
            &generated,
            "/// Not embedded: the FMU crates' own copy of the library.\npub const EMBEDDED: Option<[Embedded; 3]> = None;\n",
        );
        return;
    }
    let workspace = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    for watched in ["src", "fmu", "Cargo.toml", "Cargo.lock", "build.rs"] {
        println!("cargo:rerun-if-changed={watched}");
    }
    // OUT_DIR is <target>/<profile>/build/<pkg>-<hash>/out.
    let target = out_dir
        .ancestors()
        .nth(4)
        .expect("OUT_DIR lies four levels below the target directory")
        .join("fmu-embed");
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.arg("build")
        .arg("--release")
        .arg("--manifest-path")
        .arg(workspace.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target);
    if workspace.join("Cargo.lock").is_file() {
        cmd.arg("--locked");
    }
    for id in FMUS {
        cmd.arg("-p").arg(id.replace('_', "-"));
    }
    // The outer build's wrappers (clippy's driver) and target-specific settings are not the
    // nested build's: it always builds the shipped release binaries for the host.
    for var in [
        "RUSTC_WORKSPACE_WRAPPER",
        "CLIPPY_ARGS",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET",
    ] {
        cmd.env_remove(var);
    }
    cmd.env(NESTED, "1");
    let output = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", cargo.to_string_lossy()));
    if !output.status.success() {
        panic!(
            "the nested build of the FMU crates failed ({}):\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let release = target.join("release");
    let mut code = String::from(
        "/// The FMU binaries of this build, in packaging order.\npub const EMBEDDED: Option<[Embedded; 3]> = Some([\n",
    );
    for id in FMUS {
        let cdylib = release.join(format!("lib{id}.so"));
        let describe = release.join(format!("{id}-describe"));
        for file in [&cdylib, &describe] {
            assert!(
                file.is_file(),
                "the nested build made no {}",
                file.display()
            );
        }
        writeln!(
            code,
            "    Embedded {{ id: {id:?}, cdylib: include_bytes!({:?}), describe: include_bytes!({:?}) }},",
            cdylib.display().to_string(),
            describe.display().to_string()
        )
        .expect("writing to a String");
    }
    code.push_str("]);\n");
    write(&generated, &code);
}

/// Write the index of `mi_option_purge_delay`, read from the `mi_option_t` enum of the
/// `mimalloc.h` that libmimalloc-sys compiles (its build script exports the include directory as
/// `DEP_MIMALLOC_INCLUDE_DIR`). The enum's options are numbered from 0 in order; the entries
/// after `_mi_option_last` are aliases.
fn write_mimalloc_options(path: &Path) {
    let dir = env::var_os("DEP_MIMALLOC_INCLUDE_DIR")
        .expect("libmimalloc-sys exports DEP_MIMALLOC_INCLUDE_DIR");
    let header = Path::new(&dir).join("mimalloc.h");
    println!("cargo:rerun-if-changed={}", header.display());
    let text = std::fs::read_to_string(&header)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", header.display()));
    let body = text
        .split_once("typedef enum mi_option_e {")
        .and_then(|(_, rest)| rest.split_once("} mi_option_t;"))
        .map(|(body, _)| body)
        .unwrap_or_else(|| panic!("{}: no `mi_option_t` enum", header.display()));
    let names: Vec<&str> = body
        .lines()
        .map(|line| line.split("//").next().unwrap_or("").trim())
        .flat_map(|line| line.split(','))
        .map(str::trim)
        .filter(|name| !name.is_empty())
        .take_while(|&name| name != "_mi_option_last")
        .collect();
    let index = names
        .iter()
        .position(|&name| name == "mi_option_purge_delay")
        .unwrap_or_else(|| {
            panic!(
                "{}: `mi_option_t` has no `mi_option_purge_delay`",
                header.display()
            )
        });
    assert!(
        names[..index].iter().all(|name| !name.contains('=')),
        "{}: `mi_option_t` numbers its options explicitly before `mi_option_purge_delay`",
        header.display()
    );
    write(
        path,
        &format!(
            "/// `mi_option_purge_delay`'s value in mimalloc's `mi_option_t` (read from {}).\npub const PURGE_DELAY: i32 = {index};\n",
            header.display()
        ),
    );
}

fn write(path: &Path, content: &str) {
    std::fs::write(path, content)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
