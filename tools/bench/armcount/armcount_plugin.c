/* armcount: a qemu TCG plugin that counts executed guest instructions exactly,
 * for qemu-aarch64 (user mode) and qemu-system-arm (the Cortex-M55 on the MPS3
 * AN547). Built for the host as a shared object, loaded with
 *   qemu-aarch64 -plugin armcount_plugin.so,out=FILE[,marker=SYM][,marker_addr=0xADDR][,profile=on] prog
 *
 * Counters (whole run, and snapshotted at every marker):
 *   insns  every executed instruction
 *   sdot   aarch64 SDOT (vector and by element)
 *   smmla  aarch64 SMMLA
 *   mve    Armv8.1-M T32 vector instructions outside cp10/cp11: MVE (Helium)
 *   fp     Armv8.1-M cp10/cp11 instructions: scalar FP and the MVE lane moves
 *          (VMOV/VDUP to and from core registers) that share that space
 * Classes come from the instruction's encoding (not the disassembler: the
 * capstone 4 that Debian's qemu uses knows neither SMMLA nor MVE).
 *
 * Counting is inline (no callback per instruction): at translation each block
 * gets one "add n" per counter, executed when the block runs. That is exact as
 * long as blocks run to their end, which holds for user-mode code and for
 * bare-metal code without faults (a synchronous exception in the middle of a
 * block would over-count its tail).
 *
 * Markers: every execution of the block at the marker function's entry (by
 * symbol, default sqhoi_armcount_mark, which must have a size as compiled
 * functions do; or by address, which qemu-system-arm
 * needs: there a Thumb function's first instruction does not resolve to its
 * symbol, whose value has bit 0 set) writes a "mark" line
 * with the cumulative counters. The guest writes the meaning of its k-th
 * mark itself (the qemu 7.2 API cannot read guest registers), and the report
 * joins the two by index. A single-threaded guest is assumed (one vCPU; the
 * counters are shared).
 *
 * profile=on also counts executions per translated block and writes, at every
 * mark, the blocks run since the previous one, plus every block's address,
 * symbol and bytes at exit: the input of the llvm-mca estimate.
 *
 * The API is qemu's plugin API version 1 (qemu 7.2); no qemu header is
 * installed by Debian, so the few functions used are declared here. */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the qemu plugin API (version 1) used here ---- */
#define ARMCOUNT_EXPORT __attribute__((visibility("default")))
typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
typedef struct {
  const char *target_name;
  struct {
    int min;
    int cur;
  } version;
  bool system_emulation;
  union {
    struct {
      int smp_vcpus;
      int max_vcpus;
    } system;
  };
} qemu_info_t;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*armcount_tb_trans_cb)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*armcount_vcpu_udata_cb)(unsigned int vcpu_index, void *userdata);
typedef void (*armcount_udata_cb)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, armcount_tb_trans_cb cb);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb, armcount_vcpu_udata_cb cb,
                                          enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op, void *ptr,
                                              uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, armcount_udata_cb cb, void *userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
const void *qemu_plugin_insn_data(const struct qemu_plugin_insn *insn);
size_t qemu_plugin_insn_size(const struct qemu_plugin_insn *insn);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
const char *qemu_plugin_insn_symbol(const struct qemu_plugin_insn *insn);
void qemu_plugin_outs(const char *string);

ARMCOUNT_EXPORT int qemu_plugin_version = 1;

/* ---- counters ---- */
enum { kInsns, kSdot, kSmmla, kMve, kFp, kClasses };
static const char *const kClassNames[kClasses] = {"insns", "sdot", "smmla", "mve", "fp"};
static uint64_t g_count[kClasses];

static bool g_aarch64;
static FILE *g_out;
static char g_marker[256] = "sqhoi_armcount_mark";
static uint64_t g_marker_addr; /* 0: by symbol */
static uint64_t g_marker_entry; /* the entry seen first (symbol mode), for a sanity warning */
static uint64_t g_marks;
static bool g_profile;
static bool g_system;

