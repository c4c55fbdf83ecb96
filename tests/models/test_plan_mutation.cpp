// ValidatePlan is the one gate (issue: hostile input): every field of every
// row of the edge package's plan (each op's parameters, each op, each tensor)
// and every entry of its per-channel requantizer tables is set, one at a
// time, to values outside its domain (indices past the table, extreme
// integers, invalid requantizers, unknown enumerators, NaN / inf / negative
// scales). Each mutation must be rejected by Runtime::Init (an op's field:
// with the op named, Status::op and op_name), or be provably harmless: Init
// accepts it and two frames plus infer give the unmutated plan's bits. Runs
// under ASan + UBSan in the debug preset: no mutation may crash.
#include <gtest/gtest.h>

#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "edge_model.hpp"
#include "runtime/plan_check.hpp"
#include "tests/models/package_helpers.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;
namespace pkg = sqhoi_models::edge;

template <typename T>
std::vector<T> Copy(const Table<T>& t) {
  return std::vector<T>(t.data, t.data + t.size);
}

// A writable copy of the package's plan (tables, op lists, blob), pointing at its own vectors.
struct MutablePlan {
  Plan plan;
  std::vector<TensorDesc> tensors;
  std::vector<Op> frame_ops, clip_ops;
  std::vector<uint8_t> blob_storage;
  uint8_t* blob = nullptr;
#define SQHOI_MUTABLE_TABLE(Kind, Struct, table, name) std::vector<Struct> table;
  SQHOI_OP_KINDS(SQHOI_MUTABLE_TABLE)
#undef SQHOI_MUTABLE_TABLE

  explicit MutablePlan(const Plan& p) : plan(p), tensors(Copy(p.tensors)), frame_ops(Copy(p.frame_ops)), clip_ops(Copy(p.clip_ops)) {
    blob_storage.resize(static_cast<size_t>(p.blob_bytes) + 64);
    blob = blob_storage.data() + (64 - reinterpret_cast<uintptr_t>(blob_storage.data()) % 64) % 64;
    std::memcpy(blob, p.blob, static_cast<size_t>(p.blob_bytes));
    plan.blob = blob;
    plan.tensors = {tensors.data(), static_cast<int32_t>(tensors.size())};
    plan.frame_ops = {frame_ops.data(), static_cast<int32_t>(frame_ops.size())};
    plan.clip_ops = {clip_ops.data(), static_cast<int32_t>(clip_ops.size())};
#define SQHOI_MUTABLE_POINT(Kind, Struct, table_, name)  \
  table_ = Copy(p.table_);                                \
  plan.table_ = {table_.data(), static_cast<int32_t>(table_.size())};
    SQHOI_OP_KINDS(SQHOI_MUTABLE_POINT)
#undef SQHOI_MUTABLE_POINT
  }
};

// Two frames and infer: the bits a harmless mutation must reproduce.
struct RunResult {
  Status status;
  std::vector<uint8_t> bits;
};
RunResult RunPlan(const Plan& plan, uint8_t* arena, int64_t arena_bytes, const tools::Clip& clip) {
  RunResult run;
  Runtime rt;
  run.status = rt.Init(plan, arena, arena_bytes);
  if (!run.status.ok()) return run;
  for (int k = 0; k < 2 && run.status.ok(); ++k) run.status = rt.push_frame(Frame(clip, k));
  if (!run.status.ok()) return run;
  Outputs o(plan);
  run.status = rt.infer(&o.r);
  const auto append = [&](const void* data, size_t bytes) {
    const auto* b = static_cast<const uint8_t*>(data);
    run.bits.insert(run.bits.end(), b, b + bytes);
  };
  append(o.r.action_logits, sizeof(o.r.action_logits));
  append(o.r.verb_logits, sizeof(o.r.verb_logits));
  append(o.r.noun_logits, sizeof(o.r.noun_logits));
  append(o.r.theta_raw, sizeof(o.r.theta_raw));
  append(o.hand.data(), o.hand.size() * sizeof(float));
  return run;
}

// Out-of-domain values of each field type, as setters on a reference to the field.
template <typename V>
using Mutations = std::vector<std::pair<std::string, std::function<void(V&)>>>;

template <typename E>
  requires std::is_enum_v<E>
