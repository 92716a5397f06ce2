// slamhdl-cosim: the part of the Verilator harness that knows nothing of
// the design: values of any width, vector files, the bench's random
// generator, the command line and failure records.  It is pasted into every
// generated harness.cpp (crates/cosim/src/harness.rs, include_str!) and
// compiles on its own (tests/cpp.rs: g++ -std=c++17 -Wall -Wextra -Werror
// -fsyntax-only).  Rng is the one schedule of crates/cosim/src/bench.rs.

#ifndef SLAMHDL_COSIM_BENCH_COMMON_HPP
#define SLAMHDL_COSIM_BENCH_COMMON_HPP

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

// ---- Values: SLAMHDL_VAL_WORDS little-endian 32-bit words ----

// The harness defines SLAMHDL_VAL_WORDS as ceil(widest port / 32) when a
// port of its spec is wider than 128 bits; four words (128 bits) otherwise.
#ifndef SLAMHDL_VAL_WORDS
#define SLAMHDL_VAL_WORDS 4
#endif
static_assert(SLAMHDL_VAL_WORDS >= 4, "a value has at least four words");

struct Val {
    uint32_t w[SLAMHDL_VAL_WORDS];
};

inline Val val_zero() {
    Val v;
    for (unsigned i = 0; i < SLAMHDL_VAL_WORDS; ++i) {
        v.w[i] = 0;
    }
    return v;
}

inline bool val_eq(const Val& a, const Val& b) {
    for (unsigned i = 0; i < SLAMHDL_VAL_WORDS; ++i) {
        if (a.w[i] != b.w[i]) {
            return false;
        }
    }
    return true;
}

inline void val_mask(Val& v, unsigned width) {
    for (unsigned i = 0; i < SLAMHDL_VAL_WORDS; ++i) {
        unsigned lo = 32 * i;
        if (width <= lo) {
            v.w[i] = 0;
        } else if (width < lo + 32) {
            v.w[i] &= (1u << (width - lo)) - 1u;
        }
    }
}

// A value from two 64-bit words (low first), and the 64-bit word i of one.
inline Val val_from_words(uint64_t lo, uint64_t hi) {
    Val v;
    v.w[0] = static_cast<uint32_t>(lo);
    v.w[1] = static_cast<uint32_t>(lo >> 32);
    v.w[2] = static_cast<uint32_t>(hi);
    v.w[3] = static_cast<uint32_t>(hi >> 32);
    return v;
}

inline uint64_t val_word64(const Val& v, unsigned i) {
    return static_cast<uint64_t>(v.w[2 * i]) | (static_cast<uint64_t>(v.w[2 * i + 1]) << 32);
}

inline Val val_bit(bool b) {
    Val v = val_zero();
    v.w[0] = b ? 1u : 0u;
    return v;
}

// Lowercase hex without leading zeros ("0" for zero), like Rust's {:x}.
inline std::string val_hex(const Val& v) {
    static const char digits[] = "0123456789abcdef";
    std::string s;
    for (int nib = 8 * SLAMHDL_VAL_WORDS - 1; nib >= 0; --nib) {
        unsigned d = (v.w[nib / 8] >> (4 * (nib % 8))) & 0xfu;
        if (d != 0 || !s.empty() || nib == 0) {
            s.push_back(digits[d]);
        }
    }
    return s;
}

inline bool parse_hex(const std::string& s, unsigned width, Val& out) {
    if (s.empty()) {
        return false;
    }
    size_t start = 0;
    while (start + 1 < s.size() && s[start] == '0') {
        ++start;
    }
    size_t n = s.size() - start;
    if (n > 8u * SLAMHDL_VAL_WORDS) {
        return false;
    }
    Val v = val_zero();
    for (size_t k = 0; k < n; ++k) {
        char c = s[s.size() - 1 - k];
        unsigned d;
        if (c >= '0' && c <= '9') {
            d = static_cast<unsigned>(c - '0');
        } else if (c >= 'a' && c <= 'f') {
            d = static_cast<unsigned>(c - 'a' + 10);
        } else if (c >= 'A' && c <= 'F') {
            d = static_cast<unsigned>(c - 'A' + 10);
        } else {
            return false;
        }
        v.w[k / 8] |= d << (4 * (k % 8));
    }
    Val m = v;
    val_mask(m, width);
    if (!val_eq(m, v)) {
        return false;  // wider than the port
    }
    out = v;
    return true;
}

// ---- Errors, vector files ----

[[noreturn]] inline void die(const std::string& msg) {
    std::fflush(stdout);
    std::fprintf(stderr, "ERROR %s\n", msg.c_str());
    std::exit(2);
}

struct Line {
    size_t number;
    std::vector<std::string> fields;
};

