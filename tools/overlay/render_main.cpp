// sqhoi-geometry-render OUT.png: draws a superquadric (theta) and two FK hands
// with their contacts into a PNG; a smoke check of the overlay helpers.
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "runtime/geometry/hand_object.hpp"
#include "sqhoi_generated/hand_model_data.hpp"
#include "tools/overlay/geometry_overlay.hpp"

namespace g = sqhoi::geometry;

int main(int argc, char** argv) {
  const char* usage = "usage: sqhoi-geometry-render OUT.png\n"
                      "draws a superquadric and two FK hands with their contacts into OUT.png (.png or .jpg)\n";
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("%s", usage);
    return 0;
  }
  if (argc != 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  const float theta[11] = {0.4f, 1.3f, 0.04f, 0.03f, 0.06f, 0.3f, -0.2f, 0.5f, 0.0f, 0.02f, 0.45f};
  g::Superquadric object;
  if (!g::superquadric_from_theta(theta, &object).ok()) return 1;
  float params[2][61] = {};
  for (int h = 0; h < 2; ++h) {
    params[h][0] = -1.4f;                                  // palm towards the camera
    for (int j = 1; j < 16; ++j) params[h][3 * j + 2] = 0.35f;  // fingers curl about z
    params[h][58] = h ? -0.11f : 0.11f;
    params[h][59] = 0.02f;
    params[h][60] = 0.45f;
  }
  float keypoints[2][21][3];
  g::HandObjectGeometry geo;
  sqhoi::Status st = g::hands_forward_kinematics(g::kHandModel, params, keypoints);
  if (st.ok()) st = g::measure_hand_object(object, keypoints, {}, &geo);
  if (!st.ok()) {
    std::fprintf(stderr, "sqhoi-geometry-render: %s\n", st.message);
    return 1;
  }
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
  const sqhoi::overlay::PinholeCamera camera;
  sqhoi::overlay::draw_superquadric_wireframe(image, object, camera, cv::Scalar(255, 200, 0));
  sqhoi::overlay::draw_hand_skeleton(image, keypoints[0], camera, cv::Scalar(0, 255, 0), geo.contact[0]);
  sqhoi::overlay::draw_hand_skeleton(image, keypoints[1], camera, cv::Scalar(0, 200, 255), geo.contact[1]);
  bool written = false;
  try {  // OpenCV throws for an extension it has no writer for
    written = cv::imwrite(argv[1], image);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "sqhoi-geometry-render: cannot write %s: %s\n", argv[1], e.err.c_str());
    return 1;
  }
  if (!written) {
    std::fprintf(stderr, "sqhoi-geometry-render: cannot write %s\n", argv[1]);
    return 1;
  }
  std::printf("wrote %s: %d + %d contacts, penetration %.1f mm, intersection %.0f mm^3\n", argv[1],
              geo.contact_count[0], geo.contact_count[1], geo.max_penetration_mm, geo.intersection_volume_mm3);
  return 0;
}
