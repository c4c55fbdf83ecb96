// The model package contract: what sqhoi-codegen emits as const tables and
// what sqhoi::Runtime executes. Plain aggregates, constexpr-friendly. Tables
// hold no pointers: tensors live at offsets into the caller's arena or into
// the package's one read-only weights blob; names are offsets into one string
// table. Only the top-level Plan points at its tables. See docs/plan.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "kernels/quant.hpp"
#include "kernels/tensor.hpp"
#include "runtime/geometry/hand_model.hpp"
#include "runtime/op_schema.hpp"

namespace sqhoi {

// Bumped on every incompatible change; Runtime rejects other versions.
inline constexpr uint32_t kPlanVersion = 8;  // 6: Op::scratch; 7: Plan::target, TensorDesc::layout;
                                             // 8: ConvOp's fused max pool
// Every planned arena buffer, the ring and every blob entry start on this
// boundary; views into them (rows of a token set) need only dtype alignment.
inline constexpr int64_t kPlanAlignment = 64;
inline constexpr int kHandParamsPerHand = 61;  // axis-angle 16x3, shape 10, translation 3
inline constexpr int kThetaSize = 11;

// A read-only table: pointer to a static const array plus its length.
template <typename T>
struct Table {
  const T* data = nullptr;
  int32_t size = 0;
  constexpr const T& operator[](int32_t i) const { return data[i]; }
};

enum class DType : uint8_t { kInt8, kUInt8, kInt16, kInt32, kFloat32 };

constexpr int64_t DTypeBytes(DType t) {
  switch (t) {
    case DType::kInt8:
    case DType::kUInt8: return 1;
    case DType::kInt16: return 2;
    case DType::kInt32:
    case DType::kFloat32: return 4;
  }
  return 0;
}

// Where a tensor's bytes live.
enum class Region : uint8_t {
  kArena,  // offset from the arena base (caller memory, written by ops)
  kBlob,   // offset from Plan::blob (read-only: weights, biases, constants)
};

inline constexpr int16_t kNoTensor = -1;

// How a weights tensor's bytes are laid out (TensorDesc::layout). kPlain:
// row-major as its shape. kVnni16x4: the AVX-512 VNNI packed layout of
// kernels::PackConv2dFilter (a conv [O, KH, KW, C], a linear [N, K] as the
// 1x1 filter [N, 1, 1, K]): [ceil(O/16)][ceil(K/4)][16][4] int8, then int32
// bias_corr[ceil(O/16)*16]; bytes = kernels::PackedConv2dFilterBytes.
// kNeonDot16x4: the same bytes for the NEON sdot microkernel, its bias_corr
// without VNNI's +128. Which ops get which layout: runtime/target.hpp.
enum class WeightLayout : uint8_t { kPlain, kVnni16x4, kNeonDot16x4 };

// The kernels a package was built for (sqhoi-codegen --target; names, ISAs
// and layouts in runtime/target.hpp).
enum class Target : uint8_t { kPortable, kX86Avx2, kX86Avx512Vnni, kAarch64DotProd, kCortexM55 };

// Which keys a query may see (MaskSpec::kind); `valid` is the number of present frames.
enum class MaskKind : uint8_t {
  kNone,            // every key visible
  kKeyPadding,      // key j visible iff j < offset or j - offset < valid
  kBlock,           // query i sees key j iff j / window == i and j < valid (offset must be 0)
  kSegmentPadding,  // key j visible iff j < offset or (j - offset) * window < valid
};

inline constexpr int kConcatMaxInputs = 4;
using ConcatInputs = int16_t[kConcatMaxInputs];
using ConcatScales = Requantizer[kConcatMaxInputs];

// The row types and every op's parameters, defined by runtime/op_schema.hpp
// (the comments on each type and field are there).
SQHOI_SCHEMA_DEFINE_STRUCT(TensorDesc)
SQHOI_SCHEMA_DEFINE_STRUCT(ActRange)
SQHOI_SCHEMA_DEFINE_STRUCT(MaskSpec)
#define SQHOI_PLAN_DEFINE_OP_STRUCT(Kind, Struct, table, name) SQHOI_SCHEMA_DEFINE_STRUCT(Struct)
SQHOI_OP_KINDS(SQHOI_PLAN_DEFINE_OP_STRUCT)
#undef SQHOI_PLAN_DEFINE_OP_STRUCT

constexpr int64_t AttentionScratchBytes(int32_t queries, int32_t keys, DType scores, DType probs) {
  const int64_t count = int64_t{queries} * keys;
  const int64_t aligned = (count * DTypeBytes(scores) + 1) / 2 * 2;  // int16 probabilities start 2-byte aligned
  return aligned + count * DTypeBytes(probs);
}

#define SQHOI_PLAN_ENUMERATOR(Kind, Struct, table, name) Kind,
enum class OpKind : uint8_t { SQHOI_OP_KINDS(SQHOI_PLAN_ENUMERATOR) };
#undef SQHOI_PLAN_ENUMERATOR

SQHOI_SCHEMA_DEFINE_STRUCT(Op)

// Plain aggregates: emitted as constexpr designated initializers, copied as bytes.
#define SQHOI_PLAN_CHECK_ROW(Struct) \
  static_assert(std::is_aggregate_v<Struct> && std::is_trivially_copyable_v<Struct>, #Struct " is a plain aggregate");
#define SQHOI_PLAN_CHECK_OP_ROW(Kind, Struct, table, name) SQHOI_PLAN_CHECK_ROW(Struct)
SQHOI_PLAN_CHECK_ROW(TensorDesc)
SQHOI_PLAN_CHECK_ROW(ActRange)
SQHOI_PLAN_CHECK_ROW(MaskSpec)
SQHOI_PLAN_CHECK_ROW(Op)
SQHOI_OP_KINDS(SQHOI_PLAN_CHECK_OP_ROW)
#undef SQHOI_PLAN_CHECK_OP_ROW
#undef SQHOI_PLAN_CHECK_ROW

// Numbers of config.json the runtime needs.
struct ModelConfig {
  int32_t frames = 0;         // T (ring slots)
  int32_t window = 0;         // t
  int32_t segments = 0;       // N = T / t
  int32_t image_height = 0, image_width = 0;
  int32_t d_model = 0;
  int32_t verbs = 0, nouns = 0, actions = 0;
};

// The project hand model (models/hand/hand_model.json) the package carries
// for FK at the edge: geometry's type, so the runtime and tools share it.
using HandModelTable = geometry::HandModel;

struct Plan {
  uint32_t version = kPlanVersion;
  Target target = Target::kPortable;  // Runtime::Init refuses a CPU without its ISA
  ModelConfig config;

  const uint8_t* blob = nullptr;  // 64-byte aligned, read-only
  int64_t blob_bytes = 0;
  const char* names = nullptr;    // NUL-separated strings, offset 0 is ""
  int32_t names_bytes = 0;

  int64_t arena_bytes = 0;        // whole arena the caller provides, ring included
  int64_t ring_offset = 0;        // ring: frames slots of ring_slot_bytes each
  int64_t ring_slot_bytes = 0;    // slot stride >= d (one int8 feature [d], may be padded for alignment)

  Table<TensorDesc> tensors;
#define SQHOI_PLAN_TABLE(Kind, Struct, table, name) Table<Struct> table;
  SQHOI_OP_KINDS(SQHOI_PLAN_TABLE)  // one table per op kind: convs, max_pools, ...
#undef SQHOI_PLAN_TABLE

  // Frame plan: image -> feature. The runtime writes the frame into
  // frame_input as int8 q = pixel - 128 (scale 1/255, zero point -128;
  // mean/std are folded into conv1), runs frame_ops, then copies
  // frame_output into ring slot count mod T.
  Table<Op> frame_ops;
  int16_t frame_input = kNoTensor;   // int8 [H, W, 3]
  int16_t frame_output = kNoTensor;  // int8 [d]

  // Clip plan: the runtime copies the last valid = min(count, T) ring slots
  // in temporal order into rows 0..valid-1 of clip_input, fills the other
  // rows with its zero point, then runs clip_ops (masks read `valid`).
  // clip_input must have frame_output's quant params.
  Table<Op> clip_ops;
  int16_t clip_input = kNoTensor;      // int8 [T, d]
  int16_t action_logits = kNoTensor;   // int8 [actions]
  int16_t verb_logits = kNoTensor;     // int8 [verbs]
  int16_t noun_logits = kNoTensor;     // int8 [nouns]
  int16_t theta_raw = kNoTensor;       // int8 or int16 [11], before decode
  int16_t hand_params = kNoTensor;     // int8 or int16 [N, t*2*61] = [T, 2, 61] in memory

  HandModelTable hand_model = {};  // must pass geometry::validate
};

constexpr const char* PlanName(const Plan& p, int32_t offset) {
  return (offset >= 0 && offset < p.names_bytes) ? p.names + offset : "";
}


// ---- Walking the schema (runtime/op_schema.hpp) ----

// A field's compile-time role and its name.
template <FieldRole R>
struct Field {
  static constexpr FieldRole role = R;
  const char* name;
};
constexpr bool IsTensorRole(FieldRole r) {
  return r == FieldRole::kRead || r == FieldRole::kWrite || r == FieldRole::kScratch;
}
template <typename T>
inline constexpr bool kIsTensorIndexType = false;
template <>
inline constexpr bool kIsTensorIndexType<int16_t> = true;
template <size_t N>
inline constexpr bool kIsTensorIndexType<int16_t[N]> = true;

// Calls f(index) for each tensor index a tensor-role field holds (one, or
// each element of a fixed array), kNoTensor included.
constexpr void ForEachTensorIndex(int16_t index, auto&& f) { f(index); }
template <size_t N>
constexpr void ForEachTensorIndex(const int16_t (&indices)[N], auto&& f) {
  for (int16_t index : indices) f(index);
}

// ForEachField(row, f): f(Field<role>{"name"}, row.name) for every field of
// the row, in declaration order (row const or not).
#define SQHOI_PLAN_VISIT_FIELD(role, type, name, ...)                                              \
  static_assert(!IsTensorRole(FieldRole::role) || kIsTensorIndexType<type>,                        \
                "a tensor-role field holds int16_t tensor indices");                               \
  f(Field<FieldRole::role>{#name}, row.name);
#define SQHOI_PLAN_DEFINE_FIELD_VISITOR(Struct)                                                    \
  template <typename F>                                                                            \
  constexpr void ForEachField(const Struct& row, F&& f) { SQHOI_FIELDS_##Struct(SQHOI_PLAN_VISIT_FIELD) } \
  template <typename F>                                                                            \
  constexpr void ForEachField(Struct& row, F&& f) { SQHOI_FIELDS_##Struct(SQHOI_PLAN_VISIT_FIELD) }
#define SQHOI_PLAN_DEFINE_OP_FIELD_VISITOR(Kind, Struct, table, name) SQHOI_PLAN_DEFINE_FIELD_VISITOR(Struct)
SQHOI_PLAN_DEFINE_FIELD_VISITOR(TensorDesc)
SQHOI_PLAN_DEFINE_FIELD_VISITOR(ActRange)
SQHOI_PLAN_DEFINE_FIELD_VISITOR(MaskSpec)
SQHOI_PLAN_DEFINE_FIELD_VISITOR(Op)
SQHOI_OP_KINDS(SQHOI_PLAN_DEFINE_OP_FIELD_VISITOR)
#undef SQHOI_PLAN_DEFINE_OP_FIELD_VISITOR
#undef SQHOI_PLAN_DEFINE_FIELD_VISITOR
#undef SQHOI_PLAN_VISIT_FIELD

// Whether T has a field schema (ForEachField), e.g. for a generic printer.
template <typename T>
concept SchemaRow = requires(const T& row) { ForEachField(row, [](auto, const auto&) {}); };

// A type as a value, to pass op kinds to generic lambdas: f(KindTag<ConvOp>{}).
template <typename T>
struct KindTag {
  using Type = T;
};

// OpTraits<ConvOp>: the op kind's enumerator, printable name and Plan table.
template <typename T>
struct OpTraits;
#define SQHOI_PLAN_DEFINE_OP_TRAITS(Kind_, Struct, table_, name_) \
  template <>                                                     \
  struct OpTraits<Struct> {                                       \
    static constexpr OpKind kind = OpKind::Kind_;                 \
    static constexpr const char* name = name_;                    \
    static constexpr const char* enumerator = #Kind_;             \
    static constexpr const char* type = #Struct;                  \
    static constexpr const char* table_name = #table_;            \
    static constexpr Table<Struct> Plan::* table = &Plan::table_; \
  };
SQHOI_OP_KINDS(SQHOI_PLAN_DEFINE_OP_TRAITS)
#undef SQHOI_PLAN_DEFINE_OP_TRAITS

#define SQHOI_PLAN_COUNT_KIND(Kind, Struct, table, name) +1
inline constexpr int kOpKindCount = 0 SQHOI_OP_KINDS(SQHOI_PLAN_COUNT_KIND);
#undef SQHOI_PLAN_COUNT_KIND

// f(KindTag<T>{}) for every op kind, in OpKind order.
template <typename F>
constexpr void ForEachOpKind(F&& f) {
#define SQHOI_PLAN_CALL_KIND(Kind, Struct, table, name) f(KindTag<Struct>{});
  SQHOI_OP_KINDS(SQHOI_PLAN_CALL_KIND)
#undef SQHOI_PLAN_CALL_KIND
}

// f(KindTag<T>{}) for the params type T of `kind`; `unknown` for a value
// outside the enum (a corrupt plan). The one switch over op kinds.
template <typename R, typename F>
constexpr R VisitOpKind(OpKind kind, R unknown, F&& f) {
  switch (kind) {
#define SQHOI_PLAN_KIND_CASE(Kind, Struct, table, name) \
  case OpKind::Kind: return f(KindTag<Struct>{});
    SQHOI_OP_KINDS(SQHOI_PLAN_KIND_CASE)
#undef SQHOI_PLAN_KIND_CASE
  }
  return unknown;
}

template <typename T>
constexpr const Table<T>& PlanTable(const Plan& p) {
  return p.*OpTraits<T>::table;
}

// f(params) with the row op.index of op.kind's table (the plan must be valid).
template <typename R, typename F>
constexpr R VisitOp(const Plan& p, const Op& op, R unknown, F&& f) {
  return VisitOpKind(op.kind, unknown, [&]<typename T>(KindTag<T>) -> R { return f(PlanTable<T>(p)[op.index]); });
}

// "conv", "max_pool", ... (profiles, parity and reports print this).
constexpr const char* OpKindName(OpKind kind) {
  return VisitOpKind(kind, "unknown", []<typename T>(KindTag<T>) { return OpTraits<T>::name; });
}

}  // namespace sqhoi
