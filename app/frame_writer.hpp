#pragma once
// Headless frames as PNG files (DIR/frames/seed<N>_<count>_<stage>.png),
// rendered through OSMesa by render/. Only granbend-gui links this (the
// executable carries the OSMesa glue); the GL context is created with the
// first frame, so a run without frames never makes one.
#include <string>

#include "experiment.hpp"

namespace granbend {

FrameSink make_png_frame_sink(const Preset& preset, const std::string& out_dir);

}  // namespace granbend
