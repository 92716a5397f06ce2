// slamhdl-cosim: the Verilator side of the harness (the port table types
// and the model wrapper).  Pasted into every generated harness.cpp after
// bench_common.hpp and the definitions of SLAMHDL_TOP (the model class,
// V<top>) and SLAMHDL_TOP_HEADER (its header, "V<top>.h").

#ifndef SLAMHDL_COSIM_VERILATOR_SIM_HPP
#define SLAMHDL_COSIM_VERILATOR_SIM_HPP

#include "verilated.h"
// A model verilated with --trace-fst (VM_TRACE = 1) can write an FST; the
// default build has no trace code, which halves its compile time.
#if VM_TRACE
#include "verilated_fst_c.h"
#endif
#include SLAMHDL_TOP_HEADER

namespace {

typedef SLAMHDL_TOP Top;

// ---- Port tables (filled in per spec below) ----

struct ScalarIn {
    const char* name;
    unsigned width;
    void (*set)(Top*, const Val&);
};

struct ScalarOut {
    const char* name;
    unsigned width;
    Val (*get)(Top*);
};

struct InStreamDesc {
    const char* prefix;
    unsigned width;
    bool has_user;
    bool has_last;
    void (*set_data)(Top*, const Val&);
    void (*set_valid)(Top*, bool);
    void (*set_user)(Top*, bool);
    void (*set_last)(Top*, bool);
    bool (*get_ready)(Top*);
};

struct OutStreamDesc {
    const char* prefix;
    unsigned width;
    bool has_user;
    bool has_last;
    Val (*get_data)(Top*);
    bool (*get_valid)(Top*);
    bool (*get_user)(Top*);
    bool (*get_last)(Top*);
    void (*set_ready)(Top*, bool);
};

// ---- Simulation plumbing ----

// Defined per spec below.
void set_clock(Top* t, bool b);
void set_reset_n(Top* t, bool b);

// One model instance, optionally traced.  Time advances 5 units per half
// cycle; the clock is low at 10*k and high at 10*k + 5.
class Sim {
  public:
    explicit Sim(const char* fst) : ctx_(new VerilatedContext) {
        top_.reset(new Top(ctx_.get(), "TOP"));
#if VM_TRACE
        ctx_->traceEverOn(fst != nullptr);
        if (fst != nullptr) {
            tfp_.reset(new VerilatedFstC);
            top_->trace(tfp_.get(), 99);
            tfp_->open(fst);
        }
#else
        if (fst != nullptr) {
            die("this harness was built without trace support: build it with TRACE=1 (verilator --trace-fst)");
        }
#endif
    }
    ~Sim() {
#if VM_TRACE
        if (tfp_) {
            tfp_->close();
        }
#endif
        top_->final();
    }
    Top* top() { return top_.get(); }
#if VM_TRACE
    bool tracing() const { return tfp_ != nullptr; }
#else
    bool tracing() const { return false; }
#endif
    void half(bool clk) {
        set_clock(top_.get(), clk);
        ctx_->time(now_);
        top_->eval();
#if VM_TRACE
        if (tfp_) {
            tfp_->dump(now_);
        }
#endif
        now_ += 5;
        if (ctx_->gotFinish()) {
            die("the DUT called $finish");
        }
    }

  private:
    std::unique_ptr<VerilatedContext> ctx_;
    std::unique_ptr<Top> top_;
#if VM_TRACE
    std::unique_ptr<VerilatedFstC> tfp_;
#endif
    uint64_t now_ = 0;
};

}  // namespace

#endif  // SLAMHDL_COSIM_VERILATOR_SIM_HPP
