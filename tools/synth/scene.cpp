// Scene sampling, verb motions, hand poses and per-frame rendering of a clip.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "runtime/geometry/mesh.hpp"
#include "sqhoi_generated/hand_model_data.hpp"
#include "tools/synth/families.hpp"
#include "tools/synth/raster.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::synth {

namespace {

using geometry::kHandModel;
constexpr int kSupersample = 2;
constexpr int kMeshRows = 40, kMeshCols = 48;
constexpr float kPi = 3.14159265358979f;

// Verb motions (docs/synthetic.md); config verbs map to these by name.
enum class Motion { kGrab, kPlace, kOpen, kClose, kPour, kTakeOut, kPutIn, kApply, kRead, kSpray, kSqueeze };
Motion MotionForVerb(const std::string& verb, int index) {
  static const char* names[] = {"grab", "place", "open", "close", "pour", "take out", "put in", "apply", "read", "spray", "squeeze"};
  for (int i = 0; i < 11; ++i)
    if (verb == names[i]) return static_cast<Motion>(i);
  return static_cast<Motion>(index % 11);
}

// Where a hand is: posture relative to the object or the camera.
enum class HandMode { kRest, kSideGrasp, kTopGrasp, kPalmUp };

struct HandKey {
  HandMode mode = HandMode::kRest;
  float close = 0.3f;        // finger closure 0 (flat) .. 1 (fist)
  float index_extra = 0.0f;  // extra index flexion (spray trigger)
  float twist = 0.0f;        // top grasp: rotation about the vertical (rad)
  Vec3 offset;               // added to the wrist (world, m)
};

struct Key {
  Mat3 obj_motion;  // object rotation about its centre (world)
  Vec3 obj_offset;  // object centre displacement (world, m)
  HandKey hand[2];  // left, right
};

struct Texture {
  int pattern = 0;  // 0 plain, 1 bands, 2 stripes, 3 checker, 4 blotches
  Vec3 c1, c2;
  float freq = 4.0f, phase = 0.0f, band_lo = 0.3f, band_hi = 0.7f;
  Vec3 operator()(float u, float v) const {
    switch (pattern) {
      case 1: return (v > band_lo && v < band_hi) ? c2 : c1;
      case 2: return sinf(2 * kPi * (freq * u + phase)) > 0 ? c1 : c2;
      case 3: return ((static_cast<int>(floorf(freq * u + phase)) + static_cast<int>(floorf(freq * v))) & 1) ? c1 : c2;
      case 4: {
        const float b = sinf(7.1f * u * freq + phase) * sinf(5.3f * v * freq + 2 * phase);
        return b > 0.3f ? c2 : c1;
      }
      default: return c1;
    }
  }
};

struct Clutter {
  geometry::Superquadric sq;  // world frame, metres
  Texture texture;
};

Vec3 RandomColour(Rng& rng) {
  // HSV with moderate saturation so colour never separates nouns on its own.
  const float h = static_cast<float>(rng.uniform(0, 6)), s = static_cast<float>(rng.uniform(0.1, 0.9)),
              v = static_cast<float>(rng.uniform(0.25, 0.95));
  const int i = static_cast<int>(h) % 6;
  const float f = h - floorf(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

Texture RandomTexture(Rng& rng) {
  Texture t;
  t.pattern = rng.below(5);
  t.c1 = RandomColour(rng);
  t.c2 = RandomColour(rng);
  t.freq = static_cast<float>(rng.uniform(2, 8));
  t.phase = static_cast<float>(rng.uniform(0, 1));
  t.band_lo = static_cast<float>(rng.uniform(0.2, 0.45));
  t.band_hi = t.band_lo + static_cast<float>(rng.uniform(0.15, 0.4));
  return t;
}

float Pick(Rng& rng, Range r) { return static_cast<float>(rng.uniform(r.lo, r.hi)); }

geometry::Superquadric SampleShape(Rng& rng, const ShapeFamily& f) {
  geometry::Superquadric sq;
  sq.e1 = Pick(rng, f.e1);
  sq.e2 = Pick(rng, f.e2);
  sq.scale.x = Pick(rng, f.ax);
  sq.scale.y = f.round ? sq.scale.x * static_cast<float>(rng.uniform(0.95, 1.05)) : Pick(rng, f.ay);
  sq.scale.z = Pick(rng, f.az);
  return sq;
}

// Object axes in the world at rest: z up (-y) or, for books, towards the camera.
Mat3 BaseRotation(Rng& rng, const ShapeFamily& f) {
  const Mat3 upright = f.faces_camera ? from_columns({1, 0, 0}, {0, -1, 0}, {0, 0, -1})
                                      : from_columns({1, 0, 0}, {0, 0, 1}, {0, -1, 0});
  const float yaw = static_cast<float>(rng.uniform(-0.7, 0.7));
  const float tilt_x = static_cast<float>(rng.uniform(-0.15, 0.15)), tilt_z = static_cast<float>(rng.uniform(-0.15, 0.15));
  return rot_y(yaw) * rot_x(tilt_x) * rot_z(tilt_z) * upright;
}

// Right-hand finger pose (MANO joints 1..15, axis-angle in the template frame) for a closure.
struct FingerAxes {
  Vec3 flex[geometry::kHandJoints];  // unit flexion axis per joint (b x palm normal)
};
FingerAxes ComputeFingerAxes() {
  FingerAxes axes;
  const auto& m = kHandModel;
  for (int j = 1; j < geometry::kHandJoints; ++j) {
    Vec3 child{};
    bool found = false;
    for (int c = 1; c < geometry::kHandJoints && !found; ++c)
      if (m.parents[c] == j) child = {m.rest_joints[c][0], m.rest_joints[c][1], m.rest_joints[c][2]}, found = true;
    for (int t = 0; t < geometry::kHandTips && !found; ++t)
      if (m.tip_parents[t] == j) child = {m.rest_tips[t][0], m.rest_tips[t][1], m.rest_tips[t][2]}, found = true;
    const Vec3 bone = child - Vec3{m.rest_joints[j][0], m.rest_joints[j][1], m.rest_joints[j][2]};
    axes.flex[j] = normalized(geometry::cross(bone, {0, -1, 0}));  // rotating about it bends towards the palm
  }
  return axes;
}

struct HandStyle {
  float shape[geometry::kHandShapeCoeffs];
  float finger_bias[5];  // per-finger closure offsets (thumb, index, middle, ring, pinky)
  float spread;          // abduction scale
  Vec3 albedo;
  float radius_scale;
};

// MANO finger of a joint: 0 thumb, 1 index, 2 middle, 3 ring, 4 pinky; position 0..2 along it.
void FingerOf(int joint, int* finger, int* position) {
  static const int fingers[16] = {-1, 1, 1, 1, 2, 2, 2, 4, 4, 4, 3, 3, 3, 0, 0, 0};
  *finger = fingers[joint];
  *position = (joint - 1) % 3;
}

void FingerPose(const FingerAxes& axes, const HandStyle& style, float close, float index_extra,
                float pose[geometry::kHandJoints][3]) {
  static const float gain[3] = {1.2f, 1.45f, 0.9f};        // MCP, PIP, DIP (rad at closure 1)
  static const float spread[5] = {0.0f, -0.12f, 0.0f, 0.1f, 0.2f};  // about the dorsal axis
  for (int j = 1; j < geometry::kHandJoints; ++j) {
    int finger = 0, pos = 0;
    FingerOf(j, &finger, &pos);
    float c = clamp01(close + style.finger_bias[finger]);
    if (finger == 1) c = clamp01(c + index_extra);
    Vec3 aa = (c * gain[pos] * (finger == 0 ? 0.6f : 1.0f)) * axes.flex[j];
    if (pos == 0 && finger > 0) aa = aa + Vec3{0, spread[finger] * style.spread * (1.0f - c), 0};
    if (finger == 0 && pos == 0) aa = aa + Vec3{-0.8f * c - 0.2f, 0, 0};  // thumb opposition about the finger axis
    pose[j][0] = aa.x, pose[j][1] = aa.y, pose[j][2] = aa.z;
  }
  pose[0][0] = pose[0][1] = pose[0][2] = 0.0f;
}

// Global hand rotation from finger direction f and dorsal direction d (world):
// right maps template x -> f, y -> d; left (mirrored template) maps -x -> f, y -> d.
Mat3 HandFrame(int hand, Vec3 f, Vec3 d) {
  f = normalized(f);
  d = normalized(d - geometry::dot(d, f) * f);
  if (hand == 1) return from_columns(f, d, geometry::cross(f, d));
  const Vec3 mf = -1.0f * f;
  return from_columns(mf, d, geometry::cross(mf, d));
}

constexpr int kBones[][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {0, 5}, {5, 6}, {6, 7}, {7, 8}, {0, 9}, {9, 10}, {10, 11},
                             {11, 12}, {0, 13}, {13, 14}, {14, 15}, {15, 16}, {0, 17}, {17, 18}, {18, 19}, {19, 20},
                             {5, 9}, {9, 13}, {13, 17}, {1, 5}, {0, 7}, {0, 11}, {0, 15}};
// Capsule radius (mm) per bone: palm bones thick, fingers taper.
float BoneRadius(int b) {
  if (b >= 20) return 10.0f;
  const int pos = b % 4;  // 0 palm ray / metacarpal, 1..3 phalanges
  static const float r[4] = {11.0f, 8.5f, 7.5f, 6.5f};
  return r[pos];
}

}  // namespace

struct ClipStream::Scene {
  SynthConfig config;
  ClipInfo info;
  Motion motion;
  int size = 0, ss = 0;
  float focal = 0;
  // Object.
  geometry::Superquadric shape;  // scale/exponents only
  Mat3 base;
  Vec3 centre;  // world, rest
  Texture texture;
  float half_x = 0, half_y = 0;  // object extents in the world at rest
  // Hands.
  HandStyle style[2];
  FingerAxes axes;
  Vec3 rest_wrist[2];
  Vec3 rest_f[2], rest_d[2];
  float grasp_jitter[2][3];
  // Timing of the verb.
  float t_start = 0, t_end = 1, amplitude = 1, cycles = 2, phase = 0;
  int sign = 1;
  // Camera motion (per-frame head rotation and translation).
  float cam_drift[3], cam_jitter[3], cam_freq[3], cam_phase[3];
  Vec3 cam_shift;
  // Appearance.
  std::vector<Clutter> clutter;
  cv::Mat background;  // CV_8UC3 RGB, (ss + 2 margin)^2
  int margin = 0;
  Light light;
  float noise_sigma = 3;
  float gain = 1, flicker = 0;
  uint64_t frame_seed = 0;
  std::vector<Vec3> mesh_vertices, mesh_normals;
  std::vector<uint32_t> mesh_indices;

  Key Animate(float s) const;
  void HandWorld(int hand, const HandKey& k, const Key& key, Mat3* rot, Vec3* wrist) const;
  void Render(int index, Frame* frame, RenderAux* aux);
  void DrawSuperquadric(Raster& r, const geometry::Superquadric& sq_cam, const Texture& tex, uint8_t id);
};

namespace {

void BuildBackground(Rng& rng, int side, cv::Mat* out) {
  cv::Mat img(side, side, CV_8UC3);
  const Vec3 wall = RandomColour(rng), table = RandomColour(rng), wall2 = RandomColour(rng);
  const int horizon = static_cast<int>(side * rng.uniform(0.2, 0.55));
  const int pattern = rng.below(3);
  const float freq = static_cast<float>(rng.uniform(3, 14));
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      Vec3 c;
      if (y < horizon) {
        const float a = static_cast<float>(y) / horizon;
        c = (1 - a) * wall + a * wall2;
      } else {
        const float u = static_cast<float>(x) / side, v = static_cast<float>(y - horizon) / side;
        float k = 1.0f;
        if (pattern == 1) k = 0.85f + 0.15f * sinf(2 * kPi * freq * (u + 0.3f * v));       // wood-like stripes
        if (pattern == 2) k = (((int)(u * freq) + (int)(v * freq)) & 1) ? 1.0f : 0.8f;  // tiles
        c = (0.6f + 0.4f * v) * k * table;
      }
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(255 * clamp01(c.x)), static_cast<uint8_t>(255 * clamp01(c.y)),
                                          static_cast<uint8_t>(255 * clamp01(c.z)));
    }
  }
  // Flat clutter on wall and table (papers, shelves, stains).
  const int blobs = 3 + rng.below(7);
  for (int i = 0; i < blobs; ++i) {
    const Vec3 c = RandomColour(rng);
    const cv::Scalar colour(255 * c.x, 255 * c.y, 255 * c.z);
    const cv::Point centre(rng.below(side), rng.below(side));
    const cv::Size axes(side / 30 + rng.below(side / 6), side / 30 + rng.below(side / 6));
    if (rng.below(2))
      cv::ellipse(img, centre, axes, rng.uniform(0, 180), 0, 360, colour, cv::FILLED, cv::LINE_8);
    else
      cv::rectangle(img, centre - cv::Point(axes.width, axes.height), centre + cv::Point(axes.width, axes.height), colour,
                    cv::FILLED, cv::LINE_8);
  }
  *out = img;
}

}  // namespace

