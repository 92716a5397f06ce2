//! Logic-depth analysis on the Yosys `write_json` netlist.
//!
//! See [`crate::Resources::logic_depth`] for the definition.  The graph is
//! bit-level: a cell contributes at most one *arc node* (a subset of its
//! input bits -> a subset of its output bits, weight 1); the depth of a net
//! bit is the depth of the arc node driving it, or 0 if it is driven by
//! anything else (port, sequential output, constant, nothing).

use std::collections::{BTreeMap, HashMap};

use serde_json::Value;

use crate::cells::{is_latch_type, COMB_TYPES, FF_TYPES, LUTRAM_TYPES, SRL_TYPES};
use crate::FlowError;

/// A signal bit: a net id from the JSON, or a constant.
type Bit = u64;

pub(crate) struct Cell {
    name: String,
    ty: String,
    params: BTreeMap<String, Value>,
    /// port -> (is_input, is_output, bits); constants are dropped.
    ports: BTreeMap<String, (bool, bool, Vec<Bit>)>,
}

pub(crate) struct Netlist {
    cells: Vec<Cell>,
    /// Preferred human-readable name of each bit.
    names: HashMap<Bit, String>,
    /// Bits of top-level output ports.
    port_bits: std::collections::HashSet<Bit>,
}

fn perr(detail: impl Into<String>) -> FlowError {
    FlowError::Parse {
        what: "write_json netlist".to_string(),
        detail: detail.into(),
    }
}

/// Yosys JSON parameter value: a binary string (default), or a number.
fn param_int(v: &Value) -> Option<u64> {
    match v {
        Value::Number(n) => n.as_u64(),
        Value::String(s)
            if !s.is_empty() && s.len() <= 64 && s.bytes().all(|b| b == b'0' || b == b'1') =>
        {
            u64::from_str_radix(s, 2).ok()
        }
        _ => None,
    }
}

fn bits_of(v: &Value) -> Vec<Bit> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}