/* Encoding classes. aarch64: one little-endian 32-bit word. */
static int ClassA64(uint32_t w) {
  if ((w & 0xBFE0FC00u) == 0x0E809400u) return kSdot; /* SDOT Vd.T, Vn.T, Vm.T (size 10, U 0) */
  if ((w & 0xBFC0F400u) == 0x0F80E000u) return kSdot; /* SDOT Vd.T, Vn.T, Vm.4B[i] */
  if ((w & 0xFFE0FC00u) == 0x4E80A400u) return kSmmla; /* SMMLA Vd.4S, Vn.16B, Vm.16B */
  return -1;
}

/* Armv8.1-M T32: halfwords hw1 (first) and hw2. The coprocessor, FP and
 * Advanced-SIMD spaces (hw1 = 111x 11xx ...) hold MVE and FP on the M55; the
 * coprocessor field hw2[11:8] is 101x for FP (cp10/cp11) in the 1110 11xx and
 * 1110 1110 forms, while 111x 1111 (the A-profile Advanced-SIMD space) is MVE
 * only. VCTP sits in the branch space (1111 0000 00.. / 1110 1000 0000 0001). */
static int ClassT32(uint32_t hw1, uint32_t hw2) {
  if ((hw1 & 0xFFC0u) == 0xF000u && hw2 == 0xE801u) return kMve; /* VCTP */
  if ((hw1 & 0xEC00u) != 0xEC00u) return -1;
  if ((hw1 & 0xEF00u) == 0xEF00u) return kMve; /* 111x 1111: vector data processing */
  if (((hw2 >> 9) & 7u) == 5u) return kFp;      /* cp10 / cp11 */
  return kMve;                                   /* cp14 / cp15 forms: MVE loads, stores, vector ops */
}

static int ClassOf(const struct qemu_plugin_insn *insn) {
  const uint8_t *b = (const uint8_t *)qemu_plugin_insn_data(insn);
  const size_t n = qemu_plugin_insn_size(insn);
  if (g_aarch64) {
    if (n != 4) return -1;
    return ClassA64((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24);
  }
  if (n != 4) return -1; /* 16-bit Thumb instructions are never vector ones */
  return ClassT32((uint32_t)b[0] | (uint32_t)b[1] << 8, (uint32_t)b[2] | (uint32_t)b[3] << 8);
}

/* ---- per-block profile (profile=on) ----
 * One slot per distinct block (address + instruction count + bytes; a block
 * translated again gets its old slot). Slots live in fixed chunks so the
 * inline counters' addresses never move. */
#define kChunk 4096
#define kMaxChunks 1024
typedef struct {
  uint64_t vaddr;
  uint32_t n_insns, n_bytes;
  uint8_t *bytes;
  char *symbol;
  uint64_t count, last; /* executions; at the previous mark */
} Block;
static Block *g_chunks[kMaxChunks];
static size_t g_blocks;
static size_t *g_hash; /* open addressing: block index + 1, 0 empty */
static size_t g_hash_cap;

static Block *BlockAt(size_t i) { return &g_chunks[i / kChunk][i % kChunk]; }

static uint64_t HashKey(uint64_t vaddr, uint32_t n) { return (vaddr * 0x9E3779B97F4A7C15ull) ^ n; }

static void HashInsert(size_t i) {
  const Block *b = BlockAt(i);
  size_t h = (size_t)HashKey(b->vaddr, b->n_insns) & (g_hash_cap - 1);
  while (g_hash[h] != 0) h = (h + 1) & (g_hash_cap - 1);
  g_hash[h] = i + 1;
}

static Block *FindOrAddBlock(const struct qemu_plugin_tb *tb) {
  const size_t n = qemu_plugin_tb_n_insns(tb);
  const struct qemu_plugin_insn *first = qemu_plugin_tb_get_insn(tb, 0);
  const uint64_t vaddr = qemu_plugin_insn_vaddr(first);
  uint8_t bytes[4096];
  uint32_t n_bytes = 0;
  for (size_t k = 0; k < n; ++k) {
    const struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, k);
    const size_t s = qemu_plugin_insn_size(insn);
    if (n_bytes + s > sizeof bytes) break;
    memcpy(bytes + n_bytes, qemu_plugin_insn_data(insn), s);
    n_bytes += (uint32_t)s;
  }
  if (g_hash_cap != 0) {
    size_t h = (size_t)HashKey(vaddr, (uint32_t)n) & (g_hash_cap - 1);
    for (; g_hash[h] != 0; h = (h + 1) & (g_hash_cap - 1)) {
      Block *b = BlockAt(g_hash[h] - 1);
      if (b->vaddr == vaddr && b->n_insns == n && b->n_bytes == n_bytes && memcmp(b->bytes, bytes, n_bytes) == 0)
        return b;
    }
  }
  if (g_blocks == (size_t)kChunk * kMaxChunks) return NULL;
  if (g_blocks % kChunk == 0) {
    g_chunks[g_blocks / kChunk] = (Block *)calloc(kChunk, sizeof(Block));
    if (g_chunks[g_blocks / kChunk] == NULL) return NULL;
  }
  if (2 * (g_blocks + 1) > g_hash_cap) { /* grow and rehash */
    free(g_hash);
    g_hash_cap = g_hash_cap ? 2 * g_hash_cap : 8192;
    g_hash = (size_t *)calloc(g_hash_cap, sizeof(size_t));
    if (g_hash == NULL) abort();
    for (size_t i = 0; i < g_blocks; ++i) HashInsert(i);
  }
  Block *b = BlockAt(g_blocks);
  b->vaddr = vaddr;
  b->n_insns = (uint32_t)n;
  b->n_bytes = n_bytes;
  b->bytes = (uint8_t *)malloc(n_bytes ? n_bytes : 1);
  if (b->bytes != NULL) memcpy(b->bytes, bytes, n_bytes);
  const char *sym = qemu_plugin_insn_symbol(first);
  b->symbol = strdup(sym != NULL && sym[0] != '\0' ? sym : "?");
  HashInsert(g_blocks++);
  return b;
}

