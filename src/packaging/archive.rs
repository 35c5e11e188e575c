//! FMU and SSP archives (zip): read every entry into memory, write entries reproducibly.
//!
//! Archives are small (an FMU is one `.so` and a few text files), so the packaging works on
//! whole archives in memory and writes each result once, atomically
//! ([`crate::output::write_atomically`]).

use anyhow::{Context, Result, anyhow, bail};
use std::io::{Cursor, Read, Write};
use std::path::Path;

/// One file of an archive: its path inside the archive (forward slashes) and its bytes.
pub type Entry = (String, Vec<u8>);

/// The file entries of a zip archive, in archive order (directories skipped). `origin` names the
/// archive in errors; an entry whose path escapes the archive is refused.
pub fn read_entries(bytes: &[u8], origin: &str) -> Result<Vec<Entry>> {
    let mut archive = zip::ZipArchive::new(Cursor::new(bytes))
        .with_context(|| format!("{origin}: not a zip archive (an FMU is one)"))?;
    let mut entries = Vec::with_capacity(archive.len());
    for i in 0..archive.len() {
        let mut file = archive.by_index(i)?;
        if file.is_dir() {
            continue;
        }
        let name = file
            .name()
            .with_context(|| format!("{origin}: entry {i} has an unreadable name"))?
            .to_string();
        if file.enclosed_name().is_none() {
            bail!("{origin}: entry `{name}` escapes the archive");
        }
        let mut content = Vec::new();
        file.read_to_end(&mut content)
            .with_context(|| format!("{origin}: cannot read entry `{name}`"))?;
        entries.push((name, content));
    }
    Ok(entries)
}

/// The bytes of entry `name`, or an error naming the archive and the missing entry.
pub fn entry<'a>(entries: &'a [Entry], name: &str, origin: &str) -> Result<&'a [u8]> {
    entries
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, b)| b.as_slice())
        .ok_or_else(|| anyhow!("{origin}: no `{name}` in the archive"))
}

/// Entry `name` as UTF-8 text.
pub fn text_entry(entries: &[Entry], name: &str, origin: &str) -> Result<String> {
    String::from_utf8(entry(entries, name, origin)?.to_vec())
        .with_context(|| format!("{origin}: `{name}` is not UTF-8"))
}

/// Replace (or add) entries by name, keeping the archive sorted by path.
pub fn replace_entries(entries: &mut Vec<Entry>, replaced: Vec<Entry>) {
    entries.retain(|(n, _)| !replaced.iter().any(|(r, _)| r == n));
    entries.extend(replaced);
    entries.sort_by(|a, b| a.0.cmp(&b.0));
}

/// Zip the files `files` (relative paths, forward slashes) of directory `dir`, in that order.
pub fn zip_dir(dir: &Path, files: &[String]) -> Result<Vec<u8>> {
    let mut entries = Vec::with_capacity(files.len());
    for rel in files {
        let bytes = std::fs::read(dir.join(rel)).with_context(|| format!("cannot read {rel}"))?;
        entries.push((rel.clone(), bytes));
    }
    zip_entries(&entries)
}

/// Zip entries in the given order (deflate, fixed time stamps; `.so` files executable), so
/// identical inputs give byte-identical archives.
pub fn zip_entries(entries: &[Entry]) -> Result<Vec<u8>> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    for (rel, bytes) in entries {
        let mode = if rel.ends_with(".so") { 0o755 } else { 0o644 };
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(mode)
            .last_modified_time(zip::DateTime::default());
        zip.start_file(rel.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}
