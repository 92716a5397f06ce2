// slamhdl-cosim: the stream bench (see crates/cosim/src/harness.rs and
// crates/cosim/src/bench.rs).  Pasted after the generated port tables.

// ---- Stream bench ----

namespace {

// ---- The control script (crates/cosim/src/control.rs: the rules) ----

enum StepOp { OP_SET = 1, OP_WAIT, OP_UNTIL, OP_EXPECT, OP_SAMPLE, OP_IN_BEATS, OP_OUT_BEATS };

const char* op_keyword(int op) {
    static const char* names[] = {"end", "set", "wait", "until", "expect", "sample", "in_beats", "out_beats"};
    return op >= 1 && op <= 7 ? names[op] : names[0];
}

struct Step {
    int op;
    size_t index;  // control input (set), control output then status (look steps), stream
    Val value;
    uint64_t count;  // cycles, timeout or beats
};

// The port or stream a step names, as an index; dies naming the line.
size_t find_name(const std::string& path, const Line& l, const std::string& name, const std::vector<std::string>& names,
                 const char* what) {
    for (size_t k = 0; k < names.size(); ++k) {
        if (names[k] == name) return k;
    }
    die(where(path, l) + "'" + name + "' is not " + what + " of the bench");
}

uint64_t field_count(const std::string& path, const Line& l, size_t i) {
    uint64_t n = 0;
    if (!parse_u64(l.fields[i].c_str(), n)) {
        die(where(path, l) + "'" + l.fields[i] + "' is not a decimal number");
    }
    return n;
}

// The names a look step may name: the control outputs, then the status ports.
std::vector<std::string> looked_names() {
    std::vector<std::string> v;
    for (const ScalarOut& p : control_out_ports()) v.push_back(p.name);
    for (const ScalarOut& p : status_ports()) v.push_back(p.name);
    return v;
}

unsigned looked_width(size_t i) {
    const std::vector<ScalarOut>& c = control_out_ports();
    return i < c.size() ? c[i].width : status_ports()[i - c.size()].width;
}

Val looked_get(Top* t, size_t i) {
    const std::vector<ScalarOut>& c = control_out_ports();
    return i < c.size() ? c[i].get(t) : status_ports()[i - c.size()].get(t);
}

std::vector<Step> load_control(const std::string& path) {
    std::vector<Step> steps;
    std::ifstream probe(path.c_str());
    if (!probe.good()) return steps;
    std::vector<std::string> ins, outs, in_streams_, out_streams_;
    for (const ScalarIn& p : control_in_ports()) ins.push_back(p.name);
    outs = looked_names();
    for (const InStreamDesc& d : in_streams()) in_streams_.push_back(d.prefix);
    for (const OutStreamDesc& d : out_streams()) out_streams_.push_back(d.prefix);
    for (const Line& l : read_lines(path)) {
        const std::string kw = l.fields.empty() ? "" : l.fields[0];
        Step st;
        st.value = val_zero();
        st.count = 0;
        st.index = 0;
        if (kw == "set") {
            expect_fields(path, l, 3);
            st.op = OP_SET;
            st.index = find_name(path, l, l.fields[1], ins, "a control input");
            st.value = field_value(path, l, 2, control_in_ports()[st.index].width, l.fields[1]);
        } else if (kw == "wait") {
            expect_fields(path, l, 2);
            st.op = OP_WAIT;
            st.count = field_count(path, l, 1);
            if (st.count == 0) die(where(path, l) + "wait needs at least 1 cycle");
        } else if (kw == "until" || kw == "expect") {
            expect_fields(path, l, kw == "until" ? 4 : 3);
            st.op = kw == "until" ? OP_UNTIL : OP_EXPECT;
            st.index = find_name(path, l, l.fields[1], outs, "a control output or status port");
            st.value = field_value(path, l, 2, looked_width(st.index), l.fields[1]);
            if (kw == "until") st.count = field_count(path, l, 3);
        } else if (kw == "sample") {
            expect_fields(path, l, 2);
            st.op = OP_SAMPLE;
            st.index = find_name(path, l, l.fields[1], outs, "a control output or status port");
        } else if (kw == "in_beats" || kw == "out_beats") {
            expect_fields(path, l, 3);
            st.op = kw == "in_beats" ? OP_IN_BEATS : OP_OUT_BEATS;
            st.index = find_name(path, l, l.fields[1], kw == "in_beats" ? in_streams_ : out_streams_,
                                 kw == "in_beats" ? "an input stream" : "an output stream");
            st.count = field_count(path, l, 2);
        } else {
            die(where(path, l) + "unknown control step '" + kw + "'");
        }
        steps.push_back(st);
    }
    return steps;
}

// What a look point found (see Runner::look in control.rs).
struct LookResult {
    int kind = 0;  // 0 nothing, 1 mismatch, 2 timeout
    size_t step = 0;
    size_t port = 0;
    Val expected;
    Val got;
};

struct Script {
    std::vector<Step> steps;
    size_t pc = 0;
    uint64_t timer = 0;
    std::vector<std::pair<size_t, Val>> samples;

