//! Reserved words a name must not be. All lists are sorted (byte order) so
//! that lookups can use binary search; a unit test checks it.

/// IEEE 1364-2005 Verilog reserved keywords (Annex B); case-sensitive.
pub const VERILOG_2005_KEYWORDS: &[&str] = &[
    "always", "and", "assign", "automatic", "begin", "buf", "bufif0", "bufif1", "case", "casex",
    "casez", "cell", "cmos", "config", "deassign", "default", "defparam", "design", "disable",
    "edge", "else", "end", "endcase", "endconfig", "endfunction", "endgenerate", "endmodule",
    "endprimitive", "endspecify", "endtable", "endtask", "event", "for", "force", "forever",
    "fork", "function", "generate", "genvar", "highz0", "highz1", "if", "ifnone", "incdir",
    "include", "initial", "inout", "input", "instance", "integer", "join", "large", "liblist",
    "library", "localparam", "macromodule", "medium", "module", "nand", "negedge", "nmos",
    "nor", "noshowcancelled", "not", "notif0", "notif1", "or", "output", "parameter", "pmos",
    "posedge", "primitive", "pull0", "pull1", "pulldown", "pullup", "pulsestyle_ondetect",
    "pulsestyle_onevent", "rcmos", "real", "realtime", "reg", "release", "repeat", "rnmos",
    "rpmos", "rtran", "rtranif0", "rtranif1", "scalared", "showcancelled", "signed", "small",
    "specify", "specparam", "strong0", "strong1", "supply0", "supply1", "table", "task", "time",
    "tran", "tranif0", "tranif1", "tri", "tri0", "tri1", "triand", "trior", "trireg",
    "unsigned", "use", "uwire", "vectored", "wait", "wand", "weak0", "weak1", "while", "wire",
    "wor", "xnor", "xor",
];

/// IEEE 1800-2017 SystemVerilog reserved keywords (Annex B, which includes
/// every Verilog-2005 keyword); case-sensitive.
pub const SYSTEMVERILOG_2017_KEYWORDS: &[&str] = &[
    "accept_on", "alias", "always", "always_comb", "always_ff", "always_latch", "and", "assert",
    "assign", "assume", "automatic", "before", "begin", "bind", "bins", "binsof", "bit",
    "break", "buf", "bufif0", "bufif1", "byte", "case", "casex", "casez", "cell", "chandle",
    "checker", "class", "clocking", "cmos", "config", "const", "constraint", "context",
    "continue", "cover", "covergroup", "coverpoint", "cross", "deassign", "default", "defparam",
    "design", "disable", "dist", "do", "edge", "else", "end", "endcase", "endchecker",
    "endclass", "endclocking", "endconfig", "endfunction", "endgenerate", "endgroup",
    "endinterface", "endmodule", "endpackage", "endprimitive", "endprogram", "endproperty",
    "endsequence", "endspecify", "endtable", "endtask", "enum", "event", "eventually", "expect",
    "export", "extends", "extern", "final", "first_match", "for", "force", "foreach", "forever",
    "fork", "forkjoin", "function", "generate", "genvar", "global", "highz0", "highz1", "if",
    "iff", "ifnone", "ignore_bins", "illegal_bins", "implements", "implies", "import", "incdir",
    "include", "initial", "inout", "input", "inside", "instance", "int", "integer",
    "interconnect", "interface", "intersect", "join", "join_any", "join_none", "large", "let",
    "liblist", "library", "local", "localparam", "logic", "longint", "macromodule", "matches",
    "medium", "modport", "module", "nand", "negedge", "nettype", "new", "nexttime", "nmos",
    "nor", "noshowcancelled", "not", "notif0", "notif1", "null", "or", "output", "package",
    "packed", "parameter", "pmos", "posedge", "primitive", "priority", "program", "property",
    "protected", "pull0", "pull1", "pulldown", "pullup", "pulsestyle_ondetect",
    "pulsestyle_onevent", "pure", "rand", "randc", "randcase", "randsequence", "rcmos", "real",
    "realtime", "ref", "reg", "reject_on", "release", "repeat", "restrict", "return", "rnmos",
    "rpmos", "rtran", "rtranif0", "rtranif1", "s_always", "s_eventually", "s_nexttime",
    "s_until", "s_until_with", "scalared", "sequence", "shortint", "shortreal", "showcancelled",
    "signed", "small", "soft", "solve", "specify", "specparam", "static", "string", "strong",
    "strong0", "strong1", "struct", "super", "supply0", "supply1", "sync_accept_on",
    "sync_reject_on", "table", "tagged", "task", "this", "throughout", "time", "timeprecision",
    "timeunit", "tran", "tranif0", "tranif1", "tri", "tri0", "tri1", "triand", "trior",
    "trireg", "type", "typedef", "union", "unique", "unique0", "unsigned", "until",
    "until_with", "untyped", "use", "uwire", "var", "vectored", "virtual", "void", "wait",
    "wait_order", "wand", "weak", "weak0", "weak1", "while", "wildcard", "wire", "with",
    "within", "wor", "xnor", "xor",
];

