//! The simulator's memory ports on their own: a write-first port with
//! byte-write enables forwards only the lanes it writes, a read-first port
//! returns the old word, and a latency-2 read arrives one edge after a
//! latency-1 read of the same word.

use slamhdl_hdl::ir::{DomainId, PortKind, ReadMode};
use slamhdl_hdl::sim::Sim;
use slamhdl_hdl::{ModuleBuilder, Ty, WriteAccess};

#[test]
fn write_first_with_strobes_forwards_the_written_lanes_only() {
    let mut m = ModuleBuilder::new("wf");
    let en = m.input("en", Ty::bit());
    let we = m.input("we", Ty::bit());
    let st = m.input("st", Ty::u(2));
    let a = m.input("a", Ty::u(3));
    let d = m.input("d", Ty::u(16));
    let mem = m.memory("ram", Ty::u(16), 8);
    let p = m.mem_port(&mem, "p", PortKind::ReadWrite, DomainId(0), 1, ReadMode::WriteFirst);
    let q = m.port_read_write(&p, "q", &en, &a, WriteAccess { enable: &we, data: &d, strobe: Some(&st) });
    let r = m.mem_port(&mem, "r", PortKind::ReadWrite, DomainId(0), 2, ReadMode::ReadFirst);
    let en2 = m.input("en2", Ty::bit());
    let a2 = m.input("a2", Ty::u(3));
    let z = slamhdl_hdl::Val::uint(1, 0);
    let q2 = m.port_read_write(&r, "q2", &en2, &a2, WriteAccess { enable: &z, data: &d, strobe: None });
    m.output_val("q_o", &q);
    m.output_val("q2_o", &q2);
    let design = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Sim::new(&design).unwrap();
    sim.mem_write("ram", 5, 0xabcd).unwrap();
    for (n, v) in [("en", 1), ("we", 1), ("st", 0b01), ("a", 5), ("d", 0x1234), ("en2", 1), ("a2", 4)] {
        sim.set_by_name(n, v).unwrap();
    }
    sim.step();
    // the low lane is written and forwarded, the high lane read as it was
    assert_eq!(sim.get_by_name("q_o").unwrap(), 0xab34);
    assert_eq!(sim.mem_read("ram", 5).unwrap(), 0xab34);
    // the same with the write disabled: the plain read
    sim.set_by_name("we", 0).unwrap();
    sim.set_by_name("a2", 5).unwrap();
    sim.step();
    assert_eq!(sim.get_by_name("q_o").unwrap(), 0xab34);
    // the latency-2 port: the read of word 5 at this edge arrives one edge later
    assert_eq!(sim.get_by_name("q2_o").unwrap(), 0);
    sim.set_by_name("en2", 0).unwrap();
    sim.step();
    assert_eq!(sim.get_by_name("q2_o").unwrap(), 0xab34);
    // both lanes, and a write of no lane at all keeps the word and the data
    for (n, v) in [("we", 1), ("st", 0b11), ("d", 0x5678)] {
        sim.set_by_name(n, v).unwrap();
    }
    sim.step();
    assert_eq!(sim.get_by_name("q_o").unwrap(), 0x5678);
    sim.set_by_name("st", 0).unwrap();
    sim.set_by_name("d", 0xffff).unwrap();
    sim.step();
    assert_eq!(sim.get_by_name("q_o").unwrap(), 0x5678);
    assert_eq!(sim.mem_read("ram", 5).unwrap(), 0x5678);
}
