//! The latency check (`slamhdl_hdl::checks::latency`) on the FAST cores: the
//! latency computed through registers and instances equals the declared one
//! for the window (its newest column), the thresholder, the contiguity test,
//! the score and the tessellation unit; the detector and the top cannot be
//! computed (their pipelines hold through multiplexers under the frame
//! controller, and the top's figure counts a frame), so they are not checked.

use slamhdl_hdl::checks::latency::computed_latency;

#[test]
fn fast_cores_declare_the_latency_their_registers_give() {
    for cfg in ["fast_vga.toml", "fast_davis.toml"] {
        let g = slamhdl_gen::generate(&slamhdl_verify::config(cfg)).unwrap_or_else(|e| panic!("{e}"));
        let d = &g.elaborated.design;
        let child = |k: usize| d.modules.get(k).and_then(|c| c.latency);
        let mut seen = vec![];
        for m in &d.modules {
            let kind = m.name.rsplit_once("_fast_").map(|(_, k)| k).unwrap_or(&m.name);
            let want = match kind {
                "window" => Some(2),
                "thresholder" | "contiguity" => Some(1),
                "score" => Some(3),
                "detector" => None,
                _ if m.name.ends_with("_tessellation") => Some(1),
                _ if m.name.ends_with("_fast") => None,
                other => panic!("{cfg}: unexpected module {other}"),
            };
            let got = computed_latency(m, &child);
            assert_eq!(got, want, "{cfg}: {}", m.name);
            if let Some(c) = got {
                assert_eq!(m.latency, Some(c), "{cfg}: {} declares {:?}", m.name, m.latency);
            }
            seen.push(m.name.clone());
        }
        assert_eq!(seen.len(), 7, "{cfg}: {seen:?}");
    }
}
