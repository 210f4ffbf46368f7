// avs-modelgen: writes the object detector's appearance models — model images
// of every label's faces and their index models.yaml (model_images.h) — from
// the simulator's label textures, so the detector and the simulated camera
// agree on what each object looks like.
//
//   avs-modelgen --out firmware_config/models
//
// Exit codes: 0 ok, 1 a file could not be written, 2 bad usage.
#include <iostream>
#include <string>

#include "onboard/common/flags.h"
#include "tools/sim/render/model_images.h"

int main(int argc, char** argv) {
  std::string out;
  avs::common::FlagParser flags(
      "avs-modelgen", "avs-modelgen --out DIR",
      "Writes model images (PNG, every label x face {front, back, left, right, top} x long side {256, 128} px)\n"
      "and their index models.yaml into DIR, creating it if needed. Deterministic: the same build writes\n"
      "pixel-identical images.");
  flags.AddString("out", &out, "output directory, e.g. firmware_config/models (required)");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;
  if (out.empty()) {
    std::cerr << "avs-modelgen: --out DIR is required (see --help)\n";
    return 2;
  }
  if (absl::Status s = avs::sim::render::WriteModelSet(out); !s.ok()) {
    std::cerr << "avs-modelgen: " << s.message() << "\n";
    return 1;
  }
  std::cout << "avs-modelgen: wrote model images and " << avs::sim::render::kModelIndexFileName << " to " << out
            << "\n";
  return 0;
}