    bool finished() const { return pc >= steps.size(); }

    void drive(Top* t) {
        while (pc < steps.size() && steps[pc].op == OP_SET) {
            control_in_ports()[steps[pc].index].set(t, steps[pc].value);
            ++pc;
        }
    }

    // in_done(i) / out_done(j): beats transferred by this cycle's edge.
    template <class In, class Out>
    LookResult look(Top* t, In in_done, Out out_done) {
        LookResult r;
        while (pc < steps.size()) {
            const Step& e = steps[pc];
            if (e.op == OP_SET) return r;
            if (e.op == OP_WAIT) {
                if (++timer >= e.count) {
                    timer = 0;
                    ++pc;
                }
                return r;
            }
            if (e.op == OP_UNTIL) {
                if (!val_eq(looked_get(t, e.index), e.value)) {
                    ++timer;
                    if (e.count != 0 && timer >= e.count) {
                        r.kind = 2;
                        r.step = pc;
                    }
                    return r;
                }
                timer = 0;
            } else if (e.op == OP_EXPECT) {
                const Val got = looked_get(t, e.index);
                if (!val_eq(got, e.value)) {
                    r.kind = 1;
                    r.step = pc;
                    r.port = e.index;
                    r.expected = e.value;
                    r.got = got;
                    return r;
                }
            } else if (e.op == OP_SAMPLE) {
                samples.push_back(std::make_pair(pc, looked_get(t, e.index)));
            } else {
                const uint64_t n = e.op == OP_IN_BEATS ? in_done(e.index) : out_done(e.index);
                if (n < e.count) return r;
            }
            ++pc;
        }
        return r;
    }
};

struct InBeat {
    Val data;
    bool user;
    bool last;
    std::vector<Val> side;
};

struct OutBeat {
    Val data;
    bool user;
    bool last;
};

struct Vectors {
    std::vector<std::vector<InBeat>> in;
    // Output stream j is compared with out[j] (from out_<prefix>.txt) when
    // compare[j], else its first target[j] beats (count_<prefix>.txt) are
    // captured; either way the run waits for target[j] beats.  A count file
    // holding `script` gives UNTIL_SCRIPT: every beat until the control
    // script has finished (the end-of-run rule of crates/cosim/src/dslsim.rs).
    std::vector<std::vector<OutBeat>> out;
    std::vector<bool> compare;
    std::vector<uint64_t> target;
    // status.txt exists: the status ports' final values are compared.
    bool check_status = false;
    std::vector<Val> status;
    // control.txt, if it exists.
    std::vector<Step> control;
};

bool file_exists(const std::string& path) {
    std::ifstream f(path.c_str());
    return f.good();
}

const uint64_t UNTIL_SCRIPT = UINT64_MAX;

uint64_t read_count(const std::string& path) {
    const std::vector<Line> lines = read_lines(path);
    if (lines.size() != 1 || lines[0].fields.size() != 1) {
        die(path + ": expected one decimal number (how many beats to capture) or `script`");
    }
    if (lines[0].fields[0] == "script") {
        return UNTIL_SCRIPT;
    }
    uint64_t n = 0;
    if (!parse_u64(lines[0].fields[0].c_str(), n) || n == UNTIL_SCRIPT) {
        die(where(path, lines[0]) + "'" + lines[0].fields[0] + "' is not a decimal number of beats");
    }
    return n;
}

Vectors load_vectors(const std::string& dir) {
    Vectors v;
    const std::vector<InStreamDesc>& ins = in_streams();
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarIn>& side = sideband_ports();
    const std::vector<ScalarOut>& stat = status_ports();
    for (size_t i = 0; i < ins.size(); ++i) {
        const InStreamDesc& d = ins[i];
        const std::string path = dir + "/in_" + d.prefix + ".txt";
        const size_t nside = i == 0 ? side.size() : 0;
        std::vector<InBeat> beats;
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 1 + (d.has_user ? 1 : 0) + (d.has_last ? 1 : 0) + nside);
            InBeat b;
            size_t k = 0;
            b.data = field_value(path, l, k++, d.width, "tdata");
            b.user = d.has_user ? field_bit(path, l, k++, "tuser") : false;
            b.last = d.has_last ? field_bit(path, l, k++, "tlast") : false;
            for (size_t s = 0; s < nside; ++s) {
                b.side.push_back(field_value(path, l, k++, side[s].width, side[s].name));
            }
            beats.push_back(b);
        }
        v.in.push_back(beats);
    }
    for (size_t i = 0; i < outs.size(); ++i) {
        const OutStreamDesc& d = outs[i];
        const std::string path = dir + "/out_" + d.prefix + ".txt";
        std::vector<OutBeat> beats;
        if (!file_exists(path)) {
            const std::string count_path = dir + "/count_" + d.prefix + ".txt";
            if (!file_exists(count_path)) {
                die("output stream " + std::string(d.prefix) + ": neither " + path + " (expected beats) nor " +
                    count_path + " (number of beats to capture) exists");
            }
            v.out.push_back(beats);
            v.compare.push_back(false);
            v.target.push_back(read_count(count_path));
            continue;
        }
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 1 + (d.has_user ? 1 : 0) + (d.has_last ? 1 : 0));
            OutBeat b;
            size_t k = 0;
            b.data = field_value(path, l, k++, d.width, "tdata");
            b.user = d.has_user ? field_bit(path, l, k++, "tuser") : false;
            b.last = d.has_last ? field_bit(path, l, k++, "tlast") : false;
            beats.push_back(b);
        }
        v.target.push_back(beats.size());
        v.compare.push_back(true);
        v.out.push_back(beats);
    }
    if (!stat.empty() && file_exists(dir + "/status.txt")) {
        const std::string path = dir + "/status.txt";
        v.check_status = true;
        std::vector<bool> seen(stat.size(), false);
        v.status.assign(stat.size(), val_zero());
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 2);
            size_t k = 0;
            while (k < stat.size() && l.fields[0] != stat[k].name) {
                ++k;
            }
            if (k == stat.size()) {
                die(where(path, l) + "unknown status port " + l.fields[0]);
            }
            if (seen[k]) {
                die(where(path, l) + "status port " + l.fields[0] + " given twice");
            }
            seen[k] = true;
            v.status[k] = field_value(path, l, 1, stat[k].width, l.fields[0]);
        }
        for (size_t k = 0; k < stat.size(); ++k) {
            if (!seen[k]) {
                die(path + ": no expected value for status port " + stat[k].name);
            }
        }
    }
    v.control = load_control(dir + "/control.txt");
    for (size_t j = 0; j < outs.size(); ++j) {
        if (v.target[j] == UNTIL_SCRIPT && v.control.empty()) {
            die("output stream " + std::string(outs[j].prefix) +
                ": capture until the control script ends (count `script`) needs a control script, and there is none");
        }
    }
    return v;
}

