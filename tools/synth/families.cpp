#include "tools/synth/families.hpp"

#include <cstdint>

namespace sqhoi::synth {

// Each family differs from the others in at least one scale-free silhouette cue (aspect ratio, corner
// roundness, thickness) by a clear gap, because the depth and so the absolute size are unknown.
// Sizes in pixels at 0.34 m and f = 110 px: about 650 px per metre of semi-axis.
ShapeFamily FamilyForNoun(const std::string& noun) {
  //                     e1            e2            ax              ay              az
  // Flat sharp panel facing the camera, portrait 1.3-1.5.
  if (noun == "book") return {{0.1f, 0.2f}, {0.1f, 0.2f}, {0.055f, 0.065f}, {0.075f, 0.09f}, {0.01f, 0.016f}, false, true};
  // Barrel-shaped cup: rounded profile (e1 0.6-0.8), height / radius 1.1-1.4.
  if (noun == "espresso") return {{0.6f, 0.8f}, {0.9f, 1.0f}, {0.028f, 0.033f}, {0, 0}, {0.034f, 0.044f}, true};
  // Flattened bottle with rounded ends (e1 0.75-0.95), height / width 1.8-2.3, depth / width 0.45-0.6.
  if (noun == "lotion") return {{0.75f, 0.95f}, {0.5f, 0.8f}, {0.03f, 0.034f}, {0.015f, 0.019f}, {0.06f, 0.072f}};
  // Tall sharp-edged can: height / radius 3.3-4.3.
  if (noun == "spray") return {{0.15f, 0.3f}, {0.9f, 1.0f}, {0.02f, 0.023f}, {0, 0}, {0.075f, 0.09f}, true};
  // Tall sharp square carton: height / width 2.3-2.7.
  if (noun == "milk") return {{0.1f, 0.2f}, {0.1f, 0.2f}, {0.03f, 0.034f}, {0, 0}, {0.075f, 0.085f}, true};
  // Squat sharp tin: height / radius 0.4-0.6 (espresso 1.1-1.4).
  if (noun == "cocoa") return {{0.1f, 0.25f}, {0.9f, 1.0f}, {0.042f, 0.048f}, {0, 0}, {0.019f, 0.027f}, true};
  // Pillow bag: rounded square front (e1 0.5-0.7, height / width 0.9-1.15), thin (depth / width 0.2-0.3).
  if (noun == "chips") return {{0.5f, 0.7f}, {0.4f, 0.6f}, {0.066f, 0.075f}, {0.015f, 0.021f}, {0.066f, 0.078f}};
  // Sharp near-cube box: every side ratio 0.85-1.2.
  if (noun == "cappuccino") return {{0.1f, 0.2f}, {0.1f, 0.2f}, {0.045f, 0.052f}, {0.042f, 0.05f}, {0.044f, 0.052f}};
  // Unknown noun: a family from the name's FNV-1a hash, so any config works.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : noun) h = (h ^ c) * 1099511628211ull;
  auto pick = [&h](float lo, float hi) {
    h = h * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<float>((h >> 40) & 0xffff) / 65535.0f;
  };
  const float e1 = pick(0.15f, 1.0f), e2 = pick(0.15f, 1.0f), ax = pick(0.02f, 0.06f), ay = pick(0.02f, 0.06f),
              az = pick(0.03f, 0.1f);
  return {{e1, e1 + 0.15f}, {e2, e2 + 0.15f}, {ax, ax * 1.2f}, {ay, ay * 1.2f}, {az, az * 1.2f}};
}

}  // namespace sqhoi::synth
