//! Reserved words a design name may not be: the lists live in the DSL's name
//! check (`slamhdl_hdl::checks::keywords`), so that the config and the IR
//! refuse the same words.

pub use slamhdl_hdl::checks::keywords::SYSTEMVERILOG_2017_KEYWORDS as SYSTEMVERILOG_KEYWORDS;

/// Whether `word` is a Verilog-2005 or SystemVerilog-2017 keyword (or a word
/// Verilator reserves).
pub fn is_hdl_keyword(word: &str) -> bool {
    slamhdl_hdl::checks::keywords::reserved(word, false).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords() {
        assert!(is_hdl_keyword("module"));
        assert!(is_hdl_keyword("xor"));
        assert!(is_hdl_keyword("accept_on"));
        assert!(is_hdl_keyword("logic"));
        assert!(!is_hdl_keyword("fast_vga"));
    }
}