struct Summary {
    uint64_t cycles = 0;
    bool have_first_in = false;
    uint64_t first_in = 0;
    bool have_last_out = false;
    uint64_t last_out = 0;
    uint64_t in_beats = 0;
    uint64_t out_beats = 0;
    // Captured beats per output stream (counted streams, and with --capture
    // compared ones up to and including the first mismatching beat), and the
    // status ports' values when the run stopped.
    std::vector<std::vector<OutBeat>> got;
    std::vector<Val> status;
    // (step, value) of every sample step of the control script.
    std::vector<std::pair<size_t, Val>> samples;
};

std::string stream_fail(const char* kind, const char* prefix, uint64_t beat, uint64_t cycle, const char* field,
                        const std::string& expected, const std::string& got, uint64_t seed) {
    std::ostringstream s;
    s << kind << " stream=" << prefix << " beat=" << beat << " cycle=" << cycle << " field=" << field
      << " expected=" << expected << " got=" << got << " seed=" << seed;
    return s.str();
}

// Runs the bench once.  Untraced (fst == nullptr) it stops at the first
// failure; traced it goes on until 16 cycles past it.
void simulate(const Options& o, const Vectors& vec, const char* fst, Failure& fail, Summary& sum) {
    const std::vector<InStreamDesc>& ins = in_streams();
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarIn>& side = sideband_ports();
    const std::vector<ScalarOut>& stat = status_ports();
    fail = Failure();
    sum = Summary();
    sum.got.assign(outs.size(), std::vector<OutBeat>());

    Sim sim(fst);
    Top* t = sim.top();

    // Reset: everything the bench drives is 0.
    for (const InStreamDesc& d : ins) {
        d.set_data(t, val_zero());
        d.set_valid(t, false);
        if (d.set_user) d.set_user(t, false);
        if (d.set_last) d.set_last(t, false);
    }
    for (const ScalarIn& s : side) {
        s.set(t, val_zero());
    }
    for (const OutStreamDesc& d : outs) {
        d.set_ready(t, false);
    }
    for (const ScalarIn& p : control_in_ports()) {
        p.set(t, val_zero());
    }
    Script script;
    script.steps = vec.control;
    LookResult look;
#ifdef SLAMHDL_DRAM
    // The DRAM model behind the AXI master ports (crates/cosim/src/memory.rs).
    slamhdl_dram* dram =
        slamhdl_dram_open((o.vectors + "/dram_options.json").c_str(), (o.vectors + "/dram_init.hex").c_str());
    if (!dram) {
        die(std::string("DRAM model: ") + slamhdl_dram_last_error());
    }
    std::vector<slamhdl_dram_slave_out> dram_so(dram_ports());
    std::vector<slamhdl_dram_master_out> dram_mo(dram_ports());
    bool dram_failed = false;
    auto dram_drive_all = [&]() {
        for (unsigned p = 0; p < dram_ports(); ++p) {
            slamhdl_dram_outputs(dram, p, &dram_so[p]);
        }
        dram_drive(t, dram_so.data());
    };
    dram_drive_all();
#endif
    set_reset_n(t, false);
    for (uint64_t k = 0; k < o.reset_cycles; ++k) {
        sim.half(false);
        sim.half(true);
    }
    set_reset_n(t, true);

    struct InState {
        size_t next;
        bool valid;
        bool fire;
    };
    struct OutState {
        size_t got;
        bool ready;
        bool fire;
        bool pending;  // tvalid was high without a handshake in the previous cycle
        OutBeat beat;  // what the DUT presented in this (or the previous) cycle
    };
    std::vector<InState> ist(ins.size(), InState{0, false, false});
    std::vector<OutState> ost(outs.size(), OutState{0, true, false, false, OutBeat{val_zero(), false, false}});
    std::vector<Rng> irng;
    std::vector<Rng> orng;
    for (size_t i = 0; i < ins.size(); ++i) {
        irng.push_back(Rng::lane(o.seed, i));
    }
    for (size_t j = 0; j < outs.size(); ++j) {
        orng.push_back(Rng::lane(o.seed, 0x10000 + j));
    }

    bool done = false;
    uint64_t done_at = 0;
    for (uint64_t c = 0;; ++c) {
        if (fail.failed && (!sim.tracing() || c > fail.cycle + 16)) {
            break;
        }
        // 1. What the bench drives in this cycle.
        for (size_t i = 0; i < ins.size(); ++i) {
            InState& s = ist[i];
            const InStreamDesc& d = ins[i];
            if (!s.valid && s.next < vec.in[i].size() && !irng[i].chance(o.idle)) {
                const InBeat& b = vec.in[i][s.next];
                s.valid = true;
                d.set_data(t, b.data);
                if (d.set_user) d.set_user(t, b.user);
                if (d.set_last) d.set_last(t, b.last);
                if (i == 0) {
                    for (size_t k = 0; k < side.size(); ++k) {
                        side[k].set(t, b.side[k]);
                    }
                }
            }
            d.set_valid(t, s.valid);
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            ost[j].ready = !orng[j].chance(o.stall);
            outs[j].set_ready(t, ost[j].ready);
        }
        script.drive(t);
#ifdef SLAMHDL_DRAM
        dram_drive_all();
#endif
        sim.half(false);

        // 2. Sample the handshakes and the DUT's masters before the edge.
        for (size_t i = 0; i < ins.size(); ++i) {
            ist[i].fire = ist[i].valid && ins[i].get_ready(t);
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            const OutStreamDesc& d = outs[j];
            OutState& s = ost[j];
            const bool valid = d.get_valid(t);
            OutBeat b;
            b.data = d.get_data(t);
            b.user = d.has_user ? d.get_user(t) : false;
            b.last = d.has_last ? d.get_last(t) : false;
            if (s.pending) {
                // AXI4-Stream: a presented beat must not change or vanish
                // before its handshake.
                if (!valid) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tvalid", "1", "0", o.seed));
                } else if (!val_eq(b.data, s.beat.data)) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tdata", val_hex(s.beat.data),
                                                 val_hex(b.data), o.seed));
                } else if (b.user != s.beat.user) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tuser", val_hex(val_bit(s.beat.user)),
                                                 val_hex(val_bit(b.user)), o.seed));
                } else if (b.last != s.beat.last) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tlast", val_hex(val_bit(s.beat.last)),
                                                 val_hex(val_bit(b.last)), o.seed));
                }
            }
            s.fire = valid && s.ready;
            s.pending = valid && !s.ready;
            s.beat = b;
        }
        // The control script's look point; what it found is reported after
        // this edge's beats, as on the other engines.
        look = script.look(
            t, [&](size_t i) { return static_cast<uint64_t>(ist[i].next) + (ist[i].fire ? 1 : 0); },
            [&](size_t j) { return static_cast<uint64_t>(ost[j].got) + (ost[j].fire ? 1 : 0); });
