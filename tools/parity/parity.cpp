#include "tools/parity/parity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>

#include "codegen/float_reference/float_executor.hpp"
#include "codegen/quantize/quantize.hpp"
#include "runtime/op_runner.hpp"
#include "runtime/geometry/hand_model.hpp"
#include "runtime/geometry/mesh.hpp"
#include "runtime/postprocess.hpp"
#include "runtime/runtime.hpp"
#include "tools/common/status_text.hpp"

namespace sqhoi::tools {

void TensorStats::Add(const float* f, const float* q, size_t n, float lo, float hi) {
  for (size_t i = 0; i < n; ++i) {
    clipped += f[i] < lo || f[i] > hi ? 1 : 0;
    const double e = double{f[i]} - q[i];
    signal += double{f[i]} * f[i];
    noise += e * e;
    dot += double{f[i]} * q[i];
    ff += double{f[i]} * f[i];
    qq += double{q[i]} * q[i];
    max_abs_error = std::max(max_abs_error, std::fabs(e));
  }
  values += static_cast<int64_t>(n);
  ++calls;
}

double TensorStats::sqnr_db() const {
  if (noise == 0) return 200.0;
  if (signal == 0) return -200.0;
  return 10.0 * std::log10(signal / noise);
}

double TensorStats::cosine() const {
  if (ff == 0 && qq == 0) return 1.0;
  if (ff == 0 || qq == 0) return 0.0;
  return dot / std::sqrt(ff * qq);
}

namespace {

using TensorValues = std::map<std::string, std::vector<float>>;

// Observer context: dequantized output of every int8 op, by tensor name, and
// the real range each can represent, widened by half a step (a float value
// beyond it saturates; one inside rounds).
struct Taps {
  TensorValues values;
  std::map<std::string, std::pair<float, float>> ranges;
  std::map<std::string, const char*> op_kinds;  // OpKindName of the writer
};

void Observe(void* context, const Plan& plan, const Op& op, bool /*clip_plan*/, const uint8_t* arena) {
  Taps& taps = *static_cast<Taps*>(context);
  const int16_t out = OpOutput(plan, op);
  const TensorDesc& t = plan.tensors[out];
  const std::string name = PlanName(plan, t.name);
  std::vector<float>& v = taps.values[name];
  v.resize(static_cast<size_t>(t.shape.elements()));
  if (!DequantizeTensor(plan, arena, out, v.data())) {
    taps.values.erase(name);
    return;
  }
  const bool wide = t.dtype == DType::kInt16;
  const float qmin = wide ? -32768.0f : -128.0f, qmax = wide ? 32767.0f : 127.0f;
  const float zp = static_cast<float>(t.q.zero_point), s = t.q.scale;
  taps.ranges[name] = {s * (qmin - zp - 0.5f), s * (qmax - zp + 0.5f)};
  taps.op_kinds[name] = OpKindName(op.kind);
}

void Compare(const TensorValues& floats, const Taps& taps, std::map<std::string, TensorStats>* stats,
             std::set<std::string>* unmatched) {
  for (const auto& [name, q] : taps.values) {
    const auto it = floats.find(name);
    if (it == floats.end() || it->second.size() != q.size()) {
      unmatched->insert(name);
      continue;
    }
    const auto [lo, hi] = taps.ranges.at(name);
    (*stats)[name].Add(it->second.data(), q.data(), q.size(), lo, hi);
    (*stats)[name].op_kind = taps.op_kinds.at(name);
  }
}

double Cosine(const float* a, const float* b, int n) {
  TensorStats s;
  s.Add(a, b, static_cast<size_t>(n));
  return s.cosine();
}

int ArgMaxOf(const std::vector<float>& v) {
  return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
}

const std::vector<float>& Need(const codegen::TensorMap& m, const std::string& name) {
  const auto it = m.find(name);
  if (it == m.end()) throw std::runtime_error("parity: float reference has no tensor '" + name + "'");
  return it->second;
}

struct AlignedArena {
  explicit AlignedArena(int64_t bytes)
      : data(static_cast<uint8_t*>(std::aligned_alloc(64, static_cast<size_t>((bytes + 63) / 64 * 64)))) {
    if (!data) throw std::runtime_error("parity: cannot allocate the arena");
  }
  ~AlignedArena() { std::free(data); }
  uint8_t* data;
};

void Check(const Status& s, const std::string& where) {
  if (!s.ok())
    throw std::runtime_error(where + ": " + tools::StatusText(s));
}

// About kTarget equal-distance surface points of a decoded theta (camera frame, mm).
std::vector<geometry::Vec3> SurfacePointsMm(const float theta[kThetaSize]) {
  constexpr int kTarget = 1200;
  geometry::Superquadric sq;
  Check(geometry::superquadric_from_theta(theta, &sq), "parity: chamfer theta");
  const geometry::Vec3 s = sq.scale;
  const float box_area = 8.0f * (s.x * s.y + s.y * s.z + s.z * s.x);  // bounding box of the object frame
  float step = std::sqrt(box_area / kTarget);
  std::vector<geometry::Vec3> points(4 * kTarget);
  for (;;) {
    int count = 0;
    const Status st = geometry::sample_surface_equal_distance(sq, step, points.data(), static_cast<int>(points.size()), &count);
    if (st.ok()) {
      points.resize(static_cast<size_t>(count));
      break;
    }
    if (st.code != StatusCode::kBufferTooSmall) Check(st, "parity: chamfer sampling");
    step *= 1.5f;
  }
  for (geometry::Vec3& p : points) p = {1000.0f * p.x, 1000.0f * p.y, 1000.0f * p.z};
  return points;
}

double MeanNearest(const std::vector<geometry::Vec3>& from, const std::vector<geometry::Vec3>& to) {
  double sum = 0;
  for (const geometry::Vec3& p : from) {
    float best = std::numeric_limits<float>::infinity();
    for (const geometry::Vec3& q : to) {
      const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    sum += std::sqrt(double{best});
  }
  return from.empty() ? 0.0 : sum / static_cast<double>(from.size());
}

double JointDistanceMm(const float* a, const float* b) {
  const double dx = double{a[0]} - b[0], dy = double{a[1]} - b[1], dz = double{a[2]} - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

double ChamferMm(const float theta_a[11], const float theta_b[11]) {
  const std::vector<geometry::Vec3> a = SurfacePointsMm(theta_a), b = SurfacePointsMm(theta_b);
  return 0.5 * (MeanNearest(a, b) + MeanNearest(b, a));
}

ParityReport RunParity(const std::string& model, const codegen::Graph& graph, const Plan& plan,
                       const std::vector<Clip>& clips, bool float_features) {
  ParityReport report;
  report.model = model;
  const ModelConfig& c = plan.config;
  if (graph.frames != c.frames || graph.d_model != c.d_model)
    throw std::runtime_error("parity: float graph (T " + std::to_string(graph.frames) + ", d " +
                             std::to_string(graph.d_model) + ") does not match the package");
  codegen::FloatExecutor exec(graph);
  AlignedArena arena(plan.arena_bytes);
  Runtime rt;
  Check(rt.Init(plan, arena.data, plan.arena_bytes), "parity: runtime init");
  Taps taps;
  rt.set_observer({Observe, &taps});

  const int64_t frame_bytes = int64_t{c.image_height} * c.image_width * 3;
  const int kJointFloats = geometry::kHands * geometry::kHandKeypoints * 3;
  std::vector<float> hand(static_cast<size_t>(c.frames) * 2 * kHandParamsPerHand);
  std::vector<float> joints(static_cast<size_t>(c.frames) * kJointFloats);
  std::set<std::string> unmatched;
  EndToEnd& e = report.e2e;
  TaskMetrics& task = report.task;
  double joint_error_sum = 0;
  double label_joint_sum[2] = {0, 0};  // float, int8
  int64_t label_joints = 0;

  task.by_noun.resize(static_cast<size_t>(c.nouns));
  for (const Clip& clip : clips) {
    if (clip.height != c.image_height || clip.width != c.image_width || clip.frames != c.frames)
      throw std::runtime_error("parity: clip " + clip.name + " does not match the model's T and image size");
    report.clip_names.push_back(clip.name);
    std::vector<float> features(static_cast<size_t>(c.frames) * c.d_model, 0.0f);  // padding: real 0
    // The package's feature type: int8, or int16 (16x8 backbone, zero point 0).
    const bool wide_features = rt.feature_dtype() == DType::kInt16;
    std::vector<int8_t> qfeatures(wide_features ? 0 : static_cast<size_t>(c.frames) * c.d_model, 0);
    std::vector<int16_t> qfeatures16(wide_features ? static_cast<size_t>(c.frames) * c.d_model : 0, 0);
    for (int32_t f = 0; f < clip.valid; ++f) {
      TensorValues floats;
      const std::vector<float> feat = exec.RunFrame(clip.frame(f), static_cast<size_t>(frame_bytes),
                                                    [&](const codegen::TensorInfo& info, const float* data) {
                                                      floats[info.name].assign(data, data + info.elements());
                                                    });
      std::copy(feat.begin(), feat.end(), features.begin() + static_cast<ptrdiff_t>(f) * c.d_model);
      taps.values.clear();
      const ImageView image{clip.frame(f), c.image_width, c.image_height, int64_t{c.image_width} * 3, PixelFormat::kRGB8};
      const ptrdiff_t row = static_cast<ptrdiff_t>(f) * c.d_model;
      Check(wide_features ? rt.run_frame(image, qfeatures16.data() + row) : rt.run_frame(image, qfeatures.data() + row),
            "parity: run_frame " + clip.name);
      Compare(floats, taps, &report.frame_tensors, &unmatched);
    }

    if (float_features)
      for (size_t i = 0; i < static_cast<size_t>(clip.valid) * c.d_model; ++i) {
        const QuantParams& q = plan.tensors[plan.clip_input].q;
        if (wide_features)
          qfeatures16[i] = static_cast<int16_t>(std::clamp(std::lround(features[i] / q.scale), -32767L, 32767L));
        else
          qfeatures[i] = codegen::QuantizeValue(features[i], q);
      }
    const codegen::TensorMap temporal = exec.RunTemporal(features, clip.valid);
    taps.values.clear();
    Result r;
    r.hand_params = hand.data();
    r.hand_params_capacity = static_cast<int64_t>(hand.size());
    r.joints = joints.data();
    r.joints_capacity = static_cast<int64_t>(joints.size());
    Check(wide_features ? rt.infer_clip(qfeatures16.data(), clip.valid, &r) : rt.infer_clip(qfeatures.data(), clip.valid, &r),
          "parity: infer " + clip.name);
    Compare(temporal, taps, &report.clip_tensors, &unmatched);

    const float* q_logits[3] = {r.action_logits, r.verb_logits, r.noun_logits};
    const int32_t q_top[3] = {r.action, r.verb, r.noun};
    const char* heads[3] = {"action_logits", "verb_logits", "noun_logits"};
    for (int h = 0; h < 3; ++h) {
      const std::vector<float>& fl = Need(temporal, heads[h]);
      const double cos = Cosine(fl.data(), q_logits[h], static_cast<int>(fl.size()));
      e.logit_cosine_min[h] = std::min(e.logit_cosine_min[h], cos);
      e.logit_cosine_mean[h] += cos;
      const int32_t f_top = ArgMaxOf(fl);
      if (f_top == q_top[h]) {
        ++e.top1_agree[h];
        continue;
      }
      Disagreement d;
      d.clip = clip.name;
      d.float_top1 = f_top;
      d.int8_top1 = q_top[h];
      float runner_up = -std::numeric_limits<float>::infinity();
      for (size_t i = 0; i < fl.size(); ++i) {
        if (static_cast<int32_t>(i) != f_top) runner_up = std::max(runner_up, fl[i]);
        d.logit_error_max = std::max(d.logit_error_max, std::fabs(double{fl[i]} - q_logits[h][i]));
      }
      d.float_margin = double{fl[static_cast<size_t>(f_top)]} - runner_up;
      e.disagreements[static_cast<size_t>(h)].push_back(d);
    }
    const std::vector<float>& theta = Need(temporal, "theta");
    for (int i = 0; i < kThetaSize; ++i) {
      const double err = std::fabs(double{theta[static_cast<size_t>(i)]} - r.theta[i]);
      e.theta_abs_error_max[i] = std::max(e.theta_abs_error_max[i], err);
      e.theta_abs_error_mean[i] += err;
    }
    const ClipLabels* labels = clip.labels ? &*clip.labels : nullptr;
    if (labels != nullptr) {
      const std::array<int32_t, 3> truth = {labels->action, labels->verb, labels->noun};
      if (labels->noun < 0 || labels->noun >= c.nouns)
        throw std::runtime_error("parity: clip " + clip.name + " has noun label " + std::to_string(labels->noun) +
                                 ", the model has " + std::to_string(c.nouns) + " nouns");
      NounTask& group = task.by_noun[static_cast<size_t>(labels->noun)];
      ++group.clips;
      bool agree = true;
      for (int h = 0; h < 3; ++h) {
        const int32_t f_top = ArgMaxOf(Need(temporal, heads[h]));
        const int f_correct = f_top == truth[h] ? 1 : 0, q_correct = q_top[h] == truth[h] ? 1 : 0;
        task.float_ref.top1_correct[h] += f_correct;
        task.int8.top1_correct[h] += q_correct;
        group.float_correct[static_cast<size_t>(h)] += f_correct;
        group.int8_correct[static_cast<size_t>(h)] += q_correct;
        agree = agree && f_top == q_top[h];
      }
      task.all_heads_agree += agree ? 1 : 0;
      double l1_f = 0, l1_q = 0;
      for (int i = 0; i < kThetaSize; ++i) {
        l1_f += std::fabs(double{theta[static_cast<size_t>(i)]} - labels->theta[static_cast<size_t>(i)]);
        l1_q += std::fabs(double{r.theta[i]} - labels->theta[static_cast<size_t>(i)]);
      }
      task.float_ref.theta_l1 += l1_f / kThetaSize;
      task.int8.theta_l1 += l1_q / kThetaSize;
      task.float_ref.chamfer_mm += ChamferMm(theta.data(), labels->theta.data());
      task.int8.chamfer_mm += ChamferMm(r.theta, labels->theta.data());
      task.chamfer_float_int8_mm += ChamferMm(theta.data(), r.theta);
      ++task.clips;
    }
    const std::vector<float>& fhand = Need(temporal, "hand_params");
    for (int32_t f = 0; f < clip.valid; ++f) {
      float params[2][geometry::kHandParams];
      std::copy_n(fhand.data() + static_cast<size_t>(f) * 2 * geometry::kHandParams, 2 * geometry::kHandParams, &params[0][0]);
      float fk[2][geometry::kHandKeypoints][3];
      Check(geometry::hands_forward_kinematics(plan.hand_model, params, fk), "parity: float FK");
      const float* qj = joints.data() + static_cast<size_t>(f) * kJointFloats;
      for (int k = 0; k < 2 * geometry::kHandKeypoints; ++k) {
        const float* a = &fk[0][0][0] + 3 * k;
        const double dist = JointDistanceMm(a, qj + 3 * k);
        joint_error_sum += dist;
        e.joint_error_mm_max = std::max(e.joint_error_mm_max, dist);
        ++e.joints_compared;
        if (labels != nullptr) {
          const float* truth = labels->joints.data() + static_cast<size_t>(f) * kJointFloats + 3 * k;
          label_joint_sum[0] += JointDistanceMm(a, truth);
          label_joint_sum[1] += JointDistanceMm(qj + 3 * k, truth);
          ++label_joints;
        }
      }
    }
    ++e.clips;
  }
  if (e.clips > 0) {
    for (int h = 0; h < 3; ++h) e.logit_cosine_mean[h] /= e.clips;
    for (int i = 0; i < kThetaSize; ++i) e.theta_abs_error_mean[i] /= e.clips;
  }
  if (e.joints_compared > 0) e.joint_error_mm_mean = joint_error_sum / static_cast<double>(e.joints_compared);
  if (task.clips > 0) {
    for (TaskSide* side : {&task.float_ref, &task.int8}) {
      side->theta_l1 /= task.clips;
      side->chamfer_mm /= task.clips;
    }
    task.chamfer_float_int8_mm /= task.clips;
  }
  if (label_joints > 0) {
    task.float_ref.mepe_mm = label_joint_sum[0] / static_cast<double>(label_joints);
    task.int8.mepe_mm = label_joint_sum[1] / static_cast<double>(label_joints);
  }
  report.unmatched.assign(unmatched.begin(), unmatched.end());
  return report;
}

}  // namespace sqhoi::tools
