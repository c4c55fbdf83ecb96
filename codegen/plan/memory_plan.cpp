#include "codegen/plan/memory_plan.hpp"

#include <algorithm>
#include <functional>
#include <numeric>

namespace sqhoi::codegen {
namespace {

// Root of each tensor's in-place group (a chain input -> output -> ...).
std::vector<int32_t> GroupRoots(const std::vector<PlanTensor>& tensors) {
  std::vector<int32_t> root(tensors.size());
  for (size_t i = 0; i < tensors.size(); ++i) {
    int32_t r = static_cast<int32_t>(i);
    // reuse_of always points to an earlier-written tensor, so this terminates.
    while (tensors[r].reuse_of >= 0) r = tensors[r].reuse_of;
    root[i] = r;
  }
  return root;
}

// An in-place group planned as one buffer.
struct Buffer {
  int64_t bytes = 0;
  int32_t first = 0;
  int32_t last = 0;
  int64_t offset = 0;
};

std::vector<Buffer> MakeBuffers(const std::vector<PlanTensor>& tensors,
                                const std::vector<int32_t>& root, std::vector<int32_t>* buffer_of) {
  std::vector<int32_t> index_of_root(tensors.size(), -1);
  std::vector<Buffer> buffers;
  buffer_of->assign(tensors.size(), -1);
  for (size_t i = 0; i < tensors.size(); ++i) {
    const PlanTensor& t = tensors[i];
    int32_t& b = index_of_root[root[i]];
    if (b < 0) {
      b = static_cast<int32_t>(buffers.size());
      buffers.push_back({0, t.first, t.last, 0});
    }
    Buffer& buf = buffers[b];
    buf.bytes = std::max(buf.bytes, AlignUp(t.bytes, kArenaAlignment));
    buf.first = std::min(buf.first, t.first);
    buf.last = std::max(buf.last, t.last);
    (*buffer_of)[i] = b;
  }
  return buffers;
}

bool TimesIntersect(int32_t a_first, int32_t a_last, int32_t b_first, int32_t b_last) {
  return a_first <= b_last && b_first <= a_last;
}

// Greedy best-fit in the given order: each buffer takes the smallest gap
// between already-placed, time-overlapping buffers that holds it.
int64_t PlaceInOrder(std::vector<Buffer>& buffers, const std::vector<int32_t>& order) {
  std::vector<int32_t> placed;
  int64_t arena = 0;
  for (int32_t idx : order) {
    Buffer& b = buffers[idx];
    std::vector<int32_t> live;
    for (int32_t p : placed)
      if (TimesIntersect(b.first, b.last, buffers[p].first, buffers[p].last)) live.push_back(p);
    std::sort(live.begin(), live.end(), [&](int32_t x, int32_t y) {
      return buffers[x].offset != buffers[y].offset ? buffers[x].offset < buffers[y].offset : x < y;
    });
    int64_t best = -1;
    int64_t best_gap = 0;
    int64_t cursor = 0;
    for (int32_t p : live) {
      const int64_t gap = buffers[p].offset - cursor;
      if (gap >= b.bytes && (best < 0 || gap < best_gap)) {
        best = cursor;
        best_gap = gap;
      }
      cursor = std::max(cursor, buffers[p].offset + buffers[p].bytes);
    }
    b.offset = best >= 0 ? best : cursor;
    arena = std::max(arena, b.offset + b.bytes);
    placed.push_back(idx);
  }
  return arena;
}

}  // namespace

std::optional<std::string> ValidateTensors(const std::vector<PlanTensor>& tensors) {
  std::vector<int32_t> reused_by(tensors.size(), -1);
  for (size_t i = 0; i < tensors.size(); ++i) {
    const PlanTensor& t = tensors[i];
    const std::string where = "memory plan: tensor '" + t.name + "' (#" + std::to_string(i) + ")";
    if (t.bytes < 0) return where + " has negative size " + std::to_string(t.bytes);
    if (t.first < 0 || t.first > t.last)
      return where + " has lifetime [" + std::to_string(t.first) + ", " + std::to_string(t.last) +
             "]; expected 0 <= first <= last";
    if (t.reuse_of < 0) continue;
    if (static_cast<size_t>(t.reuse_of) >= tensors.size() || static_cast<size_t>(t.reuse_of) == i)
      return where + " reuses tensor #" + std::to_string(t.reuse_of) + ", which is not another tensor";
    const PlanTensor& in = tensors[t.reuse_of];
    if (in.last != t.first || in.first >= t.first)
      return where + " reuses '" + in.name + "' (lifetime [" + std::to_string(in.first) + ", " +
             std::to_string(in.last) + "]) but that input must be written earlier and die at step " +
             std::to_string(t.first);
    if (reused_by[t.reuse_of] >= 0)
      return where + " reuses '" + in.name + "', already reused by '" +
             tensors[reused_by[t.reuse_of]].name + "'";
    reused_by[t.reuse_of] = static_cast<int32_t>(i);
  }
  return std::nullopt;
}

int64_t PeakLiveBytes(const std::vector<PlanTensor>& tensors) {
  std::vector<int32_t> buffer_of;
  const std::vector<Buffer> buffers = MakeBuffers(tensors, GroupRoots(tensors), &buffer_of);
  std::vector<std::pair<int32_t, int64_t>> events;  // (step, +bytes at first / -bytes after last)
  for (const Buffer& b : buffers) {
    events.push_back({b.first, b.bytes});
    events.push_back({b.last + 1, -b.bytes});
  }
  std::sort(events.begin(), events.end());  // frees at a step sort before allocations
  int64_t live = 0;
  int64_t peak = 0;
  for (const auto& e : events) {
    live += e.second;
    peak = std::max(peak, live);
  }
  return peak;
}

MemoryPlan PlanMemory(const std::vector<PlanTensor>& tensors) {
  std::vector<int32_t> buffer_of;
  std::vector<Buffer> buffers = MakeBuffers(tensors, GroupRoots(tensors), &buffer_of);
  const auto length = [&](int32_t i) { return int64_t{buffers[i].last - buffers[i].first + 1}; };

  using Key = std::function<bool(int32_t, int32_t)>;
  const std::vector<std::pair<std::string, Key>> orderings = {
      {"greedy-by-size",
       [&](int32_t a, int32_t b) {
         if (buffers[a].bytes != buffers[b].bytes) return buffers[a].bytes > buffers[b].bytes;
         if (buffers[a].first != buffers[b].first) return buffers[a].first < buffers[b].first;
         return a < b;
       }},
      {"greedy-by-area",
       [&](int32_t a, int32_t b) {
         const int64_t xa = buffers[a].bytes * length(a), xb = buffers[b].bytes * length(b);
         return xa != xb ? xa > xb : a < b;
       }},
      {"greedy-by-lifetime",
       [&](int32_t a, int32_t b) {
         if (length(a) != length(b)) return length(a) > length(b);
         return buffers[a].bytes != buffers[b].bytes ? buffers[a].bytes > buffers[b].bytes : a < b;
       }},
      {"greedy-by-first-use",
       [&](int32_t a, int32_t b) {
         if (buffers[a].first != buffers[b].first) return buffers[a].first < buffers[b].first;
         return buffers[a].bytes != buffers[b].bytes ? buffers[a].bytes > buffers[b].bytes : a < b;
       }},
  };

  MemoryPlan best;
  std::vector<int64_t> best_offsets;
  for (const auto& [name, key] : orderings) {
    std::vector<int32_t> order(buffers.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), key);
    const int64_t arena = PlaceInOrder(buffers, order);
    if (best.strategy.empty() || arena < best.arena_bytes) {
      best.arena_bytes = arena;
      best.strategy = name;
      best_offsets.clear();
      for (const Buffer& b : buffers) best_offsets.push_back(b.offset);
    }
  }
  best.offsets.resize(tensors.size());
  for (size_t i = 0; i < tensors.size(); ++i) best.offsets[i] = best_offsets[buffer_of[i]];
  best.lower_bound = PeakLiveBytes(tensors);
  return best;
}