impl Netlist {
    pub(crate) fn from_json(v: &Value, top: &str) -> Result<Self, FlowError> {
        let modules = v
            .get("modules")
            .and_then(Value::as_object)
            .ok_or_else(|| perr("no \"modules\""))?;
        let is_top = |m: &Value| {
            m.get("attributes")
                .and_then(|a| a.get("top"))
                .and_then(param_int)
                .is_some_and(|t| t != 0)
        };
        let module = modules
            .get(top)
            .or_else(|| modules.get(&format!("\\{top}")))
            .or_else(|| modules.values().find(|m| is_top(m)))
            .ok_or_else(|| perr(format!("top module `{top}` not found")))?;

        let mut names: HashMap<Bit, (u8, String)> = HashMap::new();
        let mut port_bits = std::collections::HashSet::new();
        if let Some(ports) = module.get("ports").and_then(Value::as_object) {
            for (pname, p) in ports {
                let bits = bits_of(&p["bits"]);
                if p.get("direction").and_then(Value::as_str) != Some("input") {
                    port_bits.extend(bits.iter().copied());
                }
                name_bits(&mut names, pname, &bits, 0, 0);
            }
        }
        if let Some(nets) = module.get("netnames").and_then(Value::as_object) {
            for (nname, n) in nets {
                let hidden = n.get("hide_name").and_then(Value::as_u64).unwrap_or(0) != 0;
                let offset = n.get("offset").and_then(Value::as_u64).unwrap_or(0);
                name_bits(
                    &mut names,
                    nname,
                    &bits_of(&n["bits"]),
                    offset,
                    if hidden { 2 } else { 1 },
                );
            }
        }

        let mut cells = Vec::new();
        if let Some(cs) = module.get("cells").and_then(Value::as_object) {
            for (cname, c) in cs {
                let ty = c
                    .get("type")
                    .and_then(Value::as_str)
                    .ok_or_else(|| perr(format!("cell {cname} has no type")))?
                    .trim_start_matches('\\')
                    .to_string();
                let dirs = c.get("port_directions").and_then(Value::as_object);
                let mut ports = BTreeMap::new();
                if let Some(conns) = c.get("connections").and_then(Value::as_object) {
                    for (port, bits) in conns {
                        let dir = dirs
                            .and_then(|d| d.get(port))
                            .and_then(Value::as_str)
                            .ok_or_else(|| {
                                perr(format!("cell {cname} ({ty}): no direction for port {port}"))
                            })?;
                        let (i, o) = match dir {
                            "input" => (true, false),
                            "output" => (false, true),
                            "inout" => (true, true),
                            other => return Err(perr(format!("port direction `{other}`"))),
                        };
                        ports.insert(port.clone(), (i, o, bits_of(bits)));
                    }
                }
                let params = c
                    .get("parameters")
                    .and_then(Value::as_object)
                    .map(|p| p.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                    .unwrap_or_default();
                cells.push(Cell {
                    name: cname.clone(),
                    ty,
                    params,
                    ports,
                });
            }
        }
        Ok(Netlist {
            cells,
            names: names.into_iter().map(|(b, (_, n))| (b, n)).collect(),
            port_bits,
        })
    }

    pub(crate) fn cell_type_counts(&self) -> BTreeMap<String, u32> {
        let mut m = BTreeMap::new();
        for c in &self.cells {
            *m.entry(c.ty.clone()).or_insert(0) += 1;
        }
        m
    }

    fn bit_name(&self, b: Bit) -> String {
        self.names
            .get(&b)
            .cloned()
            .unwrap_or_else(|| format!("<net {b}>"))
    }

    /// A readable name for where the deepest path, ending in one of the
    /// bits `outs`, ends: a top-level output, else the input pin of the
    /// cell that loads it (e.g. `FDRE(dout[3]).D`: the D pin of the flip-flop
    /// driving `dout[3]`), else the net.  Nothing loads `outs` through a
    /// timing arc -- that path would be deeper.
    fn end_point_name(&self, outs: &[Bit]) -> String {
        if let Some(&b) = outs.iter().find(|b| self.port_bits.contains(b)) {
            return self.bit_name(b);
        }
        for &b in outs {
            for c in &self.cells {
                if let Some((pname, _)) = c
                    .ports
                    .iter()
                    .find(|(_, (i, _, bits))| *i && bits.contains(&b))
                {
                    let q = c
                        .ports
                        .values()
                        .filter(|p| p.1)
                        .flat_map(|p| p.2.iter())
                        .next()
                        .map_or_else(|| c.name.clone(), |&q| self.bit_name(q));
                    return format!("{}({}).{}", c.ty, q, pname);
                }
            }
        }
        self.bit_name(outs[0])
    }

    /// Names of the nets driven by latch cells, sorted.
    pub(crate) fn latch_signals(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .cells
            .iter()
            .filter(|c| is_latch_type(&c.ty))
            .flat_map(|c| {
                let outs: Vec<Bit> = c
                    .ports
                    .values()
                    .filter(|p| p.1)
                    .flat_map(|p| p.2.clone())
                    .collect();
                if outs.is_empty() {
                    vec![c.name.clone()]
                } else {
                    outs.into_iter().map(|b| self.bit_name(b)).collect()
                }
            })
            .collect();
        v.sort();
        v.dedup();
        v
    }
}

/// Records a name for each bit; lower rank wins (0 port, 1 public net,
/// 2 hidden net), then shorter, then lexicographically smaller.
fn name_bits(
    names: &mut HashMap<Bit, (u8, String)>,
    name: &str,
    bits: &[Bit],
    offset: u64,
    rank: u8,
) {
    let name = name.trim_start_matches('\\');
    for (i, &b) in bits.iter().enumerate() {
        let full = if bits.len() == 1 {
            name.to_string()
        } else {
            format!("{name}[{}]", i as u64 + offset)
        };
        let better = match names.get(&b) {
            None => true,
            Some((r, n)) => (rank, full.len(), &full) < (*r, n.len(), n),
        };
        if better {
            names.insert(b, (rank, full));
        }
    }
}

/// A timing arc through one cell.
struct Arc {
    cell: usize,
    inputs: Vec<Bit>,
    outputs: Vec<Bit>,
    /// Counts as a LUT level.
    lut: bool,
}

/// Timing arc of a cell, or `None` for sequential / constant cells.
fn arc_of(idx: usize, c: &Cell) -> Option<Arc> {
    let ty = c.ty.as_str();
    let collect = |pred: &dyn Fn(&str, bool, bool) -> bool| -> Vec<Bit> {
        c.ports
            .iter()
            .filter(|(name, (i, o, _))| pred(name, *i, *o))
            .flat_map(|(_, (_, _, bits))| bits.iter().copied())
            .collect()
    };
    let all_in = || collect(&|_, i, _| i);
    let all_out = || collect(&|_, _, o| o);
    let is_addr = |name: &str| name.starts_with('A') || name.starts_with("DPRA");

    let (inputs, outputs, lut) = if COMB_TYPES.contains(&ty) {
        let lut = ty.starts_with("LUT") || ty == "INV";
        (all_in(), all_out(), lut)
    } else if LUTRAM_TYPES.iter().any(|(t, _)| *t == ty) {
        // Asynchronous read: address -> data out.  D/DI*/WE/WCLK are
        // synchronous.
        (collect(&|n, i, _| i && is_addr(n)), all_out(), true)
    } else if SRL_TYPES.contains(&ty) {
        // Address -> Q is combinational; D -> Q (and Q15/Q31) is a register.
        (
            collect(&|n, i, _| i && is_addr(n)),
            collect(&|n, _, o| o && n == "Q"),
            true,
        )
    } else if ty == "DSP48E1" {
        let p = |name: &str| c.params.get(name).and_then(param_int).unwrap_or(1);
        if p("PREG") != 0 {
            return None;
        }
        let m = p("MREG");
        let comb_port = |n: &str| -> bool {
            match n {
                "A" | "ACIN" => p("AREG") == 0 && m == 0,
                "B" | "BCIN" => p("BREG") == 0 && m == 0,
                "D" => p("DREG") == 0 && p("ADREG") == 0 && m == 0,
                "C" => p("CREG") == 0,
                "PCIN" | "CARRYCASCIN" | "MULTSIGNIN" => true,
                "OPMODE" => p("OPMODEREG") == 0,
                "ALUMODE" => p("ALUMODEREG") == 0,
                "CARRYIN" => p("CARRYINREG") == 0,
                "CARRYINSEL" => p("CARRYINSELREG") == 0,
                "INMODE" => p("INMODEREG") == 0 && m == 0,
                _ => false,
            }
        };
        (
            collect(&|n, i, _| i && comb_port(n)),
            collect(&|n, _, o| o && n != "ACOUT" && n != "BCOUT"),
            false,
        )
    } else if FF_TYPES.contains(&ty)
        || ty.starts_with("FD")
        || is_latch_type(ty)
        || ty.starts_with("RAMB")
        || ty.starts_with("$_DFF")
        || ty.starts_with("$_SDFF")
        || ty.starts_with("$_ALDFF")
        || matches!(
            ty,
            "$dff"
                | "$dffe"
                | "$adff"
                | "$adffe"
                | "$sdff"
                | "$sdffe"
                | "$sdffce"
                | "$aldff"
                | "$aldffe"
                | "$dffsr"
                | "$dffsre"
        )
        || ty.starts_with("$mem")
        || matches!(ty, "GND" | "VCC")
    {
        return None;
    } else {
        // Unknown: conservatively combinational, every input to every output.
        (all_in(), all_out(), false)
    };
    if inputs.is_empty() || outputs.is_empty() {
        return None;
    }
    Some(Arc {
        cell: idx,
        inputs,
        outputs,
        lut,
    })
}

pub(crate) struct Depth {
    pub logic_depth: u32,
    pub lut_levels: u32,
    pub critical_path: String,
}

/// Longest paths (all combinational cells, and LUT cells only) over the arc
/// graph.  Fails on a combinational loop.
pub(crate) fn analyse(n: &Netlist, top: &str) -> Result<Depth, FlowError> {
    let arcs: Vec<Arc> = n
        .cells
        .iter()
        .enumerate()
        .filter_map(|(i, c)| arc_of(i, c))
        .collect();
    let mut driver: HashMap<Bit, usize> = HashMap::new();
    for (ai, a) in arcs.iter().enumerate() {
        for &b in &a.outputs {
            driver.insert(b, ai);
        }
    }

    // Per arc: (levels, lut levels, input bit on the deepest path).
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        New,
        Busy,
        Done,
    }
    let mut state = vec![State::New; arcs.len()];
    let mut levels = vec![0u32; arcs.len()];
    let mut luts = vec![0u32; arcs.len()];
    let mut pred: Vec<Option<Bit>> = vec![None; arcs.len()];

