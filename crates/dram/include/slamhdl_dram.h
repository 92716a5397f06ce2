/* slamhdl_dram.h: the C ABI of the slamhdl-dram model (crates/dram/src/ffi.rs).
 *
 * Link with the cdylib: -L<dir> -lslamhdl_dram -Wl,-rpath,<dir>
 * (slamhdl_dram::library() builds it and returns its path).
 *
 * Per cycle, in this order (crates/dram/src/model.rs):
 *   1. slamhdl_dram_outputs(h, p, &s[p]) for every port; drive the design's
 *      inputs from s[p] (a function of the model's state only);
 *   2. evaluate the design;
 *   3. read the design's AXI outputs of every port into m[p];
 *   4. slamhdl_dram_clock(h, m, nports) (a handshake is VALID && the READY of
 *      step 1); 1 means a protocol violation: slamhdl_dram_violation(h);
 *   5. clock the design.
 * At the end, slamhdl_dram_close(h, result_json, final_image, expected_image).
 *
 * Single-bit fields: 0 low, anything else high. Data: words[0] = bits 63..0,
 * words[1] = bits 127..64. wstrb bit i enables byte i.
 */
#ifndef SLAMHDL_DRAM_H
#define SLAMHDL_DRAM_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct slamhdl_dram slamhdl_dram;

/* What the design (the AXI master) drives on one port. Same layout as the
 * Rust MasterOut (#[repr(C)]): 56 bytes. */
typedef struct slamhdl_dram_master_out {
    uint64_t araddr;
    uint8_t arlen, arsize, arburst, arcache, arprot, arvalid;
    uint8_t rready;
    uint8_t awlen;
    uint64_t awaddr;
    uint8_t awsize, awburst, awcache, awprot, awvalid;
    uint8_t wlast, wvalid;
    uint8_t bready;
    uint64_t wdata[2];
    uint16_t wstrb;
} slamhdl_dram_master_out;

/* What the model drives on one port this cycle: 24 bytes. rresp and bresp
 * are always 0 (OKAY). */
typedef struct slamhdl_dram_slave_out {
    uint8_t arready, rvalid, rresp, rlast;
    uint8_t awready, wready, bvalid, bresp;
    uint64_t rdata[2];
} slamhdl_dram_slave_out;

#include <stddef.h>
#ifdef __cplusplus
#define SLAMHDL_DRAM_STATIC_ASSERT(c, m) static_assert(c, m)
#else
#define SLAMHDL_DRAM_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif
#define SLAMHDL_DRAM_ASSERT_OFFSET(t, f, o) \
    SLAMHDL_DRAM_STATIC_ASSERT(offsetof(t, f) == o, #t "." #f " offset")
SLAMHDL_DRAM_STATIC_ASSERT(sizeof(slamhdl_dram_master_out) == 56, "master_out size");
SLAMHDL_DRAM_STATIC_ASSERT(sizeof(slamhdl_dram_slave_out) == 24, "slave_out size");
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, araddr, 0);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, arlen, 8);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, arvalid, 13);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, rready, 14);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, awlen, 15);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, awaddr, 16);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, awsize, 24);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, awvalid, 28);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, wlast, 29);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, wvalid, 30);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, bready, 31);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, wdata, 32);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_master_out, wstrb, 48);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_slave_out, arready, 0);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_slave_out, rlast, 3);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_slave_out, awready, 4);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_slave_out, bresp, 7);
SLAMHDL_DRAM_ASSERT_OFFSET(slamhdl_dram_slave_out, rdata, 8);

/* Opens a model: an options JSON file (NULL or "": the defaults) and a
 * memory image file (required). NULL on error: slamhdl_dram_last_error(). */
slamhdl_dram *slamhdl_dram_open(const char *options_json_path, const char *image_path);

/* The message of the last failed call on this thread ("" if none). */
const char *slamhdl_dram_last_error(void);

/* The number of ports; the current cycle (clock calls so far); 1 when
 * nothing is in flight (no request queued, no R beat or B owed). */
unsigned slamhdl_dram_ports(const slamhdl_dram *h);
uint64_t slamhdl_dram_cycle(const slamhdl_dram *h);
int slamhdl_dram_quiescent(const slamhdl_dram *h);

/* What the model drives on `port` this cycle. 0, or -1 (bad argument). */
int slamhdl_dram_outputs(const slamhdl_dram *h, unsigned port, slamhdl_dram_slave_out *out);

/* One cycle with masters[0..nports) (nports = the port count). 0, 1 on a
 * protocol violation (then on every later call), -1 on a bad argument. */
int slamhdl_dram_clock(slamhdl_dram *h, const slamhdl_dram_master_out *masters, unsigned nports);

/* The first violation's message, NULL if none (valid until close). */
const char *slamhdl_dram_violation(const slamhdl_dram *h);

/* Writes the result JSON and the final image, compares the final image with
 * the expected image file (each skipped when NULL or ""), prints failures to
 * stderr and frees the handle. 0 ok, 1 violation or image difference, -1
 * error (slamhdl_dram_last_error()). */
int slamhdl_dram_close(slamhdl_dram *h, const char *result_path,
                       const char *final_image_path, const char *expected_image_path);

#ifdef __cplusplus
}
#endif

#endif /* SLAMHDL_DRAM_H */
