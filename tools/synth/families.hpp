// Shape family of each noun: superquadric exponent and semi-axis ranges
// (metres). Several nouns share a family type (cylinders: espresso, cocoa,
// spray, lotion; boxes: milk, cappuccino, book; chips is a pillow bag) and
// differ in proportions, which survive the unknown depth, not colour.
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