#ifdef SLAMHDL_DRAM
        // The DRAM's look point: the design's AXI outputs of this cycle.
        dram_sample(t, dram_mo.data());
        {
            const int r = slamhdl_dram_clock(dram, dram_mo.data(), dram_ports());
            if (r < 0) die("DRAM model: bad call of slamhdl_dram_clock");
            dram_failed = dram_failed || r == 1;
        }
#endif
        sim.half(true);

        // 3. Account for the handshakes of this edge.
        for (size_t i = 0; i < ins.size(); ++i) {
            if (ist[i].fire) {
                ist[i].valid = false;
                ist[i].next += 1;
                sum.in_beats += 1;
                if (!sum.have_first_in) {
                    sum.have_first_in = true;
                    sum.first_in = c;
                }
            }
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            OutState& s = ost[j];
            if (!s.fire) {
                continue;
            }
            const OutStreamDesc& d = outs[j];
            const std::vector<OutBeat>& exp = vec.out[j];
            const OutBeat& b = s.beat;
            if (vec.target[j] == UNTIL_SCRIPT) {
                // never extra; a beat in the drain starts it again
                if (c >= o.max_cycles) {
                    std::ostringstream m;
                    m << "TIMEOUT stream=" << d.prefix << " got=" << s.got << " expected=" << s.got << " cycle=" << c
                      << " seed=" << o.seed;
                    fail_at(fail, c, m.str());
                } else {
                    sum.got[j].push_back(b);
                    if (done) done_at = c;
                }
            } else if (s.got >= vec.target[j]) {
                fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "extra", "none", val_hex(b.data), o.seed));
            } else if (!vec.compare[j]) {
                sum.got[j].push_back(b);
            } else {
                if (o.capture) {
                    sum.got[j].push_back(b);
                }
                const OutBeat& e = exp[s.got];
                if (!val_eq(e.data, b.data)) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tdata", val_hex(e.data),
                                                 val_hex(b.data), o.seed));
                } else if (d.has_user && e.user != b.user) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tuser", val_hex(val_bit(e.user)),
                                                 val_hex(val_bit(b.user)), o.seed));
                } else if (d.has_last && e.last != b.last) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tlast", val_hex(val_bit(e.last)),
                                                 val_hex(val_bit(b.last)), o.seed));
                }
            }
            s.got += 1;
            sum.out_beats += 1;
            sum.have_last_out = true;
            sum.last_out = c;
        }
        if (look.kind == 1) {
            std::ostringstream m;
            m << "MISMATCH control=" << look.step << " port=" << looked_names()[look.port] << " cycle=" << c
              << " expected=" << val_hex(look.expected) << " got=" << val_hex(look.got) << " seed=" << o.seed;
            fail_at(fail, c, m.str());
        } else if (look.kind == 2) {
            std::ostringstream m;
            m << "TIMEOUT control=" << look.step << " op=" << op_keyword(script.steps[look.step].op) << " cycle=" << c
              << " seed=" << o.seed;
            fail_at(fail, c, m.str());
        }
