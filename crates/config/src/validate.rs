//! The hardware config validator: the `[design]` table, then the tables of
//! the design's core (dispatched to `cores/`), each read with the shared
//! [`TomlReader`]. Every read records a diagnostic instead of stopping, so
//! a file's problems are all reported at once.

use std::path::Path;

use toml_edit::TableLike;

use crate::cores::CoreKind;
use crate::error::{ConfigError, DiagnosticKind};
use crate::keywords::is_hdl_keyword;
use crate::reader::{quote, TomlReader};
use crate::schema::{
    DELEGATED_TABLES, DESIGN_CLOCK_MHZ, DESIGN_CORE, DESIGN_FIELDS, DESIGN_NAME, NAME_MAX_LEN, NAME_PATTERN, TABLES,
};
use crate::spec::{read_table, IntField, NameField};
use crate::{ConfigFile, HardwareConfig};

/// What a hardware config needs, for the "neither table" error.
const HARDWARE_NEEDS: &str = "a hardware config needs a `[design]` table (with `name` and `core`) \
     and the tables of its core (`fast`: an `[image]` table with `width` and `height`; `eventor`: `[eventor]` \
     and `[emvs]`, both optional); a scene description needs a `[scene]` table";

/// Why `name` does not match [`NAME_PATTERN`], if it does not.
fn name_problem(name: &str) -> Option<String> {
    let first = match name.chars().next() {
        None => return Some("it is empty".to_string()),
        Some(c) => c,
    };
    if !first.is_ascii_lowercase() {
        return Some(format!("it must start with a lowercase letter a-z, not {first:?}"));
    }
    if let Some(bad) = name.chars().find(|c| !(c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')) {
        return Some(format!("it may contain only lowercase letters a-z, digits and `_`, not {bad:?}"));
    }
    if name.len() > NAME_MAX_LEN {
        return Some(format!("it is {} characters long, at most {NAME_MAX_LEN} are allowed", name.len()));
    }
    None
}

/// Checks a design name; `Err` is the message tail after "`design.name` = "x" ".
pub(crate) fn check_name(name: &str) -> Result<(), String> {
    if let Some(p) = name_problem(name) {
        return Err(format!("is not a valid name: {p} (allowed {NAME_PATTERN})"));
    }
    if is_hdl_keyword(name) {
        return Err("is a Verilog/SystemVerilog keyword and cannot prefix module names; choose another name".to_string());
    }
    Ok(())
}

/// "`fast.threshold` = 300 is out of range (allowed 1..=255)"; for a
/// power-of-two field in range, "`eventor.cache_lines` = 3000 is not
/// allowed (a power of two in 64..=16384)".
pub(crate) fn int_out_of_range(f: &IntField, v: i64) -> String {
    if f.range.contains(&v) {
        format!("`{}` = {v} is not allowed ({})", f.path(), f.allowed())
    } else {
        format!("`{}` = {v} is out of range (allowed {})", f.path(), f.allowed())
    }
}

/// Reads the required design-name field `f` of `t`.
fn read_name(r: &mut TomlReader<'_>, t: Option<&crate::reader::Tab<'_>>, f: &NameField) -> Option<String> {
    let expected = format!("a string matching {NAME_PATTERN}");
    match r.string(t, f.key, &expected) {
        Err(_) => None,
        Ok(None) => {
            if let Some(t) = t {
                r.missing(t, f.key, &format!("string matching {NAME_PATTERN}"));
            }
            None
        }
        Ok(Some((s, span))) => match check_name(s) {
            Ok(()) => Some(s.to_string()),
            Err(why) => {
                r.error(span, DiagnosticKind::InvalidValue, &f.path(), format!("field `{}` = {} {why}", f.path(), quote(s)));
                None
            }
        },
    }
}

/// Reports the tables of other cores than `core` (their own tables and
/// the shared ones that `core` does not read, such as `[image]` in an
/// `eventor` config).
fn reject_foreign_core_tables(r: &mut TomlReader<'_>, root: &dyn TableLike, core: CoreKind) {
    let mine = |name: &str| core.tables().contains(&name) || core.shared_tables().contains(&name);
    let mut seen: Vec<&str> = Vec::new();
    for other in CoreKind::ALL.iter().copied().filter(|c| *c != core) {
        for &name in other.tables().iter().chain(other.shared_tables()) {
            if mine(name) || seen.contains(&name) {
                continue;
            }
            seen.push(name);
            let users: Vec<String> = CoreKind::ALL
                .iter()
                .filter(|c| c.tables().contains(&name) || c.shared_tables().contains(&name))
                .map(|c| format!("design.core = \"{c}\""))
                .collect();
            if let Some((k, item)) = root.get_key_value(name) {
                if item.is_none() {
                    continue;
                }
                r.error(
                    k.span().or_else(|| item.span()),
                    DiagnosticKind::UnknownTable,
                    name,
                    format!("table `[{name}]` applies only to {}, but design.core = \"{core}\"", users.join(" or ")),
                );
            }
        }
    }
}

/// Validates `text` (the UTF-8 content of `path`, whose raw bytes are `bytes`).
pub(crate) fn validate(path: &Path, text: &str, bytes: &[u8]) -> Result<ConfigFile, ConfigError> {
    validate_with(path, text, bytes, false)
}

/// [`validate`]; with `image_from_run` the rules between `[image]` and the
/// tile grid are not checked, because the run replaces the image size (the
/// caller checks them against the size it uses).
pub(crate) fn validate_with(path: &Path, text: &str, bytes: &[u8], image_from_run: bool) -> Result<ConfigFile, ConfigError> {
    let mut r = TomlReader::new(path, text);
    let Some(doc) = r.parse() else {
        return Err(r.into_error());
    };
    let root: &dyn TableLike = doc.as_table();

    let present = |name: &str| root.get(name).is_some_and(|i| !i.is_none());
    if !present("design") {
        for kind in crate::NON_HARDWARE_TABLES {
            if root.get(kind).is_some_and(|i| i.is_table_like()) {
                return Ok(ConfigFile::NonHardware { path: path.to_path_buf(), kind });
            }
        }
        let what = if root.is_empty() { "the file is empty (no tables or fields)" } else { "not a hardware config" };
        return Err(ConfigError::single(path, DiagnosticKind::NotHardware, None, format!("{what}: {HARDWARE_NEEDS}")));
    }

    let listed: Vec<&str> = TABLES.iter().map(|t| t.name).collect();
    r.reject_unknown_tables(root, &listed, DELEGATED_TABLES, &|_| None);

    // [design]
    let design = read_table(&mut r, root, DESIGN_FIELDS, "design", true);
    let name = read_name(&mut r, design.as_ref(), &DESIGN_NAME);
    let core = DESIGN_CORE.read(&mut r, design.as_ref()).and_then(CoreKind::from_name);
    let clock_mhz = DESIGN_CLOCK_MHZ.read(&mut r, design.as_ref());

    // The core's tables; when the core is not known, every core's tables
    // that are present are checked (none is required).
    let config = match core {
        Some(core) => {
            reject_foreign_core_tables(&mut r, root, core);
            core.read(&mut r, root, true, image_from_run)
        }
        None => {
            for kind in CoreKind::ALL {
                kind.read(&mut r, root, false, image_from_run);
            }
            None
        }
    };
    let delegated = DELEGATED_TABLES.iter().copied().filter(|t| present(t)).collect();

    let cfg = (|| {
        Some(HardwareConfig {
            path: path.to_path_buf(),
            name: name?,
            clock_mhz: clock_mhz?,
            core: config?,
            delegated,
            text: text.to_string(),
            source_hash: crate::sha256_hex(bytes),
        })
    })();
    r.finish(cfg).map(ConfigFile::Hardware)
}
