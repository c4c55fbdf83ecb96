#include "codegen/plan/package.hpp"

namespace sqhoi::codegen {
namespace {
template <typename T>
sqhoi::Table<T> TableOf(const std::vector<T>& v) {
  return {v.empty() ? nullptr : v.data(), static_cast<int32_t>(v.size())};
}
}  // namespace

sqhoi::Plan Package::View() const {
  sqhoi::Plan p;
  p.target = target;
  p.config = config;
  p.blob = blob.bytes().data();
  p.blob_bytes = blob.size();
  p.names = names.data().data();
  p.names_bytes = static_cast<int32_t>(names.data().size());
  p.arena_bytes = arena_bytes;
  p.ring_offset = ring_offset;
  p.ring_slot_bytes = ring_slot_bytes;
  p.tensors = TableOf(tensors);
  sqhoi::ForEachOpKind([&]<typename T>(sqhoi::KindTag<T>) { p.*sqhoi::OpTraits<T>::table = TableOf(rows<T>()); });
  p.frame_ops = TableOf(frame_ops);
  p.frame_input = frame_input;
  p.frame_output = frame_output;
  p.clip_ops = TableOf(clip_ops);
  p.clip_input = clip_input;
  p.action_logits = action_logits;
  p.verb_logits = verb_logits;
  p.noun_logits = noun_logits;
  p.theta_raw = theta_raw;
  p.hand_params = hand_params;
  p.hand_model = hand_model;
  return p;
}

}  // namespace sqhoi::codegen