Key ClipStream::Scene::Animate(float s) const {
  Key k;
  const float u = ramp(s, t_start, t_end);
  const float a = amplitude;
  auto osc = [&](float cyc) { return 0.5f - 0.5f * cosf(2 * kPi * cyc * ramp(s, t_start * 0.5f, 1.0f) + 0 * phase); };
  HandKey& L = k.hand[0];
  HandKey& R = k.hand[1];
  L.mode = HandMode::kRest;
  L.close = 0.3f;
  R.mode = HandMode::kSideGrasp;
  R.close = 0.65f;
  const Vec3 away = normalized({0.6f, 0.5f, -0.6f});  // right hand comes from right, below, near
  switch (motion) {
    case Motion::kGrab:
      R.offset = ((1 - u) * 0.11f * a) * away;
      R.close = 0.15f + 0.5f * ramp(u, 0.6f, 1.0f);
      break;
    case Motion::kPlace: {
      const float down = ramp(s, t_start, t_start + 0.55f * (t_end - t_start));
      const float release = ramp(s, t_start + 0.55f * (t_end - t_start), t_end);
      k.obj_offset = {0, -0.06f * a * (1 - down), 0};
      R.close = 0.65f - 0.5f * release;
      R.offset = (0.09f * a * ramp(release, 0.4f, 1.0f)) * away;
      break;
    }
    case Motion::kOpen:
    case Motion::kClose: {
      // Open: twist counter-clockwise (seen from above), then lift; close: lower, then twist back.
      L.mode = HandMode::kSideGrasp;
      L.close = 0.65f;
      R.mode = HandMode::kTopGrasp;
      R.close = 0.55f;
      const float turn = 1.8f * a;
      if (motion == Motion::kOpen) {
        R.twist = -turn * ramp(u, 0.0f, 0.75f);
        R.offset = {0, -0.05f * ramp(u, 0.75f, 1.0f), 0};
      } else {
        R.twist = -turn + turn * ramp(u, 0.25f, 1.0f);
        R.offset = {0, -0.05f * (1 - ramp(u, 0.0f, 0.25f)), 0};
      }
      break;
    }
    case Motion::kPour:
      k.obj_motion = rot_z(-sign * 1.7f * a * u);
      k.obj_offset = {0.02f * sign * u, -0.04f * u, 0};
      break;
    case Motion::kTakeOut:
    case Motion::kPutIn: {
      const float w = motion == Motion::kTakeOut ? 1 - u : u;  // 1 = inside the container
      k.obj_offset = {0, 0.09f * w, 0.04f * w};
      break;
    }
    case Motion::kApply:
      L.mode = HandMode::kPalmUp;
      L.close = 0.15f;
      k.obj_motion = rot_z(-2.3f);
      k.obj_offset = {-0.03f, 0.03f * a * osc(cycles) - 0.01f, 0.0f};
      R.close = 0.7f + 0.1f * osc(cycles);
      break;
    case Motion::kRead:
      L.mode = HandMode::kSideGrasp;
      L.close = 0.6f;
      k.obj_motion = rot_y(0.2f * sinf(2 * kPi * s + phase)) * rot_x(0.9f * a * (1 - u));
      break;
    case Motion::kSpray:
      R.index_extra = 0.55f * osc(cycles + 1);
      k.obj_offset = {0, -0.015f * u, 0.02f * u};
      break;
    case Motion::kSqueeze:
      R.close = 0.5f + 0.4f * osc(cycles);
      break;
  }
  return k;
}

