#include "tools/synth/families.hpp"

#include <cstdint>

namespace sqhoi::synth {

ShapeFamily FamilyForNoun(const std::string& noun) {
  //                     e1            e2            ax              ay              az
  if (noun == "book") return {{0.1f, 0.25f}, {0.1f, 0.25f}, {0.065f, 0.085f}, {0.09f, 0.115f}, {0.012f, 0.022f}, false, true};
  if (noun == "espresso") return {{0.2f, 0.45f}, {0.8f, 1.1f}, {0.026f, 0.034f}, {0, 0}, {0.035f, 0.05f}, true};
  if (noun == "lotion") return {{0.35f, 0.7f}, {0.6f, 1.0f}, {0.028f, 0.036f}, {0.018f, 0.026f}, {0.065f, 0.085f}};
  if (noun == "spray") return {{0.15f, 0.35f}, {0.85f, 1.1f}, {0.022f, 0.03f}, {0, 0}, {0.075f, 0.1f}, true};
  if (noun == "milk") return {{0.15f, 0.35f}, {0.15f, 0.35f}, {0.033f, 0.043f}, {0, 0}, {0.08f, 0.1f}, true};
  // Squat tin: height / radius 0.6-1.0, where espresso is 1.0-1.9.
  if (noun == "cocoa") return {{0.15f, 0.35f}, {0.85f, 1.1f}, {0.04f, 0.05f}, {0, 0}, {0.028f, 0.038f}, true};
  // Pillow-shaped bag: the only flat, rounded noun (a tube would differ from spray by size alone).
  if (noun == "chips") return {{0.5f, 0.8f}, {0.3f, 0.5f}, {0.06f, 0.075f}, {0.015f, 0.025f}, {0.08f, 0.1f}};
  if (noun == "cappuccino") return {{0.15f, 0.35f}, {0.15f, 0.35f}, {0.045f, 0.06f}, {0.028f, 0.036f}, {0.06f, 0.075f}};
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