#ifdef SLAMHDL_DRAM
        if (dram_failed) {
            std::ostringstream m;
            m << "PROTOCOL axi=- cycle=" << c << " seed=" << o.seed;
            fail_at(fail, c, m.str());
        }
#endif
        if (fail.failed) {
            continue;
        }

        // 4. End of the run.
        if (!done) {
            bool all = script.finished();
#ifdef SLAMHDL_DRAM
            all = all && slamhdl_dram_quiescent(dram) != 0;
#endif
            for (size_t i = 0; i < ins.size(); ++i) {
                all = all && ist[i].next == vec.in[i].size();
            }
            for (size_t j = 0; j < outs.size(); ++j) {
                all = all && (ost[j].got == vec.target[j] || vec.target[j] == UNTIL_SCRIPT);
            }
            if (all) {
                done = true;
                done_at = c;
            }
        }
        if (done && c == done_at + 64) {
            sum.cycles = c + 1;
            for (size_t k = 0; k < stat.size() && vec.check_status && !fail.failed; ++k) {
                const Val got = stat[k].get(t);
                if (!val_eq(got, vec.status[k])) {
                    std::ostringstream s;
                    s << "MISMATCH status=" << stat[k].name << " cycle=" << c << " expected=" << val_hex(vec.status[k])
                      << " got=" << val_hex(got) << " seed=" << o.seed;
                    fail_at(fail, c, s.str());
                }
            }
            if (!fail.failed) {
                break;
            }
            continue;
        }
        if (!done && c + 1 >= o.max_cycles) {
            std::ostringstream s;
            bool found = false;
            for (size_t j = 0; j < outs.size() && !found; ++j) {
                if (ost[j].got < vec.target[j] && vec.target[j] != UNTIL_SCRIPT) {
                    s << "TIMEOUT stream=" << outs[j].prefix << " got=" << ost[j].got << " expected=" << vec.target[j];
                    found = true;
                }
            }
            for (size_t i = 0; i < ins.size() && !found; ++i) {
                if (ist[i].next < vec.in[i].size()) {
                    s << "TIMEOUT stream=" << ins[i].prefix << " got=" << ist[i].next << " expected=" << vec.in[i].size();
                    found = true;
                }
            }
            if (!found) {
                s << "TIMEOUT control=" << script.pc << " op="
                  << op_keyword(script.pc < script.steps.size() ? script.steps[script.pc].op : 0);
            }
            s << " cycle=" << c << " seed=" << o.seed;
            fail_at(fail, c, s.str());
        }
    }
    // The status ports as the run left them (after the last rising edge).
    for (size_t k = 0; k < stat.size(); ++k) {
        sum.status.push_back(stat[k].get(t));
    }
    sum.samples = script.samples;