void ClipStream::Scene::HandWorld(int hand, const HandKey& k, const Key& key, Mat3* rot, Vec3* wrist) const {
  const float side = hand == 1 ? 1.0f : -1.0f;
  const float* j = grasp_jitter[hand];
  const Mat3 jitter = rot_x(j[0]) * rot_y(j[1]) * rot_z(j[2]);
  Vec3 f, d, palm;
  const float palm_to_wrist = 0.05f;
  switch (k.mode) {
    case HandMode::kRest:
      *rot = HandFrame(hand, rest_f[hand], rest_d[hand]);
      *wrist = rest_wrist[hand] + k.offset;
      return;
    case HandMode::kSideGrasp: {
      // Palm against the object's side, fingers forward and up; rotates with the object.
      f = jitter * normalized({0, -0.35f, 1});
      d = jitter * Vec3{side, 0, 0};
      palm = Vec3{side * (half_x + 0.014f), 0.01f, 0};
      const Vec3 w = palm - palm_to_wrist * normalized(f - geometry::dot(f, d) * d);
      *rot = key.obj_motion * HandFrame(hand, f, d);
      *wrist = centre + key.obj_offset + key.obj_motion * w + k.offset;
      return;
    }
    case HandMode::kTopGrasp: {
      // Palm on the top, fingers forward; twists about the vertical through the centre.
      const Mat3 twist = rot_y(k.twist);
      f = twist * (jitter * normalized({0.1f, 0.0f, 1}));
      d = {0, -1, 0};
      palm = twist * Vec3{0, -(half_y + 0.014f), 0};
      *rot = HandFrame(hand, f, d);
      *wrist = centre + key.obj_offset + palm - palm_to_wrist * f + k.offset;
      return;
    }
    case HandMode::kPalmUp: {
      f = jitter * normalized({0.4f, 0, 1});
      d = {0, 1, 0};
      palm = centre + Vec3{-0.03f, half_y + 0.05f, 0};
      *rot = HandFrame(hand, f, d);
      *wrist = palm - palm_to_wrist * normalized(f) + k.offset;
      return;
    }
  }
}

