//! A register map: the one description of a core's host registers, from
//! which the AXI4-Lite slave ([`super::axi_lite`]), the register table of
//! `report.json`, the Markdown map and the C header are all made.
//!
//! # Guarantee
//!
//! [`RegMap::check`] accepts a map only when every register sits at its
//! own 32-bit aligned byte offset, every window at a power-of-two aligned
//! range of 32-bit words that no register falls in, every field inside its
//! register's 32 bits with no two fields of a register overlapping, every
//! reset value fitting its field, every name a C identifier unique in the
//! map, and the whole map below `2^addr_bits` bytes. What each access kind
//! does on the bus is [`Access`]'s doc; the slave implements exactly that.

/// What a register does on a read and a write (bits outside every field
/// read as 0 and ignore writes, in every kind).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Access {
    /// Read-write: the fields are registers in the slave, reset to their
    /// `reset`, written byte by byte under `WSTRB`, read back as written.
    ReadWrite,
    /// Read-only: the fields read the design's values; writes are ignored
    /// (answered `OKAY`).
    ReadOnly,
    /// Write-one-to-pulse: a write with a field bit 1 (its byte strobed)
    /// makes that field's output 1 for the one clock after the write; reads
    /// return 0 (`start`, `clear`).
    Pulse,
    /// Sticky, write-one-to-clear: a field bit is set by the design's event
    /// input (1 for a clock) and stays set until a write of 1 to it clears
    /// it (an event in the clearing clock wins); reads return the bits
    /// (`done`, error flags). The interrupt output is the OR of the sticky
    /// bits of the fields marked `interrupt`.
    Sticky,
}

impl Access {
    /// The name in tables and headers.
    pub fn name(self) -> &'static str {
        match self {
            Access::ReadWrite => "RW",
            Access::ReadOnly => "RO",
            Access::Pulse => "W1P",
            Access::Sticky => "W1C",
        }
    }
}

/// A field of a register.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RegField {
    /// Its name (a C identifier, unique in the register).
    pub name: String,
    /// Its lowest bit.
    pub lsb: u32,
    /// Its width (1 to 32).
    pub width: u32,
    /// The value after reset (read-write fields; 0 otherwise).
    pub reset: u32,
    /// Sticky fields only: whether it raises the interrupt output.
    pub interrupt: bool,
    /// What it means.
    pub doc: String,
}

impl RegField {
    /// A field of `width` bits at `lsb`, reset 0.
    pub fn new(name: &str, lsb: u32, width: u32, doc: &str) -> RegField {
        RegField { name: name.into(), lsb, width, reset: 0, interrupt: false, doc: doc.into() }
    }

    /// With reset value `reset`.
    pub fn reset(mut self, reset: u32) -> RegField {
        self.reset = reset;
        self
    }

    /// Marked as raising the interrupt (sticky fields).
    pub fn interrupt(mut self) -> RegField {
        self.interrupt = true;
        self
    }

    /// The field's mask within its register.
    pub fn mask(&self) -> u32 {
        (if self.width >= 32 { u32::MAX } else { (1u32 << self.width) - 1 }) << self.lsb
    }
}

/// A 32-bit register.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Register {
    /// Its name (a C identifier).
    pub name: String,
    /// Its byte offset (a multiple of 4).
    pub offset: u32,
    /// Its access kind.
    pub access: Access,
    /// Its fields.
    pub fields: Vec<RegField>,
    /// What it is.
    pub doc: String,
}

impl Register {
    /// A register of one field `name` over `width` bits from bit 0.
    pub fn single(name: &str, offset: u32, access: Access, width: u32, doc: &str) -> Register {
        Register { name: name.into(), offset, access, fields: vec![RegField::new(name, 0, width, doc)], doc: doc.into() }
    }

    /// The value after reset: every field's reset value in place.
    pub fn reset_value(&self) -> u32 {
        self.fields.iter().fold(0, |v, f| v | (f.reset << f.lsb) & f.mask())
    }
}

/// A window of 32-bit words mapped onto a memory port of the design (the
/// correlators' shared RAM): a read of word `k` reads the port at `k` with
/// one clock of latency, a write writes it (all four bytes: a partial
/// `WSTRB` is answered `SLVERR` and writes nothing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Window {
    /// Its name (a C identifier).
    pub name: String,
    /// Its byte offset (aligned to its size, a power of two).
    pub offset: u32,
    /// Words (a power of two).
    pub words: u32,
    /// What it holds.
    pub doc: String,
}

/// A core's register map.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RegMap {
    /// The map's name (a C identifier: the prefix of the header's names).
    pub name: String,
    /// Byte address bits of the AXI4-Lite port.
    pub addr_bits: u32,
    /// The registers, by offset.
    pub registers: Vec<Register>,
    /// The windows.
    pub windows: Vec<Window>,
}

fn c_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_alphabetic() || f == '_') && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