Mutations<E> MutationsOf(const E*) {
  return {{"= 200", [](E& v) { v = static_cast<E>(200); }}};
}
Mutations<int16_t> MutationsOf(const int16_t*, int32_t tensors) {
  return {{"= -2", [](int16_t& v) { v = -2; }},
          {"= tensor count", [tensors](int16_t& v) { v = static_cast<int16_t>(tensors); }},
          {"= INT16_MAX", [](int16_t& v) { v = INT16_MAX; }}};
}
Mutations<int32_t> MutationsOf(const int32_t*) {
  return {{"= INT32_MIN", [](int32_t& v) { v = INT32_MIN; }}, {"= INT32_MAX", [](int32_t& v) { v = INT32_MAX; }}};
}
Mutations<int64_t> MutationsOf(const int64_t*) {
  return {{"= -2", [](int64_t& v) { v = -2; }},
          {"= INT64_MIN", [](int64_t& v) { v = INT64_MIN; }},
          {"= INT64_MAX", [](int64_t& v) { v = INT64_MAX; }},
          {"= INT64_MAX - 8", [](int64_t& v) { v = INT64_MAX - 8; }}};
}
Mutations<Requantizer> MutationsOf(const Requantizer*) {
  return {{".multiplier = 1", [](Requantizer& r) { r.multiplier = 1; }},
          {".multiplier = -1", [](Requantizer& r) { r.multiplier = -1; }},
          {".shift = 31", [](Requantizer& r) { r.shift = 31; }},
          {".shift = -32", [](Requantizer& r) { r.shift = -32; }}};
}
Mutations<QuantParams> MutationsOf(const QuantParams*) {
  return {{".scale = NaN", [](QuantParams& q) { q.scale = std::numeric_limits<float>::quiet_NaN(); }},
          {".scale = inf", [](QuantParams& q) { q.scale = std::numeric_limits<float>::infinity(); }},
          {".scale = -1", [](QuantParams& q) { q.scale = -1.0f; }},
          {".zero_point = INT32_MAX", [](QuantParams& q) { q.zero_point = INT32_MAX; }},
          {".zero_point = INT32_MIN", [](QuantParams& q) { q.zero_point = INT32_MIN; }}};
}
Mutations<Shape> MutationsOf(const Shape*) {
  Mutations<Shape> m = {{".rank = 0", [](Shape& s) { s.rank = 0; }}, {".rank = 5", [](Shape& s) { s.rank = 5; }}};
  for (int i = 0; i < kMaxRank; ++i) {
    m.push_back({".dims[" + std::to_string(i) + "] = INT32_MAX", [i](Shape& s) { s.dims[i] = INT32_MAX; }});
    m.push_back({".dims[" + std::to_string(i) + "] = -1", [i](Shape& s) { s.dims[i] = -1; }});
  }
  return m;
}

template <typename T>
std::vector<T>& TableOf(MutablePlan& m);
#define SQHOI_TABLE_OF(Kind, Struct, table_, name) \
  template <>                                      \
  std::vector<Struct>& TableOf<Struct>(MutablePlan & m) { return m.table_; }
SQHOI_OP_KINDS(SQHOI_TABLE_OF)
#undef SQHOI_TABLE_OF

class PlanMutation : public ::testing::Test {
 protected:
  PlanMutation()
      : mutable_(pkg::plan()),
        arena_(pkg::plan().arena_bytes),
        clip_(tools::SyntheticClip(5, pkg::plan().config.frames, pkg::plan().config.image_height,
                                   pkg::plan().config.image_width, pkg::plan().config.frames)) {}

  void SetUp() override {
    baseline_ = RunPlan(pkg::plan(), arena_.data, pkg::plan().arena_bytes, clip_);
    ASSERT_TRUE(baseline_.status.ok()) << baseline_.status.message;
    const RunResult copy = RunPlan(mutable_.plan, arena_.data, pkg::plan().arena_bytes, clip_);
    ASSERT_TRUE(copy.status.ok()) << copy.status.message;
    ASSERT_EQ(copy.bits, baseline_.bits) << "the unmutated copy must run like the package";
  }

  void TearDown() override {
    std::printf("%d mutations: %d rejected at Init, %d harmless (same bits)\n", mutations_, rejected_, harmless_);
  }

  // The plan now holds one mutation: Init must refuse it (naming the op if
  // `names_op`), or it must run to the unmutated bits. `undo` restores it.
  void Check(const std::string& what, bool names_op, const std::function<void()>& undo) {
    ++mutations_;
    Runtime rt;
    const Status init = rt.Init(mutable_.plan, arena_.data, pkg::plan().arena_bytes);
    const RunResult run = init.ok() ? RunPlan(mutable_.plan, arena_.data, pkg::plan().arena_bytes, clip_) : RunResult{};
    undo();
    if (!init.ok()) {
      ++rejected_;
      // A bad name offset cannot name the op by its name: its position must do.
      const bool name_mutated = what.find(".name ") != std::string::npos;
      if (names_op && (init.op < 0 || (init.op_name == nullptr && !name_mutated)))
        ADD_FAILURE() << what << ": rejected at Init (" << init.message << ") without naming the op";
      return;
    }
    if (!run.status.ok()) {
      ADD_FAILURE() << what << ": passed Init, then failed while running: " << run.status.message;
    } else if (run.bits != baseline_.bits) {
      ADD_FAILURE() << what << ": accepted by Init and changed the outputs";
    } else {
      ++harmless_;
      if (std::getenv("SQHOI_LIST_HARMLESS")) std::printf("harmless: %s\n", what.c_str());
    }
  }

  template <typename Row>
  void MutateRow(Row& row, const std::string& where, bool names_op) {
    ForEachField(row, [&](auto field, auto& value) { MutateValue(value, where + "." + field.name, names_op); });
  }