void ClipStream::Scene::DrawSuperquadric(Raster& r, const geometry::Superquadric& sq, const Texture& tex, uint8_t id) {
  geometry::MeshBuffers mb;
  mesh_vertices.resize(geometry::mesh_vertex_count(kMeshRows, kMeshCols));
  mesh_normals.resize(mesh_vertices.size());
  mesh_indices.resize(geometry::mesh_index_count(kMeshRows, kMeshCols));
  mb.vertices = mesh_vertices.data();
  mb.normals = mesh_normals.data();
  mb.indices = mesh_indices.data();
  mb.vertex_capacity = static_cast<int>(mesh_vertices.size());
  mb.index_capacity = static_cast<int>(mesh_indices.size());
  const Status st = geometry::superquadric_mesh(sq, kMeshRows, kMeshCols, mb);
  if (!st.ok()) throw std::runtime_error(std::string("synth: superquadric mesh: ") + st.message);
  const Raster::Albedo albedo = [&tex](float u, float v) { return tex(u, v); };
  for (size_t t = 0; t + 2 < mesh_indices.size(); t += 3) {
    Vec3 p[3], n[3];
    float uv[3][2];
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = mesh_indices[t + k];
      p[k] = mesh_vertices[i];
      n[k] = mesh_normals[i];
      uv[k][0] = static_cast<float>(i % kMeshCols) / kMeshCols;
      uv[k][1] = static_cast<float>(i / kMeshCols) / (kMeshRows - 1);
    }
    // Seam: the longitude wraps from the last column to 0; keep u continuous.
    for (int k = 0; k < 3; ++k)
      if (uv[k][0] < 0.25f && (uv[0][0] > 0.75f || uv[1][0] > 0.75f || uv[2][0] > 0.75f)) uv[k][0] += 1.0f;
    r.triangle(p, n, uv, albedo, light, id);
  }
}

