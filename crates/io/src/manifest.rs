//! `.slamhdl-manifest`: the files slamhdl wrote into an output directory.
//!
//! The format is `sha256sum`'s, so `sha256sum -c .slamhdl-manifest` checks a
//! directory: a comment line, then for each command that wrote into the
//! directory (sorted by name) a `# command: <name>` line and one line per
//! file it wrote, sorted by path (byte order), `<64 hex digits><two
//! spaces><relative path>`. Knowing which command wrote a file is what lets
//! `generate` remove a module it no longer produces while `emvs`, writing
//! into a dataset directory of `simulate-events`, leaves the dataset alone.
//! The manifest does not list itself. It depends only on the commands, the
//! files' paths and their contents, so the same outputs give the same
//! manifest byte for byte.

use std::collections::BTreeMap;
use std::fs;
use std::io;
use std::path::Path;

use sha2::{Digest, Sha256};

/// The manifest's file name, in every output directory.
pub const MANIFEST: &str = ".slamhdl-manifest";

const HEADER: &str = "# slamhdl: the files slamhdl wrote into this directory (sha256sum format; `sha256sum -c .slamhdl-manifest` checks them)";

/// SHA-256 as 64 lowercase hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in d {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// A manifest: for each command, relative path (with `/`) to SHA-256.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Manifest {
    /// Command name to its files, sorted.
    pub sections: BTreeMap<String, BTreeMap<String, String>>,
}

impl Manifest {
    /// The manifest of the files `command` wrote.
    pub fn of<'a>(command: &str, files: impl IntoIterator<Item = (&'a str, &'a [u8])>) -> Manifest {
        let mut m = Manifest::default();
        m.sections.insert(command.to_string(), files.into_iter().map(|(p, b)| (p.to_string(), sha256_hex(b))).collect());
        m
    }

    /// The files `command` wrote (empty if none).
    pub fn files_of(&self, command: &str) -> BTreeMap<String, String> {
        self.sections.get(command).cloned().unwrap_or_default()
    }

    /// Every listed file with its hash and the command that wrote it.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &str, &str)> {
        self.sections.iter().flat_map(|(c, f)| f.iter().map(move |(p, h)| (c.as_str(), p.as_str(), h.as_str())))
    }

    /// The file's text.
    pub fn to_text(&self) -> String {
        let mut s = String::from(HEADER);
        s.push('\n');
        for (cmd, files) in &self.sections {
            if files.is_empty() {
                continue;
            }
            s.push_str(&format!("# command: {cmd}\n"));
            for (p, h) in files {
                s.push_str(h);
                s.push_str("  ");
                s.push_str(p);
                s.push('\n');
            }
        }
        s
    }

    /// Parses a manifest's text; `Err` names the line that is not one.
    pub fn parse(text: &str) -> Result<Manifest, String> {
        let mut m = Manifest::default();
        let mut cmd = String::new();
        for (i, line) in text.lines().enumerate() {
            if let Some(c) = line.strip_prefix("# command: ") {
                cmd = c.trim().to_string();
                continue;
            }
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let ok = line.len() > 66
                && line.is_char_boundary(64)
                && line[..64].bytes().all(|b| b.is_ascii_hexdigit())
                && &line[64..66] == "  ";
            if !ok {
                return Err(format!("line {}: not `<sha256>  <path>`", i + 1));
            }
            let rel = &line[66..];
            if rel.split('/').any(|c| c.is_empty() || c == "." || c == "..") || rel.starts_with('/') {
                return Err(format!("line {}: `{rel}` is not a relative path inside the directory", i + 1));
            }
            m.sections.entry(cmd.clone()).or_default().insert(rel.to_string(), line[..64].to_ascii_lowercase());
        }
        Ok(m)
    }

    /// Reads `dir/.slamhdl-manifest`: `Ok(None)` when there is none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, String> {
        let p = dir.join(MANIFEST);
        match fs::read_to_string(&p) {
            Ok(t) => Manifest::parse(&t).map(Some).map_err(|e| format!("{}: {e}", p.display())),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("cannot read {}: {e}", p.display())),
        }
    }

    /// The files of `dir` that the manifest lists with other contents than
    /// the file has now (edited since slamhdl wrote them), sorted.
    pub fn edited(&self, dir: &Path) -> Vec<String> {
        let mut out: Vec<String> = self
            .entries()
            .filter(|(_, rel, h)| match fs::read(dir.join(rel)) {
                Ok(bytes) => sha256_hex(&bytes) != *h,
                Err(_) => false,
            })
            .map(|(_, rel, _)| rel.to_string())
            .collect();
        out.sort();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_sorted() {
        let mut m = Manifest::of("generate", [("b/x.v", b"x".as_slice()), ("a.v", b"".as_slice())]);
        m.sections.insert("emvs".into(), [("depth.png".to_string(), "0".repeat(64))].into());
        let t = m.to_text();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[1], "# command: emvs");
        assert_eq!(lines[3], "# command: generate");
        assert!(lines[4].ends_with("  a.v") && lines[5].ends_with("  b/x.v"));
        assert_eq!(&lines[4][..64], "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        assert_eq!(Manifest::parse(&t).unwrap(), m);
        assert!(Manifest::parse("zz  a\n").is_err());
        assert!(Manifest::parse(&format!("{}  ../x\n", "0".repeat(64))).is_err());
    }
}