  template <typename V>
  void MutateValue(V& value, const std::string& what, bool names_op) {
    if constexpr (std::is_same_v<V, ActRange> || std::is_same_v<V, MaskSpec>) {
      MutateRow(value, what, names_op);
      if constexpr (std::is_same_v<V, ActRange>) {
        const ActRange saved = value;
        value.min = value.max + 1;
        Check(what + " min > max", names_op, [&] { value = saved; });
      }
    } else if constexpr (std::is_array_v<V>) {
      for (size_t i = 0; i < std::extent_v<V>; ++i) MutateValue(value[i], what + "[" + std::to_string(i) + "]", names_op);
    } else {
      const auto mutations = [&] {
        if constexpr (std::is_same_v<V, int16_t>)
          return MutationsOf(&value, mutable_.plan.tensors.size);
        else
          return MutationsOf(&value);
      }();
      for (const auto& [label, mutate] : mutations) {
        const V saved = value;
        mutate(value);
        Check(what + " " + label, names_op, [&] { value = saved; });
      }
    }
  }

  MutablePlan mutable_;
  Arena arena_;
  tools::Clip clip_;
  RunResult baseline_;
  int mutations_ = 0, rejected_ = 0, harmless_ = 0;
};

TEST_F(PlanMutation, EveryOpParameterIsRejectedAtInitNamingTheOpOrHarmless) {
  ForEachOpKind([&]<typename T>(KindTag<T>) {
    std::vector<T>& table = TableOf<T>(mutable_);
    for (size_t r = 0; r < table.size(); ++r)
      MutateRow(table[r], std::string(OpTraits<T>::name) + "[" + std::to_string(r) + "]", true);
  });
  EXPECT_GT(rejected_, 0);
}

TEST_F(PlanMutation, EveryOpOfBothListsIsRejectedAtInitNamingTheOpOrHarmless) {
  for (std::vector<Op>* ops : {&mutable_.frame_ops, &mutable_.clip_ops})
    for (size_t i = 0; i < ops->size(); ++i)
      MutateRow((*ops)[i], std::string(ops == &mutable_.frame_ops ? "frame_ops[" : "clip_ops[") + std::to_string(i) + "]",
                true);
  EXPECT_GT(rejected_, 0);
}

TEST_F(PlanMutation, EveryTensorFieldIsRejectedAtInitOrHarmless) {
  for (size_t i = 0; i < mutable_.tensors.size(); ++i)
    MutateRow(mutable_.tensors[i], "tensors[" + std::to_string(i) + "]", false);
  EXPECT_GT(rejected_, 0);
}

// The per-channel requantizer tables in the blob (conv, linear) and the
// LayerNorm channel scales: an invalid first, middle and last entry.
TEST_F(PlanMutation, EveryRequantizerTableEntryIsRejectedAtInitNamingTheOp) {
  const auto mutate_table = [&](const std::string& what, int64_t offset, int64_t entries) {
    for (int64_t e : {int64_t{0}, entries / 2, entries - 1}) {
      Requantizer* r = reinterpret_cast<Requantizer*>(mutable_.blob + offset) + e;
      for (const auto& [label, mutate] : MutationsOf(r)) {
        if (label == ".multiplier = -1" && what.rfind("layer_norm", 0) == 0) continue;  // gamma's sign: valid
        const Requantizer saved = *r;
        mutate(*r);
        Check(what + "[" + std::to_string(e) + "]" + label, true, [&] { *r = saved; });
      }
    }
  };
  const Plan& p = mutable_.plan;
  for (size_t i = 0; i < mutable_.convs.size(); ++i)
    mutate_table("conv[" + std::to_string(i) + "] requantizer", mutable_.convs[i].requant_offset,
                 p.tensors[mutable_.convs[i].weights].shape[0]);
  for (size_t i = 0; i < mutable_.linears.size(); ++i)
    mutate_table("linear[" + std::to_string(i) + "] requantizer", mutable_.linears[i].requant_offset,
                 p.tensors[mutable_.linears[i].weights].shape[0]);
  for (size_t i = 0; i < mutable_.layer_norms.size(); ++i) {
    const TensorDesc& in = p.tensors[mutable_.layer_norms[i].input];
    mutate_table("layer_norm[" + std::to_string(i) + "] channel scale", mutable_.layer_norms[i].channel_scale_offset,
                 in.shape.dims[in.shape.rank - 1]);
  }
  EXPECT_EQ(rejected_, mutations_);
}

// The plan's own sizes and offsets: the ring bounds must not overflow.
TEST_F(PlanMutation, RingAndIoFieldsAreRejectedAtInitOrHarmless) {
  for (int64_t* field : {&mutable_.plan.ring_offset, &mutable_.plan.ring_slot_bytes})
    MutateValue(*field, field == &mutable_.plan.ring_offset ? "ring_offset" : "ring_slot_bytes", false);
  for (int16_t* field : {&mutable_.plan.frame_input, &mutable_.plan.frame_output, &mutable_.plan.clip_input,
                         &mutable_.plan.action_logits, &mutable_.plan.verb_logits, &mutable_.plan.noun_logits,
                         &mutable_.plan.theta_raw, &mutable_.plan.hand_params})
    MutateValue(*field, "plan io tensor", false);
  EXPECT_GT(rejected_, 0);
}

}  // namespace
}  // namespace sqhoi
