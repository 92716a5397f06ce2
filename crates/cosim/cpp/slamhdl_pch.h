// slamhdl-cosim: the headers every harness and Verilated model compile
// includes before its own code (the standard headers of bench_common.hpp,
// verilated.h, and in a traced build verilated_fst_c.h), precompiled once
// per Verilator runtime (crates/cosim/src/verilator.rs). Including it first
// changes nothing: each of these headers is guarded, and the harness
// includes them again.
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
#include "verilated.h"
#if VM_TRACE
#include "verilated_fst_c.h"
#endif