// Non-empty, non-comment lines of a vector file, split at whitespace.
// A line "-" stands for a row with no fields.
inline std::vector<Line> read_lines(const std::string& path) {
    std::ifstream in(path.c_str());
    if (!in) {
        die("cannot open vector file " + path);
    }
    std::vector<Line> lines;
    std::string text;
    size_t number = 0;
    while (std::getline(in, text)) {
        ++number;
        size_t p = text.find_first_not_of(" \t\r");
        if (p == std::string::npos || text[p] == '#') {
            continue;
        }
        Line l;
        l.number = number;
        std::istringstream fs(text);
        std::string f;
        while (fs >> f) {
            l.fields.push_back(f);
        }
        if (l.fields.size() == 1 && l.fields[0] == "-") {
            l.fields.clear();
        }
        lines.push_back(l);
    }
    return lines;
}

inline std::string where(const std::string& path, const Line& l) {
    return path + ":" + std::to_string(l.number) + ": ";
}

inline void expect_fields(const std::string& path, const Line& l, size_t n) {
    if (l.fields.size() != n) {
        die(where(path, l) + std::to_string(l.fields.size()) + " fields, expected " + std::to_string(n));
    }
}

inline Val field_value(const std::string& path, const Line& l, size_t i, unsigned width, const std::string& what) {
    Val v;
    if (!parse_hex(l.fields[i], width, v)) {
        die(where(path, l) + "field " + what + ": '" + l.fields[i] + "' is not a hex value of " +
            std::to_string(width) + " bit(s)");
    }
    return v;
}

inline bool field_bit(const std::string& path, const Line& l, size_t i, const std::string& what) {
    return field_value(path, l, i, 1, what).w[0] != 0;
}

// ---- Deterministic PRNG: splitmix64 ----

class Rng {
  public:
    explicit Rng(uint64_t seed) : s_(seed) {}
    // An independent generator per (seed, lane).
    static Rng lane(uint64_t seed, uint64_t lane) {
        Rng r(seed ^ (0xd1b54a32d192ed03ULL * (lane + 1)));
        r.next();
        return r;
    }
    uint64_t next() {
        uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    // Uniform in [0, 1) with 53 bits.
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    // True with probability p; p == 0 is never true.
    bool chance(double p) { return uniform() < p; }

  private:
    uint64_t s_;
};

// ---- Command line ----

struct Options {
    std::string vectors;
    uint64_t seed = 1;
    double idle = 0.0;
    double stall = 0.0;
    std::string fst;
    uint64_t max_cycles = 1000000;
    uint64_t reset_cycles = 2;
    bool capture = false;
};

inline bool parse_u64(const char* s, uint64_t& out) {
    if (s[0] < '0' || s[0] > '9') {
        return false;
    }
    char* end = nullptr;
    errno = 0;
    unsigned long long v = std::strtoull(s, &end, 10);
    if (errno != 0 || *end != '\0') {
        return false;
    }
    out = static_cast<uint64_t>(v);
    return true;
}

inline bool parse_prob(const char* s, double& out) {
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !(v >= 0.0 && v < 1.0)) {
        return false;
    }
    out = v;
    return true;
}

const char* const USAGE =
    "usage: harness --vectors DIR [--seed N] [--idle P] [--stall Q] [--fst FILE]\n"
    "               [--max-cycles N] [--reset-cycles K] [--capture]\n"
    "  P, Q: probabilities in [0, 1) of an idle input cycle / a low tready cycle\n"
    "  --capture: (stream bench) also write got_<prefix>.txt for compared output\n"
    "             streams and got_status.txt into DIR\n";

inline Options parse_options(int argc, char** argv) {
    Options o;
    bool have_vectors = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("%s", USAGE);
            std::exit(0);
        }
        if (a == "--capture") {
            o.capture = true;
            continue;
        }
        if (i + 1 >= argc) {
            die("option " + a + " needs a value\n" + USAGE);
        }
        const char* v = argv[++i];
        bool ok = true;
        if (a == "--vectors") {
            o.vectors = v;
            have_vectors = true;
        } else if (a == "--seed") {
            ok = parse_u64(v, o.seed);
        } else if (a == "--idle") {
            ok = parse_prob(v, o.idle);
        } else if (a == "--stall") {
            ok = parse_prob(v, o.stall);
        } else if (a == "--fst") {
            o.fst = v;
        } else if (a == "--max-cycles") {
            ok = parse_u64(v, o.max_cycles);
        } else if (a == "--reset-cycles") {
            ok = parse_u64(v, o.reset_cycles);
        } else {
            die("unknown option " + a + "\n" + USAGE);
        }
        if (!ok) {
            die("bad value '" + std::string(v) + "' for " + a);
        }
    }
    if (!have_vectors) {
        die(std::string("--vectors DIR is required\n") + USAGE);
    }
    return o;
}

struct Failure {
    bool failed = false;
    uint64_t cycle = 0;
    std::string line;
};

inline void fail_at(Failure& f, uint64_t cycle, const std::string& line) {
    if (!f.failed) {
        f.failed = true;
        f.cycle = cycle;
        f.line = line;
    }
}

}  // namespace

#endif  // SLAMHDL_COSIM_BENCH_COMMON_HPP