/* ---- marks ---- */
static void OnMark(unsigned int vcpu, void *udata) {
  (void)vcpu;
  (void)udata;
  if (g_out == NULL) return;
  fprintf(g_out, "mark %" PRIu64, g_marks++);
  for (int c = 0; c < kClasses; ++c) fprintf(g_out, " %" PRIu64, g_count[c]);
  fputc('\n', g_out);
  if (g_profile) { /* the blocks run since the previous mark, "blocks INDEX:COUNT ..." */
    fputs("blocks", g_out);
    for (size_t i = 0; i < g_blocks; ++i) {
      Block *b = BlockAt(i);
      if (b->count != b->last) fprintf(g_out, " %zu:%" PRIu64, i, b->count - b->last), b->last = b->count;
    }
    fputc('\n', g_out);
  }
}

static bool IsMarkerEntry(const struct qemu_plugin_insn *first) {
  const uint64_t vaddr = qemu_plugin_insn_vaddr(first);
  if (g_marker_addr != 0) return vaddr == g_marker_addr;
  const char *sym = qemu_plugin_insn_symbol(first);
  if (sym == NULL || strcmp(sym, g_marker) != 0) return false;
  if (g_marker_entry == 0) g_marker_entry = vaddr;
  if (vaddr != g_marker_entry) {
    /* A block starting inside the marker: only happens if the marker has internal branches. */
    fprintf(stderr, "armcount: a block starts inside %s at 0x%" PRIx64 " (entry 0x%" PRIx64 "): not a mark\n",
            g_marker, vaddr, g_marker_entry);
    return false;
  }
  return true;
}

