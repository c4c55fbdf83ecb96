#include "codegen/plan/plan_dataflow.hpp"

#include <vector>

namespace sqhoi::codegen {
namespace {

struct Access {
  std::vector<int16_t> reads, writes;
};

// From the schema's roles: every kRead tensor of the op's params and of its
// Op row is read, every kWrite and kScratch tensor written (kNoTensor: none).
template <typename Row>
void AddAccesses(const Row& row, Access& a) {
  sqhoi::ForEachField(row, [&](auto field, const auto& value) {
    constexpr sqhoi::FieldRole role = decltype(field)::role;
    if constexpr (sqhoi::IsTensorRole(role)) {
      sqhoi::ForEachTensorIndex(value, [&](int16_t t) {
        if (t != sqhoi::kNoTensor) (role == sqhoi::FieldRole::kRead ? a.reads : a.writes).push_back(t);
      });
    }
  });
}

Access AccessOf(const sqhoi::Plan& p, const sqhoi::Op& op) {
  Access a;
  AddAccesses(op, a);
  sqhoi::VisitOp(p, op, 0, [&](const auto& params) {
    AddAccesses(params, a);
    return 0;
  });
  return a;
}

class Shadow {
 public:
  explicit Shadow(const sqhoi::Plan& p)
      : p_(p), writer_(static_cast<size_t>(p.arena_bytes), -1), produced_by_(static_cast<size_t>(p.tensors.size), -2) {}

  std::optional<std::string> Write(int16_t t, int32_t event, const std::string& where) {
    if (const auto err = Bounds(t, where)) return err;
    const sqhoi::TensorDesc& d = p_.tensors[t];
    if (d.region != sqhoi::Region::kArena) return where + " writes blob tensor '" + Name(t) + "'";
    const int64_t ring_end = p_.ring_offset + p_.ring_slot_bytes * p_.config.frames;
    if (d.offset < ring_end && p_.ring_offset < d.offset + d.bytes && event >= 0)
      return where + " writes '" + Name(t) + "' over the frame ring";
    for (int64_t b = d.offset; b < d.offset + d.bytes; ++b) writer_[static_cast<size_t>(b)] = event;
    produced_by_[t] = event;
    return std::nullopt;
  }

  // Every byte of t must come from one write event; for a tensor written by
  // an op, from that op's write. (A view has no writer of its own: its bytes
  // must come from one write, the parent's.)
  std::optional<std::string> Read(int16_t t, const std::string& where) {
    if (const auto err = Bounds(t, where)) return err;
    const sqhoi::TensorDesc& d = p_.tensors[t];
    if (d.region != sqhoi::Region::kArena || d.bytes == 0) return std::nullopt;
    const int32_t first = writer_[static_cast<size_t>(d.offset)];
    if (first == -1) return where + " reads '" + Name(t) + "' before anything wrote it";
    if (produced_by_[t] != -2 && produced_by_[t] != first)
      return where + " reads '" + Name(t) + "' after another tensor overwrote it";
    for (int64_t b = d.offset; b < d.offset + d.bytes; ++b)
      if (writer_[static_cast<size_t>(b)] != first)
        return where + " reads '" + Name(t) + "' whose bytes were partly overwritten (byte " +
               std::to_string(b - d.offset) + ")";
    return std::nullopt;
  }

 private:
  std::optional<std::string> Bounds(int16_t t, const std::string& where) const {
    if (t < 0 || t >= p_.tensors.size) return where + " refers to tensor #" + std::to_string(t) + ", not in the table";
    const sqhoi::TensorDesc& d = p_.tensors[t];
    const int64_t limit = d.region == sqhoi::Region::kArena ? p_.arena_bytes : p_.blob_bytes;
    if (d.offset < 0 || d.bytes < 0 || d.offset + d.bytes > limit)
      return where + ": tensor '" + Name(t) + "' lies outside its region";
    return std::nullopt;
  }
  std::string Name(int16_t t) const { return sqhoi::PlanName(p_, p_.tensors[t].name); }

  const sqhoi::Plan& p_;
  std::vector<int32_t> writer_;       // per arena byte: the write event that produced it
  std::vector<int32_t> produced_by_;  // per tensor: its own write event (-2: never written)
};

std::optional<std::string> Replay(const sqhoi::Plan& p, Shadow& s, const sqhoi::Table<sqhoi::Op>& ops,
                                  const char* plan_name, int32_t* event) {
  for (int32_t k = 0; k < ops.size; ++k) {
    const sqhoi::Op& op = ops[k];
    const std::string where = std::string(plan_name) + " op " + std::to_string(k) + " ('" +
                              sqhoi::PlanName(p, op.name) + "')";
    const Access a = AccessOf(p, op);
    for (int16_t t : a.reads)
      if (const auto err = s.Read(t, where)) return err;
    const int32_t e = ++*event;
    for (int16_t t : a.writes)
      if (const auto err = s.Write(t, e, where)) return err;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> CheckPlanDataflow(const sqhoi::Plan& p) {
  if (p.arena_bytes < 0 || p.ring_offset < 0 || p.ring_offset + p.ring_slot_bytes * p.config.frames > p.arena_bytes)
    return std::string("plan: the ring lies outside the arena");
  Shadow s(p);
  int32_t event = 0;
  // The runtime writes the frame, then the frame plan runs and the ring copy reads the feature.
  if (const auto err = s.Write(p.frame_input, ++event, "push_frame input")) return err;
  if (const auto err = Replay(p, s, p.frame_ops, "frame plan", &event)) return err;
  if (const auto err = s.Read(p.frame_output, "ring copy of the frame feature")) return err;
  // infer: the runtime fills clip_input from the ring, then the clip plan runs.
  if (const auto err = s.Write(p.clip_input, ++event, "infer input")) return err;
  if (const auto err = Replay(p, s, p.clip_ops, "clip plan", &event)) return err;
  for (int16_t t : {p.action_logits, p.verb_logits, p.noun_logits, p.theta_raw, p.hand_params})
    if (const auto err = s.Read(t, "infer output")) return err;
  return std::nullopt;
}

}  // namespace sqhoi::codegen
