//! SCHEMA.md is generated from the schema constants and must stay in sync.

use slamhdl_config::schema::{schema_markdown, FIELDS, TABLES};

#[test]
fn schema_md_contains_generated_field_table() {
    let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/SCHEMA.md")).unwrap();
    let table = schema_markdown();
    assert!(
        md.contains(&table),
        "SCHEMA.md is out of date; its field table must be exactly:\n{table}"
    );
    for t in TABLES {
        assert!(
            md.contains(&format!("`[{}]`", t.name)),
            "table {} not in SCHEMA.md",
            t.name
        );
    }
    assert_eq!(table.lines().count(), FIELDS.len() + 2);
}
