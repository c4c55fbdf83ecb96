#include "runtime/postprocess.hpp"

#include "runtime/op_runner.hpp"
#include "runtime/geometry/hand_model.hpp"
#include "runtime/geometry/superquadric.hpp"

namespace sqhoi {

void Dequantize(const int8_t* q, int64_t n, const QuantParams& params, float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = params.scale * static_cast<float>(q[i] - params.zero_point);
}

void Dequantize(const int16_t* q, int64_t n, const QuantParams& params, float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = params.scale * static_cast<float>(q[i] - params.zero_point);
}

bool DequantizeTensor(const Plan& p, const uint8_t* arena, int16_t index, float* out) {
  const TensorDesc& t = p.tensors[index];
  const uint8_t* bytes = TensorBytes(p, arena, index);
  if (t.dtype == DType::kInt8) {
    Dequantize(reinterpret_cast<const int8_t*>(bytes), t.shape.elements(), t.q, out);
    return true;
  }
  if (t.dtype == DType::kInt16) {
    Dequantize(reinterpret_cast<const int16_t*>(bytes), t.shape.elements(), t.q, out);
    return true;
  }
  return false;
}

int32_t ArgMax(const float* values, int32_t n) {
  int32_t best = n > 0 ? 0 : -1;
  for (int32_t i = 1; i < n; ++i)
    if (values[i] > values[best]) best = i;
  return best;
}

Status WriteResult(const Plan& p, const uint8_t* arena, int32_t valid, Result* r) {
  const ModelConfig& c = p.config;
  r->frames = valid;
  r->actions = c.actions;
  r->verbs = c.verbs;
  r->nouns = c.nouns;
  DequantizeTensor(p, arena, p.action_logits, r->action_logits);  // dtypes checked by ValidatePlan
  DequantizeTensor(p, arena, p.verb_logits, r->verb_logits);
  DequantizeTensor(p, arena, p.noun_logits, r->noun_logits);
  r->action = ArgMax(r->action_logits, c.actions);
  r->verb = ArgMax(r->verb_logits, c.verbs);
  r->noun = ArgMax(r->noun_logits, c.nouns);
  DequantizeTensor(p, arena, p.theta_raw, r->theta_raw);
  SQHOI_RETURN_IF_ERROR(geometry::decode_theta_raw(r->theta_raw, r->theta));
  geometry::Superquadric object;
  r->has_geometry = geometry::superquadric_from_theta(r->theta, &object).ok();

  const bool want_joints = r->joints != nullptr || (r->hand_object != nullptr && r->has_geometry);
  if (r->hand_params == nullptr && !want_joints) return Status::Ok();
  // int8, or int16 when codegen widened the hand head (metres next to radians).
  const TensorDesc& hp = p.tensors[p.hand_params];
  const uint8_t* bytes = TensorBytes(p, arena, p.hand_params);
  constexpr int kPerFrame = geometry::kHands * geometry::kHandParams;
  const auto dequantize = [&](int64_t first, int64_t n, float* out) {
    if (hp.dtype == DType::kInt16)
      Dequantize(reinterpret_cast<const int16_t*>(bytes) + first, n, hp.q, out);
    else
      Dequantize(reinterpret_cast<const int8_t*>(bytes) + first, n, hp.q, out);
  };
  if (r->hand_params != nullptr) dequantize(0, hp.shape.elements(), r->hand_params);
  if (!want_joints) return Status::Ok();
  for (int32_t f = 0; f < valid; ++f) {  // padded frames have no hands
    float params[geometry::kHands][geometry::kHandParams];
    dequantize(int64_t{f} * kPerFrame, kPerFrame, &params[0][0]);
    float keypoints[geometry::kHands][geometry::kHandKeypoints][3];
    SQHOI_RETURN_IF_ERROR(geometry::hands_forward_kinematics(p.hand_model, params, keypoints));
    if (r->joints != nullptr) {
      float* out = r->joints + int64_t{f} * geometry::kHands * geometry::kHandKeypoints * 3;
      for (int i = 0; i < geometry::kHands * geometry::kHandKeypoints * 3; ++i) out[i] = (&keypoints[0][0][0])[i];
    }
    if (r->hand_object != nullptr && r->has_geometry)
      SQHOI_RETURN_IF_ERROR(geometry::measure_hand_object(object, keypoints, r->hand_object_options, &r->hand_object[f]));
  }
  return Status::Ok();
}

}  // namespace sqhoi
