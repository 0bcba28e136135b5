// Reads a camera file through the installed library and projects a point.
#include <iostream>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/io/camera_yaml.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const voxmatch::Camera camera = voxmatch::io::readCamera(argv[1]);
  const auto pixel = camera.project(Eigen::Vector3d(0.0, 0.0, 10.0));
  if (!pixel) return 1;
  std::cout << camera.width_px << "x" << camera.height_px << " " << pixel->x() << " " << pixel->y()
            << "\n";
  return 0;
}