void ClipStream::Scene::Render(int index, Frame* frame, RenderAux* aux) {
  const int T = config.frames;
  const float s = T > 1 ? static_cast<float>(index) / (T - 1) : 0.0f;
  Rng rng(SplitMix64(frame_seed ^ static_cast<uint64_t>(index)));

  // Camera k: p_cam = Rc^T (p_world - c); frame 0 is the world.
  float ang[3];
  for (int a = 0; a < 3; ++a)
    ang[a] = cam_drift[a] * s + cam_jitter[a] * (sinf(cam_freq[a] * s + cam_phase[a]) - sinf(cam_phase[a]));
  const Mat3 rc = rot_y(ang[0]) * rot_x(ang[1]) * rot_z(ang[2]);
  const Mat3 rct = transpose(rc);
  const Vec3 cpos = s * cam_shift;
  auto to_cam = [&](Vec3 p) { return rct * (p - cpos); };

  const Key key = Animate(s);
  Raster raster(ss, focal * kSupersample, ss * 0.5f, ss * 0.5f);

  // Background crop follows the head rotation (distant scene).
  const int dx = std::clamp(static_cast<int>(lroundf(raster.focal() * ang[0])), -margin, margin);
  const int dy = std::clamp(static_cast<int>(lroundf(-raster.focal() * ang[1])), -margin, margin);
  std::vector<float> bg(static_cast<size_t>(ss) * ss * 3);
  for (int y = 0; y < ss; ++y) {
    const cv::Vec3b* row = background.ptr<cv::Vec3b>(y + margin + dy);
    for (int x = 0; x < ss; ++x)
      for (int c = 0; c < 3; ++c) bg[(static_cast<size_t>(y) * ss + x) * 3 + c] = row[x + margin + dx][c] * (1.0f / 255.0f);
  }
  raster.clear(bg);
  Light lit = light;
  lit.direction = normalized(rct * light.direction);

  // Clutter, then the object (z-buffer orders everything).
  for (const Clutter& c : clutter) {
    geometry::Superquadric sq = c.sq;
    sq.rotation = rct * c.sq.rotation;
    sq.translation = to_cam(c.sq.translation);
    DrawSuperquadric(raster, sq, c.texture, kIdClutter);
  }
  geometry::Superquadric obj = shape;
  obj.rotation = rct * (key.obj_motion * base);
  obj.translation = to_cam(centre + key.obj_offset);
  DrawSuperquadric(raster, obj, texture, kIdObject);

  // Hands: labels in this camera frame, then capsules along the bones.
  FrameLabels& lab = frame->labels;
  for (int h = 0; h < 2; ++h) {
    Mat3 g;
    Vec3 wrist;
    HandWorld(h, key.hand[h], key, &g, &wrist);
    // Small tremor so hands are never perfectly still.
    wrist = wrist + Vec3{0.003f * static_cast<float>(rng.normal()), 0.003f * static_cast<float>(rng.normal()),
                         0.003f * static_cast<float>(rng.normal())};
    float pose[geometry::kHandJoints][3];
    FingerPose(axes, style[h], key.hand[h].close, key.hand[h].index_extra, pose);
    if (h == 0)  // left label = mirrored right-hand pose (naming.md: FK mirrors (x, -y, -z))
      for (int j = 1; j < geometry::kHandJoints; ++j) pose[j][1] = -pose[j][1], pose[j][2] = -pose[j][2];
    const Vec3 aa = log_rotation(rct * g);
    pose[0][0] = aa.x, pose[0][1] = aa.y, pose[0][2] = aa.z;
    const Vec3 t = to_cam(wrist);
    float* p = lab.hand_params[h];
    for (int j = 0; j < geometry::kHandJoints; ++j)
      for (int c = 0; c < 3; ++c) p[3 * j + c] = pose[j][c];
    for (int k = 0; k < geometry::kHandShapeCoeffs; ++k) p[48 + k] = style[h].shape[k];
    p[58] = t.x, p[59] = t.y, p[60] = t.z;
    const Status st = geometry::hand_forward_kinematics(kHandModel, h, pose, style[h].shape, &p[58], lab.joints[h]);
    if (!st.ok()) throw std::runtime_error(std::string("synth: hand FK: ") + st.message);
    int inside = 0;
    bool wrist_in = false;
    for (int k = 0; k < kKeypoints; ++k) {
      const float* q = lab.joints[h][k];
      const float u = focal * q[0] / q[2] + size * 0.5f, v = focal * q[1] / q[2] + size * 0.5f;
      const bool in = q[2] > 50.0f && u >= 0 && v >= 0 && u < size && v < size;
      inside += in;
      if (k == 0) wrist_in = in;
    }
    lab.hand_visible[h] = wrist_in && inside * 2 >= kKeypoints;
    const uint8_t id = h == 0 ? kIdLeftHand : kIdRightHand;
    for (size_t b = 0; b < sizeof(kBones) / sizeof(kBones[0]); ++b) {
      const float* qa = lab.joints[h][kBones[b][0]];
      const float* qb = lab.joints[h][kBones[b][1]];
      const Vec3 a{qa[0] * 1e-3f, qa[1] * 1e-3f, qa[2] * 1e-3f}, e{qb[0] * 1e-3f, qb[1] * 1e-3f, qb[2] * 1e-3f};
      const float r = BoneRadius(static_cast<int>(b)) * 1e-3f * style[h].radius_scale;
      const int steps = std::max(1, static_cast<int>(ceilf(geometry::norm(e - a) / (0.35f * r))));
      for (int i = 0; i <= steps; ++i) {
        const float w = static_cast<float>(i) / steps;
        raster.sphere((1 - w) * a + w * e, r, style[h].albedo, lit, id);
      }
    }
  }

  // Downsample (box filter), exposure, sensor noise, quantise.
  frame->rgb.resize(static_cast<size_t>(size) * size * 3);
  const float g = gain * (1.0f + flicker * sinf(5.0f * s + phase));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int sy = 0; sy < kSupersample; ++sy)
          for (int sx = 0; sx < kSupersample; ++sx)
            acc += raster.rgb[((static_cast<size_t>(y) * kSupersample + sy) * ss + x * kSupersample + sx) * 3 + c];
        const float v = 255.0f * g * acc / (kSupersample * kSupersample) + noise_sigma * static_cast<float>(rng.normal());
        frame->rgb[(static_cast<size_t>(y) * size + x) * 3 + c] = static_cast<uint8_t>(std::clamp(lroundf(v), 0l, 255l));
      }
  if (aux) {
    aux->size = ss;
    aux->focal = raster.focal();
    aux->cx = raster.cx();
    aux->cy = raster.cy();
    aux->depth = raster.depth;
    aux->id = raster.id;
  }
}

