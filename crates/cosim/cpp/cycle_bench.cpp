// slamhdl-cosim: the per-cycle bench (see crates/cosim/src/harness.rs).
// Pasted after the generated port tables.

// ---- Cycle bench ----

namespace {

struct Vectors {
    std::vector<std::vector<Val>> in;
    std::vector<std::vector<Val>> exp;
};

std::vector<std::vector<Val>> load_rows(const std::string& path, const std::vector<std::pair<const char*, unsigned>>& ports) {
    std::vector<std::vector<Val>> rows;
    for (const Line& l : read_lines(path)) {
        expect_fields(path, l, ports.size());
        std::vector<Val> row;
        for (size_t k = 0; k < ports.size(); ++k) {
            row.push_back(field_value(path, l, k, ports[k].second, ports[k].first));
        }
        rows.push_back(row);
    }
    return rows;
}

Vectors load_vectors(const std::string& dir) {
    std::vector<std::pair<const char*, unsigned>> in_ports;
    std::vector<std::pair<const char*, unsigned>> out_ports;
    for (const ScalarIn& p : input_ports()) {
        in_ports.push_back(std::make_pair(p.name, p.width));
    }
    for (const ScalarOut& p : output_ports()) {
        out_ports.push_back(std::make_pair(p.name, p.width));
    }
    Vectors v;
    v.in = load_rows(dir + "/inputs.txt", in_ports);
    v.exp = load_rows(dir + "/expected.txt", out_ports);
    if (v.in.size() != v.exp.size()) {
        die(dir + ": inputs.txt has " + std::to_string(v.in.size()) + " rows but expected.txt has " +
            std::to_string(v.exp.size()));
    }
    return v;
}

// Runs the bench once.  Untraced (fst == nullptr) it stops at the first
// mismatch; traced it goes on until 16 cycles past it.
uint64_t simulate(const Options& o, const Vectors& vec, const char* fst, Failure& fail) {
    const std::vector<ScalarIn>& ins = input_ports();
    const std::vector<ScalarOut>& outs = output_ports();
    fail = Failure();
    Sim sim(fst);
    Top* t = sim.top();
    for (const ScalarIn& p : ins) {
        p.set(t, val_zero());
    }
    set_reset_n(t, false);
    for (uint64_t k = 0; k < o.reset_cycles; ++k) {
        sim.half(false);
        sim.half(true);
    }
    set_reset_n(t, true);
    uint64_t c = 0;
    for (; c < vec.in.size(); ++c) {
        if (fail.failed && (!sim.tracing() || c > fail.cycle + 16)) {
            break;
        }
        for (size_t k = 0; k < ins.size(); ++k) {
            ins[k].set(t, vec.in[c][k]);
        }
        sim.half(false);
        for (size_t k = 0; k < outs.size(); ++k) {
            const Val got = outs[k].get(t);
            if (!val_eq(got, vec.exp[c][k])) {
                std::ostringstream s;
                s << "MISMATCH cycle=" << c << " port=" << outs[k].name << " expected=" << val_hex(vec.exp[c][k])
                  << " got=" << val_hex(got);
                fail_at(fail, c, s.str());
                break;
            }
        }
        sim.half(true);
    }
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const Vectors vec = load_vectors(o.vectors);
    Failure fail;
    const uint64_t cycles = simulate(o, vec, nullptr, fail);
    if (!fail.failed) {
        std::printf("PASS cycles=%llu\n", static_cast<unsigned long long>(cycles));
        return 0;
    }
    std::printf("%s\n", fail.line.c_str());
    std::fflush(stdout);
    if (!o.fst.empty() && VM_TRACE) {
        Failure again;
        simulate(o, vec, o.fst.c_str(), again);
        if (!again.failed || again.line != fail.line) {
            std::fprintf(stderr, "WARNING the traced re-run diverged: %s\n", again.line.c_str());
        }
        std::printf("FST %s\n", o.fst.c_str());
    }
    if (!o.fst.empty() && !VM_TRACE) {
        std::fprintf(stderr, "NOTE no waveform: this harness was built without trace support (make TRACE=1)\n");
    }
    return 1;
}