    // Iterative DFS (post-order) so deep carry chains cannot overflow the
    // stack.
    for root in 0..arcs.len() {
        if state[root] != State::New {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        state[root] = State::Busy;
        while let Some(&mut (ai, ref mut next)) = stack.last_mut() {
            let a = &arcs[ai];
            if *next < a.inputs.len() {
                let b = a.inputs[*next];
                *next += 1;
                if let Some(&d) = driver.get(&b) {
                    match state[d] {
                        State::New => {
                            state[d] = State::Busy;
                            stack.push((d, 0));
                        }
                        State::Busy => {
                            let mut nets: Vec<String> = stack
                                .iter()
                                .skip_while(|(x, _)| *x != d)
                                .map(|(x, _)| {
                                    format!(
                                        "{} ({})",
                                        n.cells[arcs[*x].cell].name, n.cells[arcs[*x].cell].ty
                                    )
                                })
                                .collect();
                            nets.truncate(20);
                            return Err(FlowError::CombinationalLoop {
                                top: top.to_string(),
                                nets,
                            });
                        }
                        State::Done => {}
                    }
                }
                continue;
            }
            // All inputs done.
            let mut best_l = 0u32;
            let mut best_u = 0u32;
            let mut best_bit = a.inputs.first().copied();
            for &b in &a.inputs {
                if let Some(&d) = driver.get(&b) {
                    if levels[d] > best_l {
                        best_l = levels[d];
                        best_bit = Some(b);
                    }
                    best_u = best_u.max(luts[d]);
                }
            }
            levels[ai] = best_l + 1;
            luts[ai] = best_u + u32::from(a.lut);
            pred[ai] = best_bit;
            state[ai] = State::Done;
            stack.pop();
        }
    }

    let mut deepest: Option<usize> = None;
    for ai in 0..arcs.len() {
        if deepest.map_or(true, |d| levels[ai] > levels[d]) {
            deepest = Some(ai);
        }
    }
    let lut_levels = luts.iter().copied().max().unwrap_or(0);
    let Some(end) = deepest else {
        return Ok(Depth {
            logic_depth: 0,
            lut_levels: 0,
            critical_path: String::new(),
        });
    };

    // Walk back along the recorded predecessors.
    let mut chain = vec![end];
    let mut start_bit = pred[end];
    while let Some(b) = start_bit {
        match driver.get(&b) {
            Some(&d) => {
                chain.push(d);
                start_bit = pred[d];
            }
            None => break,
        }
    }
    chain.reverse();
    let mut parts = Vec::with_capacity(chain.len() + 2);
    parts.push(start_bit.map_or_else(|| "<const>".to_string(), |b| n.bit_name(b)));
    // Cell types along the path, runs of the same type written `TYPE xN`.
    let mut run: Option<(&str, usize)> = None;
    for &ai in &chain {
        let ty = n.cells[arcs[ai].cell].ty.as_str();
        match run {
            Some((t, k)) if t == ty => run = Some((t, k + 1)),
            _ => {
                if let Some((t, k)) = run {
                    parts.push(if k == 1 {
                        t.to_string()
                    } else {
                        format!("{t} x{k}")
                    });
                }
                run = Some((ty, 1));
            }
        }
    }
    if let Some((t, k)) = run {
        parts.push(if k == 1 {
            t.to_string()
        } else {
            format!("{t} x{k}")
        });
    }
    parts.push(n.end_point_name(&arcs[end].outputs));
    Ok(Depth {
        logic_depth: levels[end],
        lut_levels,
        critical_path: parts.join(" -> "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn lut(name: &str, ins: &[u64], out: u64) -> (String, Value) {
        let mut conns = serde_json::Map::new();
        let mut dirs = serde_json::Map::new();
        for (i, b) in ins.iter().enumerate() {
            conns.insert(format!("I{i}"), json!([b]));
            dirs.insert(format!("I{i}"), json!("input"));
        }
        conns.insert("O".into(), json!([out]));
        dirs.insert("O".into(), json!("output"));
        (
            name.to_string(),
            json!({"type": format!("LUT{}", ins.len()), "parameters": {}, "port_directions": dirs, "connections": conns}),
        )
    }

    fn ff(name: &str, d: u64, q: u64) -> (String, Value) {
        (
            name.to_string(),
            json!({"type": "FDRE", "parameters": {},
                   "port_directions": {"C": "input", "CE": "input", "R": "input", "D": "input", "Q": "output"},
                   "connections": {"C": [2], "CE": ["1"], "R": ["0"], "D": [d], "Q": [q]}}),
        )
    }

    fn netlist(cells: Vec<(String, Value)>) -> Netlist {
        let cells: serde_json::Map<String, Value> = cells.into_iter().collect();
        let v = json!({"modules": {"t": {"attributes": {"top": "00000000000000000000000000000001"},
            "ports": {"clk": {"direction": "input", "bits": [2]}},
            "cells": cells, "netnames": {"q": {"hide_name": 0, "bits": [10]}}}}});
        Netlist::from_json(&v, "t").unwrap()
    }

    #[test]
    fn chain_between_ffs() {
        // ff(10) -> lut -> lut -> lut -> ff
        let n = netlist(vec![
            ff("a", 3, 10),
            lut("l1", &[10, 11], 12),
            lut("l2", &[12], 13),
            lut("l3", &[13, 10], 14),
            lut("l4", &[14], 16),
            lut("l5", &[16], 17),
            ff("b", 17, 15),
        ]);
        let d = analyse(&n, "t").unwrap();
        assert_eq!(d.logic_depth, 5);
        assert_eq!(d.lut_levels, 5);
        assert_eq!(
            d.critical_path,
            "q -> LUT2 -> LUT1 -> LUT2 -> LUT1 x2 -> FDRE(<net 15>).D"
        );
    }

    #[test]
    fn ff_cuts_the_path() {
        let n = netlist(vec![
            lut("l1", &[10], 11),
            ff("a", 11, 12),
            lut("l2", &[12], 13),
        ]);
        assert_eq!(analyse(&n, "t").unwrap().logic_depth, 1);
    }

    #[test]
    fn loop_is_an_error() {
        let n = netlist(vec![lut("l1", &[10, 12], 11), lut("l2", &[11], 12)]);
        assert!(matches!(
            analyse(&n, "t"),
            Err(FlowError::CombinationalLoop { .. })
        ));
    }

    #[test]
    fn params() {
        assert_eq!(
            param_int(&json!("00000000000000000000000000000101")),
            Some(5)
        );
        assert_eq!(param_int(&json!(3)), Some(3));
        assert_eq!(param_int(&json!("NONE")), None);
    }
}
