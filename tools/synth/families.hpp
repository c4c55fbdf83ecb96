// Shape family of each noun: superquadric exponent and semi-axis ranges
// (metres). Every pair of known nouns differs clearly in a scale-free
// silhouette cue (aspect ratio, thickness, corner roundness), which survives
// the unknown depth; colour never identifies a noun.
#pragma once

#include <string>

namespace sqhoi::synth {

struct Range {
  float lo, hi;
};
struct ShapeFamily {
  Range e1, e2, ax, ay, az;
  bool round = false;   // ax == ay (circular cross-section)
  bool faces_camera = false;  // z axis towards the camera (book) instead of up
};

// Known H2O nouns get hand-made families; any other name a family derived from its hash.
ShapeFamily FamilyForNoun(const std::string& noun);

}  // namespace sqhoi::synth