/// VHDL reserved words (IEEE 1076-2008 including its PSL words, plus the
/// 2019 additions `private` and `view`). VHDL is case-insensitive: compare
/// the lowercase name. They matter for names VHDL sees when a Vivado
/// mixed-language project instantiates the Verilog: module and port names.
pub const VHDL_KEYWORDS: &[&str] = &[
    "abs", "access", "after", "alias", "all", "and", "architecture", "array", "assert",
    "assume", "assume_guarantee", "attribute", "begin", "block", "body", "buffer", "bus",
    "case", "component", "configuration", "constant", "context", "cover", "default",
    "disconnect", "downto", "else", "elsif", "end", "entity", "exit", "fairness", "file", "for",
    "force", "function", "generate", "generic", "group", "guarded", "if", "impure", "in",
    "inertial", "inout", "is", "label", "library", "linkage", "literal", "loop", "map", "mod",
    "nand", "new", "next", "nor", "not", "null", "of", "on", "open", "or", "others", "out",
    "package", "parameter", "port", "postponed", "private", "procedure", "process", "property",
    "protected", "pure", "range", "record", "register", "reject", "release", "rem", "report",
    "restrict", "restrict_guarantee", "return", "rol", "ror", "select", "sequence", "severity",
    "shared", "signal", "sla", "sll", "sra", "srl", "strong", "subtype", "then", "to",
    "transport", "type", "unaffected", "units", "until", "use", "variable", "view", "vmode",
    "vprop", "vunit", "wait", "when", "while", "with", "xnor", "xor",
];

/// C++ keywords and common library words, plus SystemC words, that Verilator
/// rejects or renames with its `SYMRSVDWORD` diagnostic (an error unless
/// waived) because it turns Verilog names into C++ names.
pub const VERILATOR_CPP_WORDS: &[&str] = &[
    "NULL", "abort", "alignas", "alignof", "and", "and_eq", "asm", "atomic_cancel",
    "atomic_commit", "atomic_noexcept", "auto", "bit_vector", "bitand", "bitor", "bool",
    "break", "case", "catch", "cdecl", "char", "char16_t", "char32_t", "char8_t", "class",
    "co_await", "co_return", "co_yield", "compl", "complex", "concept", "const", "const_cast",
    "const_iterator", "const_reference", "consteval", "constexpr", "constinit", "continue",
    "decltype", "default", "delete", "deque", "do", "double", "dynamic_cast", "else", "enum",
    "explicit", "export", "extern", "false", "far", "float", "for", "friend", "goto", "huge",
    "if", "import", "inline", "int", "interrupt", "iterator", "list", "long", "map", "module",
    "mutable", "namespace", "near", "new", "noexcept", "not", "not_eq", "nullptr", "operator",
    "or", "or_eq", "override", "pascal", "private", "protected", "public", "queue", "reference",
    "register", "reinterpret_cast", "requires", "restrict", "return", "sc_clock", "sc_in",
    "sc_inout", "sc_out", "sc_signal", "sensitive", "sensitive_neg", "sensitive_pos", "set",
    "short", "signed", "sizeof", "stack", "static", "static_assert", "static_cast", "struct",
    "switch", "synchronized", "template", "this", "thread_local", "throw", "transaction_safe",
    "transaction_safe_dynamic", "true", "try", "type_info", "typedef", "typeid", "typename",
    "uint16_t", "uint32_t", "uint8_t", "union", "unsigned", "using", "vector", "virtual",
    "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
];

fn contains(list: &[&str], w: &str) -> bool {
    list.binary_search(&w).is_ok()
}

/// Why `name` is reserved, or `None` when it is not. `port_like` also checks
/// the VHDL words (case-insensitively), for module and port names.
pub fn reserved(name: &str, port_like: bool) -> Option<&'static str> {
    if contains(VERILOG_2005_KEYWORDS, name) {
        Some("a Verilog-2005 keyword")
    } else if contains(SYSTEMVERILOG_2017_KEYWORDS, name) {
        Some("a SystemVerilog-2017 keyword")
    } else if contains(VERILATOR_CPP_WORDS, name) {
        Some("a C++/SystemC word that Verilator rejects (SYMRSVDWORD)")
    } else if port_like && contains(VHDL_KEYWORDS, &name.to_ascii_lowercase()) {
        Some("a VHDL reserved word (VHDL is case-insensitive)")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorted_and_complete() {
        for list in [VERILOG_2005_KEYWORDS, SYSTEMVERILOG_2017_KEYWORDS, VHDL_KEYWORDS, VERILATOR_CPP_WORDS] {
            for w in list.windows(2) {
                assert!(w[0] < w[1], "{} !< {}", w[0], w[1]);
            }
        }
        assert_eq!(SYSTEMVERILOG_2017_KEYWORDS.len(), 248);
        for w in VERILOG_2005_KEYWORDS {
            assert!(contains(SYSTEMVERILOG_2017_KEYWORDS, w), "{w}");
        }
        assert!(reserved("logic", false).is_some());
        assert!(reserved("uwire", false).is_some());
        assert!(reserved("Signal", true).is_some());
        assert!(reserved("Signal", false).is_none());
        assert!(reserved("pixel_valid", true).is_none());
    }
}
