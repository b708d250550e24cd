// vbic::perception from the installed package: ORB features on a checkerboard drawn in code, so
// that OpenCV, private to the library, is linked and runs behind the public header.
#include <vbic/perception/orb_features.hpp>

#include <cstdio>

int main() {
  vbic::io::RgbImage image;
  image.width = 320;
  image.height = 240;
  image.rgb.resize(3 * static_cast<std::size_t>(image.width) * image.height);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const std::uint8_t grey = ((u / 20 + v / 20) % 2) ? 230 : 20;
      std::uint8_t* p = image.pixel(u, v);
      p[0] = p[1] = p[2] = grey;
    }
  }
  const std::vector<vbic::perception::Feature> features = vbic::perception::extract_orb(image);
  if (features.size() < 20) {
    std::fprintf(stderr, "perception_consumer: only %zu ORB features on a checkerboard\n", features.size());
    return 1;
  }
  std::printf("perception_consumer: %zu ORB features\n", features.size());
  return 0;
}