#ifdef SLAMHDL_DRAM
    {
        const std::string expected = o.vectors + "/dram_expected.hex";
        const int r = slamhdl_dram_close(dram, (o.vectors + "/dram_result.json").c_str(),
                                         (o.vectors + "/dram_final.hex").c_str(),
                                         file_exists(expected) ? expected.c_str() : nullptr);
        if (r < 0) die("DRAM model: cannot write its result into " + o.vectors);
    }
#endif
}

std::string opt_cycle(bool have, uint64_t c) {
    return have ? std::to_string(c) : std::string("none");
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream f(path.c_str(), std::ios::out | std::ios::binary | std::ios::trunc);
    if (!f) {
        die("cannot write " + path);
    }
    f << text;
    f.close();
    if (!f) {
        die("cannot write " + path);
    }
}

// The got_ files of a run: counted streams always, compared streams and the
// status only with --capture.  Same text as the Rust writers
// (vectors::format_got_stream / format_got_status).
void write_captures(const Options& o, const Vectors& vec, const Summary& sum) {
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarOut>& stat = status_ports();
    for (size_t j = 0; j < outs.size(); ++j) {
        if (vec.compare[j] && !o.capture) {
            continue;
        }
        const OutStreamDesc& d = outs[j];
        std::ostringstream s;
        s << '#' << " slamhdl-cosim captured stream " << d.prefix << ": " << sum.got[j].size() << " lines of: tdata["
          << d.width << "]" << (d.has_user ? " tuser" : "") << (d.has_last ? " tlast" : "") << "\n";
        for (const OutBeat& b : sum.got[j]) {
            s << val_hex(b.data);
            if (d.has_user) s << (b.user ? " 1" : " 0");
            if (d.has_last) s << (b.last ? " 1" : " 0");
            s << "\n";
        }
        write_file(o.vectors + "/got_" + d.prefix + ".txt", s.str());
    }
    bool any_sample = false;
    for (const Step& st : vec.control) any_sample = any_sample || st.op == OP_SAMPLE;
    if (any_sample) {
        // Same text as control::format_got_control.
        const std::vector<std::string> names = looked_names();
        std::ostringstream s;
        s << '#' << " slamhdl-cosim captured control samples: " << sum.samples.size()
          << " lines of: step port value\n";
        for (const std::pair<size_t, Val>& p : sum.samples) {
            s << p.first << " " << names[vec.control[p.first].index] << " " << val_hex(p.second) << "\n";
        }
        write_file(o.vectors + "/got_control.txt", s.str());
    }
    if (o.capture) {
        std::ostringstream s;
        s << '#' << " slamhdl-cosim captured status: " << stat.size() << " lines of: name value\n";
        for (size_t k = 0; k < stat.size(); ++k) {
            s << stat[k].name << " " << val_hex(sum.status[k]) << "\n";
        }
        write_file(o.vectors + "/got_status.txt", s.str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const Vectors vec = load_vectors(o.vectors);
    Failure fail;
    Summary sum;
    simulate(o, vec, nullptr, fail, sum);
    write_captures(o, vec, sum);
    if (!fail.failed) {
        std::printf("PASS cycles=%llu first_in=%s last_out=%s in_beats=%llu out_beats=%llu seed=%llu\n",
                    static_cast<unsigned long long>(sum.cycles), opt_cycle(sum.have_first_in, sum.first_in).c_str(),
                    opt_cycle(sum.have_last_out, sum.last_out).c_str(), static_cast<unsigned long long>(sum.in_beats),
                    static_cast<unsigned long long>(sum.out_beats), static_cast<unsigned long long>(o.seed));
        return 0;
    }
    std::printf("%s\n", fail.line.c_str());
    std::fflush(stdout);
    if (!o.fst.empty() && VM_TRACE) {
        Failure again;
        Summary sum2;
        simulate(o, vec, o.fst.c_str(), again, sum2);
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