impl RegMap {
    /// What is wrong with the map (see the [module doc](self)), if anything.
    pub fn check(&self) -> Option<String> {
        let m = &self.name;
        if !c_identifier(m) {
            return Some(format!("register map `{m}`: its name is not a C identifier"));
        }
        if !(3..=32).contains(&self.addr_bits) {
            return Some(format!("register map `{m}`: addr_bits = {} is outside 3..=32", self.addr_bits));
        }
        let size = 1u64 << self.addr_bits;
        let mut names: Vec<&str> = vec![];
        for r in &self.registers {
            if !c_identifier(&r.name) {
                return Some(format!("register `{}` of `{m}`: not a C identifier", r.name));
            }
            if r.offset % 4 != 0 || u64::from(r.offset) + 4 > size {
                return Some(format!("register `{}` of `{m}`: offset {:#x} is not a 32-bit word below {size:#x}", r.name, r.offset));
            }
            if self.registers.iter().filter(|o| o.offset == r.offset).count() > 1 {
                return Some(format!("register `{}` of `{m}`: offset {:#x} is taken twice", r.name, r.offset));
            }
            names.push(&r.name);
            let mut used = 0u32;
            for f in &r.fields {
                if !c_identifier(&f.name) || r.fields.iter().filter(|o| o.name == f.name).count() > 1 {
                    return Some(format!("field `{}` of `{}`: not a unique C identifier in its register", f.name, r.name));
                }
                if f.width == 0 || f.lsb + f.width > 32 {
                    return Some(format!("field `{}` of `{}`: bits {}..{} are outside the register", f.name, r.name, f.lsb, f.lsb + f.width));
                }
                if used & f.mask() != 0 {
                    return Some(format!("field `{}` of `{}` overlaps another field", f.name, r.name));
                }
                used |= f.mask();
                if (f.reset << f.lsb) & !f.mask() != 0 || (f.width < 32 && f.reset >> f.width != 0) {
                    return Some(format!("field `{}` of `{}`: reset {:#x} does not fit {} bits", f.name, r.name, f.reset, f.width));
                }
                if f.reset != 0 && r.access != Access::ReadWrite {
                    return Some(format!("field `{}` of `{}`: only read-write fields have a reset value", f.name, r.name));
                }
                if f.interrupt && r.access != Access::Sticky {
                    return Some(format!("field `{}` of `{}`: only sticky fields raise the interrupt", f.name, r.name));
                }
            }
        }
        for w in &self.windows {
            let bytes = u64::from(w.words) * 4;
            if !c_identifier(&w.name) || !w.words.is_power_of_two() || u64::from(w.offset) % bytes != 0 || u64::from(w.offset) + bytes > size {
                return Some(format!("window `{}` of `{m}`: {} words at {:#x} is not an aligned power-of-two range below {size:#x}", w.name, w.words, w.offset));
            }
            names.push(&w.name);
            if let Some(r) = self.registers.iter().find(|r| r.offset >= w.offset && u64::from(r.offset) < u64::from(w.offset) + bytes) {
                return Some(format!("register `{}` of `{m}` lies in window `{}`", r.name, w.name));
            }
        }
        if self.windows.len() > 1 {
            return Some(format!("register map `{m}`: at most one window"));
        }
        names.sort_unstable();
        if let Some(d) = names.windows(2).find(|p| p[0] == p[1]) {
            return Some(format!("register map `{m}`: `{}` is named twice", d[0]));
        }
        None
    }

    /// The register named `name`.
    pub fn register(&self, name: &str) -> Option<&Register> {
        self.registers.iter().find(|r| r.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> RegMap {
        RegMap {
            name: "t".into(),
            addr_bits: 12,
            registers: vec![
                Register::single("id", 0, Access::ReadOnly, 32, "identifier"),
                Register {
                    name: "control".into(),
                    offset: 4,
                    access: Access::ReadWrite,
                    fields: vec![RegField::new("enable", 0, 1, "on").reset(1), RegField::new("threshold", 8, 8, "t").reset(20)],
                    doc: "control".into(),
                },
            ],
            windows: vec![Window { name: "ram".into(), offset: 0x800, words: 512, doc: "shared".into() }],
        }
    }

    #[test]
    fn a_good_map_passes_and_reset_values_combine() {
        assert_eq!(map().check(), None);
        assert_eq!(map().register("control").unwrap().reset_value(), 1 | 20 << 8);
    }

    #[test]
    fn every_rule_is_enforced() {
        let bad = |f: &dyn Fn(&mut RegMap), what: &str| {
            let mut m = map();
            f(&mut m);
            let e = m.check().unwrap_or_else(|| panic!("{what}: accepted"));
            assert!(e.contains(what), "{e}");
        };
        bad(&|m| m.registers[1].offset = 6, "is not a 32-bit word");
        bad(&|m| m.registers[1].offset = 0, "taken twice");
        bad(&|m| m.registers[1].fields[1].lsb = 0, "overlaps");
        bad(&|m| m.registers[1].fields[1].lsb = 30, "outside the register");
        bad(&|m| m.registers[1].fields[0].reset = 2, "does not fit");
        bad(&|m| m.registers[0].fields[0].reset = 1, "only read-write");
        bad(&|m| m.registers[0].fields[0].interrupt = true, "only sticky");
        bad(&|m| m.registers[1].name = "2x".into(), "not a C identifier");
        bad(&|m| m.windows[0].offset = 0x400, "aligned power-of-two");
        bad(&|m| m.registers[1].offset = 0x804, "lies in window");
        bad(&|m| m.windows[0].name = "id".into(), "named twice");
        bad(&|m| m.registers[1].offset = 0x1000, "below");
    }
}