ClipStream::ClipStream(const SynthConfig& config, uint64_t seed, int action) : scene_(std::make_unique<Scene>()) {
  if (action < 0 || action >= static_cast<int>(config.actions.size()))
    throw std::runtime_error("synth: action " + std::to_string(action) + " out of range 0.." +
                             std::to_string(static_cast<int>(config.actions.size()) - 1) + " of config '" + config.name + "'");
  if (config.image_size < 16 || config.image_size > 1024 || config.frames < 1)
    throw std::runtime_error("synth: config '" + config.name + "' needs image_size in 16..1024 and frames >= 1");
  Scene& sc = *scene_;
  sc.config = config;
  Rng rng(SplitMix64(seed));
  sc.info.action = action;
  sc.info.verb = config.actions[action][0];
  sc.info.noun = config.actions[action][1];
  sc.motion = MotionForVerb(config.verbs[sc.info.verb], sc.info.verb);
  sc.size = config.image_size;
  sc.ss = sc.size * kSupersample;
  sc.focal = sc.size * static_cast<float>(rng.uniform(0.95, 1.25));
  sc.info.camera[0] = sc.info.camera[1] = sc.focal;
  sc.info.camera[2] = sc.info.camera[3] = sc.size * 0.5f;

  const ShapeFamily fam = FamilyForNoun(config.nouns[sc.info.noun]);
  sc.shape = SampleShape(rng, fam);
  sc.base = BaseRotation(rng, fam);
  sc.centre = {static_cast<float>(rng.uniform(-0.04, 0.04)), static_cast<float>(rng.uniform(0.0, 0.04)),
               static_cast<float>(rng.uniform(0.28, 0.4))};
  sc.texture = RandomTexture(rng);
  {
    geometry::Superquadric at_rest = sc.shape;
    at_rest.rotation = sc.base;
    const geometry::Aabb box = geometry::bounding_box(at_rest);
    sc.half_x = 0.5f * (box.max.x - box.min.x);
    sc.half_y = 0.5f * (box.max.y - box.min.y);
  }
  sc.axes = ComputeFingerAxes();
  for (int h = 0; h < 2; ++h) {
    HandStyle& st = sc.style[h];
    for (float& b : st.shape) b = static_cast<float>(0.8 * rng.normal());
    for (float& b : st.finger_bias) b = static_cast<float>(rng.uniform(-0.12, 0.12));
    st.spread = static_cast<float>(rng.uniform(0.3, 1.5));
    st.radius_scale = static_cast<float>(rng.uniform(0.85, 1.15));
    for (float& j : sc.grasp_jitter[h]) j = static_cast<float>(rng.uniform(-0.2, 0.2));
  }
  // Skin tone (or a glove, 1 in 5) shared by both hands.
  const Vec3 light_skin{0.93f, 0.76f, 0.65f}, dark_skin{0.36f, 0.24f, 0.17f};
  const float tone = static_cast<float>(rng.uniform(0, 1));
  const Vec3 skin = rng.below(5) == 0 ? RandomColour(rng) : (1 - tone) * light_skin + tone * dark_skin;
  sc.style[0].albedo = sc.style[1].albedo = skin;
  sc.rest_wrist[0] = {static_cast<float>(rng.uniform(-0.17, -0.09)), static_cast<float>(rng.uniform(0.08, 0.14)),
                      static_cast<float>(rng.uniform(0.26, 0.34))};
  sc.rest_f[0] = normalized({static_cast<float>(rng.uniform(0.1, 0.6)), -0.2f, 1});
  sc.rest_d[0] = normalized({static_cast<float>(rng.uniform(-0.3, 0.3)), -1, 0});
  sc.rest_wrist[1] = {0.13f, 0.11f, 0.3f};
  sc.rest_f[1] = normalized({-0.3f, -0.2f, 1});
  sc.rest_d[1] = {0, -1, 0};

  sc.t_start = static_cast<float>(rng.uniform(0.0, 0.25));
  sc.t_end = static_cast<float>(rng.uniform(0.7, 1.0));
  sc.amplitude = static_cast<float>(rng.uniform(0.75, 1.25));
  sc.cycles = static_cast<float>(rng.uniform(1.6, 2.6));
  sc.phase = static_cast<float>(rng.uniform(0, 2 * kPi));
  sc.sign = 1;
  for (int a = 0; a < 3; ++a) {
    sc.cam_drift[a] = static_cast<float>(rng.uniform(-0.06, 0.06));
    sc.cam_jitter[a] = static_cast<float>(rng.uniform(0, 0.012));
    sc.cam_freq[a] = static_cast<float>(rng.uniform(4, 14));
    sc.cam_phase[a] = static_cast<float>(rng.uniform(0, 2 * kPi));
  }
  sc.cam_shift = {static_cast<float>(rng.uniform(-0.015, 0.015)), static_cast<float>(rng.uniform(-0.015, 0.015)),
                  static_cast<float>(rng.uniform(-0.015, 0.015))};

  // Clutter: generic superquadrics behind the object, and a container for take out / put in. Not the nouns'
  // families: the backbone pools the whole frame, so another noun's shape in view would make the label ambiguous.
  const int n_clutter = rng.below(4);
  const ShapeFamily generic{{0.1f, 1.0f}, {0.1f, 1.0f}, {0.02f, 0.06f}, {0.02f, 0.06f}, {0.02f, 0.07f}};
  for (int i = 0; i < n_clutter; ++i) {
    Clutter c;
    c.sq = SampleShape(rng, generic);
    c.sq.rotation = BaseRotation(rng, ShapeFamily{});
    c.sq.translation = {static_cast<float>(rng.uniform(-0.3, 0.3)), static_cast<float>(rng.uniform(-0.02, 0.12)),
                        static_cast<float>(rng.uniform(0.55, 0.9))};
    c.texture = RandomTexture(rng);
    sc.clutter.push_back(c);
  }
  if (sc.motion == Motion::kTakeOut || sc.motion == Motion::kPutIn) {
    Clutter box;
    box.sq.e1 = box.sq.e2 = 0.15f;
    box.sq.scale = {0.08f, 0.055f, 0.07f};
    box.sq.translation = sc.centre + Vec3{0, 0.09f + sc.half_y + 0.02f, 0.02f};
    box.texture = RandomTexture(rng);
    sc.clutter.push_back(box);
  }

  sc.margin = sc.ss / 4;
  BuildBackground(rng, sc.ss + 2 * sc.margin, &sc.background);
  sc.light.direction = normalized({static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1.5, -0.3)),
                                   static_cast<float>(rng.uniform(-1, 0.2))});
  sc.light.colour = {static_cast<float>(rng.uniform(0.9, 1.1)), static_cast<float>(rng.uniform(0.9, 1.1)),
                     static_cast<float>(rng.uniform(0.9, 1.1))};
  sc.light.ambient = static_cast<float>(rng.uniform(0.25, 0.55));
  sc.light.diffuse = static_cast<float>(rng.uniform(0.45, 0.85));
  sc.light.specular = static_cast<float>(rng.uniform(0.0, 0.25));
  sc.noise_sigma = static_cast<float>(rng.uniform(2, 9));
  sc.gain = static_cast<float>(rng.uniform(0.8, 1.15));
  sc.flicker = static_cast<float>(rng.uniform(0, 0.05));
  sc.frame_seed = rng.next();

  // theta: the object at rest pose of frame 0 (camera 0 = world), plus the verb's frame-0 motion.
  const Key k0 = sc.Animate(0.0f);
  const Mat3 r0 = k0.obj_motion * sc.base;
  const Vec3 e = euler_zyx(r0);
  const Vec3 t0 = sc.centre + k0.obj_offset;
  const float theta[geometry::kThetaSize] = {sc.shape.e1, sc.shape.e2, sc.shape.scale.x, sc.shape.scale.y,
                                             sc.shape.scale.z, e.x, e.y, e.z, t0.x, t0.y, t0.z};
  std::copy(theta, theta + geometry::kThetaSize, sc.info.theta);
}

ClipStream::~ClipStream() = default;
const ClipInfo& ClipStream::info() const { return scene_->info; }
int ClipStream::frames() const { return scene_->config.frames; }
int ClipStream::next_index() const { return next_; }

bool ClipStream::next(Frame* frame, RenderAux* aux) {
  if (next_ >= scene_->config.frames) return false;
  scene_->Render(next_, frame, aux);
  ++next_;
  return true;
}

}  // namespace sqhoi::synth