std::optional<std::string> VerifyPlan(const std::vector<PlanTensor>& tensors, const MemoryPlan& plan) {
  if (plan.offsets.size() != tensors.size())
    return "memory plan: " + std::to_string(plan.offsets.size()) + " offsets for " +
           std::to_string(tensors.size()) + " tensors";
  if (plan.arena_bytes % kArenaAlignment != 0)
    return "memory plan: arena size " + std::to_string(plan.arena_bytes) + " is not 64-byte aligned";
  const std::vector<int32_t> root = GroupRoots(tensors);
  for (size_t i = 0; i < tensors.size(); ++i) {
    const int64_t off = plan.offsets[i];
    if (off < 0 || off % kArenaAlignment != 0 || off + tensors[i].bytes > plan.arena_bytes)
      return "memory plan: tensor '" + tensors[i].name + "' at offset " + std::to_string(off) + " (+" +
             std::to_string(tensors[i].bytes) + " bytes) is misaligned or outside the arena of " +
             std::to_string(plan.arena_bytes) + " bytes";
  }
  for (size_t i = 0; i < tensors.size(); ++i) {
    const PlanTensor& a = tensors[i];
    for (size_t j = i + 1; j < tensors.size(); ++j) {
      const PlanTensor& b = tensors[j];
      if (a.bytes == 0 || b.bytes == 0 || !TimesIntersect(a.first, a.last, b.first, b.last)) continue;
      const int64_t ao = plan.offsets[i], bo = plan.offsets[j];
      if (ao >= bo + b.bytes || bo >= ao + a.bytes) continue;
      const int32_t shared_steps = std::min(a.last, b.last) - std::max(a.first, b.first) + 1;
      if (root[i] == root[j] && ao == bo && shared_steps == 1) continue;  // in-place handover
      return "memory plan: live tensors '" + a.name + "' [" + std::to_string(a.first) + ", " +
             std::to_string(a.last) + "] @" + std::to_string(ao) + " and '" + b.name + "' [" +
             std::to_string(b.first) + ", " + std::to_string(b.last) + "] @" + std::to_string(bo) +
             " overlap";
    }
  }
  return std::nullopt;
}

}  // namespace sqhoi::codegen