static void OnTranslate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  if (n == 0) return;
  uint64_t per_class[kClasses] = {0};
  per_class[kInsns] = n;
  for (size_t k = 0; k < n; ++k) {
    const int c = ClassOf(qemu_plugin_tb_get_insn(tb, k));
    if (c >= 0) ++per_class[c];
  }
  /* The marker block (one `ret`) may land on either side of its own snapshot. */
  if (IsMarkerEntry(qemu_plugin_tb_get_insn(tb, 0)))
    qemu_plugin_register_vcpu_tb_exec_cb(tb, OnMark, QEMU_PLUGIN_CB_NO_REGS, NULL);
  for (int c = 0; c < kClasses; ++c)
    if (per_class[c] != 0)
      qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &g_count[c], per_class[c]);
  if (g_profile) {
    Block *b = FindOrAddBlock(tb);
    if (b != NULL) qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &b->count, 1);
  }
}

static void OnExit(qemu_plugin_id_t id, void *udata) {
  (void)id;
  (void)udata;
  char line[512];
  int len = snprintf(line, sizeof line, "armcount: %" PRIu64 " instructions, %" PRIu64 " marks", g_count[kInsns],
                     g_marks);
  snprintf(line + len, sizeof line - (size_t)len, "\n");
  if (g_marks == 0 && g_marker_addr == 0 && g_system)
    fprintf(stderr, "armcount: no marks: in qemu-system-arm a Thumb function's entry does not resolve to its "
                    "symbol (its value has bit 0 set); pass marker_addr=0x... (nm)\n");
  if (g_out == NULL) {
    qemu_plugin_outs(line);
    return;
  }
  fputs("end", g_out);
  for (int c = 0; c < kClasses; ++c) fprintf(g_out, " %" PRIu64, g_count[c]);
  fputc('\n', g_out);
  if (g_profile) { /* "block INDEX VADDR N_INSNS SYMBOL HEXBYTES" */
    for (size_t i = 0; i < g_blocks; ++i) {
      const Block *b = BlockAt(i);
      fprintf(g_out, "block %zu 0x%" PRIx64 " %u %s ", i, b->vaddr, b->n_insns, b->symbol);
      for (uint32_t k = 0; k < b->n_bytes && b->bytes != NULL; ++k) fprintf(g_out, "%02x", b->bytes[k]);
      fputc('\n', g_out);
    }
  }
  fclose(g_out);
  g_out = NULL;
}

ARMCOUNT_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  const char *out = NULL;
  for (int i = 0; i < argc; ++i) {
    const char *a = argv[i];
    if (strncmp(a, "out=", 4) == 0) {
      out = a + 4;
    } else if (strncmp(a, "marker=", 7) == 0) {
      snprintf(g_marker, sizeof g_marker, "%s", a + 7);
    } else if (strncmp(a, "marker_addr=", 12) == 0) {
      g_marker_addr = strtoull(a + 12, NULL, 0) & ~(uint64_t)1; /* a Thumb symbol's bit 0 is not in the pc */
    } else if (strcmp(a, "profile=on") == 0) {
      g_profile = true;
    } else {
      fprintf(stderr, "armcount: unknown argument '%s' (out=FILE, marker=SYMBOL, marker_addr=ADDR, profile=on)\n", a);
      return -1;
    }
  }
  g_system = info->system_emulation;
  if (strcmp(info->target_name, "aarch64") == 0) {
    g_aarch64 = true;
  } else if (strcmp(info->target_name, "arm") != 0) {
    fprintf(stderr, "armcount: target '%s' is neither aarch64 nor arm\n", info->target_name);
    return -1;
  }
  if (out != NULL) {
    g_out = fopen(out, "w");
    if (g_out == NULL) {
      fprintf(stderr, "armcount: cannot write '%s'\n", out);
      return -1;
    }
    fprintf(g_out, "armcount 1 target %s mode %s counters", info->target_name,
            info->system_emulation ? "system" : "user");
    for (int c = 0; c < kClasses; ++c) fprintf(g_out, " %s", kClassNames[c]);
    fputc('\n', g_out);
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, OnTranslate);
  qemu_plugin_register_atexit_cb(id, OnExit, NULL);
  return 0;
}
