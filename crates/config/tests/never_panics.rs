//! Property tests: no input makes the parser panic, and every error has a
//! properly formatted, non-empty diagnostic per line.

use std::path::Path;

use proptest::prelude::*;
use slamhdl_config::{parse_bytes, parse_str, ConfigFile};

const P: &str = "c.toml";

fn check(text: &str) {
    match parse_str(Path::new(P), text) {
        Ok(ConfigFile::Hardware(c)) => {
            assert!((7..=4096).contains(&c.core.as_fast().unwrap().image.width));
            assert!((7..=4096).contains(&c.core.as_fast().unwrap().image.height));
            assert!((9..=12).contains(&c.core.as_fast().unwrap().fast.arc_length));
            assert!(c.core.as_fast().unwrap().fast.threshold >= 1);
            assert!((1.0..=500.0).contains(&c.clock_mhz));
        }
        Ok(ConfigFile::NonHardware { .. }) => {}
        Err(e) => {
            assert!(!e.diagnostics().is_empty());
            let s = e.to_string();
            assert_eq!(s.lines().count(), e.diagnostics().len(), "{s:?}");
            for line in s.lines() {
                assert!(line.starts_with("c.toml:"), "{line:?}");
            }
        }
    }
}

/// Fragments that look like configs, to reach the validator and not only the TOML parser.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("[design]\n".to_string()),
        Just("[image]\n".to_string()),
        Just("[fast]\n".to_string()),
        Just("[scene]\n".to_string()),
        Just("[[fast]]\n".to_string()),
        Just("name = \"fast_vga\"\n".to_string()),
        Just("core = \"fast\"\n".to_string()),
        Just("design.core = \"fast\"\n".to_string()),
        "(name|core|clock_mhz|width|height|arc_length|threshold|x) = -?[0-9]{1,25}\n",
        "(name|core|clock_mhz|width|height|arc_length|threshold) = -?[0-9]{1,5}\\.[0-9]{0,3}\n",
        "(name|core|width|threshold) = \"[a-zA-Z0-9_\\- é]{0,45}\"\n",
        "(clock_mhz|threshold) = (inf|-inf|nan|true|1979-05-27|\\[1, 2\\]|\\{ a = 1 \\})\n",
        "[a-z_.\\[\\]=\" \\n]{0,20}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_strings_never_panic(s in "\\PC*") {
        check(&s);
    }

    #[test]
    fn arbitrary_ascii_never_panics(s in "[ -~\\n\\t\\r]{0,200}") {
        check(&s);
    }

    #[test]
    fn config_like_text_never_panics(parts in prop::collection::vec(fragment(), 0..16)) {
        check(&parts.concat());
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let _ = parse_bytes(Path::new(P), &bytes);
    }
}
